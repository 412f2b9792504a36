"""Bug2 around floor-to-ceiling pillars: the exact planar path of a point tool.

Bug2 (V. J. Lumelsky and A. A. Stepanov, "Path-planning strategies for a point mobile automaton
moving amidst unknown obstacles of arbitrary shape", Algorithmica 2, 1987, sec. 3): follow the
m-line from start to goal; at a hit point H follow the obstacle boundary in a fixed direction
until a point Q of the m-line that is closer to the goal than H and from which the goal
direction is free, then follow the m-line again. If the walk returns to H the goal is
unreachable.

A pillar is a disc in the horizontal plane, inflated by the clearance. Overlapping discs form one
obstacle: the boundary of their union is a closed chain of circular arcs joined at circle-circle
intersections, walked arc by arc. Line-circle intersections use the parametric m-line
p(t) = m1 + t (m2 - m1); the seed report's slope form (sec. 4.3.3) has a wrong linear coefficient
and fails for vertical m-lines (SEED_NOTES, "Bug2").

The result is exact geometry, lines and arcs parameterised by arc length s in [m]. Only the tool
point is kept clear; the arm's links are not checked here.

A leave point may lie beyond the goal on the m-line; the path then returns along it. Turn
convention: "left" means the tool turns left at each hit point, so the pillar is on its
right and every arc is walked clockwise (negative sweep); "right" walks counter-clockwise.
Coincidences (tangency, touching pillars, a start on a boundary) are decided with :data:`TOL`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import ObstacleError, PathError, PlannerError, UnknownNameError, UnreachableGoalError

TOL = 1e-9
"""Geometric tolerance in [m]: penetrations, gaps and distances below it count as zero."""

TURNS = ("left", "right")
_ANGLE_TOL = 1e-9  # [rad]; smaller tangent jumps are not corners
_TWO_PI = 2.0 * math.pi

Circle = tuple[ArrayLike, float]
"""A pillar: centre in [m], shape (2,), and radius in [m]."""


def _frozen(x: ArrayLike) -> np.ndarray:
    a = np.array(x, dtype=float)
    a.setflags(write=False)
    return a


def _fmt(p: ArrayLike) -> str:
    x, y = np.asarray(p, float)
    return f"({x:.6g}, {y:.6g})"


def _unit(theta: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


@dataclass(frozen=True, eq=False)
class Line:
    """Straight segment from ``p0`` to ``p1``, both in [m], shape (2,)."""

    p0: np.ndarray
    p1: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "p0", _frozen(self.p0))
        object.__setattr__(self, "p1", _frozen(self.p1))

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
        object.__setattr__(self, "center", _frozen(self.center))
        for name in ("radius", "theta0", "sweep"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep)

    @property
    def start(self) -> np.ndarray:
        return self.center + self.radius * _unit(np.float64(self.theta0))

    @property
    def end(self) -> np.ndarray:
        return self.center + self.radius * _unit(np.float64(self.theta0 + self.sweep))

    def eval(self, u: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` (0..3) w.r.t. arc length at ``u`` in [m] from the start. Shape (N,) -> (N, 2)."""
        u = np.asarray(u, float)
        sg = 1.0 if self.sweep >= 0 else -1.0
        th = self.theta0 + sg * u / self.radius
        radial, tangent = _unit(th), sg * _unit(th + math.pi / 2)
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
            object.__setattr__(self, name, _frozen(getattr(self, name)))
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
        object.__setattr__(self, "start", _frozen(self.start))
        object.__setattr__(self, "goal", _frozen(self.goal))
        object.__setattr__(self, "primitives", tuple(self.primitives))
        object.__setattr__(self, "detours", tuple(self.detours))
        lengths = [p.length for p in self.primitives]
        object.__setattr__(self, "breaks", _frozen(np.concatenate([[0.0], np.cumsum(lengths)])))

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
            if abs(angle) > _ANGLE_TOL:
                kind = ("switch" if isinstance(a, Arc) else "hit") if isinstance(b, Arc) else "leave"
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


class _Trapped(Exception):
    def __init__(self, visited: list[int]):
        self.visited = visited


class _Scene:
    """Inflated pillars seen from one m-line: chords, overlaps, and the boundary walk."""

    def __init__(self, m1: np.ndarray, m2: np.ndarray, centres: np.ndarray, radii: np.ndarray, sigma: float):
        self.m1, self.d, self.D = m1, m2 - m1, float(np.hypot(*(m2 - m1)))
        self.u = self.d / self.D
        self.C, self.R, self.sigma = centres, radii, sigma
        n = len(radii)
        self.chords = [line_circle_intersection(m1, m2, centres[i], radii[i]) for i in range(n)]
        w = m1 - centres
        self.depth = radii - np.abs(self.u[0] * w[:, 1] - self.u[1] * w[:, 0])  # penetration of the m-line
        self.pairs: list[dict[int, tuple[float, float]]] = [{} for _ in range(n)]
        for i in range(n):
            for j in range(n):
                dist = float(np.hypot(*(centres[j] - centres[i])))
                if i != j and dist < radii[i] + radii[j] - TOL:
                    cos_b = (dist**2 + radii[i] ** 2 - radii[j] ** 2) / (2 * dist * radii[i])
                    alpha = math.atan2(*(centres[j] - centres[i])[::-1])
                    self.pairs[i][j] = (alpha, math.acos(min(1.0, max(-1.0, cos_b))))

    def at(self, t: float) -> np.ndarray:
        return self.m1 + t * self.d

    def next_hit(self, t: float) -> tuple[int, float] | None:
        """First pillar entered moving from p(t) towards the goal along the m-line, and where."""
        sg = 1.0 if t < 1.0 else -1.0
        best = None
        for i, ch in enumerate(self.chords):
            if ch is None or self.depth[i] <= TOL:
                continue  # missed or touched tangentially
            t_e, t_x = ch if sg > 0 else ch[::-1]
            if sg * (t_x - t) * self.D <= TOL or sg * (1.0 - t_e) * self.D <= TOL:
                continue  # behind us, or beyond the goal
            if best is None or sg * (t_e - t) < sg * (best[1] - t):
                best = (i, t_e)
        return best

    def free(self, q: np.ndarray, t: float) -> bool:
        """Whether moving from q = p(t) along the m-line towards the goal leaves every disc through q."""
        if abs(1.0 - t) * self.D <= TOL:
            return True
        g = math.copysign(1.0, 1.0 - t) * self.u
        for c, r in zip(self.C, self.R):
            if abs(np.hypot(*(q - c)) - r) <= TOL and float((q - c) @ g) < -_ANGLE_TOL * r:
                return False
        return True

    def _delta(self, theta: float, phi: float, tol_ang: float) -> float:
        delta = (self.sigma * (theta - phi)) % _TWO_PI
        return 0.0 if delta > _TWO_PI - tol_ang else delta

    def walk(self, i: int, t_hit: float) -> tuple[list[tuple[int, float, float]], float, list[int]]:
        """Boundary walk from the hit point p(t_hit) on circle i.

        Returns:
            arcs: (circle, theta0, sweep) in order.
            t_leave: m-line parameter of the leave point.
            visited: Circles walked on, in order.

        Raises:
            _Trapped: The walk came back to the hit point.
        """
        C, R, sigma = self.C, self.R, self.sigma
        hit = self.at(t_hit)
        gap_hit = abs(1.0 - t_hit) * self.D
        phi = math.atan2(*(hit - C[i])[::-1])
        arcs, visited, last, walked = [], [i], hit, 0.0
        for _ in range(4 * len(R) ** 2 + 8):
            tol_ang = TOL / R[i]
            d_switch, j_switch = math.inf, None
            for j, (alpha, beta) in self.pairs[i].items():
                delta = self._delta(alpha - sigma * beta, phi, tol_ang)
                if delta < d_switch:
                    d_switch, j_switch = delta, j
            crossings = []
            if self.chords[i] is not None:
                for t_c in sorted(set(self.chords[i])):
                    q = self.at(t_c)
                    crossings.append((self._delta(math.atan2(*(q - C[i])[::-1]), phi, tol_ang), t_c, q))
            for delta, t_c, q in sorted(crossings, key=lambda e: e[0]):
                if delta > d_switch + tol_ang:
                    break
                if delta <= tol_ang and np.hypot(*(q - last)) <= TOL:
                    continue  # checked on the previous circle
                last = q
                if walked + delta * R[i] > TOL and np.hypot(*(q - hit)) <= TOL:
                    raise _Trapped(visited)
                if abs(1.0 - t_c) * self.D < gap_hit - TOL and self.free(q, t_c):
                    arcs.append((i, phi, sigma * delta))
                    return arcs, t_c, visited
            if j_switch is None:
                raise _Trapped(visited)  # a lone circle walked all the way round
            arcs.append((i, phi, sigma * d_switch))
            walked += d_switch * R[i]
            x = C[i] + R[i] * _unit(np.float64(phi + sigma * d_switch))
            i = j_switch
            phi = math.atan2(*(x - C[i])[::-1])
            if i not in visited:
                visited.append(i)
        raise PlannerError(f"Bug2 boundary walk from {_fmt(hit)} did not close after {4 * len(R) ** 2 + 8} arcs")


def _bypass(arcs: Sequence[Arc], m1: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, float]:
    """Point of the arcs farthest from the m-line through m1 along u, and its arc length from the first arc."""
    normal = np.array([-u[1], u[0]])
    theta_n = math.atan2(normal[1], normal[0])
    best, s0 = (-1.0, arcs[0].start, 0.0), 0.0
    for a in arcs:
        sg = 1.0 if a.sweep >= 0 else -1.0
        along = [(sg * (th - a.theta0)) % _TWO_PI for th in (theta_n, theta_n + math.pi)]
        for v in [x for x in along if x <= abs(a.sweep)] + [0.0, abs(a.sweep)]:
            p = a.eval(np.array([v * a.radius]))[0]
            dist = abs(float((p - m1) @ normal))
            if dist > best[0] + TOL:
                best = (dist, p, s0 + v * a.radius)
        s0 += a.length
    return best[1], best[2]


def plan_bug2(start: ArrayLike, goal: ArrayLike, circles: Sequence[Circle], clearance: float = 0.0,
              turn: str = "left") -> Bug2Path:
    """Bug2 from ``start`` to ``goal`` among pillars.

    Args:
        start, goal: Tool positions in the plane in [m]. Shape (2,).
        circles: Pillars as (centre (2,), radius) in [m].
        clearance: Margin in [m] added to every radius; the path keeps at least this far from
            every pillar surface.
        turn: "left" or "right" (see the module docstring).

    Returns:
        The path; a single line when nothing is in the way, no primitives when start == goal.

    Raises:
        ObstacleError: start or goal inside an inflated pillar, a negative radius or clearance.
        UnreachableGoalError: the boundary walk came back to its hit point.
        UnknownNameError: ``turn`` is not "left" or "right".
    """
    if turn not in TURNS:
        raise UnknownNameError("turn", turn, TURNS)
    if not clearance >= 0:
        raise ObstacleError(f"clearance must be >= 0 m, got {clearance}")
    m1, m2 = (np.asarray(p, float).reshape(2) for p in (start, goal))
    centres = np.array([np.asarray(c, float).reshape(2) for c, _ in circles]).reshape(-1, 2)
    radii = np.array([float(r) for _, r in circles])
    for k, r in enumerate(radii):
        if not r >= 0:
            raise ObstacleError(f"pillar {k}: radius must be >= 0 m, got {r}", obstacle=k)
    inflated = radii + clearance
    for name, p in (("start", m1), ("goal", m2)):
        dist = np.hypot(*(p - centres).T)
        for k in np.flatnonzero(dist < inflated - TOL):
            raise ObstacleError(
                f"{name} {_fmt(p)} lies inside pillar {k} (centre {_fmt(centres[k])}, radius {radii[k]:.6g} "
                f"+ clearance {clearance:.6g} m; {dist[k]:.6g} m from the centre)", obstacle=int(k))
    if np.hypot(*(m2 - m1)) <= TOL:
        return Bug2Path(m1, m2, (), (), turn, clearance)

    # A disc inside another never reaches the boundary of the union; of equal discs keep the first.
    dist = np.hypot(*(centres[:, None] - centres[None]).transpose(2, 0, 1))
    contained = dist + inflated[:, None] <= inflated[None] + TOL  # [i, j]: disc i inside disc j
    keep = [i for i in range(len(radii)) if inflated[i] > 0
            and not any(contained[i, j] and (j < i or not contained[j, i]) for j in range(len(radii)) if j != i)]
    scene = _Scene(m1, m2, centres[keep], inflated[keep], -1.0 if turn == "left" else 1.0)

    prims: list[Primitive] = []
    detours: list[tuple[tuple[int, ...], int, int, np.ndarray, np.ndarray]] = []  # pillars, first/end arc, hit, leave
    p, t = m1, 0.0
    for _ in range(2 * len(keep) + 2):
        hit = scene.next_hit(t) if abs(1.0 - t) * scene.D > TOL else None
        if hit is None:
            if np.hypot(*(m2 - p)) > TOL or not prims:
                prims.append(Line(p, m2))
            break
        i, t_hit = hit
        h = scene.at(t_hit)
        try:
            walked, t, visited = scene.walk(i, t_hit)
        except _Trapped as e:
            pillars = [keep[j] for j in e.visited]
            other = "right" if turn == "left" else "left"
            raise UnreachableGoalError(
                f"goal {_fmt(m2)} is unreachable from start {_fmt(m1)}: walking {turn} around pillars {pillars} "
                f"(clearance {clearance:.6g} m) from hit point {_fmt(h)} comes back to it without a "
                f"leave point on the m-line, so these pillars separate start from goal (turning {other} cannot help)",
                pillars, h, m2, turn) from None
        walked = [(j, th, sw) for j, th, sw in walked if scene.R[j] * abs(sw) > TOL]  # drop switches in place
        if not walked:
            raise PlannerError(f"Bug2 detour at {_fmt(h)} has no arc longer than {TOL} m")
        if np.hypot(*(h - p)) > TOL:
            prims.append(Line(p, h))
        prims += [Arc(scene.C[j], scene.R[j], th, sw) for j, th, sw in walked]
        p = scene.at(t)
        pillars = tuple(dict.fromkeys(keep[j] for j, _, _ in walked))
        detours.append((pillars, len(prims) - len(walked), len(prims), h, p))
    else:
        raise PlannerError(f"Bug2 from {_fmt(m1)} to {_fmt(m2)} did not reach the goal")

    path = Bug2Path(m1, m2, tuple(prims), (), turn, clearance)
    found = []
    for pillars, j0, j1, h, q in detours:
        bypass, s_by = _bypass(prims[j0:j1], m1, scene.u)
        found.append(Detour(pillars, h, bypass, q, path.breaks[j0], path.breaks[j0] + s_by, path.breaks[j1]))
    return Bug2Path(m1, m2, tuple(prims), tuple(found), turn, clearance)


def plan_both(start: ArrayLike, goal: ArrayLike, circles: Sequence[Circle], clearance: float = 0.0
              ) -> dict[str, Bug2Path | PlannerError]:
    """:func:`plan_bug2` for both turns: {"left": path or error, "right": path or error}."""
    out: dict[str, Bug2Path | PlannerError] = {}
    for turn in TURNS:
        try:
            out[turn] = plan_bug2(start, goal, circles, clearance, turn)
        except PlannerError as e:
            out[turn] = e
    return out
