"""Ruckig's rest-to-rest motion as a PPoly, and uniform path-parameter bounds that hold the joint limits.

Berscheid & Kroeger, "Jerk-limited Real-time Trajectory Generation with Arbitrary Target States",
RSS 2021. :func:`rest_to_rest` is Ruckig's time-optimal jerk-limited motion between two rests,
as a cubic PPoly. Along a path q(s), a 1-DoF motion in s holds the joint limits under the uniform
bounds of :func:`path_bounds` (q_dot = q' s_dot, q_ddot = q'' s_dot^2 + q' s_ddot,
q_dddot = q''' s_dot^3 + 3 q'' s_dot s_ddot + q' s_dddot); :func:`best_path_bounds` searches the
velocity share for the shortest such motion. Shared by ``ruckig``, ``topp_jerk`` (its exact joint
lines), the piecewise s(t) and the online controller.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable

import numpy as np
import ruckig
from numpy.typing import ArrayLike

from planner import deadline
from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.ppoly import PPoly
from planner.timing.base import merge_ppolys
from planner.trajectory import PathLike

UNLIMITED_JERK = 1e7  # [rad/s^3] stands in for "no jerk limit"


def profile_ppoly(profile: ruckig.Profile) -> PPoly:
    """A Ruckig 1-DoF profile (brake phases, then seven phases of constant jerk) as a cubic PPoly."""
    durations, jerks, p, v, a = [], [], [], [], []
    brake = getattr(profile, "brake", None)
    if brake is not None and sum(brake.t) > 0:
        for k in range(len(brake.t)):
            if brake.t[k] > 0:
                durations.append(brake.t[k]); jerks.append(brake.j[k])  # noqa: E702
                p.append(brake.p[k]); v.append(brake.v[k]); a.append(brake.a[k])  # noqa: E702
    for k in range(7):
        durations.append(profile.t[k]); jerks.append(profile.j[k])  # noqa: E702
        p.append(profile.p[k]); v.append(profile.v[k]); a.append(profile.a[k])  # noqa: E702
    dt = np.array(durations)
    keep = dt > 0
    if not keep.any():
        return PPoly(np.array([[0.0], [0.0], [0.0], [profile.p[-1]]]), [0.0, 1e-12])
    d = dt[keep]
    c = np.vstack([np.array(jerks)[keep] / 6, np.array(a)[keep] / 2, np.array(v)[keep], np.array(p)[keep]])
    return PPoly(c, np.concatenate([[0.0], np.cumsum(d)]))


def _phases(profile: ruckig.Profile) -> tuple[list[float], list[float], list[float], list[float]]:
    """The phases of a Ruckig 1-DoF profile that last: durations, jerks, accelerations, velocities at their starts
    (brake phases first), as plain floats: the ones :func:`profile_ppoly` keeps."""
    phases = []
    brake = getattr(profile, "brake", None)
    if brake is not None and sum(brake.t) > 0:
        phases += [(brake.t[k], brake.j[k], brake.a[k], brake.v[k]) for k in range(len(brake.t)) if brake.t[k] > 0]
    phases += [(profile.t[k], profile.j[k], profile.a[k], profile.v[k]) for k in range(7) if profile.t[k] > 0]
    if not phases:
        return [], [], [], []
    dt, jerks, accs, vels = (list(x) for x in zip(*phases))
    return dt, jerks, accs, vels


def profile_duration(profile: ruckig.Profile) -> float:
    """The end time of :func:`profile_ppoly` (its last breakpoint), without building the PPoly: the same sum."""
    end = 0.0
    for d in _phases(profile)[0]:
        end += d  # as np.cumsum adds them
    return end if end > 0 else 1e-12


def profile_low_speed(profile: ruckig.Profile) -> float:
    """The lowest speed of :func:`profile_ppoly` over its pieces (their ends and interior extrema), in the
    PPoly's own arithmetic, without building it."""
    dt, jerks, accs, vels = _phases(profile)
    if not dt:
        return 0.0
    low, x = math.inf, 0.0
    for d, j, a, v in zip(dt, jerks, accs, vels):
        h = (x + d) - x  # the PPoly's breakpoint spacing: differences of the running sum
        x += d
        jerk, acc = j / 6 * 6, a / 2 * 2
        low = min(low, v, v + acc * h + jerk * h * h / 2)
        if jerk != 0:
            t = -acc / jerk
            if 0 < t < h:
                low = min(low, v + acc * t + jerk * (t * t) / 2)
    return low


def rest_to_rest_duration(length: float, v_max: float, a_max: float, j_max: float) -> float:
    """The duration of 1-DoF :func:`rest_to_rest` from 0 to ``length`` (its PPoly's end), without the PPoly."""
    otg, inp, traj = ruckig.Ruckig(1), ruckig.InputParameter(1), ruckig.Trajectory(1)
    inp.current_position, inp.target_position = [0.0], [float(length)]
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [float(v_max)], [float(a_max)], [float(j_max)]
    inp.synchronization = ruckig.Synchronization.Phase
    _calculate(otg, inp, traj)
    end = profile_duration(traj.profiles[0][0])
    return traj.duration if end < traj.duration - 1e-12 else end  # padded to the common duration, as there


def _calculate(otg, inp, traj) -> None:
    """``otg.calculate``, its failures as :class:`SolverError`."""
    try:
        result = otg.calculate(inp, traj)
    except (ruckig.RuckigError, ValueError, RuntimeError) as e:  # ValueError: a result code Python does not know
        raise SolverError(f"ruckig failed: {e}") from e
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise SolverError(f"ruckig failed: {result}")


def rest_to_rest(q0: ArrayLike, q1: ArrayLike, v_max: ArrayLike, a_max: ArrayLike, j_max: ArrayLike,
                 synchronization: ruckig.Synchronization = ruckig.Synchronization.Phase) -> PPoly:
    """Time-optimal jerk-limited rest-to-rest motion from ``q0`` to ``q1``; an (n,)-valued PPoly.

    Args:
        q0, q1: Start and end positions in [rad]. Shape (n,).
        v_max, a_max, j_max: Limits in [rad/s], [rad/s^2], [rad/s^3]; scalars or shape (n,).
        synchronization: Ruckig's synchronisation of the joints (phase by default).
    """
    return merge_ppolys(_rest_to_rest_joints(q0, q1, v_max, a_max, j_max, synchronization))


def _rest_to_rest_joints(q0, q1, v_max, a_max, j_max, synchronization=ruckig.Synchronization.Phase) -> list[PPoly]:
    """:func:`rest_to_rest` joint by joint: one scalar PPoly each, all ending at the common duration.

    Its duration, ``max(p.x[-1])``, is that of the merged PPoly: a search compares durations and
    merges only the motion it keeps.
    """
    q0, q1 = np.atleast_1d(np.asarray(q0, float)), np.atleast_1d(np.asarray(q1, float))
    n = len(q0)
    otg = ruckig.Ruckig(n)
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.target_position = q0.tolist(), q1.tolist()
    inp.current_velocity = inp.current_acceleration = [0.0] * n
    inp.target_velocity = inp.target_acceleration = [0.0] * n
    inp.max_velocity = np.broadcast_to(v_max, (n,)).tolist()
    inp.max_acceleration = np.broadcast_to(a_max, (n,)).tolist()
    inp.max_jerk = np.broadcast_to(j_max, (n,)).tolist()
    inp.synchronization = synchronization
    traj = ruckig.Trajectory(n)
    _calculate(otg, inp, traj)
    polys = [profile_ppoly(traj.profiles[0][k]) for k in range(n)]
    T = traj.duration
    out = []
    for p in polys:  # pad every joint to the common duration (holding its final state)
        if p.x[-1] < T - 1e-12:
            end = [p(p.x[-1], k) for k in range(3)]
            p = PPoly(np.hstack([p.c, np.array([[0.0], [0.0], [end[1]], [end[0]]])]), np.append(p.x, T))
        out.append(p)
    return out


_DERIVATIVES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _abs_derivatives(path: PathLike, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Absolute first, second and third path derivatives on n points, once per path (searches reuse them)."""
    cached = _DERIVATIVES.get(path)
    if cached is None or cached[0] != n:
        s = np.linspace(0.0, path.length, n)
        cached = (n, tuple(np.abs(path.eval(s, k)) for k in (1, 2, 3)))
        _DERIVATIVES[path] = cached
    return cached[1]


def path_bounds(path: PathLike, limits: Limits, beta: float, n: int = 2001) -> tuple[float, float, float]:
    """Uniform (s_dot, s_ddot, s_dddot) bounds holding the joint limits along ``path`` for share beta.

    s_dot_max = beta * min v/|q'|; s_ddot_max = min (a - |q''| s_dot^2)/|q'|;
    s_dddot_max = min (j - |q'''| s_dot^3 - 3 |q''| s_dot s_ddot)/|q'| (triangle inequality: sufficient).
    """
    return _BoundsTable(path, limits, n)(beta)


def bounds_table(path: PathLike, limits: Limits, n: int = 2001) -> Callable[[float], tuple[float, float, float]]:
    """:func:`path_bounds` of ``path`` and ``limits`` as a function of beta, for searches over many shares."""
    return _BoundsTable(path, limits, n)


class _BoundsTable:
    """:func:`path_bounds` of one path and limits for many shares beta: what does not depend on beta, once.

    Only the grid points where |q'| > 0 bound s_ddot and s_dddot (elsewhere the bound is inf); the
    sign checks on the remainders take every point.
    """

    TINY = 1e-12

    def __init__(self, path: PathLike, limits: Limits, n: int = 2001):
        d1, d2, d3 = _abs_derivatives(path, n)
        j = limits.j_max if limits.j_max is not None else np.full_like(limits.v_max, UNLIMITED_JERK)
        shape = d1.shape
        self.a, self.j = (np.broadcast_to(x, shape) for x in (limits.a_max, j))
        self.d2, self.d3 = d2, d3
        m = d1 > self.TINY
        self.any_point = bool(m.any())
        self.d1m, self.d2m, self.d3m, self.am, self.jm = (x[m] for x in (d1, d2, d3, self.a, self.j))
        with np.errstate(divide="ignore", invalid="ignore"):
            self.sd_unit = float(np.min(np.where(m, limits.v_max / d1, np.inf)))

    def _min(self, values: np.ndarray) -> float:
        return float(np.min(values)) if self.any_point else float("inf")

    def __call__(self, beta: float) -> tuple[float, float, float]:
        sd = beta * self.sd_unit
        with np.errstate(divide="ignore", invalid="ignore"):
            if np.any(self.a - self.d2 * sd**2 <= 0):
                return sd, 0.0, 0.0
            sdd = self._min((self.am - self.d2m * sd**2) / self.d1m)
            if np.any(self.j - self.d3 * sd**3 - 3 * self.d2 * sd * sdd <= 0):
                return sd, sdd, 0.0
            sddd = self._min((self.jm - self.d3m * sd**3 - 3 * self.d2m * sd * sdd) / self.d1m)
        return sd, sdd, sddd


def best_path_bounds(path: PathLike, limits: Limits) -> tuple[tuple[float, float, float], PPoly]:
    """Search beta in (0, 1] for the shortest 1-DoF Ruckig motion along the path; returns bounds and s(t).

    The search compares durations only; s(t) is built once, for the share kept.
    """
    bounds = _BoundsTable(path, limits)
    best = None  # (bounds, duration)
    for beta in np.geomspace(1e-3, 1.0, 31):
        deadline.check()
        b = bounds(beta)
        if min(b) <= 0 or not np.all(np.isfinite(b)):
            continue
        T = rest_to_rest_duration(path.length, *b)
        if best is None or T < best[1]:
            best = (b, T)
    if best is None:
        raise InfeasibleError("ruckig: no uniform path-parameter limits satisfy the joint limits along the path")
    # Refine beta locally around the best coarse value.
    b0 = best[0][0] / bounds(1.0)[0]
    for beta in np.linspace(b0 / 1.25, min(1.0, b0 * 1.25), 11):
        b = bounds(beta)
        if min(b) <= 0:
            continue
        T = rest_to_rest_duration(path.length, *b)
        if T < best[1]:
            best = (b, T)
    b = best[0]
    (s_t,) = _rest_to_rest_joints([0.0], [path.length], b[0], b[1], b[2])
    merged = merge_ppolys([s_t])
    return b, PPoly(merged.c[:, :, 0], merged.x)


__all__ = ["UNLIMITED_JERK", "best_path_bounds", "bounds_table", "path_bounds", "profile_duration", "profile_low_speed",
           "profile_ppoly", "rest_to_rest", "rest_to_rest_duration"]
