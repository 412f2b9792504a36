"""A task kind's interface (:class:`TaskKind`) and the worked-out problem every consumer reads (:class:`Setup`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from pydantic import BaseModel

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


Fail = Callable[[str, str], None]
"""``fail(field, message)``: report a problem-file error at ``task.<field>`` (it raises)."""

OPT_IN_PLANNERS = ("ruckig_online",)
"""Planners that run only when the task asks for them (:meth:`TaskKind.default_planners`)."""


class TaskKind:
    """One kind of task: its schema, its checks, what it builds and how it runs.

    A kind is one module of :mod:`planner.tasks` that defines ``KIND = SomeKind()``; the registry
    finds it. Trajectory kinds (``trajectory = True``) build a :class:`~planner.paths.motion.Motion`
    that every planner times and the verifier judges; analysis kinds build their input and
    :meth:`run` computes the answer.

    Attributes:
        name: The ``kind:`` value in a problem file.
        schema: The task's pydantic model (``extra="forbid"``: only this kind's fields).
        trajectory: Planned and verified (True), or an analysis (False).
        rank: Position in lists of kinds (messages, ``TASK_KINDS``); ties by name.
        parallel_robot: The kind needs a parallel robot (the 3-RRR) instead of a serial arm.
        expects: ``expected:`` fields only this kind can meet (e.g. ``min_area_mm2``).
    """

    name: ClassVar[str]
    schema: ClassVar[type[BaseModel]]
    trajectory: ClassVar[bool] = True
    rank: ClassVar[int] = 100
    parallel_robot: ClassVar[bool] = False
    expects: ClassVar[tuple[str, ...]] = ()

    def check(self, task: Any, fail: Fail) -> None:
        """Contradictions between the task's fields, known before loading the robot."""

    def check_robot(self, task: Any, robot: Any, fail: Fail) -> None:
        """Contradictions between the task and its (loaded) robot."""

    def findings(self, task: Any, robot: Any) -> list:
        """Reasons, known without solving, that the task ends unreachable or infeasible
        (:class:`~planner.tasks.findings.Finding`)."""
        return []

    def build(self, setup: Setup) -> Any:
        """The task's input from the setup's robot, task and obstacles (a Motion for trajectory kinds)."""
        return None

    def default_planners(self, task: Any, names: list[str]) -> list[str]:
        """The planners that apply to the task when the problem names none, in order."""
        return [n for n in names if n not in OPT_IN_PLANNERS]

    def planner_options(self, task: Any) -> dict[str, dict]:
        """Options the task gives the planners, ``{planner: {option: value}}``."""
        return {}

    def run(self, setup: Setup, out_dir: Path | None) -> tuple[str, str, dict]:
        """An analysis kind's answer: (status, message, extras); figures go into ``out_dir`` (None: none)."""
        raise NotImplementedError(f"{self.name} is a trajectory task: it is planned, not run")


__all__ = ["Setup", "Pillar", "TaskKind", "Fail", "OPT_IN_PLANNERS"]
