"""Numeric IK: forward kinematics of every returned solution lands on the target; targets out of
reach, off the plane of a planar model or blocked by joint limits raise UnreachableError."""

from __future__ import annotations

import numpy as np
import pytest

from planner.errors import UnreachableError
from planner.robot import load_robot
from planner.robot.ik_numeric import NumericIK


@pytest.fixture(scope="module")
def planar():
    return load_robot("planar3r")


def within_limits(robot, q) -> bool:
    return bool(np.all(q >= robot.q_min - 1e-12) and np.all(q <= robot.q_max + 1e-12))


def test_round_trip_planar3r(planar):
    """On 100 seeded reachable targets (FK of random configurations) every solution is within the
    limits and reproduces the target to 1e-9 m; with near given they are sorted by distance to it."""
    rng = np.random.default_rng(20)
    Q = rng.uniform(planar.q_min, planar.q_max, size=(100, 3))
    targets = planar.tool_positions(Q)
    assert np.all(targets[:, 2] == 0.0)
    for q_true, p in zip(Q, targets):
        sols = planar.ik(p, near=q_true)
        assert sols
        for q in sols:
            assert q.shape == (3,)
            assert within_limits(planar, q)
            np.testing.assert_allclose(planar.fk(q)[:3, 3], p, rtol=0, atol=1e-9)
        d = [np.linalg.norm(q - q_true) for q in sols]
        assert d == sorted(d)


def test_solutions_are_distinct(planar):
    """No two returned solutions are the same configuration (modulo whole turns)."""
    sols = planar.ik(np.array([0.6, 0.3, 0.0]))
    for i in range(len(sols)):
        for j in range(i):
            diff = (sols[i] - sols[j] + np.pi) % (2 * np.pi) - np.pi
            assert np.max(np.abs(diff)) > 1e-6


def test_round_trip_any_serial_model():
    """The numeric solver also serves the 5-DoF arm (its own IK is analytic): FK round trip to 1e-9 m."""
    arm = load_robot("lynxmotion")
    ik = NumericIK(arm)
    rng = np.random.default_rng(21)
    Q = rng.uniform(arm.q_min, arm.q_max, size=(30, 5))
    for p in arm.tool_positions(Q):
        for q in ik.solve(p, None, 0.0, None):
            assert within_limits(arm, q)
            np.testing.assert_allclose(arm.fk(q)[:3, 3], p, rtol=0, atol=1e-9)


def test_stretched_pose(planar):
    """The boundary point (1.2, 0, 0) is reached only stretched out, q = 0."""
    sols = planar.ik(np.array([1.2, 0.0, 0.0]))
    np.testing.assert_allclose(sols[0], np.zeros(3), atol=1e-5)


def test_out_of_reach_raises(planar):
    """A target 1.5 m from the base (reach L1 + L2 + L3 = 1.2 m) raises with the point and distances."""
    with pytest.raises(UnreachableError) as info:
        planar.ik(np.array([1.5, 0.0, 0.0]))
    err = info.value
    np.testing.assert_array_equal(err.point, [1.5, 0.0, 0.0])
    assert err.distance == pytest.approx(1.5) and err.reach == pytest.approx(1.2)
    assert "1.5" in str(err) and "1.2" in str(err)


def test_off_plane_raises(planar):
    """The planar model's tool stays in z = 0: a target with z = 0.1 m raises, naming the plane."""
    with pytest.raises(UnreachableError, match="plane"):
        planar.ik(np.array([0.5, 0.5, 0.1]))


def test_blocked_by_joint_limits_raises(planar):
    """The base point is within reach but needs the elbow past its 150 deg limit: it raises."""
    with pytest.raises(UnreachableError, match="joint limits"):
        planar.ik(np.zeros(3))


def test_pitch_is_ignored(planar):
    """Position-only IK: choose_pitch is nan and a pitch argument does not change the solutions."""
    assert np.isnan(planar.choose_pitch(np.array([0.6, 0.3, 0.0])))
    a = planar.ik(np.array([0.6, 0.3, 0.0]))
    b = planar.ik(np.array([0.6, 0.3, 0.0]), pitch=1.0, roll=0.5)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
