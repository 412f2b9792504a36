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
and fails for vertical m-lines (docs/seed-errata.md, "Bug2").

The result is exact geometry, lines and arcs parameterised by arc length s in [m] (the pieces are
in :mod:`planner.bug2.geometry`). Only the tool point is kept clear; the arm's links are
checked by :mod:`planner.bug2.motion`.

A leave point may lie beyond the goal on the m-line; the path then returns along it. Turn
convention: "left" means the tool turns left at each hit point, so the pillar is on its
right and every arc is walked clockwise (negative sweep); "right" walks counter-clockwise.
Coincidences (tangency, touching pillars, a start on a boundary) are decided with :data:`TOL`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from planner.bug2.geometry import (
    ANGLE_TOL,
    TOL,
    TWO_PI,
    Arc,
    Bug2Path,
    Circle,
    Detour,
    Line,
    Primitive,
    fmt_point,
    line_circle_intersection,
    unit_vector,
)
from planner.errors import ObstacleError, PlannerError, UnknownNameError, UnreachableGoalError

TURNS = ("left", "right")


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
            if abs(np.hypot(*(q - c)) - r) <= TOL and float((q - c) @ g) < -ANGLE_TOL * r:
                return False
        return True

    def _delta(self, theta: float, phi: float, tol_ang: float) -> float:
        delta = (self.sigma * (theta - phi)) % TWO_PI
        return 0.0 if delta > TWO_PI - tol_ang else delta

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
            chord = self.chords[i]
            if chord is not None:
                for t_c in sorted(set(chord)):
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
            x = C[i] + R[i] * unit_vector(np.float64(phi + sigma * d_switch))
            i = j_switch
            phi = math.atan2(*(x - C[i])[::-1])
            if i not in visited:
                visited.append(i)
        raise PlannerError(f"Bug2 boundary walk from {fmt_point(hit)} did not close after {4 * len(R) ** 2 + 8} arcs")


def _bypass(arcs: Sequence[Arc], m1: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, float]:
    """Point of the arcs farthest from the m-line through m1 along u, and its arc length from the first arc."""
    normal = np.array([-u[1], u[0]])
    theta_n = math.atan2(normal[1], normal[0])
    best, s0 = (-1.0, arcs[0].start, 0.0), 0.0
    for a in arcs:
        sg = 1.0 if a.sweep >= 0 else -1.0
        along = [(sg * (th - a.theta0)) % TWO_PI for th in (theta_n, theta_n + math.pi)]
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
    _check_ends(m1, m2, centres, radii, clearance)
    if np.hypot(*(m2 - m1)) <= TOL:
        return Bug2Path(m1, m2, (), (), turn, clearance)
    inflated = radii + clearance
    keep = _outer_discs(centres, inflated)
    scene = _Scene(m1, m2, centres[keep], inflated[keep], -1.0 if turn == "left" else 1.0)
    prims, detours = _follow(scene, m1, m2, keep, turn, clearance)
    path = Bug2Path(m1, m2, tuple(prims), (), turn, clearance)
    found = []
    for pillars, j0, j1, h, q in detours:
        bypass, s_by = _bypass(cast("list[Arc]", prims[j0:j1]), m1, scene.u)  # a detour's primitives are arcs
        found.append(Detour(pillars, h, bypass, q, path.breaks[j0], path.breaks[j0] + s_by, path.breaks[j1]))
    return Bug2Path(m1, m2, tuple(prims), tuple(found), turn, clearance)


def _check_ends(m1: np.ndarray, m2: np.ndarray, centres: np.ndarray, radii: np.ndarray, clearance: float) -> None:
    """Raise :class:`ObstacleError` for a negative radius, or for start or goal inside an inflated pillar."""
    for k, r in enumerate(radii):
        if not r >= 0:
            raise ObstacleError(f"pillar {k}: radius must be >= 0 m, got {r}", obstacle=k)
    inflated = radii + clearance
    for name, p in (("start", m1), ("goal", m2)):
        dist = np.hypot(*(p - centres).T)
        for k in np.flatnonzero(dist < inflated - TOL).tolist():
            raise ObstacleError(
                f"{name} {fmt_point(p)} lies inside pillar {k} (centre {fmt_point(centres[k])}, radius {radii[k]:.6g} "
                f"+ clearance {clearance:.6g} m; {dist[k]:.6g} m from the centre)", obstacle=int(k))


def _outer_discs(centres: np.ndarray, inflated: np.ndarray) -> list[int]:
    """Indices of the discs that can reach the boundary of the union.

    A disc inside another never does; of equal discs the first is kept, and so are no empty ones.
    """
    dist = np.hypot(*(centres[:, None] - centres[None]).transpose(2, 0, 1))
    contained = dist + inflated[:, None] <= inflated[None] + TOL  # [i, j]: disc i inside disc j
    n = len(inflated)
    return [i for i in range(n) if inflated[i] > 0
            and not any(contained[i, j] and (j < i or not contained[j, i]) for j in range(n) if j != i)]


_DetourSpan = tuple[tuple[int, ...], int, int, np.ndarray, np.ndarray]
"""One detour while the path is built: pillars, first and end primitive index, hit and leave point."""


def _follow(scene: _Scene, m1: np.ndarray, m2: np.ndarray, keep: list[int], turn: str, clearance: float
            ) -> tuple[list[Primitive], list[_DetourSpan]]:
    """Bug2's alternation of m-line and boundary walks from ``m1`` to ``m2``: the primitives and detours.

    ``keep`` maps the scene's circles back to the pillars' indices.
    """
    prims: list[Primitive] = []
    detours: list[_DetourSpan] = []
    p, t = m1, 0.0
    for _ in range(2 * len(keep) + 2):
        hit = scene.next_hit(t) if abs(1.0 - t) * scene.D > TOL else None
        if hit is None:
            if np.hypot(*(m2 - p)) > TOL or not prims:
                prims.append(Line(p, m2))
            return prims, detours
        i, t_hit = hit
        h = scene.at(t_hit)
        try:
            walked, t, visited = scene.walk(i, t_hit)
        except _Trapped as e:
            trapped = [keep[j] for j in e.visited]
            other = "right" if turn == "left" else "left"
            raise UnreachableGoalError(
                f"goal {fmt_point(m2)} is unreachable from start {fmt_point(m1)}: walking {turn} around pillars "
                f"{trapped} (clearance {clearance:.6g} m) from hit point {fmt_point(h)} comes back to it without a "
                f"leave point on the m-line, so these pillars separate start from goal (turning {other} cannot help)",
                trapped, h, m2, turn) from None
        walked = [(j, th, sw) for j, th, sw in walked if scene.R[j] * abs(sw) > TOL]  # drop switches in place
        if not walked:
            raise PlannerError(f"Bug2 detour at {fmt_point(h)} has no arc longer than {TOL} m")
        if np.hypot(*(h - p)) > TOL:
            prims.append(Line(p, h))
        prims += [Arc(scene.C[j], scene.R[j], th, sw) for j, th, sw in walked]
        p = scene.at(t)
        pillars = tuple(dict.fromkeys(keep[j] for j, _, _ in walked))
        detours.append((pillars, len(prims) - len(walked), len(prims), h, p))
    raise PlannerError(f"Bug2 from {fmt_point(m1)} to {fmt_point(m2)} did not reach the goal")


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
