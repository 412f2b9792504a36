"""The online Ruckig controller from moving states, and online Bug2 through the independent verifier."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import ruckig

import planner
from planner.errors import SolverError
from planner.limits import Limits
from planner.solve import build_motion
from planner.timing import PlanContext
from planner.timing.online import OnlineController, hermite_ppoly
from planner.timing.ruckig_online import RuckigOnline, stop_distance
from planner.verify import verify

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
DT = 1e-3
TOL = 1e-9  # relative tolerance on the sampled limit ratios

# Three joints with different limits, of the arm's order (2 rad/s, 7 rad/s^2, 50 rad/s^3) but 4x faster
# in time (a x 4, j x 16), so that the 1000 transitions stay cheap at the same 1 ms period.
V = np.array([2.0, 1.5, 3.0])
A = np.array([28.0, 20.0, 40.0])
J = np.array([800.0, 640.0, 1280.0])


def _limits(n=3):
    return Limits(q_min=np.full(n, -10.0), q_max=np.full(n, 10.0), v_max=V[:n], a_max=A[:n], j_max=J[:n])


def _moving_state(rng, arriving=False):
    """A random (qd, qdd) within the limits from which the velocity limit can still be kept.

    A state with |qd + qdd |qdd| / (2 j)| > v_max overshoots v_max whatever the controller does (the
    acceleration needs that much velocity to fall to zero at jerk j): not a state "within limits" to
    start from. A target must also be reachable within them: the same backwards in time.
    """
    signs = (1.0, -1.0) if arriving else (1.0,)
    while True:
        qd, qdd = rng.uniform(-V, V), rng.uniform(-A, A)
        if all(np.all(np.abs(qd + s * qdd * np.abs(qdd) / (2 * J)) <= V) for s in signs):
            return qd, qdd


def _arrival_residual(q, qd, qdd, target):
    """How far the last sample is from the target state carried on for some delta in [0, dt] at its
    acceleration (Ruckig holds the target's acceleration after arriving between two periods)."""
    qt, vt, at = target
    # delta from the velocities by least squares, then clipped to one period
    den = float(at @ at)
    delta = float(np.clip(at @ (qd - vt) / den if den > 0 else 0.0, 0.0, DT))
    if den == 0:  # no acceleration: delta from the positions
        den_v = float(vt @ vt)
        delta = float(np.clip(vt @ (q - qt) / den_v if den_v > 0 else 0.0, 0.0, DT))
    res = [q - (qt + vt * delta + at * delta**2 / 2), qd - (vt + at * delta), qdd - at]
    return max(float(np.max(np.abs(r))) for r in res)


def test_random_moving_states_respect_limits_and_reach_targets():
    """From 1000 seeded random moving states every transition to a random moving target keeps v, a and the
    sampled jerk within their limits at every 1 ms sample, is a consistent motion (positions integrate the
    velocities) and ends in the target state."""
    rng = np.random.default_rng(20240611)
    ctl = OnlineController(3, _limits(), DT)
    worst = np.zeros(3)
    for _ in range(1000):
        q0, q1 = rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3)
        (qd0, qdd0), (qd1, qdd1) = _moving_state(rng), _moving_state(rng, arriving=True)
        t, q, qd, qdd = ctl.run_to_target(q0, qd0, qdd0, q1, qd1, qdd1)
        np.testing.assert_allclose(np.diff(t), DT, rtol=1e-9)
        assert np.allclose(q[0], q0) and np.allclose(qd[0], qd0) and np.allclose(qdd[0], qdd0)
        jerk = np.diff(qdd, axis=0) / DT
        worst = np.maximum(worst, [np.max(np.abs(qd) / V), np.max(np.abs(qdd) / A), np.max(np.abs(jerk) / J)])
        # constant jerk over a period: dq = dt (v0 + v1) / 2 - j dt^3 / 12
        drift = np.diff(q, axis=0) - DT * (qd[1:] + qd[:-1]) / 2
        assert np.max(np.abs(drift)) <= np.max(J) * DT**3 / 12 + 1e-12
        assert _arrival_residual(q[-1], qd[-1], qdd[-1], (q1, qd1, qdd1)) < 1e-7
    assert np.all(worst <= 1 + TOL), worst


def test_target_changes_mid_motion():
    """A target changed while moving is taken from the current state: no jump in q, qd or qdd, limits kept,
    the new target reached."""
    lim = _limits(2)
    ctl = OnlineController(2, lim, DT)
    ctl.reset([0.0, 0.0], [0.5, -0.5], [0.0, 0.0])
    ctl.set_target([1.0, -1.0])
    rows = [ctl.state] + [ctl.step() for _ in range(150)]
    moving = rows[-1]
    assert np.all(np.abs(moving[1]) > 0.1)  # still moving when the target changes
    ctl.set_target([-0.5, 0.4], [0.2, 0.0])
    while not ctl.finished:
        rows.append(ctl.step())
    q, qd, qdd = (np.array([r[k] for r in rows]) for k in range(3))
    assert np.max(np.abs(np.diff(qdd, axis=0)) / DT / J[:2]) <= 1 + TOL
    assert np.max(np.abs(qd) / V[:2]) <= 1 + TOL and np.max(np.abs(qdd) / A[:2]) <= 1 + TOL
    assert np.max(np.abs(np.diff(q, axis=0))) <= np.max(V) * DT * (1 + TOL)
    assert _arrival_residual(q[-1], qd[-1], qdd[-1], (np.array([-0.5, 0.4]), np.array([0.2, 0.0]),
                                                      np.zeros(2))) < 1e-7


def test_ruckig_errors_are_wrapped():
    """A Ruckig failure (a negative jerk limit) surfaces as our SolverError with the RuckigError chained."""
    lim = Limits(q_min=np.full(1, -1.0), q_max=np.full(1, 1.0), v_max=np.ones(1), a_max=np.ones(1),
                 j_max=-np.ones(1))
    ctl = OnlineController(1, lim, DT)
    ctl.set_target([0.5])
    with pytest.raises(SolverError) as info:
        ctl.step()
    assert isinstance(info.value.__cause__, ruckig.RuckigError)


def test_stop_distance_matches_ruckig():
    """The closed-form jerk-limited stopping distance equals Ruckig's braking distance (velocity interface)."""
    for v, a, j in [(0.3, 5.0, 40.0), (1.0, 2.0, 100.0), (0.05, 5.0, 10.0)]:
        inp = ruckig.InputParameter(1)
        inp.control_interface = ruckig.ControlInterface.Velocity
        inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [v], [0.0]
        inp.target_velocity, inp.target_acceleration = [0.0], [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [10.0], [a], [j]
        traj = ruckig.Trajectory(1)
        ruckig.Ruckig(1).calculate(inp, traj)
        assert stop_distance(v, a, j) == pytest.approx(traj.at_time(traj.duration)[0][0], rel=1e-9)


def test_hermite_ppoly_reproduces_a_quintic():
    """The quintic Hermite interpolant of samples of a quintic is that quintic, and hits every sample exactly."""
    rng = np.random.default_rng(3)
    coef = rng.normal(size=(6, 2))
    t = np.sort(np.r_[0.0, rng.uniform(0, 1, 7), 1.0])
    f = np.polynomial.polynomial.polyval(t, coef).T
    d1 = np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(coef, 1)).T
    d2 = np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(coef, 2)).T
    pp = hermite_ppoly(t, f, d1, d2)
    x = np.linspace(0, 1, 101)
    np.testing.assert_allclose(pp(x), np.polynomial.polynomial.polyval(x, coef).T, atol=1e-10)
    np.testing.assert_allclose(pp(t, 2), d2, atol=1e-9)


@pytest.fixture(scope="module")
def online_bug2():
    problem = planner.load_problem(PROBLEMS / "bug2_pillar.yaml")
    robot = problem.robot_model()
    motion = build_motion(problem, robot)
    limits = Limits.from_robot(robot)
    ctx = PlanContext(robot, motion, limits, robot.payload, options={"ruckig_online": {"sensing_range": 0.15}})
    return robot, motion, limits, RuckigOnline().plan(ctx)


def test_online_bug2_passes_the_verifier(online_bug2):
    """The online Bug2 trajectory passes the verifier with jerk judged: limits, rest at both ends, m1 and m2,
    tool clearance >= the margin, every link clear of the pillar."""
    robot, motion, limits, res = online_bug2
    assert res.status.value == "ok", res.message
    rep = verify(res.trajectory, robot, limits, robot.payload, motion, judge_jerk=True)
    assert rep.feasible, rep.violations
    assert rep.rest_start and rep.rest_end and rep.jerk_judged
    assert rep.min_clearance_tool_m >= motion.clearance - 1e-6 and rep.min_clearance_arm_m >= 0.0


def test_online_bug2_never_stops(online_bug2):
    """Between m1 and m2 the arm never stops: joint speed > 0 at every inner 1 ms sample, and the tool (by FK)
    keeps moving at least 5 cm/s once 0.1 s from either end; offline and online durations are reported."""
    robot, motion, limits, res = online_bug2
    t, q, qd, _, _ = res.trajectory.sample(DT)
    assert np.all(np.linalg.norm(qd[1:-1], axis=1) > 0.0)
    tool = robot.tool_positions(q)
    speed = np.linalg.norm(np.diff(tool, axis=0), axis=1) / DT
    inner = (t[1:] > 0.1) & (t[1:] < t[-1] - 0.1)
    assert speed[inner].min() > 0.05
    assert res.extras["online_duration_s"] == pytest.approx(res.trajectory.duration)
    assert res.extras["offline_duration_s"] > 0


def test_online_bug2_goes_round_the_pillar_on_the_chosen_side(online_bug2):
    """The online tool passes the pillar on the side Bug2 chose (left: between base and pillar) and never
    inside the inflated pillar."""
    robot, motion, limits, res = online_bug2
    _, q, *_ = res.trajectory.sample(DT)
    tool = robot.tool_positions(q)
    (cx, cy), r = motion.obstacles[0]
    beside = np.abs(tool[:, 1] - cy) < 0.01
    assert np.all(tool[beside, 0] < cx - r)  # x smaller: the base side
    assert np.min(np.hypot(tool[:, 0] - cx, tool[:, 1] - cy)) >= r + motion.clearance - 1e-6


def test_not_applicable_without_sensing_range(online_bug2):
    """Without a sensing range the online planner does not apply."""
    robot, motion, limits, _ = online_bug2
    assert not RuckigOnline().applies(PlanContext(robot, motion, limits, robot.payload))


def test_online_bug2_two_detours():
    """Two pillars: the controller replans twice onto a detour and twice back onto the m-line, every switch
    from a moving state; the verifier passes (jerk judged) and the joint speed never falls to zero inside."""
    problem = planner.load_problem(PROBLEMS / "bug2_two_pillars.yaml")
    robot = problem.robot_model()
    motion = build_motion(problem, robot)
    limits = Limits.from_robot(robot)
    ctx = PlanContext(robot, motion, limits, robot.payload,
                      options={"ruckig_online": {"sensing_range": problem.task.sensing_range}})
    res = RuckigOnline().plan(ctx)
    assert res.status.value == "ok", res.message
    assert len(res.extras["sensed_at"]) == 2
    rep = verify(res.trajectory, robot, limits, robot.payload, motion, judge_jerk=True)
    assert rep.feasible, rep.violations
    _, _, qd, _, _ = res.trajectory.sample(DT)
    assert np.all(np.linalg.norm(qd[1:-1], axis=1) > 0.0)


def test_online_bug2_holds_task_space_limits(online_bug2):
    """With a tool-speed limit at 60 % of the unlimited run's peak tool speed (by FK finite differences), the online
    run slows down until the verifier passes it, and says so; the peak tool speed is then within 0.1 % under it."""
    from planner.limits import TaskLimits

    robot, motion, limits, res = online_bug2
    t, q, *_ = res.trajectory.sample(DT)
    peak = float(np.max(np.linalg.norm(np.diff(robot.tool_positions(q), axis=0), axis=1) / DT))
    slow = Limits.from_robot(robot, TaskLimits(tool_speed=0.6 * peak))
    ctx = PlanContext(robot, motion, slow, robot.payload, options={"ruckig_online": {"sensing_range": 0.15}})
    got = RuckigOnline().plan(ctx)
    assert got.status.value == "ok", got.message
    assert "task-space limits" in got.message
    rep = verify(got.trajectory, robot, slow, robot.payload, motion, judge_jerk=True)
    assert rep.feasible, rep.violations
    _, q2, *_ = got.trajectory.sample(DT)
    speed = np.linalg.norm(np.diff(robot.tool_positions(q2), axis=0), axis=1) / DT
    assert speed.max() <= 0.6 * peak * 1.001
