"""``topp_jerk``: time-optimal path following under velocity, acceleration, jerk and torque bounds.

Sequential convex programming on the TOPP profile x(s) = s_dot^2, the scheme of Debrouwere et
al., "Time-Optimal Path Following for Robots With Convex-Concave Constraints Using Sequential
Convex Programming", IEEE T-RO 29(6), 2013, §III-IV, started below TOPPRA's profile (Pham & Pham,
T-RO 2018).

The discretised problem is in :mod:`planner.timing.jerk_profile`, its grids in
:mod:`planner.timing.jerk_grid`, its iteration in :mod:`planner.timing.jerk_scp`, the
piecewise-quintic s(t) rebuilt from the profile in :mod:`planner.timing.jerk_time`; this module
runs them on each segment, checks the result densely and registers the planner.

Grids: ``n`` uniform intervals plus the spline knots where they are dense (blends); a second
pass splits the intervals across which s_dot changes by more than 10% when that adds a fifth
to the grid (approaches to slow corners). A dense self-check of the analytic velocity,
acceleration, jerk and torque follows (2 kHz, every piece's ends and middle, both sides of
every spline knot, the located peaks between samples). Where it finds a limit exceeded by more
than 0.1%, a repair pass adds the spline knots of those intervals to the grid; what remains is
removed by slowing the segment in time by the factor it needs (exact: v / k, a / k^2, j / k^3,
torque minus gravity / k^2). If the iteration fails, the segment falls back to the ``ruckig``
path-parameter solution. On a joint line without torque bounds the path-parameter limits are
constant and Ruckig's 1-DoF motion in s is exactly optimal: it is used there unless
``exact_joint_lines`` is off.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.paths.base import JointLine
from planner.ppoly import PPoly
from planner.robot.chain import Payload
from planner.timing.base import PlanContext, Planner
from planner.timing.jerk_grid import N_GRID, REFINE_RATIO, jerk_grid, refine_grid, repair_grid, restrict
from planner.timing.jerk_profile import MARGIN, JerkProfile
from planner.timing.jerk_scp import optimize_profile, start_profile
from planner.timing.jerk_time import s_of_t_quintic, time_scaled
from planner.timing.path_torque import static_torque_check
from planner.timing.task_space import static_tilt_check, task_limit_names
from planner.timing.toppra_ import parameterize
from planner.trajectory import PathSegment, Trajectory

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath
    from planner.robot.serial import SerialRobot

REFINE_SHARE = 0.2   # a second pass when refining adds at least 20% to the grid
REPAIR_TOL = 1e-3    # a pass more, on knots, where the dense check finds a limit exceeded by more
CHECK_TOL = 1e-7     # accepted overshoot of the dense check (the verifier allows 1e-6)
CHECK_RATE = 2000.0  # [Hz] dense self-check of the rebuilt s(t), besides every piece's ends and middle


def check_ratios(seg: PathSegment, limits: Limits, robot: SerialRobot, payload: float | Payload,
                 rate: float = CHECK_RATE) -> dict:
    """Peak |v|, |a|, |j|, |tau| ratios of a segment, in [1], and ``bad_s``: the path positions of the
    samples that exceed a limit.

    Samples: ``rate`` [Hz] uniform, every piece's ends and middle, then the extremes between
    samples: the roots of q_ddot (velocity peaks) and of q_dddot (acceleration peaks) by linear
    interpolation, the vertex of the parabola through each local jerk maximum, and both sides of
    every spline knot of the path.
    """
    br = seg.s_of_t.x
    t = np.unique(np.concatenate([np.linspace(0.0, seg.duration, max(2, int(seg.duration * rate) + 1)),
                                  br, (br[:-1] + br[1:]) / 2, br[1:] - 1e-9 * np.diff(br)]))
    q, qd, qdd, qddd = seg.evaluate(t)
    piece = np.searchsorted(br, t, side="right")
    same = (piece[:-1] == piece[1:])[:, None]
    extra = []
    for f in (qdd, qddd):
        k, j = np.nonzero((f[:-1] * f[1:] < 0) & same)
        extra.append(t[k] - f[k, j] * (t[k + 1] - t[k]) / (f[k + 1, j] - f[k, j]))
    a = np.abs(qddd)
    k, j = np.nonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]) & same[1:] & same[:-1])
    if len(k):
        t0, t1, t2 = t[k], t[k + 1], t[k + 2]
        f0, f1, f2 = qddd[k, j], qddd[k + 1, j], qddd[k + 2, j]
        d01, d12 = (f1 - f0) / (t1 - t0), (f2 - f1) / (t2 - t1)
        c2 = (d12 - d01) / (t2 - t0)
        with np.errstate(divide="ignore", invalid="ignore"):
            tv = (t0 + t1) / 2 - d01 / (2 * c2)
        extra.append(tv[np.isfinite(tv) & (tv > t0) & (tv < t2)])
    knots = getattr(seg.path, "s_knots", None)
    if knots is not None:  # both sides of each spline knot, where the path's third derivative jumps
        ss = seg.s_of_t(t)
        kn = np.asarray(knots, float)[1:-1]
        tk = np.interp(kn, ss, t)
        sd = seg.s_of_t(tk, 1)
        tk = np.clip(tk - (seg.s_of_t(tk) - kn) / np.where(sd > 0, sd, np.inf), 0.0, seg.duration)
        extra += [tk - 1e-9, tk + 1e-9]
    te = np.unique(np.clip(np.concatenate(extra), 0.0, seg.duration))
    if len(te):
        more = seg.evaluate(te)
        q, qd, qdd, qddd = (np.vstack([u, w]) for u, w in zip((q, qd, qdd, qddd), more))
    t = np.concatenate([t, te])
    rv, ra, rj = np.abs(qd) / limits.v_max, np.abs(qdd) / limits.a_max, np.abs(qddd) / limits.j_max
    out: dict[str, Any] = {"v": float(rv.max()), "a": float(ra.max()), "j": float(rj.max()), "tau": 0.0,
                           "tau_dyn": 0.0}
    bad = np.max(np.maximum(np.maximum(rv, ra), rj), axis=1) > 1.0
    if limits.tau_max is not None:
        tau = robot.inverse_dynamics(q, qd, qdd, payload)
        out["tau"] = float(np.max(np.abs(tau) / limits.tau_max))
        over = np.flatnonzero(np.any(np.abs(tau) > limits.tau_max, axis=1))
        if len(over):  # slowing by k divides tau - g by k^2
            g = robot.gravity_torque(q[over], payload)
            with np.errstate(divide="ignore", invalid="ignore"):
                need = np.abs(tau[over] - g) / (limits.tau_max - np.abs(g))
            out["tau_dyn"] = float(np.nanmax(np.where(np.abs(tau[over]) > limits.tau_max, need, 0.0)))
            bad[over] = True
    if limits.task is not None:  # the exact norms and angle; slowing by k: v / k, a / k^2
        from planner.timing import task_space as ts

        coef = ts.tool_coefficients(robot, q, qd, qdd, limits.task.container_axis)
        g = np.asarray(robot.gravity, float)
        r = ts.ratios(limits.task, coef.p_s, coef.p_ss, coef.c, g)
        out["task"] = ts.worst_ratio(r)
        out["task_k"] = ts.time_scale(limits.task, coef.p_s, coef.p_ss, coef.c, g)
        for key in ("tool_speed", "tool_acc", "tilt"):
            if r[key] is not None:
                bad |= r[key] > 1.0
    out["bad_s"] = seg.s_of_t(t[bad])
    return out


def slow_down_factor(r: dict) -> float:
    """The time scaling k >= 1 that brings every ratio of ``check_ratios`` to 1."""
    return max(1.0, r["v"], np.sqrt(r["a"]), np.cbrt(r["j"]), np.sqrt(max(r["tau_dyn"], 0.0)), r.get("task_k", 1.0))


def solve_segment(path: GeometricPath, limits: Limits, robot: SerialRobot, payload: float | Payload, segment: int,
                  n_grid: int = N_GRID, qp_solver: str = "piqp",
                  refine_ratio: float | None = REFINE_RATIO) -> tuple[PathSegment, dict]:
    """Jerk-limited time-optimal s(t) along ``path`` by SCP, at rest at both ends.

    Args:
        path: The geometric path q(s).
        limits: Joint limits; ``j_max`` must be set.
        robot: The serial robot (torque coefficients, dense torque check).
        payload: Payload in [kg].
        segment: 1-based segment index for messages.
        n_grid: Uniform grid intervals (denser spline knots and the two jerk phases are added).
        qp_solver: "piqp" (interior point, through CasADi) or "osqp" (through qpsolvers).
        refine_ratio: Second pass on a grid refined where s_dot changes by more than this factor
            across an interval (when that adds 20% to the grid); None: one pass.

    Returns:
        The segment and detail: iterations, qp_solves, grid, history (model duration per
        iteration in [s]), toppra_s, slowed (time scaling of the dense check), ratios (the dense
        check's before that scaling, unless task limits made it check again), ms.

    Raises:
        InfeasibleError: gravity alone exceeds a torque bound, or TOPPRA finds no start profile.
        SolverError: a QP back-end failed, or no feasible s(t) came out.
    """
    t0 = time.perf_counter()
    if limits.tau_max is not None:
        static_torque_check(robot, path, limits.tau_max, payload, segment)
    static_tilt_check(robot, path, limits.task, segment)
    s = jerk_grid(path, limits, n_grid)
    start, _ = parameterize(path, limits, robot, payload, s, segment)
    sd0 = np.append(start.c[2], 0.0)  # TOPPRA's s_dot at the grid points (its pieces are the grid intervals)
    try:
        prof = JerkProfile(path, limits, robot, payload, s, MARGIN, qp_solver)
        v, info = optimize_profile(prof, start_profile(prof, path, limits, sd0**2))

        def again(s_new):  # a further pass on a finer grid, from the profile so far
            p = JerkProfile(path, limits, robot, payload, s_new, MARGIN, qp_solver)
            v_new, more = optimize_profile(p, v0=restrict(prof, v, s_new))
            return p, v_new, {key: info[key] + more[key] for key in info}  # iterations, QP solves, history

        passes = 1
        if refine_ratio:
            s2 = refine_grid(prof, v, refine_ratio)
            if len(s2) - len(s) >= REFINE_SHARE * len(s):  # worth a second pass (blends, not lines)
                prof, v, info = again(s2)
                passes += 1
        s_t = s_of_t_quintic(prof, v)
        seg = PathSegment(path, s_t)
        ratios = check_ratios(seg, limits, robot, payload)
        if slow_down_factor(ratios) > 1 + REPAIR_TOL:  # limits exceeded between constraint points
            s3 = repair_grid(prof, path, ratios["bad_s"])
            if len(s3) > prof.N + 1:
                prof, v, info = again(s3)
                passes += 1
                s_t = s_of_t_quintic(prof, v)
                seg = PathSegment(path, s_t)
                ratios = check_ratios(seg, limits, robot, payload)
    except (ValueError, ArithmeticError, RuntimeError, np.linalg.LinAlgError) as e:
        raise SolverError(f"segment {segment}: topp_jerk failed numerically: {e}") from e
    k, slowed = slow_down_factor(ratios), 1.0
    for _ in range(3):  # the dense check sees between grid points; slowing in time is exact
        if k <= 1.0 + CHECK_TOL:
            break
        slowed *= k * (1 + 1e-5)
        seg = PathSegment(path, time_scaled(s_t, slowed))
        if limits.task is None:  # v / k, a / k^2, j / k^3, tau - g / k^2 at the same samples: exact
            k = 1.0
            break
        ratios = check_ratios(seg, limits, robot, payload)
        k = slow_down_factor(ratios)
    if k > 1.0 + CHECK_TOL:
        raise SolverError(f"segment {segment}: topp_jerk's s(t) still exceeds a limit by {k - 1:.2e} after slowing")
    ratios.pop("bad_s")
    info.update(grid=prof.N + 1, passes=passes, toppra_s=float(start.x[-1]), slowed=slowed, ratios=ratios,
                ms=(time.perf_counter() - t0) * 1e3)
    return seg, info


def joint_line_segment(path: JointLine, limits: Limits) -> PathSegment:
    """The exact optimum on a joint line without torque bounds: q' is constant, so the path-parameter
    limits are too, and Ruckig's 1-DoF rest-to-rest motion in s is time-optimal (a cubic PPoly)."""
    from planner.timing.ruckig_motion import rest_to_rest

    d1 = np.abs(path.direction)
    act = d1 > 1e-12
    j_max = cast(np.ndarray, limits.j_max)  # set: topp_jerk plans only with a jerk limit
    V, A, J = (float(np.min(lim[act] / d1[act])) for lim in (limits.v_max, limits.a_max, j_max))
    s_t = rest_to_rest([0.0], [path.length], V, A, J)
    return PathSegment(path, PPoly(s_t.c[:, :, 0], s_t.x))


class ToppJerk(Planner):
    """Time-optimal along the path under v, a, jerk and torque bounds; rest-to-rest per segment.

    Options (``ctx.options["topp_jerk"]``): ``grid`` (uniform intervals, default 100),
    ``qp_solver`` ("piqp" or "osqp"), ``exact_joint_lines`` (default True: Ruckig's exact 1-DoF
    solution on joint lines without torque bounds instead of the SCP).
    """

    name = "topp_jerk"
    follows_path = True
    claims_jerk = True

    def applies(self, ctx: PlanContext) -> bool:
        return ctx.limits.j_max is not None

    def _plan(self, ctx: PlanContext):
        lim = ctx.limits
        if lim.j_max is None:
            raise InfeasibleError("topp_jerk needs a jerk limit (limits.jerk); none was given")
        opts = ctx.options.get(self.name, {})
        n_grid, solver = int(opts.get("grid", N_GRID)), str(opts.get("qp_solver", "piqp"))
        exact_lines = bool(opts.get("exact_joint_lines", True))
        segs, notes = [], []
        keys = ("method", "iterations", "qp_solves", "grid", "passes", "duration_history", "slowed", "segment_ms")
        extras: dict[str, Any] = {k: [] for k in keys} | {"fallback": [], "qp_solver": solver}
        for i, path in enumerate(ctx.motion.segments):
            if path.length <= 1e-12:
                continue
            t0 = time.perf_counter()
            row = dict.fromkeys(keys)
            if exact_lines and isinstance(path, JointLine) and lim.tau_max is None and lim.task is None:
                seg, row["method"] = joint_line_segment(path, lim), "ruckig_1dof"
            else:
                try:
                    seg, info = solve_segment(path, lim, ctx.robot, ctx.payload, i + 1, n_grid, solver)
                    row.update(method="scp", iterations=info["iterations"], qp_solves=info["qp_solves"],
                               grid=info["grid"], passes=info["passes"], duration_history=info["history"],
                               slowed=info["slowed"])
                except SolverError as e:
                    seg, row["method"] = _fallback(path, ctx, i + 1), "ruckig_fallback"
                    notes.append(f"segment {i + 1}: {e}; fell back to ruckig's path-parameter solution")
                    extras["fallback"].append(i + 1)
            row["segment_ms"] = (time.perf_counter() - t0) * 1e3
            for k in keys:
                extras[k].append(row[k])
            segs.append(seg)
        if not segs:
            raise InfeasibleError("the motion has no segment of non-zero length")
        torque = ", jerk and torque" if lim.tau_max is not None else " and jerk"
        if lim.task is not None:
            torque += f", and task-space ({task_limit_names(lim.task)})"
        msg = "; ".join([f"time-optimal along the path under velocity, acceleration{torque} limits"] + notes)
        return Trajectory(tuple(segs), jerk_defined=True), msg, extras


def _fallback(path, ctx: PlanContext, segment: int):
    """The ``ruckig`` planner's segment (uniform path-parameter limits, torque by time scaling)."""
    from planner.timing.ruckig_ import Ruckig
    from planner.timing.ruckig_segment import TORQUE_MARGIN, meet_task_limits, torque_ratio
    from planner.timing.ruckig_segment import ruckig_segment as _segment

    seg, _ = _segment(path, ctx.limits)
    ratio = None if ctx.limits.tau_max is None else torque_ratio(seg, ctx.robot, ctx.limits, ctx.payload)
    if ratio is not None and ratio > 1.0 - TORQUE_MARGIN:
        seg, _ = Ruckig()._scale_for_torque(path, ctx, segment, seg)
    if ctx.limits.task is not None:
        seg, _ = meet_task_limits(seg, ctx.robot, ctx.limits, segment)
    return seg


__all__ = ["ToppJerk", "joint_line_segment", "solve_segment"]
