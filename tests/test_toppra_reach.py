"""The closed-form TOPP-RA passes against toppra's own stage-wise Seidel solver and a closed form."""

import subprocess
import sys

import numpy as np
import pytest
import toppra.algorithm as algo
import toppra.constraint as constraint

import planner
from planner.limits import Limits
from planner.paths.base import SplinePath
from planner.timing import toppra_reach as reach
from planner.timing.toppra_ import s_of_t_const_accel
from planner.timing.toppra_lib import CasadiTorqueConstraint, ToppraPath


def _constraints(v_max, a_max):
    interp = constraint.DiscretizationType.Interpolation
    return [constraint.JointVelocityConstraint(np.column_stack([-v_max, v_max])),
            constraint.JointAccelerationConstraint(np.column_stack([-a_max, a_max]), discretization_scheme=interp)]


def _random_path(seed: int, n: int = 5) -> SplinePath:
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, 9)
    return SplinePath(s, np.cumsum(rng.uniform(-0.4, 0.4, (9, n)), axis=0))


def _toppra_sd(cons, path, grid):
    inst = algo.TOPPRA(cons, ToppraPath(path), gridpoints=grid, solver_wrapper="seidel")
    _, sd, _, _ = inst.compute_parameterization(0.0, 0.0, return_data=True)
    return np.maximum(sd, 0.0)


@pytest.mark.parametrize("seed", range(4))
def test_matches_toppra_seidel_kinematic(seed):
    """On seeded random spline paths under v and a bounds, s_dot matches toppra's solver to 1e-5 of its peak."""
    path = _random_path(seed)
    grid = np.linspace(0.0, path.length, 301)
    cons = _constraints(np.full(5, 2.0), np.full(5, 7.0))
    ours = reach.solve(*reach.stage_rows(cons, ToppraPath(path), grid), grid)
    ref = _toppra_sd(cons, path, grid)
    assert ours is not None
    assert np.max(np.abs(ours - ref)) < 1e-5 * np.max(ref)


def test_matches_toppra_seidel_torque():
    """With the Lynxmotion's torque bounds added (Interpolation rows), s_dot matches toppra's solver to 1e-5."""
    arm = planner.load_robot("lynxmotion")
    rng = np.random.default_rng(7)
    s = np.linspace(0.0, 1.0, 6)
    path = SplinePath(s, np.cumsum(rng.uniform(-0.3, 0.3, (6, 5)), axis=0))
    grid = np.linspace(0.0, path.length, 201)
    g = np.abs(arm.gravity_torque(path.eval(grid), 0.9)).max(axis=0)
    tau = g + 3.0
    cons = _constraints(np.full(5, 2.0), np.full(5, 7.0)) + [CasadiTorqueConstraint(arm, tau, 0.9)]
    ours = reach.solve(*reach.stage_rows(cons, ToppraPath(path), grid), grid)
    ref = _toppra_sd(cons, path, grid)
    assert ours is not None
    assert np.max(np.abs(ours - ref)) < 1e-5 * np.max(ref)


def test_one_rad_trapezoid_closed_form():
    """A 1 rad joint line at 2 rad/s and 7 rad/s^2 takes 1/2 + 2/7 s (the trapezoid) within 0.1%."""
    path = SplinePath(np.array([0.0, 1.0]), np.array([[0.0], [1.0]]))
    grid = np.linspace(0.0, 1.0, 401)
    sd = reach.solve(*reach.stage_rows(_constraints(np.array([2.0]), np.array([7.0])), ToppraPath(path), grid), grid)
    assert s_of_t_const_accel(grid, sd).x[-1] == pytest.approx(0.5 + 2 / 7, rel=1e-3)


def test_out_of_scope_returns_none():
    """A row that rest (x, u) = (0, 0) violates is left to toppra: None."""
    grid = np.linspace(0.0, 1.0, 11)
    A, B, C = np.ones((11, 1)), np.ones((11, 1)), np.full((11, 1), 0.5)
    assert reach.solve(A, B, C, np.full(11, np.inf), grid) is None


def test_planner_feasible_on_a_line():
    """Our toppra on a straight Cartesian line (the closed-form passes inside) is verified feasible at 1 kHz."""
    from planner.paths.motion import line_motion
    from planner.timing import PlanContext, get_planner
    from planner.verify import verify

    arm = planner.load_robot("lynxmotion")
    P = np.array([(0, 0.3, 0.45), (0, 0.8, 0.45)], float)
    motion = line_motion(arm, P, 0.0)
    lim = Limits.from_robot(arm)
    res = get_planner("toppra").plan(PlanContext(arm, motion, lim, 0.9, 2.0, {}))
    assert verify(res.trajectory, arm, lim, 0.9, motion).feasible


def test_own_rows_match_toppra_constraint_rows():
    """The rows built without toppra (velocity bound, Interpolation box rows of acceleration and torque) equal
    toppra's own constraints' rows; toppra's velocity bound is single precision, so to 3e-7 (two of its ulps) there."""
    from planner.timing.path_torque import torque_coefficients

    arm = planner.load_robot("lynxmotion")
    path = _random_path(3)
    grid = np.linspace(0.0, path.length, 57)
    v, a, tau = np.full(5, 2.0), np.full(5, 7.0), np.full(5, 9.0)
    cons = _constraints(v, a) + [CasadiTorqueConstraint(arm, tau, 0.4)]
    A_ref, B_ref, C_ref, x_ref = reach.stage_rows(cons, ToppraPath(path), grid)
    dq, ddq = path.eval(grid, 1), path.eval(grid, 2)
    rows = [reach.box_rows(dq, ddq, np.zeros_like(dq), a),
            reach.box_rows(*torque_coefficients(arm, path, grid, 0.4), tau)]
    rows = [reach.interpolated(*r, grid) for r in rows]
    A, B, C = (np.hstack([r[i] for r in rows]) for i in range(3))
    keep = np.any(A_ref != 0.0, axis=0) | np.any(B_ref != -1.0, axis=0)  # toppra's extra row -x <= 0 aside
    for ours, ref in ((A, A_ref), (B, B_ref), (C, C_ref)):
        np.testing.assert_allclose(ours, ref[:, keep], rtol=0, atol=1e-12)
    np.testing.assert_allclose(reach.velocity_x_max(dq, v), x_ref, rtol=3e-7)


def test_task_space_parameterisation_matches_toppra():
    """Under a tool-speed and a tool-acceleration limit on a Lynxmotion line, ``parameterize``'s s_dot (rows
    built without toppra) matches toppra's Seidel solver with our ``TaskSpaceConstraint`` to 1e-5 of its peak."""
    from planner.limits import TaskLimits
    from planner.paths.motion import line_motion
    from planner.timing.toppra_ import grid_for, parameterize
    from planner.timing.toppra_lib import constraints_for

    arm = planner.load_robot("lynxmotion")
    path = line_motion(arm, np.array([(0, 0.3, 0.45), (0, 0.8, 0.45)], float), 0.0).segments[0]
    lim = Limits.from_robot(arm, TaskLimits(tool_speed=0.4, tool_acceleration=1.5))
    grid = grid_for(path)
    _, ex = parameterize(path, lim, arm, 0.9, grid)
    ref = _toppra_sd(constraints_for(lim, 1.0 - 1e-4, arm, 0.9), path, grid)
    assert np.max(np.abs(ex["sd"] - ref)) < 1e-5 * np.max(ref)


def test_toppra_planner_runs_without_importing_toppra():
    """Our toppra plans a Cartesian line, with torque limits, in a fresh interpreter without importing toppra."""
    code = ("import sys, numpy as np, planner\n"
            "from planner.paths.motion import line_motion\n"
            "from planner.timing import PlanContext, get_planner\n"
            "from planner.limits import Limits\n"
            "arm = planner.load_robot('lynxmotion')\n"
            "motion = line_motion(arm, np.array([(0, 0.3, 0.45), (0, 0.8, 0.45)], float), 0.0)\n"
            "res = get_planner('toppra').plan(PlanContext(arm, motion, Limits.from_robot(arm), 0.9, 2.0, {}))\n"
            "assert res.trajectory is not None, res\n"
            "print('toppra' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
