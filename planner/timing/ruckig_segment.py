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

TORQUE_MARGIN = 1e-4  # sampled at 4 kHz, a segment's peak torque keeps this share below the bound, for the
# peaks between the samples (at 2 kHz and 1e-5 the verifier's 1 kHz samples found 1.00007 on a random path)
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
                 rate: float = 4000.0) -> float:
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


def _torque_scale_model(seg: Segment, robot: SerialRobot, lim: Limits, payload: float | Payload, kappa: float,
                        rate: float = 2000.0) -> float:
    """The largest scale the time-scaling model allows, from ``seg`` (the motion at scale ``kappa``).

    A time scaling leaves gravity g and multiplies the rest of the torque by kappa^2: with
    d = (tau - g) / kappa^2 at every sample, |g + k^2 d| <= b holds for k^2 <= (b - sign(d) g) / |d|, with
    b = tau_max (1 - ``TORQUE_MARGIN``).
    """
    t = np.linspace(0.0, seg.duration, min(20001, max(2, int(seg.duration * rate) + 1)))
    q, qd, qdd, _ = seg.evaluate(t)
    g = robot.gravity_torque(q, payload)
    d = (robot.inverse_dynamics(q, qd, qdd, payload) - g) / kappa**2
    bound = np.asarray(lim.tau_max, float) * (1.0 - TORQUE_MARGIN)
    with np.errstate(divide="ignore", invalid="ignore"):
        k2 = np.where(np.abs(d) > 1e-12, (bound - np.sign(d) * g) / np.abs(d), np.inf)
    return float(np.sqrt(np.clip(np.min(k2), 1e-6, 1.0)))


def scale_for_torque(path: PathLike, ctx: PlanContext, segment: int,
                     start: Segment | None = None) -> tuple[Segment, float]:
    """The segment with its kinematic limits time-scaled by kappa until it meets the torque bounds, and kappa:
    (segment, kappa). Raises InfeasibleError where gravity alone is too much or no kappa does.

    kappa is the largest scale that holds the bounds, to 1e-4 of itself. From the unscaled segment ``start``
    (when given) the time-scaling model (:func:`_torque_scale_model`) guesses it, and the guess is refined on
    the motion at the guess; a bracket is then grown from it, 1e-4 wide, then 2e-4, ..., and bisected.
    Without ``start`` the bracket is [0, 1].
    """
    lim = ctx.limits
    static_torque_check(ctx.robot, path, lim.tau_max, ctx.payload, segment)
    best: list = []

    def meets(kappa: float):
        try:
            seg, _ = ruckig_segment(path, lim.scaled(kappa))
        except SolverError:  # limits so small that Ruckig's duration overflows
            return None, None
        ok = torque_ratio(seg, ctx.robot, lim, ctx.payload) <= 1.0 - TORQUE_MARGIN
        if ok and (not best or kappa > best[1]):
            best[:] = [seg, kappa]
        return ok, seg

    lo, hi, tol = 0.0, 1.0, 1e-4
    if start is not None:
        k = _torque_scale_model(start, ctx.robot, lim, ctx.payload, 1.0)
        for _ in range(3):
            ok, seg = meets(k)
            if seg is None:
                break
            k_new = _torque_scale_model(seg, ctx.robot, lim, ctx.payload, k)
            if ok:
                lo = k
            else:
                hi = k
            if abs(k_new - k) < tol * k or not lo <= k_new <= hi:
                break
            k = k_new
        step = 1 + tol
        if best:
            while lo * step < hi * (1 - 1e-9):  # up from the largest that holds the bounds
                if not meets(lo * step)[0]:
                    hi = lo * step
                    break
                lo, step = lo * step, 1 + 2 * (step - 1)
        else:
            k = hi
            while k > 1e-3:  # down from the smallest that does not
                k /= step
                if meets(k)[0]:
                    lo = k
                    break
                hi, step = k, 1 + 2 * (step - 1)
    for _ in range(40):
        if hi - lo < tol * hi:
            break
        mid = 0.5 * (lo + hi)
        got = meets(mid)[0]
        if got is None:
            break
        lo, hi = (mid, hi) if got else (lo, mid)
    if not best:
        raise InfeasibleError(f"segment {segment}: ruckig found no time scaling that meets the torque bounds")
    return best[0], best[1]


__all__ = ["LINE_TOL", "TORQUE_MARGIN", "meet_task_limits", "off_line", "ruckig_segment", "scale_for_torque",
           "torque_ratio"]
