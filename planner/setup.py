"""A problem worked out once (:class:`~planner.tasks.base.Setup`), and the one rule "the problem's
value over the model's" for limits and payload.

Every consumer (solve, outputs, plots, bench, ``planner verify``) reads the Setup instead of loading
the robot and resolving limits again.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.limits import Limits, TaskLimits
from planner.paths.motion import Motion
from planner.robot.chain import Payload
from planner.robot.interface import SerialArm
from planner.robot.serial import payload_of
from planner.tasks import kind_of
from planner.tasks.base import Pillar, Setup

if TYPE_CHECKING:  # the problem layer: problem.py re-exports limits_for and task_limits_for from here
    from planner.problem import Problem


def task_limits_for(problem: Problem) -> TaskLimits:
    """The problem's tool speed, tool acceleration and liquid tilt limits, the container axis normalised."""
    lim = problem.limits
    axis = np.array(getattr(problem.task, "container_axis", None) or [0.0, 0.0, 1.0], float)
    return TaskLimits(lim.tool_speed, lim.tool_acceleration, lim.liquid_tilt, axis / np.linalg.norm(axis))


def limits_for(problem: Problem, robot: Any) -> Limits:
    """The problem's limits over the model's, per joint (``torque: null`` switches the model's bound off)."""
    lim = problem.limits
    limits = Limits.from_robot(robot, task_limits_for(problem), velocity=lim.velocity,
                               acceleration=lim.acceleration, jerk=lim.jerk, torque=lim.torque)
    if "torque" in lim.model_fields_set and lim.torque is None:
        limits = replace(limits, tau_max=None)
    return limits


def payload_for(problem: Problem, robot: Any) -> float | Payload:
    """The problem's payload over the model's: a mass in [kg] stays a float, a mapping becomes a Payload."""
    return robot.payload if problem.payload is None else payload_of(problem.payload)


def pillars_of(problem: Problem) -> tuple[Pillar, ...]:
    """The problem's obstacles as ((x, y), r) in [m]."""
    return tuple(((float(o.cylinder.center[0]), float(o.cylinder.center[1])), float(o.cylinder.radius))
                 for o in problem.obstacles)


def base_setup(problem: Problem, robot: Any = None) -> Setup:
    """The Setup without the task's input: robot (loaded once), limits, payload, obstacles.

    Args:
        problem: A loaded problem.
        robot: The problem's robot if already loaded; default loaded from the problem.
    """
    robot = problem.robot_model() if robot is None else robot
    serial = isinstance(robot, SerialArm)
    return Setup(robot, problem.task, limits_for(problem, robot) if serial else None,
                 payload_for(problem, robot) if serial else None, pillars_of(problem),
                 trajectory=kind_of(problem.task).trajectory)


def build_setup(problem: Problem, robot: Any = None) -> Setup:
    """Work a problem out once: :func:`base_setup` plus the task's motion or analysis input.

    Raises:
        PlannerError: the task's geometry cannot be built (unreachable, infeasible, invalid); the
            caller maps it to a status.
    """
    return with_input(base_setup(problem, robot))


def with_input(setup: Setup) -> Setup:
    """``setup`` with the task's motion or analysis input built (raises as :func:`build_setup`).

    A motion that does not route around the problem's pillars itself (every task but Bug2's) still
    carries them, with no clearance margin: the verifier judges every trajectory's clearance to them.
    """
    built = kind_of(setup.task).build(setup)
    if isinstance(built, Motion) and setup.obstacles and not built.obstacles:
        built = replace(built, obstacles=tuple(setup.obstacles))
    return replace(setup, input=built)


__all__ = ["Setup", "build_setup", "base_setup", "with_input", "limits_for", "task_limits_for", "payload_for",
           "pillars_of"]
