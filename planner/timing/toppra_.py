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

The stage rows are built here, in toppra's canonical form and order, and solved in closed form
(:mod:`planner.timing.toppra_reach`); toppra itself (:mod:`planner.timing.toppra_lib`) is imported
only where that closed form does not apply.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner import deadline
from planner.errors import InfeasibleError
from planner.limits import Limits
from planner.ppoly import PPoly
from planner.robot.chain import Payload
from planner.timing import toppra_reach as reach
from planner.timing.base import PlanContext, Planner
from planner.timing.path_torque import static_torque_check, torque_coefficients
from planner.timing.task_space import task_limit_names
from planner.trajectory import PathSegment, Trajectory

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath
    from planner.robot.serial import SerialRobot

EXACT = True  # follow a Cartesian segment's exact-derivative path where its builder made one
MARGIN = 1e-4  # relative margin on every limit, absorbing what the grid does not see


def grid_for(path: GeometricPath, n_min: int = 100) -> np.ndarray:
    """Grid points on [0, L]: ``n_min`` uniform intervals, merged with the knots of a spline path.

    A spline path's knots are its IK samples, dense where the Cartesian curve turns (blends,
    arcs), so the grid resolves tight corners that a uniform grid would step over. An exact path's
    (:class:`~planner.paths.exact.HermitePath`) ``grid_knots`` add the curvature kinks.
    """
    L = path.length
    grid = np.linspace(0.0, L, n_min + 1)
    knots = getattr(path, "grid_knots", getattr(path, "s_knots", None))
    if knots is not None:
        grid = np.union1d(grid, knots)
        grid = grid[np.concatenate([[True], np.diff(grid) > 1e-9 * max(L, 1.0)])]
        grid[-1] = L
    return grid


def parameterize(path: GeometricPath, limits: Limits, robot: SerialRobot | None = None,
                 payload: float | Payload = 0.0, gridpoints: np.ndarray | None = None, segment: int = 1,
                 margin: float = MARGIN, coefficients: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                 polygon: int | None = None) -> tuple[PPoly, dict]:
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
    dq, ddq = path.eval(gridpoints, 1), path.eval(gridpoints, 2)
    x_hi = reach.velocity_x_max(dq, limits.v_max * k)
    rows = [reach.box_rows(dq, ddq, np.zeros_like(dq), limits.a_max * k)]
    if limits.tau_max is not None and robot is not None:
        if coefficients is None:
            coefficients = torque_coefficients(robot, path, gridpoints, payload)
        static_torque_check(robot, path, limits.tau_max, payload, segment, gridpoints, coefficients[2])
        a, b, c = coefficients
        rows.append(reach.box_rows(a, b, c, limits.tau_max * k))
    if limits.task is not None and robot is not None:
        from planner.timing.task_space import POLYGON, path_rows

        a_u, a_x, c_t, top = path_rows(robot, path, gridpoints, limits.task, k, polygon or POLYGON)
        rows.append((a_u, a_x, c_t))
        if top is not None:
            x_hi = np.minimum(x_hi, top)
    rows = [reach.interpolated(*r, gridpoints) for r in rows]  # toppra's order: per constraint
    A, B, C = (np.hstack([r[i] for r in rows]) for i in range(3))
    sd = reach.solve(A, B, C, x_hi, gridpoints)
    if sd is None:  # outside the closed form's scope: toppra's own stage-wise solver
        from planner.timing import toppra_lib

        pre = None if coefficients is None else (gridpoints, *coefficients)
        cons = toppra_lib.constraints_for(limits, k, robot, payload, pre, polygon)
        sd = toppra_lib.toppra_sd(cons, path, gridpoints, segment)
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
                  segment: int, rounds: int = 4, polygon: int | None = None,
                  refinements: int = 3) -> tuple[PathSegment, dict]:
    """``parameterize`` until a self-check between grid points sees no overshoot.

    Between grid points the constraints are not imposed; on tight curves the limits can be exceeded
    there. The grid is refined first: up to ``refinements`` times, every interval whose interior
    overshoots is split in four, and its neighbours too (adaptive where the curvature or the active
    limit changes); then up to ``rounds`` times the margin on every limit widens by the overshoot seen.
    """
    if limits.task is not None:
        from planner.timing.task_space import static_tilt_check

        static_tilt_check(robot, path, limits.task, segment)
    margin, coefficients, refined = MARGIN, None, 0
    for _ in range(rounds + refinements):
        deadline.check()
        s_t, ex = parameterize(path, limits, robot, payload, grid, segment, margin, coefficients, polygon)
        coefficients = ex.pop("coefficients")
        seg = PathSegment(path, s_t)
        ratio = interval_ratios(path, grid, ex.pop("sd"), limits, robot, payload)
        worst = float(np.max(ratio))
        if worst <= 1.0:
            break
        if refined < refinements:
            bad = np.flatnonzero(np.convolve(ratio > 1.0, np.ones(3), "same") > 0)  # and their neighbours
            h = np.diff(grid)[bad]
            grid = np.union1d(grid, (grid[bad, None] + h[:, None] * np.array([0.25, 0.5, 0.75])).ravel())
            coefficients, refined = None, refined + 1
            continue
        margin += (worst - 1.0) * 1.5 + MARGIN
    ex["margin"] = margin
    ex["refinements"] = refined
    return seg, ex


def interval_ratios(path: GeometricPath, grid: np.ndarray, sd: np.ndarray, limits: Limits, robot: SerialRobot,
                    payload: float | Payload, per_interval: int = 3) -> np.ndarray:
    """Peak limit ratio of every grid interval at ``per_interval`` interior points (evenly spaced). Shape (N,).

    The grid points themselves need no check: the Interpolation constraints hold there for the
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
    q, dq, ddq = (path.eval(s, k) for k in range(3))
    qd = dq * np.sqrt(xs)[:, None]
    qdd = ddq * xs[:, None] + dq * us[:, None]
    worst = np.maximum(np.max(np.abs(qd) / limits.v_max, axis=1), np.max(np.abs(qdd) / limits.a_max, axis=1))
    if limits.tau_max is not None:
        tau = robot.inverse_dynamics(q, qd, qdd, payload)
        worst = np.maximum(worst, np.max(np.abs(tau) / limits.tau_max, axis=1))
    if limits.task is not None:  # the exact norms and angle, not the polyhedra
        from planner.timing import task_space as ts

        coef = ts.tool_coefficients(robot, q, qd, qdd, limits.task.container_axis)
        r = ts.ratios(limits.task, coef.p_s, coef.p_ss, coef.c, np.asarray(robot.gravity, float))
        for key in ("tool_speed", "tool_acc", "tilt"):
            if r[key] is not None:
                worst = np.maximum(worst, r[key])
    return worst.reshape(-1, per_interval).max(axis=1)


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
            if EXACT:
                path = getattr(path, "exact", None) or path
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
