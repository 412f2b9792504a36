"""What the verifier finds (:mod:`planner.verify`): its :class:`Report`, the actuator :class:`Sizing` and the
:class:`Samples` it judged."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np

from planner.checks.records import Violation, messages


@dataclass(frozen=True)
class Sizing:
    """What an actuator must deliver, per joint (the seed's question ii). Arrays of shape (n,)."""

    peak_torque: list
    rms_torque: list
    peak_speed: list
    peak_power: list


@dataclass(frozen=True, eq=False)
class Samples:
    """The samples a trajectory was judged on, for its CSV and figures: times (N,) in [s]; positions, their
    three derivatives and the inverse-dynamics torques (N, n) in [rad], [rad/s], [rad/s^2], [rad/s^3], [N m]."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray
    tau: np.ndarray


@dataclass(frozen=True)
class Report:
    """The verifier's findings. Ratios are max |x| / x_max over samples and joints.

    Attributes:
        feasible: Every judged ratio <= 1 + 1e-6 and every geometric check within tolerance.
        violations: Each failed check as a :class:`~planner.checks.records.Violation`
            (``str(v)`` says it in words, naming the joint (1-based) and the time).
        orientation_error_rad: Largest angle between the tool orientation (or z-axis) and the one
            the task fixes, along the path (Cartesian lines) or at the waypoints (joint lines), or None.
        orientation_judged: Whether it counted in the verdict (path-following planners).
        derivatives: ``"claimed"`` (the trajectory's or CSV's own, checked against the positions)
            or ``"positions"`` (computed from them, none being given).
        max_mismatch_ratio: Worst disagreement of a claimed derivative or torque with the
            positions, over its tolerance (> 1 rejects), or None when nothing was claimed.
        samples: What :func:`verify` sampled and judged (:class:`Samples`), or None (a CSV's samples,
            :func:`verify_samples`). Not part of :meth:`to_dict`.
    """

    feasible: bool
    duration_s: float
    dt: float
    max_vel_ratio: float
    max_acc_ratio: float
    max_jerk_ratio: float | None
    max_torque_ratio: float | None
    joint_margin_rad: float
    rest_start: bool
    rest_end: bool
    waypoint_error_m: float | None
    path_error_m: float | None
    min_clearance_tool_m: float | None
    min_clearance_arm_m: float | None
    clearance_link: str | None
    continuity_ok: bool
    jerk_judged: bool
    path_judged: bool
    sizing: Sizing
    violations: list = field(default_factory=list)
    orientation_error_rad: float | None = None
    orientation_judged: bool = False
    max_tool_speed_ratio: float | None = None  # |v| / v_max of the tool point (limits.tool_speed)
    max_tool_acc_ratio: float | None = None    # |a| / a_max of the tool point (limits.tool_acceleration)
    max_tilt_ratio: float | None = None        # liquid tilt / theta (limits.liquid_tilt)
    max_tilt_deg: float | None = None          # the largest liquid tilt in [deg], where a task limit is set
    derivatives: str = "claimed"
    max_mismatch_ratio: float | None = None
    samples: Samples | None = field(default=None, repr=False, compare=False)

    @property
    def messages(self) -> list[str]:
        """The violations in words, as the summary shows them."""
        return messages(self.violations)

    def to_dict(self) -> dict:
        out = asdict(replace(self, samples=None))
        del out["samples"]
        out["violations"] = [v.to_dict() if isinstance(v, Violation) else {"message": str(v)}
                             for v in self.violations]
        return out


__all__ = ["Report", "Samples", "Sizing"]
