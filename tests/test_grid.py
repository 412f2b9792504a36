"""CasADi Functions on grids (planner.robot.grid): buffered calls equal CasADi's own."""

import casadi as ca
import numpy as np

from planner.robot import load_robot
from planner.robot.grid import call_dense


def test_buffered_call_equals_casadis_own_call():
    """call_dense gives exactly the values of an ordinary CasADi call, for several inputs and a wide output."""
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    f = ca.Function("f", [x, y], [ca.vertcat(ca.sin(x) * y[0], ca.dot(x, x) - y[1], ca.exp(y))]).map(257)
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(3, 257)), rng.normal(size=(2, 257))
    out = call_dense(f, [a, b])
    ref = np.asarray(f(ca.DM(a), ca.DM(b)))
    assert out.shape == ref.shape == (6, 257) and np.array_equal(out, ref) and out.flags.c_contiguous


def test_robot_torques_equal_a_per_sample_evaluation():
    """The mapped inverse dynamics over a grid equal the Function called sample by sample."""
    robot = load_robot("lynxmotion")
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.normal(size=(300, robot.n_joints)) for _ in range(3))
    tau = robot.inverse_dynamics(q, qd, qdd)
    one = np.array([robot.inverse_dynamics(q[k], qd[k], qdd[k]) for k in range(len(q))])
    np.testing.assert_array_equal(tau, one)
