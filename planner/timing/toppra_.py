"""``toppra``: time-optimal path parameterisation under velocity, acceleration and torque bounds.

Pham & Pham, "A New Approach to Time-Optimal Path Parameterization Based on Reachability
Analysis", IEEE T-RO 2018. Torque enters as the second-order constraint
tau(s) = a(s) s_ddot + b(s) s_dot^2 + c(s) with a = M q', b = M q'' + C(q, q') q', c = g(q), read off
the CasADi Newton-Euler model evaluated on the whole grid in one mapped call:
a = ID(q, 0, q') - g, b = ID(q, q', q'') - g, c = g.

Known traps avoided (issue 3): every constraint uses Interpolation discretisation (toppra's
``JointTorqueConstraint`` defaults to Collocation and overshoots ~2x at N = 100), and s(t) is
rebuilt with constant path acceleration between grid points (toppra's ``ParametrizeConstAccel``;
the default ``ParametrizeSpline`` overshoots acceleration ~10% at switch points).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from planner import deadline
from planner.deferred import deferred
from planner.errors import InfeasibleError, SolverError
from planner.limits import Limits
from planner.ppoly import PPoly
from planner.robot.chain import Payload
from planner.timing.base import PlanContext, Planner
from planner.timing.path_torque import static_torque_check, torque_coefficients
from planner.timing.task_space import task_limit_names
from planner.trajectory import PathSegment, Trajectory

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath
    from planner.robot.serial import SerialRobot

with deferred("matplotlib", "matplotlib.pyplot", "scipy.interpolate"):  # toppra: its own plots, splines
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from toppra.constraint.linear_constraint import LinearConstraint, canlinear_colloc_to_interpolate

toppra.setup_logging("CRITICAL")

MARGIN = 1e-4  # relative margin on every limit, absorbing what the grid does not see


class ToppraPath(toppra.interpolator.AbstractGeometricPath):
    """Adapter: a :class:`~planner.paths.base.GeometricPath` as a toppra geometric path."""

    def __init__(self, path: GeometricPath):
        self.path = path

    def __call__(self, path_positions, order=0):
        s = np.asarray(path_positions, float)
        out = self.path.eval(np.atleast_1d(s), order)
        return out[0] if s.ndim == 0 else out

    @property
    def dof(self):
        return self.path.dof

    @property
    def path_interval(self):
        return np.array([0.0, self.path.length])

    @property
    def waypoints(self):
        return None


class CasadiTorqueConstraint(LinearConstraint):
    """|tau_i(s)| <= tau_max_i with tau = a s_ddot + b s_dot^2 + c from vectorised CasADi RNEA.

    ``coefficients`` (s, a, b, c), when given, are reused if toppra asks for the same grid.
    """

    def __init__(self, robot: SerialRobot, tau_max: np.ndarray, payload: float | Payload, coefficients=None):
        super().__init__()
        self.robot = robot
        self.tau_max = np.asarray(tau_max, float)
        self.payload = payload
        self.dof = robot.n_joints
        self.coefficients = coefficients
        self.identical = True  # one F, g for every grid point: |tau| <= tau_max
        self.set_discretization_type(constraint.DiscretizationType.Interpolation)

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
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
def _kinematic_constraints(v: tuple, a: tuple) -> tuple:
    """toppra's joint velocity and acceleration constraints, built once per bound (their constructors format
    strings for logging, which costs as much as a short solve)."""
    v_max, a_max = np.array(v), np.array(a)
    return (constraint.JointVelocityConstraint(np.column_stack([-v_max, v_max])),
            constraint.JointAccelerationConstraint(
                np.column_stack([-a_max, a_max]), discretization_scheme=constraint.DiscretizationType.Interpolation))


def grid_for(path: GeometricPath, n_min: int = 100) -> np.ndarray:
    """Grid points on [0, L]: ``n_min`` uniform intervals, merged with the knots of a spline path.

    A spline path's knots are its IK samples, dense where the Cartesian curve turns (blends,
    arcs), so the grid resolves tight corners that a uniform grid would step over.
    """
    L = path.length
    grid = np.linspace(0.0, L, n_min + 1)
    knots = getattr(path, "s_knots", None)
    if knots is not None:
        grid = np.union1d(grid, knots)
        grid = grid[np.concatenate([[True], np.diff(grid) > 1e-9 * max(L, 1.0)])]
        grid[-1] = L
    return grid


def parameterize(path: GeometricPath, limits: Limits, robot: SerialRobot | None = None,
                 payload: float | Payload = 0.0, gridpoints=None, segment: int = 1,
                 margin: float = MARGIN, coefficients=None, polygon: int | None = None) -> tuple[PPoly, dict]:
    """Time-optimal s(t) along ``path`` at rest at both ends.

    Args:
        coefficients: Torque coefficients (a, b, c) on ``gridpoints`` (see :func:`torque_coefficients`),
            when the caller already has them; computed here otherwise.
        polygon: Sides of the inner polygons of the task-space cones (default
            :data:`~planner.timing.task_space.POLYGON`).

    Returns:
        s(t) as a piecewise quadratic ``PPoly`` and extras (grid size, sd profile, torque coefficients).

    Raises:
        InfeasibleError: no parameterisation exists (with the joint and path position when known).
        SolverError: toppra failed numerically.
    """
    if gridpoints is None:
        gridpoints = grid_for(path)
    k = 1.0 - margin
    cons = list(_kinematic_constraints(tuple(limits.v_max * k), tuple(limits.a_max * k)))
    if limits.tau_max is not None and robot is not None:
        if coefficients is None:
            coefficients = torque_coefficients(robot, path, gridpoints, payload)
        static_torque_check(robot, path, limits.tau_max, payload, segment, gridpoints, coefficients[2])
        cons.append(CasadiTorqueConstraint(robot, limits.tau_max * k, payload, (gridpoints, *coefficients)))
    if limits.task is not None and robot is not None:
        from planner.timing.task_space import POLYGON
        from planner.timing.toppra_task import TaskSpaceConstraint

        cons.append(TaskSpaceConstraint(robot, limits.task, k, polygon or POLYGON))
    tpath = ToppraPath(path)
    try:
        inst = algo.TOPPRA(cons, tpath, gridpoints=gridpoints, solver_wrapper="seidel")
        sdd, sd, _, K = inst.compute_parameterization(0.0, 0.0, return_data=True)
    except Exception as e:  # toppra raises bare exceptions on numerical trouble
        raise SolverError(f"segment {segment}: toppra failed: {e}") from e
    code = inst.problem_data.return_code
    if sd is None or code != algo.ParameterizationReturnCode.Ok or np.any(~np.isfinite(sd)):
        raise InfeasibleError(f"segment {segment}: toppra found no parameterisation ({code.name}): the path cannot be "
                              "followed within the limits")
    sd = np.maximum(sd, 0.0)
    return s_of_t_const_accel(gridpoints, sd), {"grid": len(gridpoints), "sd": sd, "coefficients": coefficients}


def s_of_t_const_accel(s: np.ndarray, sd: np.ndarray) -> PPoly:
    """s(t) with constant s_ddot between grid points (what ``ParametrizeConstAccel`` does)."""
    ds = np.diff(s)
    dt = 2 * ds / (sd[:-1] + sd[1:])
    u = (sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    c = np.vstack([np.zeros_like(u), u / 2, sd[:-1], s[:-1]])
    return PPoly(c, t)


def solve_segment(path: GeometricPath, limits: Limits, robot: SerialRobot, payload: float | Payload, grid: np.ndarray,
                  segment: int,
                  rounds: int = 4, polygon: int | None = None) -> tuple[PathSegment, dict]:
    """``parameterize`` with a margin that grows until a self-check between grid points sees no overshoot.

    Between grid points the constraints are not imposed; on tight curves the limits can be
    exceeded by ~1e-4 there. Each round widens the margin by the overshoot seen.
    """
    if limits.task is not None:
        from planner.timing.task_space import static_tilt_check

        static_tilt_check(robot, path, limits.task, segment)
    margin, coefficients = MARGIN, None
    for _ in range(rounds):
        s_t, ex = parameterize(path, limits, robot, payload, grid, segment, margin, coefficients, polygon)
        coefficients = ex.pop("coefficients")
        seg = PathSegment(path, s_t)
        worst = _worst_ratio(path, grid, ex.pop("sd"), limits, robot, payload)
        if worst <= 1.0:
            break
        margin += (worst - 1.0) * 1.5 + MARGIN
    ex["margin"] = margin
    return seg, ex


def _worst_ratio(path, grid: np.ndarray, sd: np.ndarray, limits: Limits, robot, payload: float | Payload,
                 per_interval: int = 3) -> float:
    """Peak limit ratio at ``per_interval`` interior points of every grid interval (evenly spaced).

    The grid points themselves need no check: toppra's Interpolation constraints hold there for the
    accelerations of both neighbouring intervals.

    With constant s_ddot = u_i on interval i, s_dot^2 is linear in s there: x(s) = x_i + 2 u_i (s - s_i),
    so q_dot = q' sqrt(x) and q_ddot = q'' x + q' u_i are exact at any s of the interval.
    """
    x = sd**2
    ds = np.diff(grid)
    u = np.diff(x) / (2 * ds)
    frac = np.arange(1, per_interval + 1) / (per_interval + 1)
    s = (grid[:-1, None] + ds[:, None] * frac).ravel()
    xs = np.maximum((x[:-1, None] + 2 * (u * ds)[:, None] * frac).ravel(), 0.0)
    us = np.repeat(u, per_interval)
    dq, ddq = path.eval(s, 1), path.eval(s, 2)
    qd = dq * np.sqrt(xs)[:, None]
    qdd = ddq * xs[:, None] + dq * us[:, None]
    q = path.eval(s, 0)
    worst = max(float(np.max(np.abs(qd) / limits.v_max)), float(np.max(np.abs(qdd) / limits.a_max)))
    if limits.tau_max is not None:
        worst = max(worst, float(np.max(np.abs(robot.inverse_dynamics(q, qd, qdd, payload)) / limits.tau_max)))
    if limits.task is not None:  # the exact norms and angle, not the polyhedra
        from planner.timing import task_space as ts

        coef = ts.tool_coefficients(robot, q, qd, qdd, limits.task.container_axis)
        r = ts.ratios(limits.task, coef.p_s, coef.p_ss, coef.c, np.asarray(robot.gravity, float))
        worst = max(worst, ts.worst_ratio(r))
    return worst


class Toppra(Planner):
    """Time-optimal along the path, rest-to-rest per segment, under v, a and torque bounds."""

    name = "toppra"
    follows_path = True

    def __init__(self, n_grid: int = 400):
        self.n_grid = n_grid

    def _plan(self, ctx: PlanContext):
        opts = ctx.options.get(self.name, {})
        n_grid = int(opts.get("grid", self.n_grid))
        segs, grids = [], []
        for i, path in enumerate(ctx.motion.segments):
            if path.length <= 1e-12:
                continue
            deadline.check()
            n = 100 if _is_line(path) else n_grid
            seg, ex = solve_segment(path, ctx.limits, ctx.robot, ctx.payload, grid_for(path, n), i + 1,
                                    polygon=opts.get("polygon"))
            segs.append(seg)
            grids.append(ex["grid"])
        if not segs:
            raise InfeasibleError("the motion has no segment of non-zero length")
        torque = "velocity, acceleration and torque" if ctx.limits.tau_max is not None else "velocity and acceleration"
        if ctx.limits.task is not None:
            torque = f"{torque}, and task-space ({task_limit_names(ctx.limits.task)})"
        return Trajectory(tuple(segs), jerk_defined=False), f"time-optimal under {torque} limits", {"grid": grids}


def _is_line(path) -> bool:
    from planner.paths.base import JointLine

    return isinstance(path, JointLine)
