"""The verifier flags trajectories known to be infeasible, naming the joint and the time."""

import re

import numpy as np
import pytest
from scipy.interpolate import PPoly

import planner
from planner.errors import InfeasibleError
from planner.limits import Limits
from planner.paths.motion import free_motion, line_motion
from planner.paths.tool import ToolTask
from planner.timing import PlanContext, Status, get_planner
from planner.timing.cubic import cubic_segment
from planner.trajectory import JointPolySegment, Trajectory
from planner.verify import verify


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


def test_squeezed_cubic_is_flagged(arm):
    """A 1 rad cubic in 0.5 s (peak 24 rad/s^2 > 7, 3 rad/s > 2) fails on joint 1 at the right times."""
    traj = Trajectory((cubic_segment(np.zeros(5), np.array([1.0, 0, 0, 0, 0]), 0.5),))
    rep = verify(traj, arm, Limits.from_robot(arm), 0.9)
    assert not rep.feasible
    assert rep.max_acc_ratio == pytest.approx(24 / 7, rel=1e-6)
    assert rep.max_vel_ratio == pytest.approx(1.5 / 0.5 / 2, rel=1e-6)
    acc = [v for v in rep.messages if v.startswith("acceleration")][0]
    vel = [v for v in rep.messages if v.startswith("velocity")][0]
    assert "joint 1" in acc and re.search(r"t = 0\.000 s", acc)  # cubic's acceleration peaks at the ends
    assert "joint 1" in vel and "t = 0.250 s" in vel               # and its speed at mid-time


def test_torque_below_static_gravity_is_flagged(arm):
    """A shoulder bound below the static gravity torque: the verifier names joint 2; toppra refuses with s."""
    q = np.array([0.0, 0.0, 0.0, np.pi / 2, 0.0])  # the arm stretched horizontally, the last link folded back
    g = arm.gravity_torque(q, 0.9)
    # By hand (lever arms about joints 2, 3, 4 along x): link 2, 2 kg at 0.25 m; link 3, 2 kg at 0.75 m; link 4,
    # 1 kg 0.1 m back from the wrist at 1.0 m; the 0.9 kg pint 0.2 m back. g2 = 9.81 (0.5 + 1.5 + 0.9 + 0.72).
    np.testing.assert_allclose(g, [0.0, 35.5122, 11.4777, -2.7468, 0.0], atol=1e-9)
    lim = Limits.from_robot(arm, torque=np.maximum(np.abs(g) * 0.5, 1.0))
    hold = Trajectory((cubic_segment(q, q, 1.0),))
    rep = verify(hold, arm, lim, 0.9)
    assert not rep.feasible and rep.max_torque_ratio == pytest.approx(2.0, rel=1e-12)
    assert "torque on joint 2 at t = 0.000 s: |35.51| N m exceeds 17.76 N m (ratio 2.0000)" in rep.messages
    q2 = q.copy()
    q2[0] = 0.5
    m = free_motion(arm, np.array([q, q2]))
    res = get_planner("toppra").plan(PlanContext(arm, m, lim, 0.9))
    assert res.status == Status.INFEASIBLE and "tau2" in res.message and "s = " in res.message


def test_position_jump_and_missed_waypoint_are_flagged(arm):
    """Two segments that do not meet make a position jump; a motion's waypoint not reached is reported."""
    a = cubic_segment(np.zeros(5), np.full(5, 0.1), 1.0)
    b = cubic_segment(np.full(5, 0.2), np.full(5, 0.3), 1.0)
    rep = verify(Trajectory((a, b)), arm, Limits.from_robot(arm), 0.9)
    assert not rep.continuity_ok and any("position jump" in v for v in rep.messages)
    (jump,) = [v for v in rep.violations if v.kind == "position_jump"]
    assert jump.value == pytest.approx(0.1 / 1e-3, rel=1e-2)  # 0.1 rad in one 1 ms step, at rest on both sides
    assert "the positions change 100 rad/s faster than the velocity" in str(jump)
    m = free_motion(arm, np.array([np.zeros(5), np.full(5, 0.3)]))
    rep = verify(Trajectory((cubic_segment(np.zeros(5), np.full(5, 0.29), 1.0),)), arm, Limits.from_robot(arm), 0.9, m)
    assert any("waypoint 2 missed" in v for v in rep.messages)


def test_not_at_rest_and_position_limit(arm):
    """A trajectory ending with speed fails 'rest at the end'; one beyond a joint limit names the joint."""
    c = np.zeros((4, 1, 5))
    c[2, 0, 2] = 1.0  # constant 1 rad/s on joint 3
    c[3, 0, 2] = 2.5
    rep = verify(Trajectory((JointPolySegment(PPoly(c, [0.0, 0.5])),)), arm, Limits.from_robot(arm), 0.9)
    assert not rep.rest_end and any("joint 3" in v and "position limit" in v for v in rep.messages)


def test_baseline_path_error_is_reported_not_judged(arm):
    """Baselines interpolating IK at the waypoints leave the Cartesian line: the error is reported in metres."""
    P = np.array([(0, 0.3, 0.45), (0, 0.8, 0.45)], float)
    m = line_motion(arm, P, 0.0)
    res = get_planner("cubic").plan(PlanContext(arm, m, Limits.from_robot(arm), 0.9))
    rep = verify(res.trajectory, arm, Limits.from_robot(arm), 0.9, m, judge_path=False)
    assert rep.path_error_m > 0.01 and rep.feasible
    rep = verify(res.trajectory, arm, Limits.from_robot(arm), 0.9, m, judge_path=True)
    assert not rep.feasible


def test_jerk_counts_only_when_claimed(arm):
    """The jerk ratio of an LSPB (acceleration steps) is reported; it fails only a planner claiming jerk."""
    m = free_motion(arm, np.array([np.zeros(5), np.full(5, 0.5)]))
    lim = Limits.from_robot(arm)
    traj = get_planner("lspb").plan(PlanContext(arm, m, lim, 0.9)).trajectory
    assert verify(traj, arm, lim, 0.9, m).feasible
    rep = verify(traj, arm, lim, 0.9, m, judge_jerk=True)
    assert rep.max_jerk_ratio > 1 and not rep.feasible


def test_sizing_matches_the_seed_planar_numbers():
    """Actuator sizing of a hold at q = 0 on the planar 3R gives the seed's static torques as peak and RMS."""
    arm3 = planner.load_robot("planar3r")
    traj = Trajectory((cubic_segment(np.zeros(3), np.zeros(3), 1.0),))
    rep = verify(traj, arm3, Limits.from_robot(arm3), 0.9)
    assert rep.sizing.peak_torque == pytest.approx([41.006, 16.971, 2.747], abs=1e-3)
    assert rep.sizing.rms_torque == pytest.approx([41.006, 16.971, 2.747], abs=1e-3)


def test_infeasible_error_type():
    """InfeasibleError carries the joint and path position as attributes."""
    e = InfeasibleError("x", joint=2, s=0.5)
    assert e.joint == 2 and e.s == 0.5


def test_orientation_error_is_flagged():
    """On a Panda line that fixes the hand's orientation, a joint-space cubic between the line's end
    configurations keeps the position near the line but turns the hand: judged as path-following, the
    verifier reports the angle (computed here independently from FK) and flags it beyond 1e-3 rad."""
    robot = planner.load_robot("panda")
    R = np.diag([1.0, -1.0, -1.0])  # roll pi: the hand pointing down
    P = np.array([[0.45, -0.25, 0.35], [0.45, 0.25, 0.35]])
    motion = line_motion(robot, P, None, tool=ToolTask(P, np.array([R, R])), q_start=robot.home)
    Q = motion.joint_waypoints
    traj = Trajectory((cubic_segment(Q[0], Q[1], 2.0),))
    rep = verify(traj, robot, Limits.from_robot(robot), 0.0, motion, judge_path=True)
    _, q, *_ = traj.sample(1e-3)
    angles = [np.arccos(np.clip((np.trace(R.T @ robot.fk(qk)[:3, :3]) - 1) / 2, -1, 1)) for qk in q]
    assert rep.orientation_error_rad == pytest.approx(max(angles), abs=1e-6)
    assert rep.orientation_error_rad > 1e-3
    assert any(v.startswith("tool orientation error") for v in rep.messages)
    ok = verify(get_planner("toppra").plan(PlanContext(robot, motion, Limits.from_robot(robot), 0.0, 2.0, {}))
                .trajectory, robot, Limits.from_robot(robot), 0.0, motion, judge_path=True)
    assert ok.feasible and ok.orientation_error_rad < 1e-6


def test_report_keeps_the_samples_it_judged(arm, tmp_path):
    """verify keeps its 1 kHz samples and torques: the cubic's closed form and a per-sample inverse dynamics;
    they stay out of to_dict, and the trajectory CSV holds exactly them."""
    from planner.outputs import read_trajectory_csv, trajectory_csv

    q1 = np.array([0.4, -0.3, 0.2, 0.1, 0.0])
    traj = Trajectory((cubic_segment(np.zeros(5), q1, 2.0),))
    rep = verify(traj, arm, Limits.from_robot(arm), 0.2)
    s = rep.samples
    assert s is not None and len(s.t) == 2001 and s.t[-1] == 2.0
    u = s.t / 2.0
    np.testing.assert_allclose(s.q, np.outer(3 * u**2 - 2 * u**3, q1), atol=1e-14)
    np.testing.assert_allclose(s.qd, np.outer((6 * u - 6 * u**2) / 2.0, q1), atol=1e-13)
    np.testing.assert_allclose(s.qddd, np.outer(np.full_like(u, -12 / 8.0), q1), atol=1e-12)
    k = [0, 777, 2000]
    np.testing.assert_array_equal(s.tau[k], [arm.inverse_dynamics(s.q[i], s.qd[i], s.qdd[i], 0.2) for i in k])
    assert "samples" not in rep.to_dict() and rep.to_dict()["feasible"] == rep.feasible
    path = tmp_path / "c.csv"
    path.write_text(trajectory_csv(s.t, s.q, s.qd, s.qdd, s.tau))
    _, data = read_trajectory_csv(path)
    np.testing.assert_array_equal(data[:, 1:6], s.q)
