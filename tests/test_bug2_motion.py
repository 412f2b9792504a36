"""Bug2 for the whole arm: clearance along planned trajectories, the turn choice, key configurations, errors.

Independent references: chain points from a plain numpy modified-DH product of the model file,
capsule-to-pillar distances from plain planar geometry, and the closed-form Bug2 points of a
pillar centred on the m-line.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.bug2.motion import bug2_motion
from planner.errors import InfeasibleError, ObstacleError, UnreachableGoalError
from planner.solve import build_motion

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
Z = 0.45
M1, M2 = np.array([0.7, -0.4, Z]), np.array([0.7, 0.4, Z])
PILLAR = ((0.7, 0.0), 0.08)
CLEARANCE = 0.05


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


def _chain_numpy(robot, Q):
    """Base origin, every frame origin and the tool point by a numpy modified-DH product (Craig eq. 3.6)."""
    out = []
    for q in np.atleast_2d(Q):
        T = np.eye(4)
        pts = [T[:3, 3].copy()]
        for (alpha, a, d, off), th in zip(robot.spec.dh, q):
            th = th + off
            ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(th), math.sin(th)
            T = T @ np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d],
                              [0, 0, 0, 1]])
            pts.append(T[:3, 3].copy())
        pts.append((T @ np.r_[robot.tool, 1.0])[:3])
        out.append(pts)
    return np.array(out)


def _clearances(robot, Q, pillars):
    """(tool distance to the nearest pillar surface, smallest capsule surface distance) per configuration."""
    P = _chain_numpy(robot, Q)[..., :2]
    radii = np.r_[robot.spec.links[0].radius, [link.radius for link in robot.spec.links]]
    tool = np.full(len(P), np.inf)
    arm = np.full(len(P), np.inf)
    for c, r in pillars:
        c = np.asarray(c, float)
        a, b = P[:, :-1], P[:, 1:]
        ab = b - a
        L2 = np.maximum((ab**2).sum(-1), 1e-300)
        u = np.clip(((c - a) * ab).sum(-1) / L2, 0.0, 1.0)
        d = np.linalg.norm(a + u[..., None] * ab - c, axis=-1) - r - radii
        arm = np.minimum(arm, d.min(axis=1))
        tool = np.minimum(tool, np.linalg.norm(P[:, -1] - c, axis=1) - r)
    return tool, arm


def _problem_motion(name):
    problem = planner.load_problem(PROBLEMS / f"{name}.yaml")
    robot = problem.robot_model()
    return robot, build_motion(problem, robot), problem


PATH_FOLLOWERS = ("toppra", "ruckig", "topp_jerk", "ruckig_online")
BASELINES = ("lspb", "cubic", "spline")


@pytest.mark.parametrize("name", ["bug2_pillar", "bug2_two_pillars", "bug2_arm_side"])
def test_every_path_follower_keeps_tool_and_arm_clear(name):
    """Every planner that follows the Bug2 path passes the verifier and, by numpy FK and planar geometry, keeps
    the tool the clearance away from every pillar and every link capsule outside every pillar. The baselines,
    which interpolate the key configurations in joint space as the seed does, cut through a pillar with the
    arm, and the verifier says so."""
    problem = planner.load_problem(PROBLEMS / f"{name}.yaml")
    robot = problem.robot_model()
    result = planner.solve(problem)
    assert set(result.outcomes) == set(PATH_FOLLOWERS + BASELINES)
    pillars = result.motion.obstacles
    for planner_name in PATH_FOLLOWERS:
        o = result.outcomes[planner_name]
        assert o.feasible, (planner_name, o.message, o.report and o.report.messages)
        _, q, *_ = o.trajectory.sample(1e-3)
        tool, arm_clear = _clearances(robot, q, pillars)
        assert tool.min() >= problem.task.clearance - 1e-6, planner_name
        assert arm_clear.min() >= -1e-9, planner_name
    for planner_name in BASELINES:
        o = result.outcomes[planner_name]
        _, q, *_ = o.trajectory.sample(1e-3)
        assert _clearances(robot, q, pillars)[1].min() < 0.0, planner_name  # a link inside a pillar
        assert not o.feasible and any("hits pillar" in v for v in o.report.messages), planner_name


def test_omitted_pitch_takes_the_first_candidate_that_clears(arm):
    """bug2_pillar without a tool pitch: IK keeps the pint upright (pitch 0, the first candidate), the note says so,
    and along the joint paths psi = q2 + q3 + q4 stays 0 and the whole arm stays clear (numpy FK)."""
    problem = planner.load_problem(PROBLEMS / "bug2_pillar.yaml")
    m1, m2 = np.array(problem.task.waypoints)
    pillars = [(tuple(o.cylinder.center), o.cylinder.radius) for o in problem.obstacles]
    motion = bug2_motion(arm, m1, m2, pillars, clearance=problem.task.clearance, pitch=None)
    assert motion.notes[0].startswith("tool pitch 0 rad chosen, the first candidate whose whole arm clears")
    Q = np.vstack([seg.q_knots for seg in motion.segments])
    psi = Q[:, 1:4].sum(axis=1)
    assert np.max(np.abs(np.sin(psi))) < 1e-9 and np.min(np.cos(psi)) > 0
    assert _clearances(arm, Q, motion.obstacles)[1].min() >= 0.0


def test_auto_turn_avoids_sweeping_the_arm_into_the_pillar(arm):
    """Where the fixed left turn would sweep the forearm through the pillar (numpy FK along its joint paths),
    auto takes the right turn, whose whole arm stays clear, and the notes say so."""
    robot, motion, problem = _problem_motion("bug2_arm_side")
    (m1, m2), pillars = np.array(problem.task.waypoints), motion.obstacles
    left = bug2_motion(robot, m1, m2, pillars, clearance=CLEARANCE, turn="left", pitch=0.0)
    q_left = np.vstack([seg.q_knots for seg in left.segments])
    q_auto = np.vstack([seg.q_knots for seg in motion.segments])
    assert _clearances(robot, q_left, pillars)[1].min() < -0.1  # the forearm 100+ mm inside the pillar
    assert _clearances(robot, q_auto, pillars)[1].min() >= 0.0
    assert motion.extras["turn"] == "right"
    note = motion.notes[0]
    assert note.startswith("turn left: forearm (link 3) would pass") and "took right" in note
    assert left.notes[0].startswith("turn left (forced): whole arm NOT clear")


def test_key_configurations_reproduce_their_points(arm):
    """FK (numpy DH) of m1, hit, bypass, leave, m2 gives the closed-form Bug2 points of a centred pillar
    (hit and leave R = r + clearance before and after the centre, bypass R beside it on the base side),
    with the tool upright; the joint waypoints are those configurations in path order."""
    motion = bug2_motion(arm, M1, M2, [PILLAR], clearance=CLEARANCE, pitch=0.0)
    R = PILLAR[1] + CLEARANCE
    expected = {"m1": M1, "hit 1": [0.7, -R, Z], "bypass 1": [0.7 - R, 0.0, Z], "leave 1": [0.7, R, Z], "m2": M2}
    assert list(motion.key_configurations) == list(expected)
    for name, p in expected.items():
        q = np.array(motion.key_configurations[name])
        np.testing.assert_allclose(_chain_numpy(arm, q)[0, -1], p, atol=1e-9, err_msg=name)
        assert q[1] + q[2] + q[3] == pytest.approx(0.0, abs=1e-9)  # pitch psi = 0: the pint upright
    np.testing.assert_allclose(motion.joint_waypoints, list(motion.key_configurations.values()))
    assert motion.extras["bug2_length"] == pytest.approx(0.8 - 2 * R + math.pi * R, rel=1e-12)


def test_rest_points_join_the_segments(arm):
    """The arm rests at m1, at every corner and at m2; each rest-to-rest segment runs from one rest
    configuration to the next, and the baselines' waypoints add the bypass point between them."""
    motion = bug2_motion(arm, M1, M2, [PILLAR], clearance=CLEARANCE, pitch=0.0)
    names = motion.extras["waypoint_names"]
    assert names == ["m1", "hit 1", "bypass 1", "leave 1", "m2"]
    assert [names[i] for i in motion.stops] == ["m1", "hit 1", "leave 1", "m2"]
    assert len(motion.segments) == len(motion.stops) - 1
    for seg, i, j in zip(motion.segments, motion.stops[:-1], motion.stops[1:]):
        np.testing.assert_allclose(seg.start, motion.joint_waypoints[i], atol=1e-9)
        np.testing.assert_allclose(seg.end, motion.joint_waypoints[j], atol=1e-9)
    np.testing.assert_allclose(motion.cart_waypoints, [M1, M2])


def test_overlapping_pillars_rest_at_the_switch_point(arm):
    """Two overlapping pillars: the walk switches from one boundary to the other at their intersection,
    a corner where the arm rests too (FK of the switch configuration is on both inflated circles)."""
    pillars = [((0.72, -0.05), 0.07), ((0.69, 0.07), 0.06)]
    motion = bug2_motion(arm, [0.7, -0.45, Z], [0.7, 0.45, Z], pillars, clearance=CLEARANCE, pitch=0.0)
    names = motion.extras["waypoint_names"]
    assert names == ["m1", "hit 1", "switch 1.1", "bypass 1", "leave 1", "m2"]
    p = _chain_numpy(arm, motion.key_configurations["switch 1.1"])[0, -1, :2]
    for c, r in pillars:
        assert np.hypot(*(p - c)) == pytest.approx(r + CLEARANCE, abs=1e-9)


def test_trapped_goal_raises_unreachable_goal(arm):
    """A goal enclosed by overlapping pillars raises UnreachableGoalError naming every pillar of the ring."""
    ring = [((0.7 + 0.12 * math.cos(a), 0.4 + 0.12 * math.sin(a)), 0.06) for a in np.radians(np.arange(0, 360, 60))]
    with pytest.raises(UnreachableGoalError) as info:
        bug2_motion(arm, M1, M2, ring, clearance=CLEARANCE, pitch=0.0)
    assert sorted(info.value.pillars) == list(range(6))
    assert "goal (0.7, 0.4) is unreachable from start (0.7, -0.4)" in str(info.value)


def test_goal_inside_a_pillar_raises_obstacle_error(arm):
    """A goal inside an inflated pillar raises ObstacleError naming the pillar and the distance."""
    with pytest.raises(ObstacleError) as info:
        bug2_motion(arm, M1, M2, [((0.7, 0.42), 0.08)], clearance=CLEARANCE, pitch=0.0)
    assert info.value.obstacle == 0
    assert str(info.value).startswith("goal (0.7, 0.4) lies inside pillar 0 (centre (0.7, 0.42), radius 0.08")


def test_neither_turn_clears_the_arm(arm):
    """A pillar on an m-line pointing away from the base: both turns (and the m-line behind the pillar) put
    it between base and tool, so bug2_motion raises InfeasibleError naming the link and the place."""
    with pytest.raises(InfeasibleError) as info:
        bug2_motion(arm, [0.35, 0.0, Z], [0.95, 0.0, Z], [((0.65, 0.0), 0.06)], clearance=CLEARANCE, pitch=0.0)
    msg = str(info.value)
    assert msg.startswith("Bug2 cannot keep the whole arm clear either way: turn left: forearm (link 3)")
    assert "turn right: forearm (link 3) would pass" in msg and "tool at (" in msg


def test_default_clearance_keeps_the_wrist_clear(arm):
    """With the default 0.02 m clearance the 15 mm wrist capsule stays clear; here the forearm decides."""
    with pytest.raises(InfeasibleError, match=r"forearm \(link 3\) would pass") as info:
        bug2_motion(arm, M1, M2, [PILLAR], clearance=0.02, pitch=0.0)
    assert "link 4" not in str(info.value) and "link 5" not in str(info.value)


def test_free_m_line_with_the_arm_in_a_pillar(arm):
    """A pillar between the base and a free m-line: the tool needs no detour but the forearm would cross it."""
    with pytest.raises(InfeasibleError, match="m-line is free of pillars for the tool, but the arm is not: forearm"):
        bug2_motion(arm, [0.7, -0.3, Z], [0.7, 0.3, Z], [((0.4, 0.0), 0.05)], clearance=CLEARANCE, pitch=0.0)
