"""``ruckig``: jerk-limited time-optimal motion with Ruckig (Berscheid & Kroeger, RSS 2021).

- Joint lines (free motion): rest-to-rest in joint space with phase synchronisation, so every
  joint moves on the straight joint line, the same path as ``lspb``. Where per-joint limits keep
  Ruckig from phase-synchronising (it then falls back to time synchronisation, off the line), the
  segment is the exact 1-DoF jerk-limited motion along the line that ``topp_jerk`` uses, and the
  message says so.
- Other paths (Cartesian lines, blends, Bug2): Ruckig on the path parameter s with uniform
  limits (s_dot_max, s_ddot_max, s_dddot_max) under which the joint limits hold along the whole
  path: q_dot = q' s_dot, q_ddot = q'' s_dot^2 + q' s_ddot, q_dddot = q''' s_dot^3 + 3 q'' s_dot s_ddot + q' s_dddot.
  For a share beta of the velocity bound, the largest acceleration and then jerk bounds follow
  in closed form; beta is searched for the shortest duration.
- Torque bounds (Ruckig knows none): the kinematic limits are time-scaled by kappa (v kappa, a kappa^2,
  j kappa^3), kappa found by bisection until the torque check passes; the result says so.
- Task-space limits (tool speed, tool acceleration, liquid tilt; Ruckig knows none): each segment is
  slowed uniformly in time by the factor its samples need (v / k, a / k^2), and the result says so.

Community Ruckig sends intermediate waypoints to a remote service: ``intermediate_positions`` is
never set here. Ruckig does not enforce position limits: the verifier checks them.
"""

from __future__ import annotations

import weakref
from dataclasses import replace

import numpy as np
import ruckig

from planner import deadline
from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.paths.base import JointLine
from planner.ppoly import PPoly
from planner.robot.chain import Payload
from planner.timing.base import PlanContext, Planner, merge_ppolys
from planner.trajectory import JointPolySegment, PathSegment, Trajectory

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
    return out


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
    return _BoundsTable(path, limits, n)(beta)


class _BoundsTable:
    """:func:`path_bounds` of one path and limits for many shares beta: what does not depend on beta, once.

    Only the grid points where |q'| > 0 bound s_ddot and s_dddot (elsewhere the bound is inf); the
    sign checks on the remainders take every point.
    """

    TINY = 1e-12

    def __init__(self, path, limits: Limits, n: int = 2001):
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


def best_path_bounds(path, limits: Limits) -> tuple[tuple[float, float, float], PPoly]:
    """Search beta in (0, 1] for the shortest 1-DoF Ruckig motion along the path; returns bounds and s(t)."""
    bounds = _BoundsTable(path, limits)
    best = None  # (bounds, s(t), its duration): merged into a PPoly once, for the share kept
    for beta in np.geomspace(1e-3, 1.0, 31):
        deadline.check()
        b = bounds(beta)
        if min(b) <= 0 or not np.all(np.isfinite(b)):
            continue
        (s_t,) = _rest_to_rest_joints([0.0], [path.length], b[0], b[1], b[2])
        if best is None or s_t.x[-1] < best[2]:
            best = (b, s_t, s_t.x[-1])
    if best is None:
        raise InfeasibleError("ruckig: no uniform path-parameter limits satisfy the joint limits along the path")
    # Refine beta locally around the best coarse value.
    b0 = best[0][0] / bounds(1.0)[0]
    for beta in np.linspace(b0 / 1.25, min(1.0, b0 * 1.25), 11):
        b = bounds(beta)
        if min(b) <= 0:
            continue
        (s_t,) = _rest_to_rest_joints([0.0], [path.length], b[0], b[1], b[2])
        if s_t.x[-1] < best[2]:
            best = (b, s_t, s_t.x[-1])
    merged = merge_ppolys([best[1]])
    return best[0], PPoly(merged.c[:, :, 0], merged.x)


LINE_TOL = 1e-9  # [rad] per unit of line length: a joint motion further off its line is not phase-synchronised


def off_line(poly: PPoly, line: JointLine, n: int = 401) -> float:
    """Largest distance [rad] of a joint motion from its straight joint line (every breakpoint and n samples)."""
    t = np.unique(np.concatenate([poly.x, np.linspace(poly.x[0], poly.x[-1], n)]))
    d = poly(t) - line.q0
    return float(np.max(np.linalg.norm(d - np.outer(d @ line.direction, line.direction), axis=1)))


def _segment(path, limits: Limits):
    """One segment: Ruckig in joint space on a joint line (phase-synchronised), in s on any other path.

    Where Ruckig cannot phase-synchronise a joint line (per-joint limits whose ratios differ from the
    line's direction) it falls back to time synchronisation, which leaves the line; the segment is then
    the exact 1-DoF jerk-limited motion along the line of ``topp_jerk`` (a PathSegment; bounds "line").
    """
    if isinstance(path, JointLine):
        j = limits.j_max if limits.j_max is not None else np.full_like(limits.v_max, UNLIMITED_JERK)
        poly = rest_to_rest(path.q0, path.q1, limits.v_max, limits.a_max, j)
        if off_line(poly, path) <= LINE_TOL * max(1.0, path.length):
            return JointPolySegment(poly), None
        from planner.timing.topp_jerk import joint_line_segment

        return joint_line_segment(path, replace(limits, j_max=j)), "line"
    bounds, s_t = best_path_bounds(path, limits)
    pieces = _pieces_segment(path, limits)
    if pieces is not None and pieces[0].x[-1] < s_t.x[-1]:
        return PathSegment(path, pieces[0]), pieces[1]
    return PathSegment(path, s_t), bounds


def _pieces_segment(path, limits: Limits):
    """s(t) along the path cut into pieces with their own limits (:mod:`planner.timing.ruckig_pieces`), or None."""
    from planner.timing.ruckig_pieces import piecewise_s_of_t

    j = limits.j_max if limits.j_max is not None else np.full_like(limits.v_max, UNLIMITED_JERK)
    try:
        return piecewise_s_of_t(path, limits, j)
    except (InfeasibleError, SolverError):
        return None


def torque_ratio(segment, robot, limits: Limits, payload: float | Payload, rate: float = 2000.0) -> float:
    """Peak |tau| / tau_max of a segment sampled at ``rate`` [Hz]."""
    t = np.linspace(0.0, segment.duration, min(20001, max(2, int(segment.duration * rate) + 1)))
    q, qd, qdd, _ = segment.evaluate(t)
    return float(np.max(np.abs(robot.inverse_dynamics(q, qd, qdd, payload)) / limits.tau_max))


def meet_task_limits(seg, robot, lim: Limits, segment: int):
    """The segment slowed uniformly in time until it holds the task-space limits, and a note saying by how much
    ("" when it already holds them). Raises InfeasibleError where the tilt fails at rest."""
    from planner.timing.task_space import segment_time_scale, slow_segment, static_tilt_check

    if lim.task is None:
        return seg, ""
    path = getattr(seg, "path", None)
    if path is None:  # a joint line: the same path as a JointLine
        q0, q1 = seg.poly(seg.poly.x[0]), seg.poly(seg.poly.x[-1])
        path = JointLine(np.asarray(q0, float), np.asarray(q1, float))
    static_tilt_check(robot, path, lim.task, segment)
    k = segment_time_scale(seg, robot, lim.task)
    if k <= 1.0:
        return seg, ""
    return slow_segment(seg, k), (f"segment {segment}: slowed uniformly by {k:.4f} in time to meet the task-space "
                                  "limits (Ruckig knows none)")


def planned(ctx: PlanContext):
    """The ``ruckig`` planner's result on ``ctx``: the one it returned already, else a new plan."""
    kept = ctx.__dict__.get("_ruckig_result")
    return kept if kept is not None else Ruckig().plan(ctx)


def bounds_table(path, limits: Limits, n: int = 2001):
    """:func:`path_bounds` of ``path`` and ``limits`` as a function of beta, for searches over many shares."""
    return _BoundsTable(path, limits, n)


class Ruckig(Planner):
    """Jerk-limited, time-optimal per segment; exact path following; torque by limit scaling."""

    name = "ruckig"
    follows_path = True
    claims_jerk = True

    def plan(self, ctx: PlanContext):
        """:meth:`Planner.plan`, the result also kept on ``ctx`` for :func:`planned` (ruckig_online reports it)."""
        res = super().plan(ctx)
        object.__setattr__(ctx, "_ruckig_result", res)  # PlanContext is frozen; this is a cache, not state
        return res

    def _plan(self, ctx: PlanContext):
        lim = ctx.limits
        notes = [] if lim.j_max is not None else ["no jerk limit given: jerk unbounded (1e7 rad/s^3)"]
        segs: list = []
        extras: dict[str, list] = {"bounds": [], "torque_scale": []}
        for i, path in enumerate(ctx.motion.segments):
            if path.length <= 1e-12:
                continue
            seg, bounds = _segment(path, lim)
            if isinstance(bounds, str) and bounds == "line":
                notes.append(f"segment {i + 1}: Ruckig cannot phase-synchronise this joint line under per-joint "
                             "limits (its time synchronisation would leave the line): the exact jerk-limited 1-DoF "
                             "motion along the line instead")
            kappa = 1.0
            if lim.tau_max is not None and torque_ratio(seg, ctx.robot, lim, ctx.payload) > 1.0:
                seg, kappa = self._scale_for_torque(path, ctx, i + 1)
                notes.append(f"segment {i + 1}: kinematic limits scaled by {kappa:.4f} (v), "
                             f"{kappa**2:.4f} (a), {kappa**3:.4f} (j) to meet the torque bounds")
            if lim.task is not None:
                seg, note = meet_task_limits(seg, ctx.robot, lim, i + 1)
                notes += [note] if note else []
            segs.append(seg)
            extras["bounds"].append(bounds)
            extras["torque_scale"].append(kappa)
        if not segs:
            raise InfeasibleError("the motion has no segment of non-zero length")
        lines = all(isinstance(p, JointLine) for p in ctx.motion.segments if p.length > 1e-12)
        kind = "phase-synchronised joint motion" if all(isinstance(s, JointPolySegment) for s in segs) else \
            "motion along the joint lines" if lines else "path-parameter motion with uniform limits"
        return Trajectory(tuple(segs), jerk_defined=True), "; ".join([kind] + notes), extras

    def _scale_for_torque(self, path, ctx: PlanContext, segment: int):
        lim = ctx.limits
        from planner.timing.toppra_ import static_torque_check

        static_torque_check(ctx.robot, path, lim.tau_max, ctx.payload, segment)
        lo, hi, best = 0.0, 1.0, None
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            try:
                seg, _ = _segment(path, lim.scaled(mid))
            except SolverError:  # limits so small that Ruckig's duration overflows: stop here
                break
            if torque_ratio(seg, ctx.robot, lim, ctx.payload) <= 1.0 - 1e-5:
                lo, best = mid, (seg, mid)
            else:
                hi = mid
            if hi - lo < 1e-3 * hi:
                break
        if best is None:
            raise InfeasibleError(f"segment {segment}: ruckig found no time scaling that meets the torque bounds")
        return best
