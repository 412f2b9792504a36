"""Analytic IK of the Lynxmotion arm against forward kinematics and the seed's numbers."""

import numpy as np
import pytest

import planner
from planner.errors import UnreachableError


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


def _targets(arm, n, seed):
    """Reachable (position, pitch) targets made by FK of random configurations within the limits."""
    rng = np.random.default_rng(seed)
    Q = rng.uniform(arm.q_min, arm.q_max, size=(n, 5))
    return [(arm.fk(q)[:3, 3], float(q[1] + q[2] + q[3]), float(q[4])) for q in Q]


def test_ik_round_trip_every_branch(arm):
    """1000 random reachable targets: every returned branch reproduces the target by FK to 1e-9 m,
    keeps the pitch and the roll (q5), and lies within the joint limits; the configuration the target was
    made from is one of the branches (completeness)."""
    worst = 0.0
    rng = np.random.default_rng(0)
    Q = rng.uniform(arm.q_min, arm.q_max, size=(1000, 5))  # as _targets(arm, 1000, 0) draws them
    for (p, psi, roll), q_true in zip(_targets(arm, 1000, 0), Q):
        sols = arm.ik(p, pitch=psi, roll=roll)
        assert sols, p
        gap = min(float(np.max(np.abs((q - q_true + np.pi) % (2 * np.pi) - np.pi))) for q in sols)
        assert gap < 1e-6, (q_true, sols)
        for q in sols:
            assert q[4] == pytest.approx(roll, abs=1e-12)
            T = arm.fk(q)
            worst = max(worst, float(np.linalg.norm(T[:3, 3] - p)))
            assert np.all(q >= arm.q_min - 1e-12) and np.all(q <= arm.q_max + 1e-12)
            assert np.isclose(np.cos(q[1] + q[2] + q[3]), np.cos(psi)) and np.isclose(
                np.sin(q[1] + q[2] + q[3]), np.sin(psi))
    assert worst < 1e-9


def test_branch_order_is_stable_and_labelled(arm):
    """The branches come in the documented order, and 'elbow up' puts the elbow above the shoulder-wrist line."""
    p = np.array([0.3, 0.2, 0.6])
    names = arm.ik_solver.branch_names(p, 0.0)
    sols = arm.ik(p, pitch=0.0)
    order = ["front/elbow-up", "front/elbow-down", "back/elbow-up", "back/elbow-down"]
    assert names == [n for n in order if n in names]
    for name, q in zip(names, sols):
        pts = arm.chain_points(q[None])[0]
        shoulder, elbow, wrist = pts[2], pts[3], pts[4]
        # height of the elbow over the shoulder-wrist chord at the elbow's horizontal position
        r = lambda x: np.hypot(x[0], x[1]) * np.sign(np.dot(x[:2], p[:2]) + 1e-15)  # noqa: E731
        frac = (r(elbow) - r(shoulder)) / (r(wrist) - r(shoulder))
        chord_z = shoulder[2] + frac * (wrist[2] - shoulder[2])
        assert (elbow[2] > chord_z) == name.endswith("elbow-up"), name


def test_seed_point_4_is_out_of_reach(arm):
    """The seed's M point 4, (0, 1, 1.0), is 1.2806 m from the shoulder against a 1.20 m reach."""
    with pytest.raises(UnreachableError) as e:
        arm.ik([0.0, 1.0, 1.0], pitch=0.0)
    assert e.value.distance == pytest.approx(np.sqrt(1 + 0.8**2), abs=1e-12)
    assert e.value.reach == pytest.approx(1.2)
    assert "1.2806 m from the shoulder" in str(e.value) and "1.20 m" in str(e.value)


def test_joint_limit_blocks_are_named(arm):
    """A target reachable only by bending past 150 degrees names the blocking joint."""
    with pytest.raises(UnreachableError) as e:
        arm.ik([0.0, 0.0, 0.5], pitch=0.0)
    assert e.value.joint is not None and f"q{e.value.joint}" in str(e.value)


def test_nearest_branch_and_base_axis(arm):
    """ik_nearest returns the branch closest to a reference; on the base axis theta1 comes from it."""
    p, psi, _ = _targets(arm, 1, 3)[0]
    sols = arm.ik(p, pitch=psi)
    for q in sols:
        assert np.allclose(arm.ik_nearest(p, q + 1e-3, psi), q)
    q_axis = arm.ik([0.0, 0.0, 1.1], pitch=0.3, seed=np.array([0.7, 0, 0, 0, 0]))
    assert all(np.isclose(q[0], 0.7) or np.isclose(abs(q[0] - 0.7), np.pi) for q in q_axis)
    for q in q_axis:
        assert np.linalg.norm(arm.fk(q)[:3, 3] - [0, 0, 1.1]) < 1e-9


def test_omitted_pitch_is_one_pitch_for_the_whole_line_task(arm):
    """The M by straight lines without a tool pitch: one pitch serves every line, so psi = q2 + q3 + q4 is the
    same at every point of the joint path and at every waypoint (no wrist swing), and the notes say which."""
    from planner.paths.motion import line_motion

    M = np.array([(0, 0.3, 0.45), (0, 0.8, 0.45), (0, 0.55, 0.6), (0, 0.8, 0.7), (0, 0.3, 0.7)], float)
    motion = line_motion(arm, M, None)
    psi = np.concatenate([seg.eval(np.linspace(0, seg.length, 200))[:, 1:4].sum(axis=1) for seg in motion.segments])
    psi_w = motion.joint_waypoints[:, 1:4].sum(axis=1)
    assert np.ptp(np.cos(psi)) < 1e-9 and np.ptp(np.sin(psi)) < 1e-9
    assert np.ptp(np.cos(psi_w)) < 1e-9 and np.ptp(np.sin(psi_w)) < 1e-9
    (note,) = [n for n in motion.notes if n.startswith("tool pitch chosen")]
    assert note.startswith(f"tool pitch chosen {np.arctan2(np.sin(psi[0]), np.cos(psi[0])):.4f} rad along every line")
    for q, p in zip(motion.joint_waypoints, M):
        assert np.linalg.norm(arm.fk(q)[:3, 3] - p) < 1e-9


def test_pitch_search_form_matches_the_scalar_branches(arm):
    """The pitch search's vectorised branches equal the scalar IK branches (roll 0) at random targets and pitches."""
    ik = arm.ik_solver
    rng = np.random.default_rng(5)
    for p, _, _ in _targets(arm, 50, 3):
        psis = rng.uniform(-np.pi, np.pi, 7)
        q1 = ik._q1(p, None)
        np.testing.assert_allclose(ik._branches_over_pitch(p, psis, q1),
                                   np.stack([ik._branches(p, psi, 0.0, q1) for psi in psis]), rtol=0, atol=1e-12)


def test_chosen_pitch_is_valid_and_reported(arm):
    """Without a pitch, IK picks one with a solution inside the limits, away from them."""
    p = np.array([0.0, 0.55, 0.6])
    psi = arm.choose_pitch(p)
    sols = arm.ik(p)
    assert sols
    for q in arm.ik(p, pitch=psi):
        assert np.linalg.norm(arm.fk(q)[:3, 3] - p) < 1e-9
        assert np.min(np.minimum(q - arm.q_min, arm.q_max - q)[1:4]) > 0.2


def test_ik_of_a_full_orientation(arm):
    """Given a rotation matrix, the analytic IK returns every branch whose tool frame has it (to 1e-9 rad),
    the configuration it came from among them; the README's pitch form keeps working."""
    from planner.robot.so3 import rotation_angle

    rng = np.random.default_rng(5)
    for q_true in rng.uniform(arm.q_min, arm.q_max, size=(30, 5)):
        T = arm.fk(q_true)
        sols = arm.ik(T[:3, 3], T[:3, :3])
        assert any(np.abs((s - q_true + np.pi) % (2 * np.pi) - np.pi).max() < 1e-7 for s in sols)
        for s in sols:
            assert rotation_angle(arm.fk(s)[:3, :3], T[:3, :3]) < 1e-9
            assert np.linalg.norm(arm.fk(s)[:3, 3] - T[:3, 3]) < 1e-9
    assert len(arm.ik([0.0, 0.55, 0.6], pitch=0.0)) == 4
