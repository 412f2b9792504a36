"""Numeric IK: round trips pose -> q -> pose against a plain numpy DH product, for positions (3-D), tool
axes (5-D) and full poses (6-D) on a 6- and a 7-joint arm; continuity along lines; targets out of reach,
off the plane of a planar model or blocked by joint limits raise UnreachableError."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planner.errors import UnreachableError
from planner.robot import load_robot
from planner.robot.ik_numeric import TaskSpace
from planner.robot.so3 import rotation_angle, rpy_to_matrix

FIXTURES = Path(__file__).resolve().parent / "fixtures"
PANDA_HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def fk_numpy(robot, q) -> np.ndarray:
    """Tool frame by a plain product of Craig's modified-DH transforms (eq. 3.6) and the tool point."""
    T = np.eye(4)
    for (alpha, a, d, *off), qi in zip(robot.spec.dh, q):
        th = qi + (off[0] if off else 0.0)
        ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(th), np.sin(th)
        T = T @ np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d],
                          [0, 0, 0, 1.0]])
    tool = np.eye(4)
    tool[:3, 3] = robot.spec.tool
    return T @ tool


@pytest.fixture(scope="module")
def planar():
    return load_robot("planar3r")


@pytest.fixture(scope="module")
def panda():
    return load_robot(FIXTURES / "panda_mdh.yaml")


@pytest.fixture(scope="module")
def puma():
    return load_robot(FIXTURES / "puma560.yaml")


def within_limits(robot, q) -> bool:
    return bool(np.all(q >= robot.q_min - 1e-12) and np.all(q <= robot.q_max + 1e-12))


def test_round_trip_planar3r(planar):
    """On 100 seeded reachable targets (FK of random configurations) the solution is within the limits and
    reproduces the target to 1e-9 m."""
    rng = np.random.default_rng(20)
    Q = rng.uniform(planar.q_min, planar.q_max, size=(100, 3))
    targets = planar.tool_positions(Q)
    assert np.all(targets[:, 2] == 0.0)
    for q_true, p in zip(Q, targets):
        sols = planar.ik(p, seed=q_true)
        assert sols
        for q in sols:
            assert q.shape == (3,)
            assert within_limits(planar, q)
            np.testing.assert_allclose(fk_numpy(planar, q)[:3, 3], p, rtol=0, atol=1e-9)


@pytest.mark.parametrize("arm", ["panda", "puma"])
def test_full_pose_round_trip(arm, request):
    """6-D: on 25 seeded random reachable poses, from the model's home, the solution is within the limits
    and its numpy-DH pose matches to 1e-9 m and 1e-9 rad."""
    robot = request.getfixturevalue(arm)
    rng = np.random.default_rng(7)
    for q_true in rng.uniform(robot.q_min, robot.q_max, size=(25, robot.n_joints)):
        T = fk_numpy(robot, q_true)
        q = robot.ik(T[:3, 3], T[:3, :3])[0]
        assert within_limits(robot, q)
        T2 = fk_numpy(robot, q)
        assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 1e-9
        assert rotation_angle(T2[:3, :3], T[:3, :3]) < 1e-9


@pytest.mark.parametrize("arm", ["panda", "puma"])
def test_tool_axis_round_trip(arm, request):
    """5-D: the tool z-axis is put along the target axis (to 1e-9 rad, not reversed) and the point reached."""
    robot = request.getfixturevalue(arm)
    rng = np.random.default_rng(8)
    for q_true in rng.uniform(robot.q_min, robot.q_max, size=(20, robot.n_joints)):
        T = fk_numpy(robot, q_true)
        q = robot.ik(T[:3, 3], axis=T[:3, 2])[0]
        T2 = fk_numpy(robot, q)
        assert within_limits(robot, q)
        assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 1e-9
        z, a = T2[:3, 2], T[:3, 2]
        assert np.arctan2(np.linalg.norm(np.cross(z, a)), z @ a) < 1e-9


def test_orientation_as_rpy(panda):
    """An orientation given as [roll, pitch, yaw] is R = Rz(yaw) Ry(pitch) Rx(roll)."""
    rpy = [np.pi, 0.1, -0.4]
    p = fk_numpy(panda, PANDA_HOME)[:3, 3]
    q = panda.ik(p, rpy, seed=PANDA_HOME)[0]
    c = np.cos
    s = np.sin
    r, pi, y = rpy
    Rx = np.array([[1, 0, 0], [0, c(r), -s(r)], [0, s(r), c(r)]])
    Ry = np.array([[c(pi), 0, s(pi)], [0, 1, 0], [-s(pi), 0, c(pi)]])
    Rz = np.array([[c(y), -s(y), 0], [s(y), c(y), 0], [0, 0, 1]])
    assert rotation_angle(fk_numpy(panda, q)[:3, :3], Rz @ Ry @ Rx) < 1e-9
    np.testing.assert_allclose(rpy_to_matrix(rpy), Rz @ Ry @ Rx, atol=1e-15)


@pytest.mark.parametrize("mode", ["position", "axis", "pose"])
def test_task_jacobian_matches_finite_differences(panda, mode):
    """J_task, built from the geometric Jacobian, is the derivative of the task error (central differences)."""
    task = panda.ik_task(mode)
    rng = np.random.default_rng(3)
    q = rng.uniform(panda.q_min, panda.q_max)
    target = TaskSpace.target(mode, [0.3, 0.1, 0.5], rpy_to_matrix([0.3, 0.2, 1.0]), [0.1, 0.2, -1.0])
    J = np.asarray(task.jacobian(q, target))
    h = 1e-6
    fd = np.column_stack([(np.asarray(task.error(q + h * e, target)) - np.asarray(task.error(q - h * e, target)))
                          .ravel() / (2 * h) for e in np.eye(7)])
    np.testing.assert_allclose(J, fd, rtol=0, atol=1e-8)


def _line(p0, p1, ds=1e-3):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    L = float(np.linalg.norm(p1 - p0))
    s = np.linspace(0.0, L, int(round(L / ds)) + 1)
    return p0 + np.outer(s / L, p1 - p0), s


@pytest.mark.parametrize("arm, q0, move", [
    ("panda", PANDA_HOME, [0.0, 0.5, 0.0]),
    ("panda", PANDA_HOME, [0.25, -0.2, -0.25]),
    ("puma", np.array([0.3, -0.6, 0.9, 0.2, 0.8, 0.1]), [0.0, 0.3, -0.1]),
])
@pytest.mark.parametrize("held", ["pose", "axis"])
def test_line_continuity(arm, q0, move, held, request):
    """Along a line at 1 mm spacing the pose (or axis) holds at every sample to 1e-9 (numpy DH) and no
    joint moves more than 0.02 rad per mm (no branch flip, no jump); the joints stay within the limits."""
    robot = request.getfixturevalue(arm)
    T0 = fk_numpy(robot, q0)
    P, s = _line(T0[:3, 3], T0[:3, 3] + np.array(move))
    if held == "pose":
        Q = robot.ik_path(P, s, q0, T0[:3, :3])
    else:
        Q = robot.ik_path(P, s, q0, axis=T0[:3, 2])
    assert np.abs(np.diff(Q, axis=0)).max() < 0.02
    assert all(within_limits(robot, q) for q in Q)
    for q, p in zip(Q, P):
        T = fk_numpy(robot, q)
        assert np.linalg.norm(T[:3, 3] - p) < 1e-9
        if held == "pose":
            assert rotation_angle(T[:3, :3], T0[:3, :3]) < 1e-9
        else:
            assert np.linalg.norm(np.cross(T[:3, 2], T0[:3, 2])) < 1e-9 and T[:3, 2] @ T0[:3, 2] > 0


def test_redundancy_does_not_depend_on_sampling(panda):
    """The null-space motion is per metre of path: a Panda line sampled at 1 mm and at 0.5 mm gives the same
    joint path to 1e-3 rad at the common points (and stays near the start posture)."""
    T0 = fk_numpy(panda, PANDA_HOME)
    end = T0[:3, 3] + np.array([0.0, 0.3, -0.4])
    P1, s1 = _line(T0[:3, 3], end, 1e-3)
    P2, s2 = _line(T0[:3, 3], end, 0.5e-3)
    Q1 = panda.ik_path(P1, s1, PANDA_HOME, T0[:3, :3])
    Q2 = panda.ik_path(P2, s2, PANDA_HOME, T0[:3, :3])
    assert np.abs(Q1 - Q2[::2]).max() < 1e-3


def test_line_out_of_the_workspace(puma):
    """A line running out of reach is unreachable, naming the sample, its point and the workspace."""
    q0 = np.array([0.3, -0.6, 0.9, 0.2, 0.8, 0.1])
    T0 = fk_numpy(puma, q0)
    P, s = _line(T0[:3, 3], T0[:3, 3] + np.array([1.5, 0.0, 0.0]))
    with pytest.raises(UnreachableError, match=r"sample \d+ at s = .* m, point \(.*\): the path") as info:
        puma.ik_path(P, s, q0, T0[:3, :3])
    assert info.value.index is not None and info.value.point is not None


def test_line_into_a_joint_limit(puma):
    """A line that drives joint 3 into its limit is unreachable and says which joint."""
    q0 = np.array([0.3, -0.6, 0.9, 0.2, 0.8, 0.1])
    T0 = fk_numpy(puma, q0)
    P, s = _line(T0[:3, 3], T0[:3, 3] + np.array([0.0, 1.5, 0.0]))
    with pytest.raises(UnreachableError, match="hits a joint limit \\(joint 3"):
        puma.ik_path(P, s, q0, T0[:3, :3])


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
    ik = arm.numeric_ik
    rng = np.random.default_rng(21)
    Q = rng.uniform(arm.q_min, arm.q_max, size=(30, 5))
    for p in arm.tool_positions(Q):
        for q in ik.solve(p):
            assert within_limits(arm, q)
            np.testing.assert_allclose(fk_numpy(arm, q)[:3, 3], p, rtol=0, atol=1e-9)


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
    assert "shoulder" not in str(err) and "L1" not in str(err)


def test_off_plane_raises(planar):
    """The planar model's tool stays in z = 0: a target with z = 0.1 m raises, naming the plane."""
    with pytest.raises(UnreachableError, match="plane"):
        planar.ik(np.array([0.5, 0.5, 0.1]))


def test_blocked_by_joint_limits_raises(planar):
    """The base point is within reach but needs the elbow past its 150 deg limit: it raises."""
    with pytest.raises(UnreachableError, match="joint limits"):
        planar.ik(np.zeros(3))


def test_pitch_is_refused(planar):
    """Numeric IK takes an orientation, not the Lynxmotion's pitch and roll: a pitch raises ValueError."""
    assert np.isnan(planar.choose_pitch(np.array([0.6, 0.3, 0.0])))
    with pytest.raises(ValueError, match="orientation"):
        planar.ik(np.array([0.6, 0.3, 0.0]), pitch=1.0)


def test_bench_ik_rows():
    """The bench's Panda-line IK rows: 501 poses solved to 1e-9 (FK of the result), the time's ratio is to the
    50 ms target, and the per-point peer's ratio is to the path IK."""
    from planner.bench.micro import IK_TARGET_MS, ik_path_rows

    rows = {(r.method, r.metric): r for r in ik_path_rows(1)}
    assert rows[("ik_path", "max_error")].value < 1e-9
    fast, slow = rows[("ik_path", "ik_ms")], rows[("per_point", "ik_ms")]
    assert fast.ratio == pytest.approx(fast.value / IK_TARGET_MS) and fast.ratio_to == "target 50 ms"
    assert slow.ratio == pytest.approx(slow.value / fast.value)
