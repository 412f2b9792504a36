"""Exact-derivative Cartesian paths: q', q'' against central differences of independent IK solutions, FK on
the Cartesian curve to 1e-9 m, the quintic through the samples against the exact path, and toppra on it
verified at 1 kHz."""

from __future__ import annotations

import numpy as np
import pytest

import planner
from planner.limits import Limits
from planner.paths.blend import blend_polyline
from planner.paths.cartesian import Curve, Line3, joint_path
from planner.paths.exact import ExactPath, HermitePath, exact_path
from planner.paths.tool import ToolTask

M = np.array([(0, 0.3, 0.45), (0, 0.8, 0.45), (0, 0.55, 0.6)], float)
DELTA = 1e-4  # [m] central-difference step along the curve


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


@pytest.fixture(scope="module")
def ur5e():
    return planner.load_robot("ur5e")


def _lynx_path(arm, curve) -> ExactPath:
    q0 = arm.ik(curve.derivatives(np.zeros(1))[0, 0], pitch=0.0)[0]
    spline = joint_path(arm, curve, 0.0, 0.0, q0, segment=1)
    path = exact_path(arm, curve, spline, 0.0, 0.0)
    assert path is not None
    return path


def _nearest(sols, q):
    return min(sols, key=lambda c: float(np.sum((c - q) ** 2)))


def _fd(ik_at, path, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of the IK solutions at curve points s - DELTA, s, s + DELTA: q' and q''."""
    d1, d2 = [], []
    for sk, q in zip(s, path.eval(s)):
        qm, q0, qp = (ik_at(sk + k * DELTA, q) for k in (-1, 0, 1))
        d1.append((qp - qm) / (2 * DELTA))
        d2.append((qp - 2 * q0 + qm) / DELTA**2)
    return np.array(d1), np.array(d2)


def test_lynxmotion_line_derivatives_match_analytic_ik_differences(arm):
    """On a Lynxmotion line at pitch 0, q' and q'' match central differences of the analytic IK (1e-6 relative)."""
    curve = Curve((Line3(M[0], M[1]),))
    path = _lynx_path(arm, curve)
    s = np.linspace(0.05, 0.45, 9)

    def ik_at(sk, near):
        return _nearest(arm.ik(curve.derivatives(np.array([sk]))[0, 0], pitch=0.0, seed=near), near)

    d1, d2 = _fd(ik_at, path, s)
    assert np.max(np.abs(path.eval(s, 1) - d1)) < 1e-6 * np.max(np.abs(d1))
    assert np.max(np.abs(path.eval(s, 2) - d2)) < 1e-5 * np.max(np.abs(d2))


def test_lynxmotion_blend_derivatives_match_analytic_ik_differences(arm):
    """Inside a 1 cm G2 corner blend, q' and q'' match central differences of the analytic IK (1e-5, 1e-4 relative)."""
    curve, _ = blend_polyline(M, 0.01)
    path = _lynx_path(arm, curve)
    blend = curve.primitives[1]
    start = curve.primitives[0].length
    s = start + blend.length * np.array([0.1, 0.2, 0.45, 0.5, 0.55, 0.8, 0.9])  # off the curvature kinks

    def ik_at(sk, near):
        return _nearest(arm.ik(curve.derivatives(np.array([sk]))[0, 0], pitch=0.0, seed=near), near)

    step = DELTA * 0.1  # the blend's curvature radius is millimetres
    d1, d2 = [], []
    for sk, q in zip(s, path.eval(s)):
        qm, q0, qp = (ik_at(sk + k * step, q) for k in (-1, 0, 1))
        d1.append((qp - qm) / (2 * step))
        d2.append((qp - 2 * q0 + qm) / step**2)
    d1, d2 = np.array(d1), np.array(d2)
    assert np.max(np.abs(path.eval(s, 1) - d1)) < 1e-5 * np.max(np.abs(d1))
    assert np.max(np.abs(path.eval(s, 2) - d2)) < 1e-4 * np.max(np.abs(d2))


def test_ur5e_held_pose_derivatives_match_numeric_ik_differences(ur5e):
    """A UR5e line with the start's orientation held (6 task rows, 6 joints): q', q'' match central
    differences of the numeric IK solutions (1e-5 relative), and FK stays on the line and orientation."""
    q_start = ur5e.home
    R = ur5e.fk(q_start)[:3, :3]
    p0 = ur5e.fk(q_start)[:3, 3]
    P = np.array([p0, p0 + np.array([0.0, 0.15, -0.05])])
    tool = ToolTask(P, np.repeat(R[None], 2, axis=0))
    curve = Curve((Line3(P[0], P[1]),))
    spline = joint_path(ur5e, curve, None, None, q_start, segment=1, tool=tool)
    path = exact_path(ur5e, curve, spline, tool=tool)
    assert path is not None and path.Z is None
    s = np.linspace(0.02, curve.length - 0.02, 6)

    def ik_at(sk, near):
        return _nearest(ur5e.ik(curve.derivatives(np.array([sk]))[0, 0], R, seed=near), near)

    d1, d2 = _fd(ik_at, path, s)
    assert np.max(np.abs(path.eval(s, 1) - d1)) < 1e-5 * np.max(np.abs(d1))
    assert np.max(np.abs(path.eval(s, 2) - d2)) < 1e-4 * np.max(np.abs(d2))
    ss = np.linspace(0.0, curve.length, 501)
    T = np.array([ur5e.fk(q) for q in path.eval(ss)])
    assert np.max(np.abs(T[:, :3, 3] - curve.derivatives(ss)[0])) < 1e-9
    assert np.max(np.abs(T[:, :3, :3] - R)) < 1e-9


@pytest.mark.parametrize("blended", [False, True])
def test_fk_on_the_curve_and_quintic_matches(arm, blended):
    """FK of the exact path and of its quintic lies on the Cartesian curve within 1e-9 m; the quintic's q'
    and q'' match the exact ones within 1e-6 and 1e-4 of their peaks between the samples."""
    curve = blend_polyline(M, 0.01)[0] if blended else Curve((Line3(M[0], M[1]),))
    path = _lynx_path(arm, curve)
    quintic = path.hermite()
    s = np.linspace(0.0, curve.length, 4001)
    p = curve.derivatives(s)[0]
    for geo in (path, quintic):
        assert np.max(np.linalg.norm(arm.tool_positions(geo.eval(s)) - p, axis=1)) < 1e-9
    for k, tol in ((1, 1e-6), (2, 1e-4)):
        exact = path.eval(s, k)
        assert np.max(np.abs(quintic.eval(s, k) - exact)) < tol * np.max(np.abs(exact))


def test_redundant_panda_path_holds_pose_and_differentiates(tmp_path):
    """On the Panda's held-pose line (7 joints, 6 task rows and one redundancy row), FK stays on the line and
    the orientation within 1e-9, and q', q'' match central differences of the path's own q(s) (1e-6)."""
    from planner.problem import load_problem
    from planner.solve import build_motion

    problem = load_problem("problems/panda_line.yaml")
    robot = problem.robot_model()
    motion = build_motion(problem, robot)
    seg = motion.segments[0]
    assert isinstance(seg.exact, HermitePath)
    s = np.linspace(0.01, seg.length - 0.01, 7)
    T = np.array([robot.fk(q) for q in seg.exact.eval(np.linspace(0.0, seg.length, 301))])
    assert np.max(np.abs(T[:, :3, :3] - motion.tool_rotation)) < 1e-9
    line = motion.cart_waypoints[:2]
    d = (line[1] - line[0]) / np.linalg.norm(line[1] - line[0])
    off = T[:, :3, 3] - line[0]
    assert np.max(np.linalg.norm(off - (off @ d)[:, None] * d, axis=1)) < 1e-9
    h = 1e-5
    q = seg.exact
    fd1 = (q.eval(s + h) - q.eval(s - h)) / (2 * h)
    fd2 = (q.eval(s + h, 1) - q.eval(s - h, 1)) / (2 * h)
    assert np.max(np.abs(q.eval(s, 1) - fd1)) < 1e-6 * np.max(np.abs(fd1))
    assert np.max(np.abs(q.eval(s, 2) - fd2)) < 1e-6 * np.max(np.abs(fd2))


def test_toppra_on_the_blended_m_is_feasible(arm):
    """toppra follows the exact path of the blended M (a HermitePath) and the verifier passes it at 1 kHz."""
    from planner.paths.motion import line_motion
    from planner.timing import PlanContext, get_planner
    from planner.verify import verify

    P = np.array([(0, 0.3, 0.45), (0, 0.8, 0.45), (0, 0.55, 0.6), (0, 0.8, 0.7), (0, 0.3, 0.7)], float)
    motion = line_motion(arm, P, 0.0, stop_at_waypoints=False, blend_tolerance=0.01)
    assert isinstance(motion.segments[0].exact, HermitePath)
    lim = Limits.from_robot(arm)
    res = get_planner("toppra").plan(PlanContext(arm, motion, lim, 0.9, 2.0, {}))
    assert res.trajectory.segments[0].path is motion.segments[0].exact
    assert verify(res.trajectory, arm, lim, 0.9, motion).feasible
