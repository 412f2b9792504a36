"""``cubic``: rest-to-rest cubic polynomial per segment (seed §4.2; Craig §7.3, eq. 7.3).

q(t) = q0 + Delta (3 (t/T)^2 - 2 (t/T)^3); peak speed 1.5 |Delta| / T, peak acceleration 6 |Delta| / T^2.
"""

from __future__ import annotations

import numpy as np

from planner.ppoly import PPoly
from planner.timing.base import PlanContext, Planner
from planner.trajectory import JointPolySegment, Trajectory


def cubic_segment(q0: np.ndarray, qf: np.ndarray, T: float) -> JointPolySegment:
    """Rest-to-rest cubic from ``q0`` to ``qf`` (shape (n,), [rad]) in ``T`` [s]."""
    d = np.asarray(qf, float) - np.asarray(q0, float)
    c = np.stack([-2 * d / T**3, 3 * d / T**2, np.zeros_like(d), np.asarray(q0, float)])[:, None, :]
    return JointPolySegment(PPoly(c, [0.0, T]))


class Cubic(Planner):
    """Rest-to-rest cubic per segment through the joint waypoints, fixed time per segment."""

    name = "cubic"
    baseline = True

    def _plan(self, ctx: PlanContext):
        T = ctx.segment_time
        Q = ctx.motion.joint_waypoints
        segs = tuple(cubic_segment(Q[i], Q[i + 1], T) for i in range(len(Q) - 1))
        return Trajectory(segs, jerk_defined=True), f"{T:g} s per segment", {}
