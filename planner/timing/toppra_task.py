"""Task-space limits as a toppra constraint: the inner polyhedra of :mod:`planner.timing.task_space`.

The rows A_u u + A_x x + C <= 0 enter toppra's canonical linear form (a u + b x + c = v, F v <= g)
with F = I and g = 0, identical at every grid point, in the Interpolation discretisation (each
row also at the interval's far end, x_{i+1} = x_i + 2 h_i u_i); the tool speed bounds x directly.
Used only where toppra's own solver runs (:mod:`planner.timing.toppra_lib`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import toppra.constraint as constraint
from toppra.constraint.linear_constraint import LinearConstraint, canlinear_colloc_to_interpolate

from planner.limits import TaskLimits
from planner.timing.task_space import path_rows

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot
    from planner.timing.toppra_lib import ToppraPath


class TaskSpaceConstraint(LinearConstraint):
    """Tool speed, tool acceleration and liquid tilt along a path, for toppra.

    Args:
        robot: The serial robot (forward kinematics, gravity).
        lim: The task-space limits.
        scale: Factor <= 1 on every task-space limit (toppra's margin).
        m: Sides of the inner polygons.
    """

    def __init__(self, robot: SerialRobot, lim: TaskLimits, scale: float, m: int):
        super().__init__()
        self.robot, self.lim, self.scale, self.m = robot, lim, scale, m
        self.identical = True
        self.set_discretization_type(constraint.DiscretizationType.Interpolation)

    def compute_constraint_params(self, path: ToppraPath, gridpoints: np.ndarray, *args: Any, **kwargs: Any) -> tuple:
        a, b, c, top = path_rows(self.robot, path.path, gridpoints, self.lim, self.scale, self.m)
        xb = None if top is None else np.column_stack([np.zeros(len(gridpoints)), top])
        r = a.shape[1]
        if r == 0:
            return None, None, None, None, None, None, xb
        a, b, c, F, g, _, _ = canlinear_colloc_to_interpolate(a, b, c, np.eye(r), np.zeros(r), None, None,
                                                              gridpoints, identical=True)
        return a, b, c, F, g, None, xb


__all__ = ["TaskSpaceConstraint"]
