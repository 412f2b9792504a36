"""Kinematic and torque limits as per-joint arrays."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class Limits:
    """Per-joint limits; all arrays have shape (n,).

    Attributes:
        q_min, q_max: Joint position limits in [rad].
        v_max: Velocity limits in [rad/s].
        a_max: Acceleration limits in [rad/s^2].
        j_max: Jerk limits in [rad/s^3], or None.
        tau_max: Torque limits in [N m] (symmetric), or None for no torque bound.
    """

    q_min: np.ndarray
    q_max: np.ndarray
    v_max: np.ndarray
    a_max: np.ndarray
    j_max: np.ndarray | None = None
    tau_max: np.ndarray | None = None

    @classmethod
    def from_robot(cls, robot, **overrides) -> Limits:
        """The model's limits, with scalar or per-joint ``overrides`` (velocity, acceleration, jerk, torque)."""
        n = robot.n_joints
        base = dict(v_max=robot.v_max, a_max=robot.a_max, j_max=robot.j_max, tau_max=robot.tau_max)
        names = {"velocity": "v_max", "acceleration": "a_max", "jerk": "j_max", "torque": "tau_max"}
        for key, value in overrides.items():
            if value is not None:
                base[names.get(key, key)] = np.broadcast_to(np.asarray(value, float), (n,)).copy()
        return cls(q_min=robot.q_min.copy(), q_max=robot.q_max.copy(), **base)

    def scaled(self, factor: float) -> Limits:
        """Kinematic limits scaled: v by factor, a by factor^2, j by factor^3 (time scaling)."""
        return replace(
            self, v_max=self.v_max * factor, a_max=self.a_max * factor**2,
            j_max=None if self.j_max is None else self.j_max * factor**3,
        )

    def to_dict(self) -> dict:
        f = lambda a: None if a is None else [float(x) for x in a]  # noqa: E731
        return {"position_lower": f(self.q_min), "position_upper": f(self.q_max), "velocity": f(self.v_max),
                "acceleration": f(self.a_max), "jerk": f(self.j_max), "torque": f(self.tau_max)}
