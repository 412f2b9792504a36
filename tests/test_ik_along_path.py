"""The Lynxmotion's IK along a path, evaluated on all points at once, against the closed form point by point."""

import numpy as np
import pytest

import planner
from planner.paths import cartesian
from planner.robot.ik_lynxmotion import BRANCHES, LynxmotionIK


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


def _line(p0, p1, ds=0.002):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    n = max(2, int(np.ceil(np.linalg.norm(p1 - p0) / ds)) + 1)
    s = np.linspace(0.0, np.linalg.norm(p1 - p0), n)
    return p0 + (p1 - p0) * (s / s[-1])[:, None], s


LINES = [  # (start, end, pitch at the start, at the end, roll)
    ([0.0, 0.3, 0.45], [0.0, 0.8, 0.45], 0.0, 0.0, 0.0),  # the M's legs
    ([0.0, 0.8, 0.45], [0.0, 0.55, 0.6], 0.0, 0.0, 0.0),
    ([0.0, 0.55, 0.6], [0.0, 0.8, 0.7], 0.0, 0.0, 0.0),
    ([0.3, 0.2, 0.3], [0.5, -0.3, 0.6], -0.4, 0.5, 0.3),  # a pitch ramp and a roll
    ([-0.5, 0.3, 0.4], [-0.5, -0.3, 0.4], 0.2, 0.2, 0.0),  # q1 across +-pi
]


@pytest.mark.parametrize("line", LINES)
def test_path_at_once_equals_the_point_by_point_closed_form(arm, line):
    """Every sample's configuration equals the branch the scalar IK picks nearest the previous one, to 1e-12,
    reaches its point by FK to 1e-9 m, and joint angles stay continuous (q1 unwrapped across +-pi)."""
    p0, p1, pitch0, pitch1, roll = line
    pts, s = _line(p0, p1)
    q_start = arm.ik(pts[0], pitch=pitch0, roll=roll)[0]
    pitches = pitch0 + (pitch1 - pitch0) * s / s[-1]
    Q = cartesian._analytic_path_at_once(arm.ik_solver, pts, pitches, roll, q_start)
    assert Q is not None
    ref = cartesian._analytic_path_by_point(arm, pts, s, pitch0, pitch1, q_start, 1, float(s[-1]), 0.002, roll)
    np.testing.assert_allclose(Q, ref, rtol=0, atol=1e-12)
    assert np.max(np.abs(np.diff(Q, axis=0))) < 0.05
    tool = np.array([arm.fk(q)[:3, 3] for q in Q[::25]])
    np.testing.assert_allclose(tool, pts[::25], atol=1e-9)
    np.testing.assert_allclose(Q[:, 1] + Q[:, 2] + Q[:, 3], pitches, atol=1e-9)


def test_branches_along_match_the_scalar_branches(arm):
    """At random reachable points and pitches, the branches and their masks equal the scalar closed form's."""
    rng = np.random.default_rng(7)
    Qr = rng.uniform(arm.q_min, arm.q_max, size=(200, 5))
    pts = np.array([arm.fk(q)[:3, 3] for q in Qr])
    psi = Qr[:, 1] + Qr[:, 2] + Qr[:, 3]
    ik: LynxmotionIK = arm.ik_solver
    sols, ok, regular = ik.branches_along(pts, psi, 0.25)
    assert regular.all()
    for k, p in enumerate(pts):
        ref = ik._branches(p, float(psi[k]), 0.25, ik._q1(p, None))
        np.testing.assert_allclose(sols[k], ref, rtol=0, atol=1e-12)
        assert [b for b in range(4) if ok[k, b]] == [BRANCHES.index(n) for n in ik.branch_names(p, psi[k], 0.25)]


def test_a_point_out_of_reach_or_on_the_base_axis_is_left_to_the_point_by_point_loop(arm):
    """Irregular points are flagged, so that the path falls back to the loop that reports them."""
    _, _, regular = arm.ik_solver.branches_along(np.array([[0.0, 0.0, 0.8], [0.0, 1.5, 0.2], [0.0, 0.5, 0.4]]),
                                                 np.zeros(3))
    assert regular.tolist() == [False, False, True]


def test_singularity_measure_matches_the_svd_of_each_jacobian(arm):
    """The mapped measure equals the smallest singular value of each configuration's reduced Jacobian (numpy SVD)."""
    rng = np.random.default_rng(3)
    Q = rng.uniform(arm.q_min, arm.q_max, size=(300, 5))
    Q[0, 2] = 0.0  # elbow stretched: singular
    ref = []
    for q in Q:
        J = arm.jacobian(q)[:3]
        ref.append(np.linalg.svd(np.column_stack([J[:, 0], J[:, 1] - J[:, 3], J[:, 2] - J[:, 3]]),
                                 compute_uv=False)[-1])
    np.testing.assert_allclose(arm.ik_solver.singularity_measure(Q), ref, rtol=1e-12, atol=1e-14)
    assert ref[0] < 1e-12
