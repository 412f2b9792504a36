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

The per-segment step is :mod:`planner.timing.ruckig_segment` (``topp_jerk`` falls back to it), the
rest-to-rest motion and the path-parameter bounds are :mod:`planner.timing.ruckig_motion`.
"""

from __future__ import annotations

from planner.errors import InfeasibleError
from planner.paths.base import JointLine
from planner.timing.base import PlanContext, Planner, PlanResult
from planner.timing.ruckig_segment import (
    TORQUE_MARGIN,
    meet_task_limits,
    ruckig_segment,
    scale_for_torque,
    torque_ratio,
)
from planner.trajectory import JointPolySegment, PathLike, Segment, Trajectory


def planned(ctx: PlanContext) -> PlanResult:
    """The ``ruckig`` planner's result on ``ctx``: the one it returned already, else a new plan."""
    kept = ctx.__dict__.get("_ruckig_result")
    return kept if kept is not None else Ruckig().plan(ctx)


class Ruckig(Planner):
    """Jerk-limited, time-optimal per segment; exact path following; torque by limit scaling."""

    name = "ruckig"
    follows_path = True
    claims_jerk = True

    def plan(self, ctx: PlanContext) -> PlanResult:
        """:meth:`Planner.plan`, the result also kept on ``ctx`` for :func:`planned` (ruckig_online reports it)."""
        res = super().plan(ctx)
        object.__setattr__(ctx, "_ruckig_result", res)  # PlanContext is frozen; this is a cache, not state
        return res

    def _plan(self, ctx: PlanContext) -> tuple[Trajectory, str, dict]:
        lim = ctx.limits
        notes = [] if lim.j_max is not None else ["no jerk limit given: jerk unbounded (1e7 rad/s^3)"]
        segs: list = []
        extras: dict[str, list] = {"bounds": [], "torque_scale": []}
        for i, path in enumerate(ctx.motion.segments):
            if path.length <= 1e-12:
                continue
            seg, bounds = ruckig_segment(path, lim)
            if isinstance(bounds, str) and bounds == "line":
                notes.append(f"segment {i + 1}: Ruckig cannot phase-synchronise this joint line under per-joint "
                             "limits (its time synchronisation would leave the line): the exact jerk-limited 1-DoF "
                             "motion along the line instead")
            kappa = 1.0
            ratio = None if lim.tau_max is None else torque_ratio(seg, ctx.robot, lim, ctx.payload)
            if ratio is not None and ratio > 1.0 - TORQUE_MARGIN:
                seg, kappa = scale_for_torque(path, ctx, i + 1, seg)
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

    def _scale_for_torque(self, path: PathLike, ctx: PlanContext, segment: int,
                          start: Segment | None = None) -> tuple[Segment, float]:
        """:func:`~planner.timing.ruckig_segment.scale_for_torque` (``topp_jerk``'s fallback calls it here)."""
        return scale_for_torque(path, ctx, segment, start)
