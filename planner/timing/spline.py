"""``spline``: a cubic spline through the via points, rest at the ends (seed §4.2, last paragraph).

Position, velocity and acceleration are continuous across the via points (Craig §7.3, "cubic
polynomials for a path with via points" with continuous acceleration), with zero velocity at the
first and last point (clamped end conditions).
"""

from __future__ import annotations

import numpy as np

from planner.ppoly import cubic_spline
from planner.timing.base import PlanContext, Planner
from planner.trajectory import JointPolySegment, Trajectory


class Spline(Planner):
    """Clamped cubic spline through every joint waypoint, fixed time per segment."""

    name = "spline"
    baseline = True

    def _plan(self, ctx: PlanContext):
        T = ctx.segment_time
        Q = ctx.motion.joint_waypoints
        t = np.arange(len(Q)) * T
        poly = cubic_spline(t, Q, "clamped")
        message = f"{T:g} s per segment, C2 through the via points"
        return Trajectory((JointPolySegment(poly),), jerk_defined=True), message, {}
