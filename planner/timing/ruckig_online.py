"""``ruckig_online``: Bug2 run online by a jerk-limited Ruckig controller that never stops on the way.

The planner is a thin adapter: the online run itself (sensing, rounding a detour, replanning from
the moving state, splicing) is :class:`planner.bug2.online.OnlineBug2`, whose docstring gives the
design. Here the run is repeated with the kinematic limits time-scaled (v kappa, a kappa^2,
j kappa^3) until the torques and the task-space limits (tool speed, acceleration, tilt) hold,
and the online duration is reported next to the offline ``ruckig`` plan's, which rests at every
corner; it does not claim to follow the Bug2 path (the verifier judges limits, clearance, m1 and m2).
"""

from __future__ import annotations

import math

import numpy as np

from planner.errors import InfeasibleError
from planner.timing.base import PlanContext, Planner
from planner.timing.online import DT, hermite_ppoly
from planner.timing.ruckig_ import planned
from planner.timing.task_space import samples_time_scale, static_tilt_check
from planner.trajectory import JointPolySegment, Trajectory


class RuckigOnline(Planner):
    """Online Bug2: jerk-limited Ruckig on the path parameter, detours rounded when a pillar is sensed."""

    name = "ruckig_online"
    follows_path = False
    claims_jerk = True

    def applies(self, ctx: PlanContext) -> bool:
        return (ctx.motion is not None and "bug2_path" in getattr(ctx.motion, "extras", {})
                and ctx.options.get("ruckig_online", {}).get("sensing_range") is not None)

    def _plan(self, ctx: PlanContext):
        from planner.bug2.online import OnlineBug2  # Bug2's geometry: only for Bug2 problems

        opts = ctx.options.get("ruckig_online", {})
        sensing, dt = float(opts["sensing_range"]), float(opts.get("dt", DT))
        kappa, notes = 1.0, []
        if ctx.limits.task is not None:
            static_tilt_check(ctx.robot, ctx.motion.segments[0], ctx.limits.task, 1)
        for _ in range(8):
            limits = ctx.limits if kappa == 1.0 else ctx.limits.scaled(kappa)
            run = OnlineBug2(ctx.robot, ctx.motion, sensing, dt, limits)
            t, q, qd, qdd = run.run()
            ratio = _torque_ratio(ctx, q, qd, qdd)
            slow = _task_scale(ctx, q, qd, qdd)
            if ratio <= 1.0 and slow <= 1.0:
                break
            kappa *= min(0.98 / math.sqrt(max(ratio, 1e-300)), 1.0 / slow)
        else:
            raise InfeasibleError(f"ruckig_online: the torque ({ratio:.3f}x its bound) or task-space limits (slow "
                                  f"down {slow:.3f}x) fail even with the kinematic limits time-scaled by {kappa:.3f}")
        if kappa < 1.0:
            held = " and ".join(w for w, on in (("torque bounds", ratio > 0.0),
                                                 ("task-space limits", ctx.limits.task is not None)) if on)
            notes.append(f"kinematic limits scaled by {kappa:.4f} (v), {kappa**2:.4f} (a), {kappa**3:.4f} (j) "
                         f"to meet the {held}")
        traj = Trajectory((JointPolySegment(hermite_ppoly(t, q, qd, qdd)),), jerk_defined=True)
        extras = dict(run.extras, torque_scale=kappa)
        offline = _offline_duration(ctx)
        extras["online_duration_s"] = float(t[-1])
        extras["offline_duration_s"] = offline
        speed = np.linalg.norm(qd, axis=1)
        extras["min_joint_speed_inside"] = float(speed[1:-1].min()) if len(speed) > 2 else 0.0
        off = f"{offline:.3f} s" if offline is not None else "n/a"
        msg = (f"online Bug2 at {1 / run.dt:.0f} Hz, sensing range {run.sensing * 1e3:.0f} mm: {t[-1]:.3f} s "
               f"without stopping (offline ruckig, resting at every corner: {off}); " + "; ".join(run.events + notes))
        return traj, msg, extras


def _torque_ratio(ctx: PlanContext, q, qd, qdd) -> float:
    """Peak |tau| / tau_max over the samples (0 without a torque bound); gravity alone too much raises."""
    tau_max = ctx.limits.tau_max
    if tau_max is None:
        return 0.0
    g = float(np.max(np.abs(ctx.robot.gravity_torque(q, ctx.payload)) / tau_max))
    if g > 1.0:
        raise InfeasibleError(f"ruckig_online: holding the arm against gravity alone needs {g:.3f}x the torque "
                              "bound somewhere along the path")
    return float(np.max(np.abs(ctx.robot.inverse_dynamics(q, qd, qdd, ctx.payload)) / tau_max))


def _task_scale(ctx: PlanContext, q, qd, qdd) -> float:
    """How much slower (>= 1) the samples must run to hold the task-space limits; 1 without any."""
    lim = ctx.limits.task
    return 1.0 if lim is None else samples_time_scale(ctx.robot, lim, q, qd, qdd)


def _offline_duration(ctx: PlanContext) -> float | None:
    """The offline ``ruckig`` plan's duration in [s] (it rests at every corner), None where it fails."""
    res = planned(ctx)  # the ruckig planner's own result when it ran on this context
    return None if res.trajectory is None else float(res.trajectory.duration)


def __getattr__(name: str):
    """``cruise_speed`` and ``stop_distance``, re-exported from :mod:`planner.bug2.online` on first use."""
    if name in ("cruise_speed", "stop_distance"):
        from planner.bug2 import online

        return getattr(online, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["RuckigOnline", "cruise_speed", "stop_distance"]  # noqa: F822 - the last two by __getattr__
