"""The closed-form TOPP-RA passes against toppra's own stage-wise Seidel solver and a closed form."""

import numpy as np
import pytest
import toppra.algorithm as algo
import toppra.constraint as constraint

import planner
from planner.limits import Limits
from planner.paths.base import SplinePath
from planner.timing import toppra_reach as reach
from planner.timing.toppra_ import CasadiTorqueConstraint, ToppraPath, s_of_t_const_accel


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
