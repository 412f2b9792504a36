"""Reachable workspace of a serial arm by sampling its joint ranges (seed report §2, Listing 2).

The seed evaluates forward kinematics in a loop over theta1..theta4 with theta5 = 0; here the
whole grid goes through one mapped CasADi function (:meth:`SerialRobot.tool_positions`). Joints
that never move the tool point (the Lynxmotion wrist roll, whose axis passes through it) are held
at the middle of their range, as the seed holds theta5 = 0. The ranges are the model's joint
limits, or the model file's ``seed_ranges`` (the seed's theta2..4 in [-pi/2, pi/2]).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.errors import ModelFileError

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot


@dataclass(frozen=True)
class WorkspaceExtent:
    """Extent of a sampled workspace. Lengths in [m].

    Attributes:
        shoulder: The last chain point fixed in the base (Lynxmotion: (0, 0, d1)). Shape (3,).
        max_reach: Largest tool distance from ``shoulder``.
        min_reach: Smallest tool distance from ``shoulder``.
        x, y, z: (min, max) of the tool coordinates in the base frame.
    """

    shoulder: tuple[float, float, float]
    max_reach: float
    min_reach: float
    x: tuple[float, float]
    y: tuple[float, float]
    z: tuple[float, float]


@dataclass(frozen=True)
class Workspace:
    """A sampled workspace.

    Attributes:
        robot: Model name.
        ranges: "limits" (the joint limits) or "seed" (the model file's ``seed_ranges``).
        lower, upper: Sampled joint ranges in [rad]. Shape (n,).
        fixed: 0-based joints held at mid-range because they do not move the tool point.
        Q: Sampled configurations in [rad]. Shape (N, n).
        points: Tool positions in [m]. Shape (N, 3).
        extent: Their extent.
    """

    robot: str
    ranges: str
    lower: np.ndarray
    upper: np.ndarray
    fixed: tuple[int, ...]
    Q: np.ndarray
    points: np.ndarray
    extent: WorkspaceExtent


MAX_GRID = 200_000  # samples beyond which the grid gives way to seeded uniform samples


def _joint_ranges(robot, seed_ranges: bool) -> tuple[np.ndarray, np.ndarray]:
    if not seed_ranges:
        return robot.q_min.copy(), robot.q_max.copy()
    ranges = robot.seed_ranges
    if ranges is None:
        raise ModelFileError(robot.source, "seed_ranges", "not given in the model file; sample the joint limits "
                             "instead (without --seed-ranges)")
    return np.array(ranges.lower, float), np.array(ranges.upper, float)


def _idle_joints(robot, rng: np.random.Generator) -> tuple[int, ...]:
    """Joints whose linear Jacobian column vanishes at random configurations."""
    Q = rng.uniform(robot.q_min, robot.q_max, size=(8, robot.n_joints))
    cols = np.array([np.linalg.norm(robot.jacobian(q)[:3], axis=0) for q in Q])
    return tuple(int(j) for j in np.flatnonzero(np.all(cols < 1e-12, axis=0)))


def _shoulder(robot, Q: np.ndarray) -> np.ndarray:
    """The last base origin, frame origin or tool point that does not move over the samples."""
    chain = robot.chain_points(Q[:: max(1, len(Q) // 64)])
    still = np.flatnonzero(np.ptp(chain, axis=0).max(axis=1) < 1e-12)
    return chain[0, still[-1]]


def extent_of(points: np.ndarray, shoulder: np.ndarray) -> WorkspaceExtent:
    """Extent of tool points (N, 3) about a shoulder point (3,), in [m]."""
    r = np.linalg.norm(points - shoulder, axis=1)
    lo, hi = points.min(axis=0), points.max(axis=0)
    return WorkspaceExtent(
        shoulder=(float(shoulder[0]) + 0.0, float(shoulder[1]) + 0.0, float(shoulder[2]) + 0.0),
        max_reach=float(r.max()),
        min_reach=float(r.min()),
        x=(float(lo[0]), float(hi[0])),
        y=(float(lo[1]), float(hi[1])),
        z=(float(lo[2]), float(hi[2])),
    )


def hull_size(points: np.ndarray) -> tuple[float, str]:
    """Size of the convex hull of tool points (N, 3): (volume in [m^3], "volume"), or (area in [m^2], "area")
    for a planar arm whose points share one coordinate. The hull encloses the true, possibly non-convex
    workspace: an upper bound."""
    from scipy.spatial import ConvexHull, QhullError

    spread = np.ptp(points, axis=0)
    keep = np.flatnonzero(spread > 1e-9 * max(1.0, float(spread.max())))
    try:
        size = float(ConvexHull(points[:, keep]).volume) if len(keep) >= 2 else 0.0
    except QhullError:  # degenerate (collinear) samples
        size = 0.0
    return size, "volume" if len(keep) == 3 else "area"


def sample_workspace(robot: SerialRobot, samples_per_joint: int = 15, seed_ranges: bool = False) -> Workspace:
    """Tool positions on a regular grid over the joint ranges.

    Args:
        robot: A :class:`~planner.robot.serial.SerialRobot`.
        samples_per_joint: Grid points per sampled joint (both range ends included, except on a
            full turn; an odd count includes the middle of a symmetric range).
        seed_ranges: Sample the model file's ``seed_ranges`` instead of the joint limits.

    Returns:
        The samples (samples_per_joint ** k of them for k joints that move the tool, or ``MAX_GRID``
        seeded uniform samples where that grid would be larger) and their extent.

    Raises:
        ModelFileError: ``seed_ranges`` asked for but absent from the model file.
    """
    lower, upper = _joint_ranges(robot, seed_ranges)
    fixed = _idle_joints(robot, np.random.default_rng(0))
    moving = robot.n_joints - len(fixed)
    if samples_per_joint ** moving > MAX_GRID:
        # A 6- or 7-joint grid would hold millions of points: seeded uniform samples instead.
        Q = np.random.default_rng(0).uniform(lower, upper, size=(MAX_GRID, robot.n_joints))
        Q[:, list(fixed)] = 0.5 * (lower + upper)[list(fixed)]
    else:
        # A full turn is sampled without its duplicate end point.
        axes = [np.array([0.5 * (lo + hi)]) if j in fixed
                else np.linspace(lo, hi, samples_per_joint, endpoint=hi - lo < 2 * np.pi - 1e-9)
                for j, (lo, hi) in enumerate(zip(lower, upper))]
        Q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, robot.n_joints)
    points = robot.tool_positions(Q)
    return Workspace(robot.name, "seed" if seed_ranges else "limits", lower, upper, fixed, Q, points,
                     extent_of(points, _shoulder(robot, Q)))
