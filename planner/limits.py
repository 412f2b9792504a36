"""Kinematic and torque limits as per-joint arrays, and the task-space limits of the tool."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike


class LimitedModel(Protocol):
    """What :meth:`Limits.from_robot` reads of a serial arm's model (``a_max`` None for a bare URDF)."""

    @property
    def n_joints(self) -> int: ...

    @property
    def q_min(self) -> np.ndarray: ...

    @property
    def q_max(self) -> np.ndarray: ...

    @property
    def v_max(self) -> np.ndarray: ...

    @property
    def a_max(self) -> np.ndarray | None: ...

    @property
    def j_max(self) -> np.ndarray | None: ...

    @property
    def tau_max(self) -> np.ndarray | None: ...


@dataclass(frozen=True)
class TaskLimits:
    """Limits on the tool point and on a liquid carried at the tool (issue 12).

    Attributes:
        tool_speed: Largest |v| of the tool point in [m/s], or None.
        tool_acceleration: Largest |a| of the tool point in [m/s^2], or None.
        liquid_tilt: Largest angle in [rad], 0 < theta < pi/2, between the container's axis and
            a - g (the normal of the liquid's surface, quasi-static), or None.
        container_axis: The container's axis in the tool frame, unit length. Shape (3,).
    """

    tool_speed: float | None = None
    tool_acceleration: float | None = None
    liquid_tilt: float | None = None
    container_axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))

    @property
    def active(self) -> bool:
        """Whether any limit is set."""
        return any(v is not None for v in (self.tool_speed, self.tool_acceleration, self.liquid_tilt))

    def to_dict(self) -> dict:
        return {"tool_speed": self.tool_speed, "tool_acceleration": self.tool_acceleration,
                "liquid_tilt": self.liquid_tilt, "container_axis": [float(x) for x in self.container_axis]}


@dataclass(frozen=True)
class Limits:
    """Per-joint limits; all arrays have shape (n,).

    Attributes:
        q_min, q_max: Joint position limits in [rad].
        v_max: Velocity limits in [rad/s].
        a_max: Acceleration limits in [rad/s^2].
        j_max: Jerk limits in [rad/s^3], or None.
        tau_max: Torque limits in [N m] (symmetric), or None for no torque bound.
        task: Task-space limits of the tool (speed, acceleration, liquid tilt), or None.
    """

    q_min: np.ndarray
    q_max: np.ndarray
    v_max: np.ndarray
    a_max: np.ndarray
    j_max: np.ndarray | None = None
    tau_max: np.ndarray | None = None
    task: TaskLimits | None = None

    @classmethod
    def from_robot(cls, robot: LimitedModel, task: TaskLimits | None = None, **overrides: ArrayLike | None) -> Limits:
        """The model's limits, with scalar or per-joint ``overrides`` (velocity, acceleration, jerk, torque)
        and the task-space limits ``task`` (None unless one of them is set).

        Raises:
            TypeError: an override of another name.
            ValueError: no acceleration limits, neither the model's (a bare URDF has none) nor given.
        """
        n = robot.n_joints
        names = {"velocity": "v_max", "acceleration": "a_max", "jerk": "j_max", "torque": "tau_max"}
        given = {names.get(key, key): np.broadcast_to(np.asarray(value, float), (n,)).copy()
                 for key, value in overrides.items() if value is not None}
        unknown = sorted(set(given) - set(names.values()))
        if unknown:
            raise TypeError(f"Limits.from_robot: unknown override(s) {', '.join(unknown)}; "
                            f"expected {', '.join(names)} (or {', '.join(names.values())})")
        a_max = given.get("a_max", robot.a_max)
        if a_max is None:
            raise ValueError("Limits.from_robot: the model has no acceleration limits (a bare URDF): give them")
        task = task if task is not None and task.active else None
        return cls(q_min=robot.q_min.copy(), q_max=robot.q_max.copy(), v_max=given.get("v_max", robot.v_max),
                   a_max=a_max, j_max=given.get("j_max", robot.j_max),
                   tau_max=given.get("tau_max", robot.tau_max), task=task)

    def scaled(self, factor: float) -> Limits:
        """Kinematic limits scaled: v by factor, a by factor^2, j by factor^3 (time scaling)."""
        return replace(
            self, v_max=self.v_max * factor, a_max=self.a_max * factor**2,
            j_max=None if self.j_max is None else self.j_max * factor**3,
        )

    def to_dict(self) -> dict:
        f = lambda a: None if a is None else [float(x) for x in a]  # noqa: E731
        return {"position_lower": f(self.q_min), "position_upper": f(self.q_max), "velocity": f(self.v_max),
                "acceleration": f(self.a_max), "jerk": f(self.j_max), "torque": f(self.tau_max)} | (
            {} if self.task is None else self.task.to_dict())
