"""The worked-out problem every consumer reads: :class:`Setup`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from planner.limits import Limits
from planner.robot.chain import Payload
from planner.timing.base import PlanContext

Pillar = tuple[tuple[float, float], float]
"""A floor-to-ceiling pillar: centre (x, y) and radius, in [m]."""


@dataclass(frozen=True)
class Setup:
    """A problem worked out once: the robot loaded, the limits and payload resolved (the problem's
    value over the model's), the task's geometry or analysis input built.

    Built by :func:`planner.setup.build_setup`; solve, outputs, report, plots, bench and ``planner
    verify`` read it instead of working the problem out again.

    Attributes:
        robot: The robot model (a serial arm or the planar 3-RRR).
        task: The problem's validated task (one kind's schema).
        limits: Joint (and task-space) limits, or None for a robot without joint limits (the 3-RRR).
        payload: A mass in [kg] at the tool point or a :class:`~planner.robot.chain.Payload`; None
            for a robot without one.
        obstacles: The problem's pillars as ((x, y), r) in [m].
        input: What the task kind built from the rest: a :class:`~planner.paths.motion.Motion` for
            a trajectory task, the analysis's input otherwise; None until built.
        trajectory: Whether the task is a trajectory task (planned and verified) or an analysis.
    """

    robot: Any
    task: Any
    limits: Limits | None
    payload: float | Payload | None
    obstacles: tuple[Pillar, ...] = ()
    input: Any = None
    trajectory: bool = True

    @property
    def motion(self) -> Any:
        """The task's :class:`~planner.paths.motion.Motion` (trajectory tasks), else None."""
        return self.input if self.trajectory else None

    def context(self, segment_time: float = 2.0, options: dict | None = None) -> PlanContext:
        """The planners' view of this setup.

        Args:
            segment_time: Baseline time per segment in [s].
            options: Planner options by planner name.
        """
        if self.limits is None or self.payload is None:
            raise TypeError("a planner context needs a serial arm's limits and payload")
        return PlanContext(self.robot, self.motion, self.limits, self.payload, segment_time, options or {})


__all__ = ["Setup", "Pillar"]
