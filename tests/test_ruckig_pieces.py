"""Ruckig on a path cut into pieces with their own limits (planner.timing.ruckig_pieces)."""

from pathlib import Path

import numpy as np
import pytest

import planner
from planner.timing.ruckig_pieces import change_distance, junction_speeds, state_to_state

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def _s_curve_distance(v0: float, v1: float, a: float, j: float, n: int = 200001) -> float:
    """Distance of the jerk-limited speed change v0 -> v1 (rest acceleration at both ends), integrated numerically."""
    dv = abs(v1 - v0)
    sign = 1.0 if v1 >= v0 else -1.0
    ap = min(a, np.sqrt(dv * j))  # peak acceleration
    t1, t2 = ap / j, max(0.0, dv / ap - ap / j)
    T = 2 * t1 + t2
    t = np.linspace(0.0, T, n)
    acc = sign * np.where(t < t1, j * t, np.where(t < t1 + t2, ap, j * (T - t)))
    vel = v0 + np.concatenate([[0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * np.diff(t))])
    assert abs(vel[-1] - v1) < 1e-6
    return float(np.sum(0.5 * (vel[1:] + vel[:-1]) * np.diff(t)))


@pytest.mark.parametrize("v0, v1, a, j", [(0.0, 1.0, 2.0, 10.0), (0.3, 0.1, 2.0, 10.0), (0.2, 0.25, 2.0, 10.0),
                                          (1.0, 0.0, 0.5, 50.0)])
def test_change_distance_matches_the_integrated_s_curve(v0, v1, a, j):
    """The closed-form distance of a speed change equals the numerically integrated S-curve."""
    assert change_distance(v0, v1, a, j) == pytest.approx(_s_curve_distance(v0, v1, a, j), rel=1e-6)


def test_junction_speeds_fit_every_piece():
    """After the forward-backward pass every piece is long enough for its speed change and both ends rest."""
    rng = np.random.default_rng(3)
    lengths = rng.uniform(0.001, 0.3, 12)
    bounds = np.column_stack([rng.uniform(0.05, 1.0, 12), rng.uniform(0.5, 3.0, 12), rng.uniform(5.0, 30.0, 12)])
    v = junction_speeds(lengths, bounds)
    assert v[0] == 0.0 and v[-1] == 0.0
    assert np.all(v[1:-1] <= np.minimum(bounds[:-1, 0], bounds[1:, 0]) + 1e-15)
    for i in range(12):
        assert change_distance(v[i], v[i + 1], bounds[i, 1], bounds[i, 2]) <= lengths[i] * (1 + 1e-9)
        s_t, v_low = state_to_state(0.0, v[i], lengths[i], v[i + 1], bounds[i])
        assert v_low >= -1e-9
        assert s_t(s_t.x[-1]) == pytest.approx(lengths[i], abs=1e-9)
        assert s_t(s_t.x[-1], 1) == pytest.approx(v[i + 1], abs=1e-9)
        t = np.linspace(0.0, s_t.x[-1], 2001)
        assert np.all(np.abs(s_t(t, 1)) <= bounds[i, 0] * (1 + 1e-9))
        assert np.all(np.abs(s_t(t, 2)) <= bounds[i, 1] * (1 + 1e-9))


def test_blended_m_line_within_1_5_of_topp_jerk_and_verified():
    """On the blended M, ruckig with pieces is verified feasible at 1 kHz (jerk judged) and within 1.5x topp_jerk."""
    problem = planner.load_problem(PROBLEMS / "m_line_blend.yaml")
    result = planner.solve(problem, planners=["ruckig", "topp_jerk"])
    ruck, jerk = result.outcomes["ruckig"], result.outcomes["topp_jerk"]
    assert ruck.feasible and jerk.feasible, ruck.report.violations
    assert ruck.report.jerk_judged and ruck.report.path_judged
    assert ruck.duration_s <= 1.5 * jerk.duration_s


def test_bounds_over_shares_equal_the_closed_forms():
    """The bounds of a path for many shares beta, their beta-independent part taken once, equal the closed forms
    of ruckig_.path_bounds and ruckig_pieces.piece_bounds computed afresh."""
    from planner.limits import Limits
    from planner.solve import build_motion
    from planner.timing.ruckig_motion import bounds_table
    from planner.timing.ruckig_pieces import _PieceTable, path_derivatives, piece_bounds, speed_scale

    problem = planner.load_problem(PROBLEMS / "m_line_blend.yaml")
    robot = problem.robot_model()
    motion = build_motion(problem, robot)
    limits = Limits.from_robot(robot)
    j = np.full(robot.n_joints, 200.0)
    limits = Limits(limits.q_min, limits.q_max, limits.v_max, limits.a_max, j_max=j)
    path = motion.segments[0]
    table = bounds_table(path, limits)
    s = np.linspace(0.0, path.length, 2001)
    d1, d2, d3 = (np.abs(path.eval(s, k)) for k in (1, 2, 3))
    seen = set()
    for beta in np.geomspace(1e-3, 1.0, 13):
        with np.errstate(divide="ignore", invalid="ignore"):
            sd = beta * np.min(np.where(d1 > 1e-12, limits.v_max / d1, np.inf))
            rem_a = limits.a_max - d2 * sd**2
            sdd = np.min(np.where(d1 > 1e-12, rem_a / d1, np.inf)) if np.all(rem_a > 0) else 0.0
            rem_j = j - d3 * sd**3 - 3 * d2 * sd * sdd
            sddd = np.min(np.where(d1 > 1e-12, rem_j / d1, np.inf)) if sdd > 0 and np.all(rem_j > 0) else 0.0
        assert table(beta) == (sd, sdd, sddd)
        seen.add((sdd > 0, sddd > 0))
    assert {(True, True), (True, False)} <= seen  # both outcomes of the jerk check met
    _, e1, e2, e3 = path_derivatives(path)
    w = speed_scale(e1, e2, e3, limits, j)
    a, b = 100, 400
    piece = _PieceTable(e1[a:b + 1], e2[a:b + 1], e3[a:b + 1], float(np.min(w[a:b + 1])), limits, j)
    for beta in (0.5, 0.8, 0.995):
        assert piece(beta) == piece_bounds(e1[a:b + 1], e2[a:b + 1], e3[a:b + 1], limits, j, beta)


def test_profile_duration_and_low_speed_read_without_the_ppoly():
    """On random state-to-state motions, including ones that overshoot and run backwards, the duration and
    lowest speed read off the Ruckig profile are the PPoly's end and the lowest speed sampled densely on it."""
    from planner.timing.ruckig_motion import profile_duration, profile_low_speed, profile_ppoly
    from planner.timing.ruckig_pieces import _state_profile

    rng = np.random.default_rng(8)
    backwards = 0
    for _ in range(60):
        bounds = (rng.uniform(0.2, 2.0), rng.uniform(0.5, 5.0), rng.uniform(5.0, 50.0))
        v0, v1 = rng.uniform(0.0, bounds[0], 2)
        profile = _state_profile(0.0, v0, rng.uniform(0.001, 0.5), v1, bounds)
        p = profile_ppoly(profile)
        assert profile_duration(profile) == p.x[-1]
        t = np.concatenate([np.linspace(0.0, p.x[-1], 20001), p.x])
        low = float(p(t, 1).min())
        assert profile_low_speed(profile) <= low + 1e-12
        assert profile_low_speed(profile) == pytest.approx(low, abs=1e-6)
        backwards += low < -1e-6
    assert backwards > 0  # some short pieces with fast ends do run backwards


def test_rest_to_rest_duration_is_the_motions_end():
    """The duration a beta search compares is the end of the 1-DoF rest-to-rest PPoly it finally keeps."""
    from planner.timing.ruckig_motion import rest_to_rest, rest_to_rest_duration

    rng = np.random.default_rng(9)
    for _ in range(30):
        length, v, a, j = rng.uniform(0.01, 2.0), rng.uniform(0.1, 2.0), rng.uniform(0.5, 7.0), rng.uniform(5.0, 100.0)
        assert rest_to_rest_duration(length, v, a, j) == rest_to_rest([0.0], [length], v, a, j).x[-1]
