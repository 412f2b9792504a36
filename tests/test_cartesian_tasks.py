"""Cartesian tasks on arms without the Lynxmotion's analytic IK: the planar3r and PUMA-like lines solve (the
``'NumericIK' object has no attribute 'd1'`` crash cannot come back), the shipped Panda and UR5e lines are
feasible at 1 kHz with the orientation (or axis) held and the path followed, toppra is at the converged
optimum of its joint path, waypoint rows of six numbers set the tool orientation, and ``ruckig`` stays on
the joint lines of a 7-joint free motion under per-joint limits."""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest

from planner.bench.optimum import converged_duration
from planner.problem import limits_for, load_problem
from planner.robot.so3 import rpy_to_matrix
from planner.solve import solve

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures"


def _angle(Ra, Rb) -> np.ndarray:
    """Geodesic angle between rotations (..., 3, 3), written out here from M = Ra^T Rb: the angle whose sine
    is |vee(M - M^T)| / 2 and cosine (tr M - 1) / 2 (acos alone loses half the digits near 0)."""
    M = np.einsum("...ji,...jk->...ik", Ra, Rb)
    w = np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]], axis=-1)
    return np.arctan2(np.linalg.norm(w, axis=-1) / 2, (np.trace(M, axis1=-2, axis2=-1) - 1) / 2)


def _write(tmp_path, text: str) -> Path:
    path = tmp_path / "p.yaml"
    path.write_text(text)
    return path


def test_planar3r_line_solves(tmp_path):
    """Regression: a Cartesian line task on planar3r (numeric, position-only IK) solves instead of raising
    AttributeError from a Lynxmotion-only attribute; toppra is feasible and follows the lines."""
    path = _write(tmp_path, "robot: planar3r\ntask:\n  kind: line\n  waypoints:\n    - [0.9, 0.2, 0.0]\n"
                            "    - [0.5, 0.6, 0.0]\n    - [0.3, 0.3, 0.0]\nplanners: [toppra]\n")
    res = solve(load_problem(path))
    assert res.status == "feasible", res.message
    rep = res.outcomes["toppra"].report
    assert rep.feasible and rep.path_error_m < 1e-6


def test_planar3r_cartesian_free_solves(tmp_path):
    """A free task with Cartesian waypoints on planar3r reaches each waypoint (joint lines between them)."""
    path = _write(tmp_path, "robot: planar3r\ntask:\n  kind: free\n  waypoints:\n    - [0.9, 0.2, 0.0]\n"
                            "    - [0.5, 0.6, 0.0]\nplanners: [toppra, ruckig]\n")
    res = solve(load_problem(path))
    assert res.status == "feasible", res.message
    assert all(o.feasible for o in res.outcomes.values())


def test_planar3r_line_out_of_reach(tmp_path):
    """A waypoint beyond planar3r's 1.2 m reach is unreachable in generic words (no shoulder, no L1 + L2 + L3).
    (Expected so: without it the file is invalid, as validate reports.)"""
    path = _write(tmp_path, "robot: planar3r\ntask:\n  kind: line\n  waypoints:\n    - [0.9, 0.2, 0.0]\n"
                            "    - [1.5, 0.2, 0.0]\nplanners: [toppra]\nexpected: {status: unreachable}\n")
    res = solve(load_problem(path))
    assert res.status == "unreachable"
    assert "point 2 (1.5, 0.2, 0)" in res.message and "from the first joint" in res.message
    assert "shoulder" not in res.message and "L1" not in res.message


def test_puma_line_holds_the_start_orientation(tmp_path):
    """A PUMA-560-like line task with a blended corner solves; without an orientation field a 6-joint arm
    holds FK(start_configuration)'s orientation, to 1e-3 rad along toppra's trajectory (FK sampled here)."""
    q0 = [0.3, -0.6, 0.9, 0.2, 0.8, 0.1]
    path = _write(tmp_path, f"robot: {FIXTURES / 'puma560.yaml'}\ntask:\n  kind: line\n"
                            f"  start_configuration: {q0}\n  waypoints:\n    - [0.1, 0.2, -0.22]\n"
                            "    - [0.1, 0.45, -0.22]\n    - [0.3, 0.45, -0.12]\n  stop_at_waypoints: false\n"
                            "  blend_tolerance: 0.02\nplanners: [toppra]\n")
    problem = load_problem(path)
    res = solve(problem)
    assert res.status == "feasible", res.message
    robot = problem.robot_model()
    R0 = robot.fk(np.array(q0))[:3, :3]
    _, q, *_ = res.outcomes["toppra"].trajectory.sample(1e-3)
    assert max(_angle(robot.fk(qk)[:3, :3], R0) for qk in q[::10]) < 1e-3


@pytest.fixture(scope="module", params=["panda_line", "ur5e_line"])
def shipped(request):
    problem = load_problem(ROOT / "problems" / f"{request.param}.yaml")
    return problem, solve(problem, ["toppra", "topp_jerk"])


@pytest.mark.parametrize("planner", ["toppra", "topp_jerk"])
def test_shipped_lines_feasible_with_the_orientation_held(shipped, planner):
    """panda_line and ur5e_line: feasible at 1 kHz; the hand's orientation (Panda) or tool axis (UR5e) held to
    1e-3 rad and the tool within 0.5 mm of the straight lines, from FK of the samples (computed here)."""
    problem, res = shipped
    o = res.outcomes[planner]
    assert o.feasible, o.report.messages
    assert o.report.dt == 1e-3 and o.report.orientation_judged
    robot = problem.robot_model()
    t, q, *_ = o.trajectory.sample(1e-3)
    T = np.array([robot.fk(qk) for qk in q])
    if problem.task.tool_orientation is not None:
        err = _angle(T[:, :3, :3], rpy_to_matrix(problem.task.tool_orientation))
    else:
        a = np.asarray(problem.task.tool_axis, float)
        err = np.arccos(np.clip(T[:, :3, 2] @ (a / np.linalg.norm(a)), -1.0, 1.0))
    assert err.max() < 1e-3
    P = np.array(problem.task.waypoints)
    d = np.full(len(T), np.inf)
    for a, b in zip(P[:-1], P[1:]):
        u = np.clip((T[:, :3, 3] - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        d = np.minimum(d, np.linalg.norm(a + u[:, None] * (b - a) - T[:, :3, 3], axis=1))
    assert d.max() < 0.5e-3


def test_toppra_at_the_converged_optimum(shipped):
    """toppra's duration is within 0.3 % of the converged optimum on its own joint path (grid refined until
    the duration settles, planner/bench/optimum.py)."""
    problem, res = shipped
    robot = problem.robot_model()
    case = types.SimpleNamespace(motion=res.motion, limits=limits_for(problem, robot), robot=robot,
                                 payload=robot.payload if problem.payload is None else problem.payload)
    opt = converged_duration(case, n_max=6400)
    assert opt is not None
    assert abs(res.outcomes["toppra"].duration_s / opt.duration_s - 1) < 3e-3


def test_ur5e_torque_bound_binds(shipped):
    """ur5e_line's torque bound is active: toppra's peak torque ratio is 1 (to 1e-3)."""
    problem, res = shipped
    if problem.name != "ur5e_line":
        pytest.skip("ur5e_line only")
    assert res.outcomes["toppra"].report.max_torque_ratio > 0.999


def test_six_number_rows_set_the_orientation():
    """panda_free: at each waypoint (where the arm rests) the hand has the row's [roll, pitch, yaw]."""
    problem = load_problem(ROOT / "problems" / "panda_free.yaml")
    res = solve(problem, ["toppra"])
    assert res.status == "feasible", res.message
    robot = problem.robot_model()
    traj = res.outcomes["toppra"].trajectory
    qb = traj.evaluate(traj.boundaries())[0]
    for row, q in zip(problem.task.waypoints, qb):
        T = robot.fk(q)
        assert np.linalg.norm(T[:3, 3] - row[:3]) < 1e-6
        assert _angle(T[:3, :3], rpy_to_matrix(row[3:])) < 1e-6


def test_ruckig_stays_on_the_joint_lines(tmp_path):
    """A 7-joint free motion under Franka's per-joint limits: ``ruckig`` stays on each joint line (to 1e-9 rad,
    sampled at 1 kHz, measured here), says where it could not phase-synchronise, and the verifier passes it."""
    Q = [[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785], [1.2, -0.2, 0.6, -1.4, 0.8, 2.4, -0.5],
         [-0.8, 0.3, -0.5, -2.0, -1.0, 1.2, 2.0]]
    path = _write(tmp_path, "robot: panda\ntask:\n  kind: free\n  joint_waypoints:\n"
                  + "".join(f"    - {q}\n" for q in Q) + "planners: [ruckig]\n")
    res = solve(load_problem(path))
    o = res.outcomes["ruckig"]
    assert o.feasible, o.report.messages
    assert "cannot phase-synchronise" in o.message
    traj = o.trajectory
    tb = traj.boundaries()
    t, q, *_ = traj.sample(1e-3)
    Q = np.array(Q)
    for i in range(len(Q) - 1):
        inside = (t >= tb[i] - 1e-12) & (t <= tb[i + 1] + 1e-12)
        d = Q[i + 1] - Q[i]
        d /= np.linalg.norm(d)
        rel = q[inside] - Q[i]
        assert np.linalg.norm(rel - np.outer(rel @ d, d), axis=1).max() < 1e-9


def test_six_number_rows_slerp_along_lines_and_across_a_blend():
    """Orientations given per waypoint: on the straight part of a line they are scipy's Slerp at the fraction
    of the waypoint segment reached; across a blended corner they turn continuously (no step above what
    the turn rate explains), and the path's ends carry the first and last rows' orientations."""
    from scipy.spatial.transform import Rotation, Slerp

    from planner.paths.blend import blend_polyline
    from planner.paths.tool import ToolTask

    P = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.3, 0.3, 0.0]])
    rpy = [[np.pi, 0.0, 0.0], [np.pi, 0.0, 0.6], [np.pi, 0.3, 1.2]]
    R = Rotation.from_euler("xyz", rpy).as_matrix()  # extrinsic x, y, z: Rz(yaw) Ry(pitch) Rx(roll)
    curve, devs = blend_polyline(P, 0.02)
    pts, s = curve.sample(1e-3)
    Rs = ToolTask(P, R).along(curve, s)
    first = curve.primitives[0]
    on_line = s <= first.length
    u = pts[on_line, 0] / 0.3
    ref = Slerp([0.0, 1.0], Rotation.from_matrix(R[:2]))(u).as_matrix()
    assert _angle(Rs[on_line], ref).max() < 1e-9
    steps = _angle(Rs[1:], Rs[:-1])
    assert steps.max() < 0.004  # rad per mm sample
    assert _angle(Rs[0], R[0]) < 1e-9 and _angle(Rs[-1], R[-1]) < 1e-9


def test_line_into_a_joint_limit_is_unreachable(tmp_path):
    """A PUMA-like line whose ends are within reach but whose middle drives joint 3 into its limit: the task is
    unreachable and the message names the segment, the sample, its point and the joint."""
    q0 = [0.3, -0.6, 0.9, 0.2, 0.8, 0.1]
    path = _write(tmp_path, f"robot: {FIXTURES / 'puma560.yaml'}\ntask:\n  kind: line\n"
                            f"  start_configuration: {q0}\n  waypoints:\n    - [0.10469389, 0.20436865, -0.22048292]\n"
                            "    - [0.10469389, 0.85, -0.22048292]\nplanners: [toppra]\n")
    res = solve(load_problem(path))
    assert res.status == "unreachable"
    assert "segment 1: sample" in res.message and "point (" in res.message
    assert "hits a joint limit (joint 3" in res.message


def test_analytic_line_past_the_base_joints_limit_is_unreachable(tmp_path):
    """A Lynxmotion line behind the base (x = -0.4 m) from y = -0.2 to 0.2 m turns the base, q1 = atan2(y, x),
    through +-pi, the limits of joint 1: continuing the branch, the path hits that limit where it crosses
    y = 0, 0.2 m along (each IK sample alone lies within the limits, a full turn apart): unreachable,
    naming joint 1 and the point, not a position violation of every planner."""
    path = _write(tmp_path, "robot: lynxmotion\ntask:\n  kind: line\n  waypoints:\n    - [-0.4, -0.2, 0.4]\n"
                            "    - [-0.4, 0.2, 0.4]\nplanners: [toppra, lspb]\n")
    res = solve(load_problem(path))
    assert res.status == "unreachable"
    assert "segment 1: the path hits a joint limit at point (-0.4, 0.002, 0.4) (s = 0.2020 m): joint 1" in res.message
    assert "outside [-3.1416, 3.1416]" in res.message
