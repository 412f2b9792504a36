"""``lspb``: linear segments with parabolic blends, rest-to-rest per segment (seed §4.1.1).

Craig, *Introduction to Robotics*, §7.3 (eq. 7.16-7.19), correctly bracketed as in docs/seed-errata.md:
for a move Delta = q_f - q_0 in time T with blend acceleration |qdd| >= 4 |Delta| / T^2,
t_b = T/2 - sqrt(qdd^2 T^2 - 4 |qdd| |Delta|) / (2 |qdd|), the acceleration taking the sign of
Delta. All joints share the segment time T (synchronised). The default blend acceleration is
4/3 of the minimum, which gives t_b = T/4 — the seed's Listing 4 (t_b = 0.5 s at T = 2 s).
"""

from __future__ import annotations

import numpy as np

from planner.errors import PlannerError
from planner.ppoly import PPoly
from planner.timing.base import PlanContext, Planner, merge_ppolys
from planner.trajectory import JointPolySegment, Trajectory

DEFAULT_FACTOR = 4.0 / 3.0


def lspb_1d(q0: float, qf: float, T: float, accel: float | None = None, factor: float = DEFAULT_FACTOR) -> PPoly:
    """One joint's LSPB from rest to rest.

    Args:
        q0, qf: Start and end positions in [rad].
        T: Duration in [s].
        accel: Blend acceleration magnitude in [rad/s^2]; None: ``factor`` times the minimum 4|Delta|/T^2.
        factor: Multiple of the minimum blend acceleration, >= 1.

    Raises:
        PlannerError: ``accel`` below the minimum 4 |Delta| / T^2.
    """
    delta = qf - q0
    if abs(delta) < 1e-15:
        return PPoly(np.array([[0.0], [0.0], [0.0], [q0]]), [0.0, T])
    a_min = 4 * abs(delta) / T**2
    a = factor * a_min if accel is None else float(accel)
    if a < a_min * (1 - 1e-12):
        raise PlannerError(f"lspb: blend acceleration {a:.4g} rad/s^2 is below the minimum 4|dq|/T^2 = {a_min:.4g}")
    tb = T / 2 - np.sqrt(max(a * a * T * T - 4 * a * abs(delta), 0.0)) / (2 * a)
    sa = np.sign(delta) * a
    v = sa * tb
    qb = q0 + sa * tb**2 / 2
    breaks = [0.0, tb, T - tb, T]
    c = np.array([
        [0.0, 0.0, 0.0],
        [sa / 2, 0.0, -sa / 2],
        [0.0, v, v],
        [q0, qb, qf - sa * tb**2 / 2],
    ])
    if tb >= T / 2 - 1e-12:  # pure parabolic (a at the minimum): drop the empty linear piece
        c = c[:, [0, 2]]
        breaks = [0.0, T / 2, T]
        c[3, 1] = q0 + sa * (T / 2) ** 2 / 2
    return PPoly(c, breaks)


class Lspb(Planner):
    """Rest-to-rest LSPB per segment through the joint waypoints, fixed time per segment."""

    name = "lspb"
    baseline = True

    def _plan(self, ctx: PlanContext):
        opts = ctx.options.get(self.name, {})
        factor = float(opts.get("accel_factor", DEFAULT_FACTOR))
        accel = opts.get("accel")
        T = ctx.segment_time
        Q = ctx.motion.joint_waypoints
        segs = []
        for i in range(len(Q) - 1):
            polys = [lspb_1d(Q[i, j], Q[i + 1, j], T, accel, factor) for j in range(Q.shape[1])]
            segs.append(JointPolySegment(merge_ppolys(polys)))
        return Trajectory(tuple(segs), jerk_defined=False), f"{T:g} s per segment, blend acceleration x{factor:.3g}", {}
