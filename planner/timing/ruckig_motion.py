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

import weakref

import numpy as np
import ruckig

from planner import deadline
from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.ppoly import PPoly
from planner.timing.base import merge_ppolys

UNLIMITED_JERK = 1e7  # [rad/s^3] stands in for "no jerk limit"


def profile_ppoly(profile) -> PPoly:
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


def rest_to_rest(q0, q1, v_max, a_max, j_max, synchronization=ruckig.Synchronization.Phase) -> PPoly:
    """Time-optimal jerk-limited rest-to-rest motion from ``q0`` to ``q1`` (shape (n,)); an (n,)-valued PPoly."""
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
    try:
        result = otg.calculate(inp, traj)
    except (ruckig.RuckigError, ValueError, RuntimeError) as e:  # ValueError: a result code Python does not know
        raise SolverError(f"ruckig failed: {e}") from e
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise SolverError(f"ruckig failed: {result}")
    polys = [profile_ppoly(traj.profiles[0][k]) for k in range(n)]
    T = traj.duration
    out = []
    for p in polys:  # pad every joint to the common duration (holding its final state)
        if p.x[-1] < T - 1e-12:
            end = [p(p.x[-1], k) for k in range(3)]
            p = PPoly(np.hstack([p.c, np.array([[0.0], [0.0], [end[1]], [end[0]]])]), np.append(p.x, T))
        out.append(p)
    return merge_ppolys(out)


_DERIVATIVES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _abs_derivatives(path, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Absolute first, second and third path derivatives on n points, once per path (searches reuse them)."""
    cached = _DERIVATIVES.get(path)
    if cached is None or cached[0] != n:
        s = np.linspace(0.0, path.length, n)
        cached = (n, tuple(np.abs(path.eval(s, k)) for k in (1, 2, 3)))
        _DERIVATIVES[path] = cached
    return cached[1]


def path_bounds(path, limits: Limits, beta: float, n: int = 2001) -> tuple[float, float, float]:
    """Uniform (s_dot, s_ddot, s_dddot) bounds holding the joint limits along ``path`` for share beta.

    s_dot_max = beta * min v/|q'|; s_ddot_max = min (a - |q''| s_dot^2)/|q'|;
    s_dddot_max = min (j - |q'''| s_dot^3 - 3 |q''| s_dot s_ddot)/|q'| (triangle inequality: sufficient).
    """
    d1, d2, d3 = _abs_derivatives(path, n)
    tiny = 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        sd = beta * float(np.min(np.where(d1 > tiny, limits.v_max / d1, np.inf)))
        rem_a = limits.a_max - d2 * sd**2
        if np.any(rem_a <= 0):
            return sd, 0.0, 0.0
        sdd = float(np.min(np.where(d1 > tiny, rem_a / d1, np.inf)))
        j = limits.j_max if limits.j_max is not None else np.full_like(limits.v_max, UNLIMITED_JERK)
        rem_j = j - d3 * sd**3 - 3 * d2 * sd * sdd
        if np.any(rem_j <= 0):
            return sd, sdd, 0.0
        sddd = float(np.min(np.where(d1 > tiny, rem_j / d1, np.inf)))
    return sd, sdd, sddd


def best_path_bounds(path, limits: Limits) -> tuple[tuple[float, float, float], PPoly]:
    """Search beta in (0, 1] for the shortest 1-DoF Ruckig motion along the path; returns bounds and s(t)."""
    best = None
    for beta in np.geomspace(1e-3, 1.0, 31):
        deadline.check()
        b = path_bounds(path, limits, beta)
        if min(b) <= 0 or not np.all(np.isfinite(b)):
            continue
        s_t = rest_to_rest([0.0], [path.length], b[0], b[1], b[2])
        if best is None or s_t.x[-1] < best[1].x[-1]:
            best = (b, s_t)
    if best is None:
        raise InfeasibleError("ruckig: no uniform path-parameter limits satisfy the joint limits along the path")
    # Refine beta locally around the best coarse value.
    b0 = best[0][0] / path_bounds(path, limits, 1.0)[0]
    for beta in np.linspace(b0 / 1.25, min(1.0, b0 * 1.25), 11):
        b = path_bounds(path, limits, beta)
        if min(b) <= 0:
            continue
        s_t = rest_to_rest([0.0], [path.length], b[0], b[1], b[2])
        if s_t.x[-1] < best[1].x[-1]:
            best = (b, s_t)
    return best[0], PPoly(best[1].c[:, :, 0], best[1].x)


__all__ = ["UNLIMITED_JERK", "best_path_bounds", "path_bounds", "profile_ppoly", "rest_to_rest"]
