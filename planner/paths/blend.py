"""Corner blending of a Cartesian polyline with a bounded deviation.

Each interior corner is replaced by a symmetric curvature-continuous (G2) blend: a clothoid
whose curvature ramps linearly from 0, a circular arc, and the mirrored clothoid (each a third
of the blend's length) — the classic transition curve of road and rail design. Unlike the
circular blend of Kunz & Stilman's TOTG (RSS 2012, §IV), whose curvature jumps where it meets
the lines, the joint path's q'' stays continuous and q''' bounded, which jerk-limited planners
need. The blend is built once at unit size by integrating its curvature, then scaled so that
its distance from the corner is the tolerance delta; the scale is capped so that the blend takes
at most half of each adjacent line (the deviation then shrinks to fit).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from planner.errors import PathError
from planner.paths.cartesian import Curve, Line3

_N = 20001  # integration points of the unit blend


def _unit_blend(turn: float) -> tuple[np.ndarray, float, float]:
    """Planar G2 blend of unit length turning by ``turn`` [rad] (to +y), starting at 0 along +x.

    Returns:
        Points (N, 2), the distance l from the corner to either end, and the corner's distance
        to the curve (its deviation).
    """
    u = np.linspace(0.0, 1.0, _N)
    km = 1.5 * turn  # ramps of 1/3 each: total turn = km (1 - 1/3)
    kappa = np.minimum(np.minimum(3 * u, 1.0), 3 * (1 - u)) * km
    heading = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(u))])
    c, s = np.cos(heading), np.sin(heading)
    du = np.diff(u)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * du)])
    y = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * du)])
    P = np.column_stack([x, y])
    end, d2 = P[-1], np.array([np.cos(turn), np.sin(turn)])
    # the corner: on the x axis, where the end tangent line crosses it
    ell = end[0] - end[1] * d2[0] / d2[1]
    corner = np.array([ell, 0.0])
    dev = float(np.min(np.linalg.norm(P - corner, axis=1)))
    return P, float(ell), dev


@dataclass(frozen=True, eq=False)
class G2Blend:
    """A corner blend in 3-D: corner ``C``, in-direction ``d1``, turn normal ``n``, scale ``scale``."""

    corner: np.ndarray
    d1: np.ndarray
    normal: np.ndarray
    turn: float
    scale: float

    @cached_property
    def _unit(self):
        return _unit_blend(self.turn)

    @property
    def length(self) -> float:
        return float(self.scale)

    @property
    def min_samples(self) -> int:
        """Dense sampling: the curvature peaks along the blend's middle third."""
        return 90

    @property
    def kinks(self) -> tuple[float, float]:
        """Arc lengths from the blend's start in [m] where its curvature has a kink (ramp meets arc)."""
        return (self.scale / 3, 2 * self.scale / 3)

    def point(self, u: np.ndarray) -> np.ndarray:
        """Points at arc lengths ``u`` in [m] from the blend's start. Shape (N, 3)."""
        P, ell, _ = self._unit
        w = np.clip(np.asarray(u, float) / self.scale, 0.0, 1.0)
        # the table point below w, then the rest of the way by 3-point Gauss-Legendre on the closed-form
        # heading: smooth in w (linear interpolation of the table would kink at every table point)
        k = np.minimum((w * (_N - 1)).astype(int), _N - 2)
        w0 = k / (_N - 1)
        dw = w - w0
        x, y = P[k, 0].copy(), P[k, 1].copy()
        for node, weight in ((-np.sqrt(0.6), 5 / 18), (0.0, 8 / 18), (np.sqrt(0.6), 5 / 18)):
            h = _heading(w0 + dw * (1 + node) / 2, 1.5 * self.turn)[0]
            x += weight * dw * np.cos(h)
            y += weight * dw * np.sin(h)
        start = self.corner - self.d1 * ell * self.scale
        return start + self.scale * (x[:, None] * self.d1 + y[:, None] * self.normal)

    def derivatives(self, u: np.ndarray) -> np.ndarray:
        """p, dp/du, d2p/du2, d3p/du3 at arc lengths ``u`` in [m], the heading in closed form. Shape (4, N, 3)."""
        w = np.clip(np.asarray(u, float) / self.scale, 0.0, 1.0)
        h, k, dk = _heading(w, 1.5 * self.turn)
        c, s = np.cos(h)[:, None], np.sin(h)[:, None]
        t, n = c * self.d1 + s * self.normal, -s * self.d1 + c * self.normal
        k, dk = k[:, None] / self.scale, dk[:, None] / self.scale**2
        return np.stack([self.point(u), t, k * n, dk * n - k**2 * t])


def _heading(w: np.ndarray, km: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Heading, curvature and its derivative of the unit blend at fractions ``w`` of its length.

    The curvature km min(3w, 1, 3(1 - w)) integrated in closed form (what :func:`_unit_blend` sums).
    """
    a, b = w < 1 / 3, w > 2 / 3
    h = np.where(a, 1.5 * w**2, np.where(b, 0.5 + 3 * (w - 2 / 3) - 1.5 * (w**2 - 4 / 9), 1 / 6 + (w - 1 / 3)))
    k = np.where(a, 3 * w, np.where(b, 3 * (1 - w), 1.0))
    dk = np.where(a, 3.0, np.where(b, -3.0, 0.0))
    return km * h, km * k, km * dk


def blend_polyline(points: np.ndarray, tolerance: float) -> tuple[Curve, list[float]]:
    """Lines and G2 blends through ``points`` with every interior corner rounded.

    Args:
        points: Waypoints in [m]. Shape (k, 3), consecutive points distinct.
        tolerance: Largest distance from a corner to its blend in [m].

    Returns:
        The curve and, per interior corner, its actual deviation in [m] (below ``tolerance``
        where the adjacent lines are too short for the full blend; 0 for collinear corners).
    """
    P = np.asarray(points, float)
    prims: list = []
    deviations: list[float] = []
    cursor = P[0]
    for i in range(1, len(P) - 1):
        a, b, c = P[i - 1], P[i], P[i + 1]
        d1 = (b - a) / np.linalg.norm(b - a)
        d2 = (c - b) / np.linalg.norm(c - b)
        turn = float(np.arccos(np.clip(d1 @ d2, -1.0, 1.0)))
        if turn < 1e-6:
            deviations.append(0.0)
            continue
        if turn > np.pi - 1e-6:
            raise PathError(f"waypoint {i + 1}: the path reverses there (A -> B -> A); a reversal cannot be blended: "
                            "rest at it (stop_at_waypoints: true) or split the task", segment=i + 1, point=b)
        normal = d2 - (d2 @ d1) * d1
        normal /= np.linalg.norm(normal)
        _, ell, dev = _unit_blend(turn)
        scale = tolerance / dev
        scale = min(scale, 0.5 * np.linalg.norm(b - cursor) / ell, 0.5 * np.linalg.norm(c - b) / ell)
        blend = G2Blend(b, d1, normal, turn, float(scale))
        prims.append(Line3(cursor, b - d1 * ell * scale))
        prims.append(blend)
        deviations.append(float(dev * scale))
        cursor = b + d2 * ell * scale
    prims.append(Line3(cursor, P[-1]))
    return Curve(tuple(p for p in prims if p.length > 0)), deviations
