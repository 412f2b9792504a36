"""Task-space limits (issue 12): tool speed, tool acceleration and liquid tilt, against closed forms."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import PPoly

import planner
from planner.errors import ProblemFileError
from planner.limits import Limits, TaskLimits
from planner.paths.motion import line_motion
from planner.problem import limits_for
from planner.robot import load_robot
from planner.solve import build_motion
from planner.timing import PlanContext, get_planner
from planner.timing import task_space as ts
from planner.trajectory import PathSegment, Trajectory
from planner.verify import verify

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
G = 9.81
A_LINE = 1.5   # [m/s^2] the horizontal acceleration of the closed-form line
T_LINE = 0.4   # [s] accelerating from rest for this long: 0.12 m of the 0.5 m line


@pytest.fixture(scope="module")
def robot():
    return load_robot("lynxmotion")


@pytest.fixture(scope="module")
def line(robot):
    """The upright tool on a horizontal straight line along y, s(t) = A t^2 / 2 (s: arc length in m)."""
    motion = line_motion(robot, np.array([[0.0, 0.3, 0.45], [0.0, 0.8, 0.45]]), 0.0)
    path = motion.segments[0]
    s_t = PPoly(np.array([[A_LINE / 2], [0.0], [0.0]]), [0.0, T_LINE])
    return Trajectory((PathSegment(path, s_t),), jerk_defined=False), motion


def _joint_limits(robot, task: TaskLimits | None) -> Limits:
    free = Limits.from_robot(robot, velocity=100.0, acceleration=1000.0)
    return dataclasses.replace(free, task=task)


def test_line_speed_acceleration_and_tilt_match_closed_forms(robot, line):
    """On a straight horizontal line with s = A t^2 / 2: |v| = A t, |a| = A, tilt = atan(A / g), in the
    verifier and in the planners' path coefficients alike."""
    traj, _ = line
    task = TaskLimits(10.0, 100.0, 1.0, np.array([0.0, 0.0, 1.0]))
    rep = verify(traj, robot, _joint_limits(robot, task), 0.9)
    assert rep.max_tool_speed_ratio * 10.0 == pytest.approx(A_LINE * T_LINE, rel=1e-5)
    assert rep.max_tool_acc_ratio * 100.0 == pytest.approx(A_LINE, rel=1e-5)
    assert math.radians(rep.max_tilt_deg) == pytest.approx(math.atan(A_LINE / G), rel=1e-5)
    t = np.linspace(0.0, T_LINE, 7)
    q, qd, qdd, _ = traj.evaluate(t)
    coef = ts.tool_coefficients(robot, q, qd, qdd, task.container_axis)
    np.testing.assert_allclose(coef.p_s, np.column_stack([0 * t, A_LINE * t, 0 * t]), atol=1e-5)
    np.testing.assert_allclose(coef.p_ss, np.tile([0.0, A_LINE, 0.0], (7, 1)), atol=1e-4)
    np.testing.assert_allclose(coef.c, np.tile([0.0, 0.0, 1.0], (7, 1)), atol=1e-9)
    np.testing.assert_allclose(ts.tilt_angle(coef.p_ss - robot.gravity, coef.c), math.atan(A_LINE / G), rtol=1e-5)


@pytest.mark.parametrize("field", ["tool_speed", "tool_acceleration", "liquid_tilt"])
def test_one_percent_over_a_limit_is_rejected(robot, line, field):
    """A limit 1% below the closed-form peak is a violation naming the limit and the time; 1% above it passes
    (the line does not come to rest: only the task-space findings are read)."""
    traj, _ = line
    peak = {"tool_speed": A_LINE * T_LINE, "tool_acceleration": A_LINE, "liquid_tilt": math.atan(A_LINE / G)}[field]
    words = {"tool_speed": "tool speed", "tool_acceleration": "tool acceleration", "liquid_tilt": "liquid tilt"}
    for factor, ok in ((1 / 1.01, False), (1.01, True)):
        task = TaskLimits(**{field: peak * factor})
        rep = verify(traj, robot, _joint_limits(robot, task), 0.9)
        found = [v for v in rep.messages if v.startswith(tuple(words.values()))]
        assert (not found) is ok, rep.violations
        if not ok:
            assert len(found) == 1 and found[0].startswith(words[field]) and "ratio 1.0100" in found[0], found


def test_inner_polygons_lie_inside_the_exact_cones_within_their_conservatism():
    """Random (u, x) meeting the polygon rows meet the exact norm and angle; any point of the exact cones
    shrunk by cos(pi / m) meets the rows (the conservatism bound, here 0.48%)."""
    rng = np.random.default_rng(3)
    N = 2000
    coef = ts.ToolCoefficients(np.zeros((N, 3)), rng.normal(size=(N, 3)), rng.normal(size=(N, 3)),
                               (lambda c: c / np.linalg.norm(c, axis=1, keepdims=True))(
                                   rng.normal(size=(N, 3)) * [0.2, 0.2, 1.0] + [0, 0, 2.0]))
    g = np.array([0.0, 0.0, -G])
    for lim in (TaskLimits(tool_acceleration=3.0), TaskLimits(liquid_tilt=0.3)):
        au, ax, c0 = ts.cone_rows(coef, lim, g)
        u, x = rng.uniform(-8, 8, N), rng.uniform(0, 8, N)
        inside = np.all(au * u[:, None] + ax * x[:, None] + c0 <= 0, axis=1)
        a = coef.p_s * u[:, None] + coef.p_ss * x[:, None]
        if lim.tool_acceleration is not None:
            exact = np.linalg.norm(a, axis=1) / 3.0
        else:
            exact = np.tan(ts.tilt_angle(a - g, coef.c)) / np.tan(0.3)
        assert inside.sum() > 100
        assert np.all(exact[inside] <= 1 + 1e-12)
        tight = exact <= math.cos(math.pi / ts.POLYGON) - 1e-9
        if lim.tool_acceleration is not None:
            assert np.all(inside[tight])
        else:  # the angle cone: points in front of it (c'e > 0) shrunk in tan(theta)
            front = np.einsum("ij,ij->i", a - g, coef.c) > 0
            assert np.all(inside[tight & front])


@pytest.fixture(scope="module")
def m_pint():
    problem = planner.load_problem(PROBLEMS / "m_pint.yaml")
    robot = problem.robot_model()
    motion = build_motion(problem, robot)
    return problem, robot, motion, limits_for(problem, robot)


def _uniformly_slowed(traj, robot, lim: TaskLimits) -> float:
    """The duration of ``traj`` slowed by one factor until every segment holds the task-space limits."""
    return max(ts.segment_time_scale(s, robot, lim) for s in traj.segments) * traj.duration


def test_m_pint_tilt_binds_and_toppra_reaches_it(m_pint):
    """Unconstrained, toppra tilts the pint past 15 deg; with the limit it reaches 10 deg within 1% and
    is at least 5% shorter than the unconstrained trajectory slowed uniformly until the tilt holds."""
    problem, robot, motion, lim = m_pint
    free = get_planner("toppra").plan(PlanContext(robot, motion, dataclasses.replace(lim, task=None), 0.9))
    judged = verify(free.trajectory, robot, lim, 0.9, motion, judge_path=True)
    assert judged.max_tilt_deg > 15.0
    ours = get_planner("toppra").plan(PlanContext(robot, motion, lim, 0.9))
    rep = verify(ours.trajectory, robot, lim, 0.9, motion, judge_path=True)
    assert rep.feasible, rep.violations
    assert 0.99 <= rep.max_tilt_ratio <= 1 + 1e-6
    slowed = _uniformly_slowed(free.trajectory, robot, lim.task)
    assert ours.trajectory.duration <= 0.95 * slowed


def test_m_pint_jerk_topp_jerk_holds_jerk_and_tilt():
    """topp_jerk holds jerk and tilt together; its duration lies at or above toppra's tilt-limited one and
    below its own unconstrained trajectory slowed uniformly until the tilt holds."""
    problem = planner.load_problem(PROBLEMS / "m_pint_jerk.yaml")
    robot = problem.robot_model()
    motion = build_motion(problem, robot)
    lim = limits_for(problem, robot)
    ours = get_planner("topp_jerk").plan(PlanContext(robot, motion, lim, 0.9))
    rep = verify(ours.trajectory, robot, lim, 0.9, motion, judge_jerk=True, judge_path=True)
    assert rep.feasible, rep.violations
    assert rep.max_jerk_ratio <= 1 + 1e-6 and rep.max_tilt_ratio <= 1 + 1e-6
    toppra = get_planner("toppra").plan(PlanContext(robot, motion, lim, 0.9))
    assert ours.trajectory.duration >= toppra.trajectory.duration
    free = get_planner("topp_jerk").plan(PlanContext(robot, motion, dataclasses.replace(lim, task=None), 0.9))
    assert ours.trajectory.duration < _uniformly_slowed(free.trajectory, robot, lim.task)


def test_ruckig_meets_the_tilt_by_slowing_down(m_pint):
    """ruckig's trajectory holds the tilt after uniform time scaling, and its message says so."""
    problem, robot, motion, lim = m_pint
    res = get_planner("ruckig").plan(PlanContext(robot, motion, lim, 0.9))
    rep = verify(res.trajectory, robot, lim, 0.9, motion, judge_jerk=True, judge_path=True)
    assert rep.feasible, rep.violations
    assert "slowed uniformly" in res.message


@pytest.mark.parametrize("name, degrees", [("pint_tilted", "20.00"), ("pint_upside_down", "180.00")])
def test_a_tilt_impossible_at_rest_is_infeasible_and_says_where(name, degrees):
    """A glass tilted past the limit at rest (pitch 20 deg, or the axis pointing down) is infeasible, and
    the planners' message names the segment, the path position and the tool point."""
    result = planner.solve(planner.load_problem(PROBLEMS / f"{name}.yaml"))
    assert result.status == "infeasible"
    assert f"at rest the container is already tilted {degrees} deg" in result.message
    assert "segment 1" in result.message and "tool at (" in result.message


def test_a_zero_container_axis_is_a_file_error(tmp_path):
    """container_axis [0, 0, 0] is reported as a file error naming the field and its line."""
    text = (PROBLEMS / "m_pint.yaml").read_text().replace("container_axis: [0, 0, 1]", "container_axis: [0, 0, 0]")
    f = tmp_path / "zero_axis.yaml"
    f.write_text(text)
    with pytest.raises(ProblemFileError, match=r"task\.container_axis: must be a non-zero direction"):
        planner.load_problem(f)


def test_summary_gains_the_task_space_columns_and_the_tilt_in_degrees():
    """summary.csv keeps its 14 leading columns and adds the three ratios after them; summary.md shows each
    planner's largest tilt in degrees (the baselines tilt the glass of pint_tilted past 20 deg)."""
    from planner.report import COLUMNS, read_csv, rows_for, to_csv, to_markdown

    problem = planner.load_problem(PROBLEMS / "pint_tilted.yaml")
    rows = rows_for(planner.solve(problem, planners=["cubic", "toppra"]), problem.expected)
    text = to_csv(rows)
    header = text.splitlines()[0].split(",")
    assert header[:14] == COLUMNS
    assert {"max_tool_speed_ratio", "max_tool_acc_ratio", "max_tilt_ratio"} <= set(header[14:])
    cubic = next(r for r in read_csv(text) if r["planner"] == "cubic")
    assert float(cubic["max_tilt_ratio"]) > 2.0 and cubic["max_tool_speed_ratio"] == ""
    md = to_markdown(rows)
    deg = float(md.split("- cubic: largest tilt ")[1].split("°")[0])
    assert deg == pytest.approx(float(cubic["max_tilt_ratio"]) * 10.0, abs=0.01)
