"""Ruckig along a path cut into pieces, each with its own path-parameter limits.

Uniform limits on s (``ruckig_motion.path_bounds``) are set by the worst point of the whole path: on
a blended Cartesian path the 1 cm blends have millimetre curvature radii, and the straight lines
are then crawled at the blends' speed. Here the path is cut where its pointwise speed scale
``w(s) = min_j min(v_j / |q_j'|, sqrt(a_j / |q_j''|), cbrt(j_j / |q_j'''|))`` changes by more than a
factor, every piece gets the uniform bounds of its own points (the same closed forms, so the
joint limits hold along it), and the pieces are joined state to state at zero path acceleration
with junction speeds from a forward–backward pass: the distance a jerk-limited velocity change
v0 -> v1 at rest acceleration needs is (v0 + v1) / 2 * T, T = |dv| / A + A / J (or 2 sqrt(|dv| / J)
when A is not reached). Ruckig (Berscheid & Kroeger, RSS 2021) then times each piece from its
start state to its target state (target velocities are a Ruckig input); s(t) is their chain.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence

import numpy as np
import ruckig

from planner import deadline
from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.ppoly import PPoly
from planner.timing.ruckig_motion import profile_duration, profile_low_speed, profile_ppoly
from planner.trajectory import PathLike

N_POINTS = 4001  # grid on which the path's derivatives bound the limits
RATIO = 0.8      # a piece ends where its speed scale leaves [RATIO, 1/RATIO] of its running extremes
MIN_POINTS = 1   # grid intervals per piece at least
BETAS = np.linspace(0.5, 0.995, 12)  # shares of each piece's speed scale tried
FIT = 1e-5       # share of a piece's length left over by its speed change (Ruckig's tolerance)


_DERIVATIVES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def path_derivatives(path: PathLike, n: int = N_POINTS) -> tuple[np.ndarray, ...]:
    """s on a uniform grid and |q'|, |q''|, |q'''| there; shapes (n,) and (n, dof).

    Once per path and grid: the torque search plans the same path under many scaled limits.
    """
    cached = _DERIVATIVES.get(path)
    if cached is None or cached[0] != n:
        s = np.linspace(0.0, path.length, n)
        cached = (n, (s, *(np.abs(path.eval(s, k)) for k in (1, 2, 3))))
        _DERIVATIVES[path] = cached
    return cached[1]


def cut_pieces(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray, limits: Limits, j_max: np.ndarray) -> list[int]:
    """Grid indices where pieces start and end (first 0, last n - 1), by the speed scale w(s)."""
    return _cuts(speed_scale(d1, d2, d3, limits, j_max))


def _cuts(w: np.ndarray) -> list[int]:
    """:func:`cut_pieces` from the speed scale w (n,)."""
    w = w.tolist()  # a loop over Python floats: the same comparisons, without numpy scalars
    cuts, lo, hi = [0], w[0], w[0]
    for k in range(1, len(w)):
        lo, hi = min(lo, w[k]), max(hi, w[k])
        if lo < RATIO * hi and k - cuts[-1] >= MIN_POINTS:
            # the shared point belongs to both pieces: on a fall, cut before the low point
            cut = k - 1 if w[k] < w[k - 1] and k - 1 > cuts[-1] else k
            cuts.append(cut)
            lo, hi = min(w[cut], w[k]), max(w[cut], w[k])
    if len(w) - 1 - cuts[-1] < MIN_POINTS and len(cuts) > 1:
        cuts.pop()
    cuts.append(len(w) - 1)
    return cuts


def speed_scale(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray, limits: Limits, j_max: np.ndarray) -> np.ndarray:
    """w(s): the path speed at which velocity, centripetal acceleration or jerk alone use a joint's whole limit."""
    with np.errstate(divide="ignore"):
        w = np.minimum.reduce([limits.v_max / d1, np.sqrt(limits.a_max / d2), np.cbrt(j_max / d3)])
    return np.minimum(np.min(w, axis=1), 1e12)


class _PieceTable:
    """:func:`piece_bounds` of one piece for many shares beta: what does not depend on beta, once.

    The bounds take the same expressions on the points that bound them (|q'| > 0, |q''| > 0 for
    the jerk's share of s_ddot), the others giving inf.
    """

    TINY = 1e-12

    def __init__(self, d1, d2, d3, w_min: float, limits: Limits, j_max: np.ndarray):
        a, j = (np.broadcast_to(x, d1.shape) for x in (limits.a_max, j_max))
        m1, m2 = d1 > self.TINY, d2 > self.TINY
        self.w_min = w_min
        self.d1, self.d2_1, self.d3_1, self.a_1, self.j_1 = d1[m1], d2[m1], d3[m1], a[m1], j[m1]
        self.d2_2, self.d3_2, self.j_2 = d2[m2], d3[m2], j[m2]

    @staticmethod
    def _min(values: np.ndarray) -> float:
        return float(np.min(values)) if values.size else float("inf")

    def __call__(self, beta: float) -> tuple[float, float, float]:
        sd = beta * self.w_min
        with np.errstate(divide="ignore", invalid="ignore"):
            sdd_a = self._min((self.a_1 - self.d2_1 * sd**2) / self.d1)
            sdd_j = self._min((self.j_2 - self.d3_2 * sd**3) / (3 * self.d2_2 * sd))
            sdd = float(min(sdd_a, 0.5 * sdd_j))
            sddd = self._min(((self.j_1 - self.d3_1 * sd**3) - 3 * self.d2_1 * sd * sdd) / self.d1)
        return sd, sdd, sddd


def piece_bounds(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray, limits: Limits, j_max: np.ndarray,
                 beta: float) -> tuple[float, float, float]:
    """Uniform (s_dot, s_ddot, s_dddot) bounds on the points of one piece, s_dot a share ``beta`` < 1 of the
    piece's lowest speed scale.

    With |q_dot| <= |q'| s_dot, |q_ddot| <= |q''| s_dot^2 + |q'| s_ddot and
    |q_dddot| <= |q'''| s_dot^3 + 3 |q''| s_dot s_ddot + |q'| s_dddot (the triangle inequality), s_ddot takes
    the acceleration left, at most half of what the jerk leaves, and s_dddot the rest of the jerk.
    """
    tiny = 1e-12
    sd = beta * float(np.min(speed_scale(d1, d2, d3, limits, j_max)))
    with np.errstate(divide="ignore", invalid="ignore"):
        sdd_a = np.where(d1 > tiny, (limits.a_max - d2 * sd**2) / d1, np.inf)
        rem_j = j_max - d3 * sd**3
        sdd_j = np.where(d2 > tiny, rem_j / (3 * d2 * sd), np.inf)
        sdd = float(min(np.min(sdd_a), 0.5 * np.min(sdd_j)))
        sddd = float(np.min(np.where(d1 > tiny, (rem_j - 3 * d2 * sd * sdd) / d1, np.inf)))
    return sd, sdd, sddd


def change_distance(v0: float, v1: float, a: float, j: float) -> float:
    """Path length a jerk-limited speed change v0 -> v1 needs, starting and ending at zero acceleration."""
    dv = abs(v1 - v0)
    T = dv / a + a / j if dv >= a * a / j else 2 * math.sqrt(dv / j)
    return 0.5 * (v0 + v1) * T


def _fastest(v_from: float, length: float, a: float, j: float, cap: float) -> float:
    """The highest speed <= cap reachable from (or brakeable to) ``v_from`` within ``length``."""
    length *= 1.0 - FIT
    if cap <= v_from or change_distance(v_from, cap, a, j) <= length:
        return cap
    lo, hi = v_from, cap
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if change_distance(v_from, mid, a, j) <= length else (lo, mid)
    return lo


def junction_speeds(lengths: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Speeds at the piece ends: rest at both ends, at most both neighbours' s_dot bound, and every
    piece long enough for its speed change (forward, then backward pass)."""
    n = len(lengths)
    v = np.zeros(n + 1)
    cap = np.zeros(n + 1)
    cap[1:-1] = np.minimum(bounds[:-1, 0], bounds[1:, 0])
    for i in range(n):
        v[i + 1] = _fastest(v[i], lengths[i], bounds[i, 1], bounds[i, 2], cap[i + 1])
    for i in range(n - 1, -1, -1):
        v[i] = min(v[i], _fastest(v[i + 1], lengths[i], bounds[i, 1], bounds[i, 2], v[i]))
    return v


def state_to_state(p0: float, v0: float, p1: float, v1: float,
                   bounds: Sequence[float] | np.ndarray) -> tuple[PPoly, float]:
    """Ruckig's time-optimal 1-DoF motion (p0, v0, 0) -> (p1, v1, 0) under ``bounds`` (v, a, j);
    the cubic PPoly s(t) and its lowest speed."""
    profile = _state_profile(p0, v0, p1, v1, bounds)
    return profile_ppoly(profile), profile_low_speed(profile)


def _state_profile(p0: float, v0: float, p1: float, v1: float, bounds: Sequence[float] | np.ndarray):
    """The Ruckig profile of :func:`state_to_state`."""
    otg, inp, traj = ruckig.Ruckig(1), ruckig.InputParameter(1), ruckig.Trajectory(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [p0], [v0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [p1], [v1], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [bounds[0]], [bounds[1]], [bounds[2]]
    try:
        result = otg.calculate(inp, traj)
    except (ruckig.RuckigError, ValueError, RuntimeError) as e:
        raise SolverError(f"ruckig failed: {e}") from e
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise SolverError(f"ruckig failed: {result}")
    return traj.profiles[0][0]


def chain(pieces: list[PPoly]) -> PPoly:
    """The pieces' s(t) laid end to end in time, as one cubic PPoly."""
    x, c, t0 = [0.0], [], 0.0
    for p in pieces:
        x.extend(t0 + p.x[1:])
        c.append(p.c)
        t0 += p.x[-1]
    return PPoly(np.hstack(c), np.array(x))


def _plan_pieces(s, ends, tables: list[_PieceTable], beta: float) -> tuple[float, list] | None:
    """The duration of the pieces' chain at share ``beta`` and their Ruckig profiles, or None.

    Only durations and lowest speeds are read from the profiles here; the caller builds s(t) by
    :func:`chain` of the profiles it keeps (its end is the same sum of the same piece ends)."""
    bounds = np.array([table(beta) for table in tables])
    if np.any(bounds <= 0) or not np.all(np.isfinite(bounds)):
        return None
    lengths = np.diff(s[ends])
    v = junction_speeds(lengths, bounds)
    for _ in range(8):
        parts, bad = [], []
        for i in range(len(lengths)):
            profile = _state_profile(s[ends[i]], v[i], s[ends[i + 1]], v[i + 1], bounds[i])
            parts.append(profile)
            if profile_low_speed(profile) < -1e-9 * max(1.0, v.max()):  # would run backwards out of its piece
                bad.append(i)
        if not bad:
            duration = 0.0
            for profile in parts:
                duration += profile_duration(profile)  # as chain() adds the pieces' ends
            return duration, parts
        for i in bad:  # slow the faster end of a piece whose change does not fit
            k = i if v[i] > v[i + 1] else i + 1
            v[k] *= 0.8
    return None


def piecewise_s_of_t(path: PathLike, limits: Limits, j_max: np.ndarray) -> tuple[PPoly, dict]:
    """Shortest s(t) over the velocity shares ``BETAS``, with pieces cut by :func:`cut_pieces`.

    Raises:
        InfeasibleError: no share gives every piece positive bounds.
    """
    s, d1, d2, d3 = path_derivatives(path)
    w = speed_scale(d1, d2, d3, limits, j_max)
    ends = _cuts(w)
    tables = [_PieceTable(d1[a:b + 1], d2[a:b + 1], d3[a:b + 1], float(np.min(w[a:b + 1])), limits, j_max)
              for a, b in zip(ends[:-1], ends[1:])]
    best, best_beta = None, None
    for beta in BETAS:
        deadline.check()
        plan = _plan_pieces(s, ends, tables, float(beta))
        if plan is not None and (best is None or plan[0] < best[0]):
            best, best_beta = plan, float(beta)
    if best is None:
        raise InfeasibleError("ruckig: no piecewise path-parameter limits satisfy the joint limits along the path")
    return chain([profile_ppoly(p) for p in best[1]]), {"pieces": len(ends) - 1, "beta": best_beta}
