"""The verifier's own clearance geometry: capsules against floor-to-ceiling pillars.

Written apart from the planners' geometry (Bug2 chooses its side with
:mod:`planner.bug2.clearance`) so that a fault in one is not repeated by the other; a test
holds the two together on random configurations.

A pillar is a vertical cylinder of infinite height, so the distance of a capsule (the segment
A-B swept by a ball of radius rho) from its surface is the planar distance of the projected
segment from the pillar's axis, less the pillar's radius and rho. The planar point-to-segment
distance is the least of the distances to the two end points and, when the foot of the
perpendicular falls inside the segment, the perpendicular distance |cross(B - A, C - A)| / |B - A|.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot


def axis_distance(A: np.ndarray, B: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Planar distance from segments A-B to a vertical axis through ``center``, in [m].

    Args:
        A, B: Segment end points in [m]. Shape (..., 3) (z is ignored) or (..., 2).
        center: The axis' (x, y) in [m]. Shape (2,).

    Returns:
        Shape (...,).
    """
    a = A[..., :2] - center
    e = B[..., :2] - A[..., :2]
    length = np.hypot(e[..., 0], e[..., 1])
    ends = np.minimum(np.hypot(a[..., 0], a[..., 1]), np.hypot(a[..., 0] + e[..., 0], a[..., 1] + e[..., 1]))
    # foot of the perpendicular from the axis: A + u e with u = -a.e / |e|^2, inside when 0 < u < 1
    dot = -(a[..., 0] * e[..., 0] + a[..., 1] * e[..., 1])
    inside = (dot > 0) & (dot < length**2)
    cross = np.abs(e[..., 0] * a[..., 1] - e[..., 1] * a[..., 0])
    perp = np.divide(cross, length, out=np.full_like(length, np.inf), where=length > 0)
    return np.where(inside, np.minimum(perp, ends), ends)


def capsule_clearance(A: np.ndarray, B: np.ndarray, rho: np.ndarray, center: np.ndarray,
                      radius: float) -> np.ndarray:
    """Gap between capsules (A-B, radius rho) and a pillar's surface in [m]; < 0: they overlap.

    Args:
        A, B: Capsule axis end points in [m]. Shape (N, L, 3).
        rho: Capsule radii in [m]. Shape (L,).
        center: Pillar axis (x, y) in [m]. Shape (2,).
        radius: Pillar radius in [m].

    Returns:
        Shape (N, L).
    """
    return axis_distance(A, B, np.asarray(center, float)) - radius - rho


def point_clearance(P: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    """Gap between points P (N, 3) and a pillar's surface in [m]. Shape (N,)."""
    d = P[:, :2] - np.asarray(center, float)
    return np.hypot(d[:, 0], d[:, 1]) - radius


def capsule_radii(robot: SerialRobot) -> np.ndarray:
    """Radii of the capsules between consecutive chain points in [m]: the base column takes
    link 1's radius, then link 1..n. Shape (n + 1,)."""
    return np.concatenate([[robot.radii[0]], robot.radii])


def capsule_names(robot: SerialRobot) -> list[str]:
    """Names of the capsules between chain points: the base column, then link 1..n."""
    return ["base"] + [f"link {i + 1}" for i in range(robot.n_joints)]
