"""One rest-to-rest segment by Ruckig, under torque and task-space limits too.

The ``ruckig`` planner's step, shared with ``topp_jerk``, which falls back to it: on a joint line,
Ruckig in joint space (phase-synchronised); on any other path, Ruckig on the path parameter s
under uniform bounds (:mod:`planner.timing.ruckig_motion`) or the piecewise s(t)
(:mod:`planner.timing.ruckig_pieces`), whichever is shorter. Torque bounds (Ruckig knows none) by
time-scaling the kinematic limits (:func:`scale_for_torque`); task-space limits by slowing the
segment uniformly in time (:func:`meet_task_limits`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.paths.base import JointLine
from planner.ppoly import PPoly
from planner.robot.chain import Payload
from planner.timing.base import PlanContext
from planner.timing.path_torque import static_torque_check
from planner.timing.ruckig_motion import UNLIMITED_JERK, best_path_bounds, rest_to_rest
from planner.timing.ruckig_pieces import piecewise_s_of_t
from planner.timing.task_space import segment_time_scale, slow_segment, static_tilt_check
from planner.trajectory import JointPolySegment, PathLike, PathSegment, Segment

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot

LINE_TOL = 1e-9  # [rad] per unit of line length: a joint motion further off its line is not phase-synchronised


def off_line(poly: PPoly, line: JointLine, n: int = 401) -> float:
    """Largest distance [rad] of a joint motion from its straight joint line (every breakpoint and n samples)."""
    t = np.unique(np.concatenate([poly.x, np.linspace(poly.x[0], poly.x[-1], n)]))
    d = poly(t) - line.q0
    return float(np.max(np.linalg.norm(d - np.outer(d @ line.direction, line.direction), axis=1)))


def ruckig_segment(path: PathLike, limits: Limits) -> tuple[Segment, object]:
    """One segment: Ruckig in joint space on a joint line (phase-synchronised), in s on any other path.

    Where Ruckig cannot phase-synchronise a joint line (per-joint limits whose ratios differ from the
    line's direction) it falls back to time synchronisation, which leaves the line; the segment is then
    the exact 1-DoF jerk-limited motion along the line of ``topp_jerk`` (a PathSegment; bounds "line").

    Returns:
        The segment and what bounded it: None (joint space), "line", the uniform (s_dot, s_ddot,
        s_dddot) bounds, or the piecewise s(t)'s detail dict.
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


def _pieces_segment(path: PathLike, limits: Limits):
    """s(t) along the path cut into pieces with their own limits (:mod:`planner.timing.ruckig_pieces`), or None."""
    j = limits.j_max if limits.j_max is not None else np.full_like(limits.v_max, UNLIMITED_JERK)
    try:
        return piecewise_s_of_t(path, limits, j)
    except (InfeasibleError, SolverError):
        return None


def torque_ratio(segment: Segment, robot: SerialRobot, limits: Limits, payload: float | Payload,
                 rate: float = 2000.0) -> float:
    """Peak |tau| / tau_max of a segment sampled at ``rate`` [Hz]."""
    t = np.linspace(0.0, segment.duration, min(20001, max(2, int(segment.duration * rate) + 1)))
    q, qd, qdd, _ = segment.evaluate(t)
    return float(np.max(np.abs(robot.inverse_dynamics(q, qd, qdd, payload)) / limits.tau_max))


def meet_task_limits(seg: Segment, robot: SerialRobot, lim: Limits, segment: int) -> tuple[Segment, str]:
    """The segment slowed uniformly in time until it holds the task-space limits, and a note saying by how much
    ("" when it already holds them). Raises InfeasibleError where the tilt fails at rest."""
    if lim.task is None:
        return seg, ""
    if isinstance(seg, PathSegment):
        path = seg.path
    else:  # a joint line: the same path as a JointLine
        q0, q1 = seg.poly(seg.poly.x[0]), seg.poly(seg.poly.x[-1])
        path = JointLine(np.asarray(q0, float), np.asarray(q1, float))
    static_tilt_check(robot, path, lim.task, segment)
    k = segment_time_scale(seg, robot, lim.task)
    if k <= 1.0:
        return seg, ""
    return slow_segment(seg, k), (f"segment {segment}: slowed uniformly by {k:.4f} in time to meet the task-space "
                                  "limits (Ruckig knows none)")


def scale_for_torque(path: PathLike, ctx: PlanContext, segment: int) -> tuple[Segment, float]:
    """The segment with its kinematic limits time-scaled by kappa (bisection) until it meets the torque
    bounds, and kappa: (segment, kappa). Raises InfeasibleError where gravity alone is too much or no kappa does."""
    lim = ctx.limits
    static_torque_check(ctx.robot, path, lim.tau_max, ctx.payload, segment)
    lo, hi, best = 0.0, 1.0, None
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        try:
            seg, _ = ruckig_segment(path, lim.scaled(mid))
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


__all__ = ["LINE_TOL", "meet_task_limits", "off_line", "ruckig_segment", "scale_for_torque", "torque_ratio"]
