"""toppra's own classes, for where toppra itself runs: the fallback solver, the bench, the tests.

:mod:`planner.timing.toppra_` builds its stage rows without toppra and solves them in closed form
(:mod:`planner.timing.toppra_reach`); only where that closed form does not apply is toppra's
stage-wise Seidel solver called, with the same limits as toppra constraints, built here. Importing
toppra costs about 0.6 s, so it happens on first use of this module, not at start-up.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from planner.deferred import deferred
from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.robot.chain import Payload
from planner.timing.path_torque import torque_coefficients

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath
    from planner.robot.serial import SerialRobot

# toppra's module-level imports we do not use: its debugging plots, spline paths and ECOS wrapper (scipy.sparse,
# with scipy's array-API layer: 0.2-0.3 s)
with deferred("matplotlib", "matplotlib.pyplot", "scipy.interpolate", "scipy.sparse"):
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from toppra.constraint.linear_constraint import LinearConstraint, canlinear_colloc_to_interpolate

toppra.setup_logging("CRITICAL")


class ToppraPath(toppra.interpolator.AbstractGeometricPath):
    """Adapter: a :class:`~planner.paths.base.GeometricPath` as a toppra geometric path."""

    def __init__(self, path: GeometricPath):
        self.path = path

    def __call__(self, path_positions: ArrayLike, order: int = 0) -> np.ndarray:
        s = np.asarray(path_positions, float)
        out = self.path.eval(np.atleast_1d(s), order)
        return out[0] if s.ndim == 0 else out

    @property
    def dof(self) -> int:
        return self.path.dof

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, self.path.length])

    @property
    def waypoints(self) -> None:
        return None


class CasadiTorqueConstraint(LinearConstraint):
    """|tau_i(s)| <= tau_max_i with tau = a s_ddot + b s_dot^2 + c from vectorised CasADi RNEA.

    ``coefficients`` (s, a, b, c), when given, are reused if toppra asks for the same grid.
    """

    def __init__(self, robot: SerialRobot, tau_max: np.ndarray, payload: float | Payload,
                 coefficients: tuple | None = None):
        super().__init__()
        self.robot = robot
        self.tau_max = np.asarray(tau_max, float)
        self.payload = payload
        self.dof = robot.n_joints
        self.coefficients = coefficients
        self.identical = True  # one F, g for every grid point: |tau| <= tau_max
        self.set_discretization_type(constraint.DiscretizationType.Interpolation)

    def compute_constraint_params(self, path: ToppraPath, gridpoints: np.ndarray, *args: Any, **kwargs: Any) -> tuple:
        pre = self.coefficients
        if pre is not None and np.array_equal(pre[0], gridpoints):
            a, b, c = pre[1:]
        else:
            a, b, c = torque_coefficients(self.robot, path.path, gridpoints, self.payload)
        n = self.dof
        F = np.vstack([np.eye(n), -np.eye(n)])
        g = np.concatenate([self.tau_max, self.tau_max])
        return canlinear_colloc_to_interpolate(a, b, c, F, g, None, None, gridpoints, identical=True)


@lru_cache(maxsize=64)
def kinematic_constraints(v: tuple, a: tuple) -> tuple:
    """toppra's joint velocity and acceleration constraints, built once per bound (their constructors format
    strings for logging, which costs as much as a short solve)."""
    v_max, a_max = np.array(v), np.array(a)
    return (constraint.JointVelocityConstraint(np.column_stack([-v_max, v_max])),
            constraint.JointAccelerationConstraint(
                np.column_stack([-a_max, a_max]), discretization_scheme=constraint.DiscretizationType.Interpolation))


def constraints_for(limits: Limits, scale: float, robot: SerialRobot | None = None, payload: float | Payload = 0.0,
                    coefficients: tuple | None = None, polygon: int | None = None) -> list:
    """toppra constraints for ``limits``, every limit times ``scale``.

    Args:
        coefficients: (grid, a, b, c) torque coefficients to reuse on that grid.
        polygon: Sides of the task-space cones' inner polygons.
    """
    cons = list(kinematic_constraints(tuple(limits.v_max * scale), tuple(limits.a_max * scale)))
    if limits.tau_max is not None and robot is not None:
        cons.append(CasadiTorqueConstraint(robot, limits.tau_max * scale, payload, coefficients))
    if limits.task is not None and robot is not None:
        from planner.timing.task_space import POLYGON
        from planner.timing.toppra_task import TaskSpaceConstraint

        cons.append(TaskSpaceConstraint(robot, limits.task, scale, polygon or POLYGON))
    return cons


def toppra_sd(cons: list, path: GeometricPath, gridpoints: np.ndarray, segment: int) -> np.ndarray:
    """s_dot at the grid points by toppra's ``TOPPRA`` with its Seidel solver, rest to rest."""
    try:
        inst = algo.TOPPRA(cons, ToppraPath(path), gridpoints=gridpoints, solver_wrapper="seidel")
        _, sd, _, _ = inst.compute_parameterization(0.0, 0.0, return_data=True)
    except Exception as e:  # toppra raises bare exceptions on numerical trouble
        raise SolverError(f"segment {segment}: toppra failed: {e}") from e
    code = inst.problem_data.return_code
    if sd is None or code != algo.ParameterizationReturnCode.Ok or np.any(~np.isfinite(sd)):
        raise InfeasibleError(f"segment {segment}: toppra found no parameterisation ({code.name}): the path cannot be "
                              "followed within the limits")
    return np.maximum(sd, 0.0)


__all__ = ["CasadiTorqueConstraint", "ToppraPath", "constraints_for", "kinematic_constraints", "toppra_sd"]
