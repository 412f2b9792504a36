"""Planners against closed forms, against each other, and through the independent verifier."""

from dataclasses import replace

import numpy as np
import pytest

import planner
from planner.limits import Limits
from planner.paths.motion import free_motion, ik_waypoints, line_motion
from planner.timing import PlanContext, get_planner
from planner.timing.lspb import lspb_1d
from planner.verify import verify

M = np.array([(0, 0.3, 0.45), (0, 0.8, 0.45), (0, 0.55, 0.6), (0, 0.8, 0.7), (0, 0.3, 0.7)], float)


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


def _one_rad(arm):
    return free_motion(arm, np.array([[0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0]]))


def _plan(arm, motion, name, limits=None, T=2.0, payload=0.9, **opts):
    ctx = PlanContext(arm, motion, limits or Limits.from_robot(arm), payload, T, {name: opts})
    return get_planner(name).plan(ctx)


def test_toppra_one_rad_trapezoid(arm):
    """A 1 rad rest-to-rest move at 2 rad/s and 7 rad/s^2 takes 1/2 + 2/7 s (the trapezoid) within 0.1%."""
    res = _plan(arm, _one_rad(arm), "toppra")
    assert res.trajectory.duration == pytest.approx(0.5 + 2 / 7, rel=1e-3)


def test_ruckig_infinite_jerk_is_the_trapezoid(arm):
    """Ruckig with an unbounded jerk gives the same 1/2 + 2/7 s."""
    res = _plan(arm, _one_rad(arm), "ruckig", Limits.from_robot(arm, jerk=1e9))
    assert res.trajectory.duration == pytest.approx(0.5 + 2 / 7, rel=1e-3)


def test_ruckig_jerk_limited_closed_form(arm):
    """With a jerk limit j the 1 rad move takes v/a + a/j + d/v (acceleration and velocity limits reached)."""
    res = _plan(arm, _one_rad(arm), "ruckig", Limits.from_robot(arm, jerk=50.0))
    assert res.trajectory.duration == pytest.approx(2 / 7 + 7 / 50 + 1 / 2, rel=1e-6)


def _min_feasible_time(arm, motion, name, lo=0.3, hi=2.0, iters=40):
    """The shortest segment time of baseline ``name`` that the verifier passes, by bisection on [lo, hi].

    Free motions do not judge the Cartesian path, so its (costly) deviation is not computed here.
    """
    lim = Limits.from_robot(arm)
    motion = replace(motion, reference=None)
    assert verify(_plan(arm, motion, name, T=hi).trajectory, arm, lim, 0.9, motion).feasible, (name, hi)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        rep = verify(_plan(arm, motion, name, T=mid).trajectory, arm, lim, 0.9, motion)
        lo, hi = (lo, mid) if rep.feasible else (mid, hi)
    return hi


def test_cubic_minimum_time(arm):
    """The shortest cubic the verifier passes for 1 rad is sqrt(6/7) = 0.926 s (peak acceleration 6/T^2)."""
    assert _min_feasible_time(arm, _one_rad(arm), "cubic") == pytest.approx(np.sqrt(6 / 7), rel=1e-3)


def test_lspb_closed_form_and_signs():
    """LSPB reaches its end, respects t_b from Craig's formula, and handles negative and zero moves."""
    for d in (1.0, -0.7, 0.0):
        p = lspb_1d(0.2, 0.2 + d, 2.0)
        assert p(2.0) == pytest.approx(0.2 + d) and p(0.0) == pytest.approx(0.2)
        assert p(0.0, 1) == 0 and abs(p(2.0, 1)) < 1e-12
        if d:
            a = 4 / 3 * 4 * abs(d) / 4.0
            tb = 1.0 - np.sqrt(a * a * 4 - 4 * a * abs(d)) / (2 * a)
            assert tb == pytest.approx(0.5)  # the seed's Listing 4 blend time at the default factor
            assert p(0.25, 2) == pytest.approx(np.sign(d) * a)
            assert p(1.0, 1) == pytest.approx(d / (2.0 - tb))


def _random_free(arm, rng, k=5):
    Q = rng.uniform(arm.q_min * 0.6, arm.q_max * 0.6, size=(k, 5))
    return free_motion(arm, Q)


def test_toppra_never_slower_than_a_feasible_baseline(arm):
    """On seeded random 5-waypoint paths, no baseline the verifier passes, squeezed to its shortest, beats toppra.

    ``lspb`` and ``cubic`` rest at every waypoint, so their shortest is each segment squeezed to its own
    minimum feasible time (bisected on the verifier's verdict); ``spline`` keeps its velocity across the
    waypoints, so one segment time for all is bisected.
    """
    rng = np.random.default_rng(7)
    for _ in range(3):
        m = _random_free(arm, rng)
        t_opt = _plan(arm, m, "toppra").trajectory.duration
        Q = m.joint_waypoints
        for name in ("lspb", "cubic"):
            best = sum(_min_feasible_time(arm, free_motion(arm, Q[i:i + 2]), name, lo=0.05, hi=10.0, iters=16)
                       for i in range(len(Q) - 1))
            assert t_opt <= best, name
        best = (len(Q) - 1) * _min_feasible_time(arm, m, "spline", lo=0.05, hi=10.0, iters=16)
        assert t_opt <= best, "spline"


def test_toppra_converges_and_passes_the_verifier(arm):
    """On Cartesian lines toppra's duration decreases and converges with the grid; each result is feasible."""
    m = line_motion(arm, M[:3], 0.0)
    lim = Limits.from_robot(arm)
    ds = []
    for n in (400, 800, 1600, 3200):
        res = _plan(arm, m, "toppra", grid=n)
        assert verify(res.trajectory, arm, lim, 0.9, m, judge_path=True).feasible
        ds.append(res.trajectory.duration)
    steps = np.diff(ds)
    assert np.all(steps <= 1e-9) and abs(steps[-1]) < abs(steps[0])
    assert abs(steps[-1]) / ds[-1] < 5e-4  # converged in the sense: the last doubling changes < 0.05%
    assert (ds[0] - ds[-1]) / ds[-1] < 3e-3  # the default grid is within 0.3% of the converged duration


def test_torque_limited_toppra_is_feasible_and_slower(arm):
    """Random paths with torque bounds at 85% of the unconstrained peak: toppra slows down and passes the verifier."""
    rng = np.random.default_rng(11)
    for _ in range(3):
        m = _random_free(arm, rng, k=3)
        free = _plan(arm, m, "toppra")
        rep = verify(free.trajectory, arm, Limits.from_robot(arm), 0.9, m)
        peak = np.array(rep.sizing.peak_torque)
        t_, q, *_ = free.trajectory.sample(1e-2)
        static = np.abs(arm.gravity_torque(q, 0.9)).max(axis=0)
        bound = np.maximum(0.85 * peak, static * 1.05 + 0.5)
        lim = Limits.from_robot(arm, torque=bound)
        res = _plan(arm, m, "toppra", lim)
        rep = verify(res.trajectory, arm, lim, 0.9, m, judge_path=True)
        assert rep.feasible, rep.violations
        assert res.trajectory.duration >= free.trajectory.duration * (1 - 1e-9)


def test_ruckig_torque_scaling_meets_bounds(arm):
    """Ruckig scales its kinematic limits until the verifier's torque check passes, and says so."""
    Q, _, _ = ik_waypoints(arm, M[:3], 0.0)
    m = free_motion(arm, Q, M[:3])
    lim = Limits.from_robot(arm, torque=[10, 33, 15, 5, 5])
    res = _plan(arm, m, "ruckig", lim)
    rep = verify(res.trajectory, arm, lim, 0.9, m, judge_jerk=True, judge_path=True)
    assert rep.feasible, rep.violations
    assert "scaled" in res.message


@pytest.mark.parametrize("bounds", [[10, 33, 15, 5, 5], [12, 40, 20, 8, 8]])
def test_ruckig_torque_scale_is_the_largest_that_holds(arm, bounds):
    """The torque scale found for each segment holds the bounds at 2 kHz, and 1.001 times it does not (the
    search stops within 1e-4 of the boundary; checked against the definition, not the search)."""
    from planner.timing.ruckig_segment import ruckig_segment, torque_ratio

    Q, _, _ = ik_waypoints(arm, M[:3], 0.0)
    m = free_motion(arm, Q, M[:3])
    lim = Limits.from_robot(arm, torque=bounds)
    res = _plan(arm, m, "ruckig", lim)
    scaled = [(path, k) for path, k in zip(m.segments, res.extras["torque_scale"]) if k < 1.0]
    assert scaled
    for path, kappa in scaled:
        ok, _ = ruckig_segment(path, lim.scaled(kappa))
        over, _ = ruckig_segment(path, lim.scaled(kappa * 1.001))
        assert torque_ratio(ok, arm, lim, 0.9) <= 1.0
        assert torque_ratio(over, arm, lim, 0.9) > 1.0 - 1e-5


def test_paths_with_repeated_and_tiny_moves(arm):
    """Zero-length segments are skipped and a 1e-3 rad move is timed like the trapezoid's closed form."""
    q0 = np.zeros(5)
    q1 = q0.copy()
    q1[1] = 1e-3
    m = free_motion(arm, np.array([q0, q0, q1]))
    res = _plan(arm, m, "toppra")
    # 1e-3 rad never reaches 2 rad/s: bang-bang at 7 rad/s^2, T = 2 sqrt(d/a)
    assert res.trajectory.duration == pytest.approx(2 * np.sqrt(1e-3 / 7), rel=1e-3)
    assert verify(res.trajectory, arm, Limits.from_robot(arm), 0.9, m).feasible
    assert _plan(arm, m, "ruckig").trajectory.duration > 0
