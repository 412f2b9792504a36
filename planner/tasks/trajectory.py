"""What the trajectory kinds (free, line, bug2) share: their common fields, the checks of waypoints
and tool fields, and the Cartesian waypoints' tool task.

Not a kind itself (no ``KIND``): :mod:`planner.tasks.free`, :mod:`~planner.tasks.line` and
:mod:`~planner.tasks.bug2` build on it.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import StrictBool

from planner.paths.tool import ToolTask, tool_task_for
from planner.tasks import findings
from planner.tasks.base import Fail, TaskKind
from planner.tasks.fields import Angle, Direction, Finite, Frozen, Rpy, Waypoint


class MotionFields(Frozen):
    """Fields every trajectory task has (the Lynxmotion's tool pitch and roll included)."""

    kind: str
    waypoints: list[Waypoint] | None = None        # [m] base frame; free, line: + [roll, pitch, yaw] (rad)
    tool_pitch: Angle | None = None                # [rad] psi = q2 + q3 + q4; None: IK chooses
    tool_roll: Angle = 0.0                         # [rad] q5
    container_axis: Direction | None = None        # tool frame, normalised; None: the tool z-axis (limits.liquid_tilt)


class ToolFields(MotionFields):
    """The fields of tasks that hold a tool orientation (line, and free with Cartesian waypoints)."""

    tool_orientation: Literal["free"] | Rpy | None = None  # [rad] held; R = Rz(yaw) Ry(pitch) Rx(roll)
    tool_axis: Direction | None = None                 # base-frame direction the tool z-axis is held along
    start_configuration: list[Finite] | None = None  # [rad] IK seed of the first waypoint; default the model's home
    stop_at_waypoints: StrictBool = True           # false: blend the corners (line)


class TrajectoryKind(TaskKind):
    """A task planned by every planner and judged by the verifier: the checks the three kinds share."""

    trajectory = True

    def check(self, task: Any, fail: Fail) -> None:
        """A task whose waypoints all coincide has no motion to plan."""
        name = "waypoints" if getattr(task, "joint_waypoints", None) is None else "joint_waypoints"
        pts = [list(map(float, p)) for p in getattr(task, name)]
        if all(len(p) == len(pts[0]) and max(abs(a - b) for a, b in zip(p, pts[0])) <= 1e-12 for p in pts[1:]):
            fail(name, f"every waypoint is {pts[0]}: there is no motion to plan")

    def check_robot(self, task: Any, robot: Any, fail: Fail) -> None:
        """The Lynxmotion's tool pitch and roll need an arm whose IK takes them."""
        if robot.ik_orients:
            return
        given = {"tool_pitch": task.tool_pitch is not None, "tool_roll": task.tool_roll != 0}
        orientation = [name for name, set_ in given.items() if set_]
        if orientation:
            fail(orientation[0], f"robot {robot.name!r} has numeric inverse kinematics, which takes no tool pitch "
                 "or roll; give task.tool_orientation [roll, pitch, yaw] or task.tool_axis instead")

    def findings(self, task: Any, robot: Any) -> list:
        """Cartesian waypoints beyond the arm's reach."""
        if task.waypoints is None:
            return []
        return findings.reach(robot, np.array([w[:3] for w in task.waypoints], float))  # rows may add rpy


class ToolKind(TrajectoryKind):
    """A trajectory kind with :class:`ToolFields`: the tool fields' rules and the start configuration."""

    def check(self, task: Any, fail: Fail) -> None:
        super().check(task, fail)
        check_tool_fields(task, fail, cartesian=task.waypoints is not None)

    def check_robot(self, task: Any, robot: Any, fail: Fail) -> None:
        super().check_robot(task, robot, fail)
        check_start_configuration(task, robot, fail)


def check_start_configuration(task: Any, robot: Any, fail: Fail) -> None:
    """``start_configuration`` has one value per joint, each within its limits."""
    q0, n = task.start_configuration, robot.n_joints
    if q0 is None:
        return
    if len(q0) != n:
        fail("start_configuration", f"expected {n} joint values, got {len(q0)}")
    out = [j for j in range(n) if not robot.q_min[j] - 1e-12 <= q0[j] <= robot.q_max[j] + 1e-12]
    if out:
        j = out[0]
        fail("start_configuration", f"joint {j + 1}: {q0[j]:g} rad is outside its limits "
             f"[{robot.q_min[j]:g}, {robot.q_max[j]:g}] rad")


def check_tool_fields(task: Any, fail: Fail, cartesian: bool) -> None:
    """The tool orientation fields: where they apply and which exclude which.

    Args:
        task: A task with :class:`ToolFields`.
        fail: Reports an error at ``task.<field>``.
        cartesian: The task has Cartesian waypoints (the tool fields apply).
    """
    rows = {len(p) for p in task.waypoints or []}
    six = rows == {6}
    if len(rows) > 1:
        fail("waypoints", "mixes rows of 3 and 6 numbers: give every waypoint as [x, y, z] or every one as "
             "[x, y, z, roll, pitch, yaw]")
    given = [name for name in ("tool_orientation", "tool_axis") if getattr(task, name) is not None]
    for name in given + (["start_configuration"] if task.start_configuration is not None else []):
        if not cartesian:
            fail(name, f"applies to line tasks and free tasks with Cartesian waypoints, not to {task.kind} with "
                 "joint_waypoints")
    if six and given:
        fail(given[0], "the waypoints already give the tool orientation (rows of six numbers); remove "
             f"task.{given[0]} or give the waypoints as [x, y, z]")
    if len(given) == 2:
        fail("tool_axis", "give task.tool_orientation or task.tool_axis, not both")
    pitch = [name for name, set_ in (("tool_pitch", task.tool_pitch is not None), ("tool_roll", task.tool_roll != 0))
             if set_]
    if pitch and (given or six):
        fail(pitch[0], f"the Lynxmotion's {pitch[0]} and a tool orientation or axis exclude each other; remove one")


def cartesian_task(task: Any, robot: Any) -> tuple[np.ndarray, ToolTask | None, np.ndarray | None]:
    """Waypoint positions in [m] (shape (k, 3)), the :class:`~planner.paths.tool.ToolTask` (None: the
    Lynxmotion's pitch) and the start configuration in [rad] (None: the IK's own choice) of a Cartesian task."""
    rows = np.array(task.waypoints, float)
    q_start = None if task.start_configuration is None else np.array(task.start_configuration, float)
    tool = tool_task_for(task, robot, rows, robot.home if q_start is None else q_start)
    return rows[:, :3], tool, q_start


__all__ = ["MotionFields", "ToolFields", "TrajectoryKind", "ToolKind", "check_tool_fields", "check_start_configuration",
           "cartesian_task"]
