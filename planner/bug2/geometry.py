"""Bug2's exact planar geometry: lines, circular arcs and the path they make, by arc length.

The pieces a Bug2 path is made of (:class:`Line`, :class:`Arc`), the detours and key points the
seed's §4.4 asks for, and :class:`Bug2Path`, evaluated at any arc length s in [m] with its
derivatives. Line-circle intersections use the parametric m-line p(t) = m1 + t (m2 - m1), exact
for vertical and horizontal lines (the seed's slope form is not; docs/seed-errata.md, "Bug2"). The
algorithm that builds a path is in :mod:`planner.bug2.plan`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import PathError

TOL = 1e-9
"""Geometric tolerance in [m]: penetrations, gaps and distances below it count as zero."""

ANGLE_TOL = 1e-9  # [rad]; smaller tangent jumps are not corners
TWO_PI = 2.0 * math.pi

Circle = tuple[ArrayLike, float]
"""A pillar: centre in [m], shape (2,), and radius in [m]."""


def frozen_array(x: ArrayLike) -> np.ndarray:
    """A read-only float copy of ``x`` (the path classes are frozen)."""
    a = np.array(x, dtype=float)
    a.setflags(write=False)
    return a


def fmt_point(p: ArrayLike) -> str:
    """A planar point (2,) in [m] for messages."""
    x, y = np.asarray(p, float)
    return f"({x:.6g}, {y:.6g})"


def unit_vector(theta: np.ndarray) -> np.ndarray:
    """Unit vectors at angles ``theta`` in [rad]: shape theta.shape + (2,)."""
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


@dataclass(frozen=True, eq=False)
class Line:
    """Straight segment from ``p0`` to ``p1``, both in [m], shape (2,)."""

    p0: np.ndarray
    p1: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "p0", frozen_array(self.p0))
        object.__setattr__(self, "p1", frozen_array(self.p1))

    @property
    def length(self) -> float:
        return float(np.hypot(*(self.p1 - self.p0)))

    @property
    def start(self) -> np.ndarray:
        return self.p0

    @property
    def end(self) -> np.ndarray:
        return self.p1

    def eval(self, u: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` (0..3) w.r.t. arc length at ``u`` in [m] from ``p0``. Shape (N,) -> (N, 2)."""
        u = np.asarray(u, float)
        L = self.length
        e = (self.p1 - self.p0) / L if L > 0 else np.zeros(2)
        if order == 0:
            f = (u / L if L > 0 else np.zeros_like(u))[:, None]
            return (1.0 - f) * self.p0 + f * self.p1  # exact at both ends
        return np.broadcast_to(e if order == 1 else np.zeros(2), (len(u), 2)).copy()


@dataclass(frozen=True, eq=False)
class Arc:
    """Circular arc: ``center`` in [m] (2,), ``radius`` in [m], start angle ``theta0`` and signed
    ``sweep`` in [rad] (positive counter-clockwise)."""

    center: np.ndarray
    radius: float
    theta0: float
    sweep: float

    def __post_init__(self):
        object.__setattr__(self, "center", frozen_array(self.center))
        for name in ("radius", "theta0", "sweep"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep)

    @property
    def start(self) -> np.ndarray:
        return self.center + self.radius * unit_vector(np.float64(self.theta0))

    @property
    def end(self) -> np.ndarray:
        return self.center + self.radius * unit_vector(np.float64(self.theta0 + self.sweep))

    def eval(self, u: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` (0..3) w.r.t. arc length at ``u`` in [m] from the start. Shape (N,) -> (N, 2)."""
        u = np.asarray(u, float)
        sg = 1.0 if self.sweep >= 0 else -1.0
        th = self.theta0 + sg * u / self.radius
        radial, tangent = unit_vector(th), sg * unit_vector(th + math.pi / 2)
        if order == 0:
            return self.center + self.radius * radial
        return [tangent, -radial / self.radius, -tangent / self.radius**2][order - 1]


Primitive = Line | Arc


@dataclass(frozen=True, eq=False)
class Detour:
    """One boundary walk, from its hit point to its leave point.

    Attributes:
        pillars: 0-based indices of the pillars walked around, in the order met.
        hit, bypass, leave: Hit point, boundary point farthest from the m-line, leave point,
            in [m], shape (2,).
        s_hit, s_bypass, s_leave: Their arc-length positions on the path in [m].
    """

    pillars: tuple[int, ...]
    hit: np.ndarray
    bypass: np.ndarray
    leave: np.ndarray
    s_hit: float
    s_bypass: float
    s_leave: float

    def __post_init__(self):
        object.__setattr__(self, "pillars", tuple(int(i) for i in self.pillars))
        for name in ("hit", "bypass", "leave"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        for name in ("s_hit", "s_bypass", "s_leave"):
            object.__setattr__(self, name, float(getattr(self, name)))


@dataclass(frozen=True, eq=False)
class KeyPoint:
    """A named point of the path: ``name`` in start/hit/bypass/leave/goal, ``point`` in [m] (2,),
    ``s`` in [m], ``detour`` the 0-based detour index (None for start and goal)."""

    name: Literal["start", "hit", "bypass", "leave", "goal"]
    point: np.ndarray
    s: float
    detour: int | None


@dataclass(frozen=True, eq=False)
class Corner:
    """A tangent discontinuity: at ``s`` in [m] and ``point`` in [m] (2,), the tangent turns by
    ``angle`` in [rad] (positive counter-clockwise). ``kind``: "hit" (m-line onto a pillar),
    "leave" (pillar onto the m-line) or "switch" (from one pillar to an overlapping one)."""

    s: float
    point: np.ndarray
    angle: float
    kind: Literal["hit", "leave", "switch"]


@dataclass(frozen=True, eq=False)
class Bug2Path:
    """A Bug2 path: lines and arcs laid end to end, parameterised by arc length s in [m].

    C-infinity inside each primitive, C0 at :attr:`corners` (hit, leave and pillar-switch points,
    where the tangent jumps: a follower must stop there or blend them), C1 elsewhere. Has the
    ``length``, ``dof`` and ``eval(s, order)`` of :class:`planner.paths.base.GeometricPath`, in the plane.

    Attributes:
        start, goal: In [m], shape (2,).
        primitives: The pieces in order; each ends where the next begins.
        detours: One per pillar group walked around.
        turn: "left" or "right".
        clearance: Margin added to every pillar radius in [m].
        breaks: Arc length at the ends of the primitives in [m]. Shape (P + 1,).
    """

    start: np.ndarray
    goal: np.ndarray
    primitives: tuple[Primitive, ...]
    detours: tuple[Detour, ...] = ()
    turn: str = "left"
    clearance: float = 0.0
    breaks: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "start", frozen_array(self.start))
        object.__setattr__(self, "goal", frozen_array(self.goal))
        object.__setattr__(self, "primitives", tuple(self.primitives))
        object.__setattr__(self, "detours", tuple(self.detours))
        lengths = [p.length for p in self.primitives]
        object.__setattr__(self, "breaks", frozen_array(np.concatenate([[0.0], np.cumsum(lengths)])))

    @property
    def length(self) -> float:
        """Total arc length in [m]."""
        return float(self.breaks[-1])

    @property
    def dof(self) -> int:
        return 2

    @property
    def hit_points(self) -> np.ndarray:
        """Shape (K, 2), one per detour."""
        return np.array([d.hit for d in self.detours]).reshape(-1, 2)

    @property
    def bypass_points(self) -> np.ndarray:
        """Shape (K, 2), one per detour."""
        return np.array([d.bypass for d in self.detours]).reshape(-1, 2)

    @property
    def leave_points(self) -> np.ndarray:
        """Shape (K, 2), one per detour."""
        return np.array([d.leave for d in self.detours]).reshape(-1, 2)

    @property
    def pillars(self) -> tuple[tuple[int, ...], ...]:
        """Pillar indices walked around, one tuple per detour."""
        return tuple(d.pillars for d in self.detours)

    @property
    def key_points(self) -> tuple[KeyPoint, ...]:
        """Start, then hit, bypass and leave point of each detour, then goal (the seed's sec. 4.4 list)."""
        pts = [KeyPoint("start", self.start, 0.0, None)]
        for k, d in enumerate(self.detours):
            pts += [KeyPoint("hit", d.hit, d.s_hit, k), KeyPoint("bypass", d.bypass, d.s_bypass, k),
                    KeyPoint("leave", d.leave, d.s_leave, k)]
        return (*pts, KeyPoint("goal", self.goal, self.length, None))

    @property
    def corners(self) -> tuple[Corner, ...]:
        """Junctions where the tangent jumps; the path is C1 everywhere else."""
        out = []
        for k in range(1, len(self.primitives)):
            a, b = self.primitives[k - 1], self.primitives[k]
            t_in, t_out = a.eval(np.array([a.length]), 1)[0], b.eval(np.array([0.0]), 1)[0]
            angle = math.atan2(t_in[0] * t_out[1] - t_in[1] * t_out[0], float(t_in @ t_out))
            if abs(angle) > ANGLE_TOL:
                kind: Literal["hit", "leave", "switch"] = (
                    ("switch" if isinstance(a, Arc) else "hit") if isinstance(b, Arc) else "leave")
                out.append(Corner(float(self.breaks[k]), b.start, angle, kind))
        return tuple(out)

    def eval(self, s: ArrayLike, order: int = 0, side: Literal["after", "before"] = "after") -> np.ndarray:
        """Derivative ``order`` (0 point, 1 unit tangent, 2 curvature vector, 3) w.r.t. s.

        Args:
            s: Arc length in [m], clipped to [0, length]. Scalar or shape (N,).
            order: 0..3.
            side: At a junction, use the primitive that starts there ("after") or ends there.

        Returns:
            Shape (2,) for scalar ``s``, else (N, 2).
        """
        s_arr = np.clip(np.atleast_1d(np.asarray(s, float)), 0.0, self.length)
        out = np.zeros((len(s_arr), 2))
        if not self.primitives:
            out[:] = self.start if order == 0 else 0.0
        else:
            k = np.clip(np.searchsorted(self.breaks, s_arr, "right" if side == "after" else "left") - 1,
                        0, len(self.primitives) - 1)
            for j in np.unique(k):
                m = k == j
                prim = self.primitives[j]
                u = np.where(s_arr[m] >= self.breaks[j + 1], prim.length, np.maximum(s_arr[m] - self.breaks[j], 0.0))
                out[m] = prim.eval(u, order)
        return out[0] if np.ndim(s) == 0 else out

    def point_at(self, s: ArrayLike) -> np.ndarray:
        """Position in [m] at arc length ``s`` in [m]; shape (2,) or (N, 2)."""
        return self.eval(s, 0)

    def tangent_at(self, s: ArrayLike, side: Literal["after", "before"] = "after") -> np.ndarray:
        """Unit tangent at arc length ``s`` in [m]; at a corner the outgoing one unless ``side="before"``."""
        return self.eval(s, 1, side)

    def sample(self, ds: float) -> tuple[np.ndarray, np.ndarray]:
        """Points spaced at most ``ds`` in [m] of arc length, including every primitive's end points.

        Returns:
            points: In [m]. Shape (N, 2).
            s: Their arc lengths in [m], increasing from 0 to ``length``. Shape (N,).
        """
        if not ds > 0:
            raise PathError(f"sample step ds must be > 0 m, got {ds}")
        pts, ss = [self.start[None]], [np.zeros(1)]
        for j, prim in enumerate(self.primitives):
            n = max(1, math.ceil(prim.length / ds))
            u = np.linspace(0.0, prim.length, n + 1)[1:]
            p = prim.eval(u, 0)
            nxt = self.primitives[j + 1] if j + 1 < len(self.primitives) else prim
            p[-1] = nxt.start if isinstance(nxt, Line) and nxt is not prim else prim.end  # m-line points are exact
            pts.append(p)
            ss.append(self.breaks[j] + u)
            ss[-1][-1] = self.breaks[j + 1]
        points = np.concatenate(pts)
        if np.hypot(*(points[-1] - self.goal)) <= TOL:
            points[-1] = self.goal  # a walk that leaves at the goal itself ends on an arc
        return points, np.concatenate(ss)


def line_circle_intersection(m1: ArrayLike, m2: ArrayLike, center: ArrayLike,
                             radius: float) -> tuple[float, float] | None:
    """Where the line p(t) = m1 + t (m2 - m1) meets a circle.

    Args:
        m1, m2: Two distinct points of the line in [m]. Shape (2,).
        center: Circle centre in [m]. Shape (2,).
        radius: In [m].

    Returns:
        (t_in, t_out) with t_in <= t_out (equal for a tangent line), or None if they do not meet.
    """
    m1, d, w = np.asarray(m1, float), np.asarray(m2, float) - m1, np.asarray(m1, float) - center
    dd = float(d @ d)
    t_mid = -float(d @ w) / dd
    h = float(np.hypot(*(w + t_mid * d)))  # distance of the centre from the line
    if h > radius:
        return None
    half = math.sqrt((radius - h) * (radius + h) / dd)
    return t_mid - half, t_mid + half


def min_distance_to_circles(points: ArrayLike, circles: Sequence[Circle]) -> np.ndarray:
    """Distance from each point to the nearest circle's surface, negative inside a disc.

    Args:
        points: In [m]. Shape (N, 2).
        circles: (centre (2,), radius) pairs in [m].

    Returns:
        In [m]. Shape (N,); +inf when there are no circles.
    """
    p = np.asarray(points, float).reshape(-1, 2)
    out = np.full(len(p), np.inf)
    for c, r in circles:
        out = np.minimum(out, np.hypot(*(p - np.asarray(c, float)).T) - float(r))
    return out
