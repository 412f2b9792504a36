"""``free``: rest-to-rest joint-space motion through waypoints (joint values, or Cartesian points by IK)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Literal

import numpy as np
from pydantic import model_validator

from planner.paths import motion as paths
from planner.paths.motion import Motion
from planner.tasks import findings
from planner.tasks.base import Fail, Setup
from planner.tasks.fields import Finite
from planner.tasks.trajectory import ToolFields, ToolKind, TrajectoryKind, cartesian_task, check_start_configuration


class FreeTask(ToolFields):
    """Joint lines between the waypoints, resting at each."""

    kind: Literal["free"]
    joint_waypoints: list[list[Finite]] | None = None  # [rad]; instead of waypoints

    @model_validator(mode="after")
    def _needs(self) -> FreeTask:
        if not (self.waypoints or self.joint_waypoints):
            raise ValueError("free needs waypoints (m) or joint_waypoints (rad)")
        if self.waypoints and self.joint_waypoints:
            raise ValueError("give waypoints or joint_waypoints, not both")
        if self.joint_waypoints is None and (not self.waypoints or len(self.waypoints) < 2):
            raise ValueError("free needs at least two waypoints")
        if self.joint_waypoints is not None and len(self.joint_waypoints) < 2:
            raise ValueError("free needs at least two joint_waypoints")
        return self


class Free(ToolKind):
    name = "free"
    schema = FreeTask
    rank = 0

    def check(self, task: FreeTask, fail: Fail) -> None:
        super().check(task, fail)
        if not task.stop_at_waypoints:
            fail("stop_at_waypoints", "free motion rests at every waypoint (joint-space corners are sharp); for a "
                 "motion that does not stop, use kind: line with stop_at_waypoints: false and a blend_tolerance")

    def check_robot(self, task: FreeTask, robot: Any, fail: Fail) -> None:
        TrajectoryKind.check_robot(self, task, robot, fail)  # the tool pitch first, as for every trajectory kind
        n = robot.n_joints
        for i, q in enumerate(task.joint_waypoints or []):
            if len(q) != n:
                fail(f"joint_waypoints[{i}]", f"expected {n} joint values, got {len(q)}")
        check_start_configuration(task, robot, fail)

    def findings(self, task: FreeTask, robot: Any) -> list:
        """Cartesian waypoints beyond reach; joint waypoints outside the joint limits."""
        found = super().findings(task, robot)
        if task.joint_waypoints is not None:
            found += findings.joint_limits(robot, np.asarray(task.joint_waypoints, float))
        return found

    def build(self, setup: Setup) -> Motion:
        task, robot = setup.task, setup.robot
        if task.joint_waypoints is not None:
            return paths.free_motion(robot, np.array(task.joint_waypoints, float))
        P, tool, q_start = cartesian_task(task, robot)
        Q, _, notes = paths.ik_waypoints(robot, P, task.tool_pitch, q_start=q_start, tool=tool)
        motion = paths.free_motion(robot, Q, P, tuple(notes))
        if tool is not None:
            motion = replace(motion, tool_rotation=tool.held_rotation, tool_axis=tool.axis,
                             waypoint_rotations=tool.slerped_rotations)
        return motion


KIND = Free()
