"""Serial-arm kinematics against independent references: a plain numpy modified-DH product and
finite differences of forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from planner.robot import load_robot

MODELS = ["lynxmotion", "planar3r"]


def dh_craig(alpha: float, a: float, d: float, theta: float) -> np.ndarray:
    """Craig eq. 3.6, written out: RotX(alpha) TransX(a) RotZ(theta) TransZ(d). Shape (4, 4)."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    ct, st = np.cos(theta), np.sin(theta)
    rot_x = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
    trans_x = np.eye(4)
    trans_x[0, 3] = a
    rot_z = np.array([[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    trans_z = np.eye(4)
    trans_z[2, 3] = d
    return rot_x @ trans_x @ rot_z @ trans_z


def fk_numpy(robot, q: np.ndarray) -> np.ndarray:
    """Tool frame from the model file's DH rows and tool point, by a plain product. Shape (4, 4)."""
    T = np.eye(4)
    for row, qi in zip(robot.spec.dh, q):
        alpha, a, d = row[:3]
        offset = row[3] if len(row) > 3 else 0.0
        T = T @ dh_craig(alpha, a, d, qi + offset)
    tool = np.eye(4)
    tool[:3, 3] = robot.spec.tool
    return T @ tool


def random_q(robot, rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(robot.q_min, robot.q_max, size=(n, robot.n_joints))


def test_fk_zero_pose():
    """At q = 0 the Lynxmotion tool sits at (1.0, 0, 0.4) m (seed §1, eq. 2-5)."""
    robot = load_robot("lynxmotion")
    T = robot.fk(np.zeros(5))
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[:3, 3], [1.0, 0.0, 0.4], atol=1e-12)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1], atol=0)


@pytest.mark.parametrize("q, p", [
    ([0, np.pi / 2, 0, 0, 0], [-0.2, 0.0, 1.2]),      # the arm straight up, the last link pointing back along -x
    ([np.pi / 2, 0, np.pi / 2, 0, 0], [0.0, 0.3, 0.7]),  # turned to +y, elbow folded up, last link pointing back
])
def test_fk_hand_derived_poses(q, p):
    """Poses worked out by hand from the seed's link lengths (0.2 base, 0.5, 0.5, 0.2 wrist): they pin the signs
    of the DH twists, which the numpy product (reading the same rows) cannot."""
    np.testing.assert_allclose(load_robot("lynxmotion").fk(q)[:3, 3], p, atol=1e-12)


def test_wrong_number_of_joints_is_a_clear_error():
    """A configuration of the wrong length is a ValueError naming the joint count, not a CasADi assertion."""
    robot = load_robot("lynxmotion")
    for call in (robot.fk, robot.jacobian, robot.gravity_torque, robot.tool_positions):
        with pytest.raises(ValueError, match=r"has 5 joints: expected shape \(5,\) or \(N, 5\), got \(3,\)"):
            call([0.0, 0.0, 0.0])


@pytest.mark.parametrize("name", MODELS)
def test_fk_matches_numpy_dh(name):
    """CasADi FK equals a numpy modified-DH product at 1000 random configurations to 1e-12."""
    robot = load_robot(name)
    rng = np.random.default_rng(1)
    for q in random_q(robot, rng, 1000):
        np.testing.assert_allclose(robot.fk(q), fk_numpy(robot, q), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", MODELS)
def test_jacobian_matches_finite_differences(name):
    """Linear rows equal central differences of the tool position; angular rows those of the rotation."""
    robot = load_robot(name)
    rng = np.random.default_rng(2)
    h = 1e-6
    n = robot.n_joints
    for q in random_q(robot, rng, 50):
        J = robot.jacobian(q)
        assert J.shape == (6, n)
        R = robot.fk(q)[:3, :3]
        for i in range(n):
            e = np.zeros(n)
            e[i] = h
            Tp, Tm = robot.fk(q + e), robot.fk(q - e)
            dp = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ R.T  # skew(omega_i)
            w = np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2
            np.testing.assert_allclose(J[:3, i], dp, rtol=0, atol=1e-8)
            np.testing.assert_allclose(J[3:, i], w, rtol=0, atol=1e-8)


@pytest.mark.parametrize("name", MODELS)
def test_tool_positions_vectorised(name):
    """tool_positions(Q) (CasADi map) equals per-sample fk on 200 random configurations."""
    robot = load_robot(name)
    Q = random_q(robot, np.random.default_rng(3), 200)
    P = robot.tool_positions(Q)
    assert P.shape == (200, 3)
    expected = np.array([robot.fk(q)[:3, 3] for q in Q])
    np.testing.assert_allclose(P, expected, rtol=0, atol=1e-14)
