"""``line``: the tool along straight Cartesian lines between waypoints, resting at each or blending the corners."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Literal

import numpy as np
from pydantic import model_validator

from planner.paths import motion as paths
from planner.paths.motion import Motion
from planner.tasks import findings
from planner.tasks.base import Fail, Setup
from planner.tasks.fields import Positive
from planner.tasks.trajectory import ToolFields, ToolKind, cartesian_task


class LineTask(ToolFields):
    """Straight tool lines; ``stop_at_waypoints: false`` blends the corners within ``blend_tolerance``."""

    kind: Literal["line"]
    blend_tolerance: Positive | None = None        # [m] largest deviation at a blended corner

    @model_validator(mode="after")
    def _needs(self) -> LineTask:
        if not self.waypoints or len(self.waypoints) < 2:
            raise ValueError("line needs at least two waypoints")
        return self


class Line(ToolKind):
    name = "line"
    schema = LineTask
    rank = 1

    def check(self, task: LineTask, fail: Fail) -> None:
        super().check(task, fail)
        if not task.stop_at_waypoints and task.blend_tolerance is None and len(task.waypoints or []) > 2:
            fail("stop_at_waypoints", "false needs task.blend_tolerance (m): without a blend the path turns a "
                 "sharp corner without stopping and the velocity would jump there; set blend_tolerance or "
                 "stop_at_waypoints: true")

    def findings(self, task: LineTask, robot: Any) -> list:
        """Waypoints beyond reach; a blended path that reverses."""
        found = super().findings(task, robot)
        if not task.stop_at_waypoints:
            found += findings.reversals(np.array([w[:3] for w in task.waypoints or []], float))
        return found

    def build(self, setup: Setup) -> Motion:
        task = setup.task
        P, tool, q_start = cartesian_task(task, setup.robot)
        motion = paths.line_motion(setup.robot, P, task.tool_pitch, task.stop_at_waypoints, task.blend_tolerance,
                             tool=tool, q_start=q_start)
        if task.stop_at_waypoints and task.blend_tolerance is not None:
            motion = replace(motion, notes=motion.notes + (
                "blend_tolerance unused: stop_at_waypoints is true, so the arm rests at every waypoint",))
        return motion


KIND = Line()
