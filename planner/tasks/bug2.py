"""``bug2``: the tool from m1 to m2 in a horizontal plane around floor-to-ceiling pillars (Lumelsky and
Stepanov's Bug2)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import model_validator

from planner.paths.motion import Motion
from planner.tasks.base import Fail, Setup
from planner.tasks.fields import NonNeg, Positive
from planner.tasks.trajectory import MotionFields, TrajectoryKind


class Bug2Task(MotionFields):
    """Two waypoints [m1, m2] at one height; the problem's obstacles are the pillars."""

    kind: Literal["bug2"]
    clearance: NonNeg = 0.02                       # [m] margin kept from a pillar's surface
    turn: Literal["auto", "left", "right"] = "auto"  # boundary-following direction
    sensing_range: Positive | None = None          # [m] the ruckig_online planner's

    @model_validator(mode="after")
    def _needs(self) -> Bug2Task:
        wp = self.waypoints or []
        if len(wp) < 2:
            raise ValueError("bug2 needs at least two waypoints")
        if len(wp) != 2:
            raise ValueError(f"bug2 needs exactly two waypoints [m1, m2], got {len(wp)}")
        if abs(wp[0][2] - wp[1][2]) > 1e-9:
            raise ValueError("bug2 plans in a horizontal plane: m1 and m2 must have the same height z")
        return self


class Bug2(TrajectoryKind):
    name = "bug2"
    schema = Bug2Task
    rank = 2

    def check(self, task: Bug2Task, fail: Fail) -> None:
        super().check(task, fail)
        if any(len(p) == 6 for p in task.waypoints or []):
            fail("waypoints", "rows of six numbers (a tool orientation per waypoint) apply to line and free tasks, "
                 "not to bug2")

    def default_planners(self, task: Bug2Task, names: list[str]) -> list[str]:
        """ruckig_online joins when the task gives a sensing range."""
        return names if task.sensing_range is not None else super().default_planners(task, names)

    def planner_options(self, task: Bug2Task) -> dict[str, dict]:
        return {} if task.sensing_range is None else {"ruckig_online": {"sensing_range": task.sensing_range}}

    def build(self, setup: Setup) -> Motion:
        from planner.bug2.motion import bug2_motion  # Bug2's geometry: only for Bug2 tasks

        task = setup.task
        P = np.array(task.waypoints, float)
        return bug2_motion(setup.robot, P[0], P[1], list(setup.obstacles), clearance=task.clearance, turn=task.turn,
                           pitch=task.tool_pitch, roll=task.tool_roll)


KIND = Bug2()
