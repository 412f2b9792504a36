"""topp_jerk against the verifier, against toppra (lower bound) and ruckig (uniform limits), and closed forms."""

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import PPoly

import planner
from planner.errors import SolverError
from planner.limits import Limits
from planner.paths.motion import free_motion, ik_waypoints, line_motion
from planner.problem import limits_for
from planner.solve import build_motion
from planner.timing import PlanContext, Status, get_planner, jerk_scp, jerk_time
from planner.trajectory import PathSegment
from planner.verify import verify

M = np.array([(0, 0.3, 0.45), (0, 0.8, 0.45), (0, 0.55, 0.6), (0, 0.8, 0.7), (0, 0.3, 0.7)], float)
TORQUE = [10, 33, 15, 5, 5]  # m_line_torque's bounds in [N m]
PAYLOAD = 0.9
PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
BUG2 = ["bug2_pillar", "bug2_two_pillars", "bug2_arm_side"]  # arcs and lines around pillars, jerk-limited


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


@pytest.fixture(scope="module")
def motions(arm):
    Q, _, _ = ik_waypoints(arm, M, 0.0)
    line = line_motion(arm, M, 0.0)
    return {
        "m_line": (line, Limits.from_robot(arm)),
        "m_free": (free_motion(arm, Q, M), Limits.from_robot(arm)),
        "m_line_torque": (line, Limits.from_robot(arm, torque=TORQUE)),
        "m_line_blend": (line_motion(arm, M, 0.0, False, 0.01), Limits.from_robot(arm)),
        **{name: _problem_motion(name) for name in BUG2},
    }


def _problem_motion(name):
    problem = planner.load_problem(PROBLEMS / f"{name}.yaml")
    robot = problem.robot_model()
    return build_motion(problem, robot), limits_for(problem, robot)


def _plan(arm, motion, limits, name, **opts):
    return get_planner(name).plan(PlanContext(arm, motion, limits, PAYLOAD, 2.0, {name: opts}))


@pytest.fixture(scope="module")
def results(arm, motions):
    return {k: {n: _plan(arm, m, lim, n) for n in ("topp_jerk", "toppra", "ruckig")} for k, (m, lim) in motions.items()}


@pytest.mark.parametrize("problem", ["m_line", "m_free", "m_line_torque", "m_line_blend", *BUG2])
def test_m_problems_verified(arm, motions, results, problem):
    """On each M and Bug2 problem the 1 kHz verifier (jerk and path judged) finds no violation; the path error
    is toppra's."""
    motion, lim = motions[problem]
    res = results[problem]["topp_jerk"]
    assert res.status == Status.OK and res.follows_path and res.claims_jerk and res.trajectory.jerk_defined
    assert res.extras["fallback"] == []
    rep = verify(res.trajectory, arm, lim, PAYLOAD, motion, judge_jerk=True, judge_path=True, dt=1e-3)
    assert rep.feasible, rep.violations
    assert max(rep.max_vel_ratio, rep.max_acc_ratio, rep.max_jerk_ratio) <= 1 + 1e-6
    if lim.tau_max is not None:
        assert rep.max_torque_ratio <= 1 + 1e-6
    ref = verify(results[problem]["toppra"].trajectory, arm, lim, PAYLOAD, motion, judge_path=True)
    assert rep.path_error_m == pytest.approx(ref.path_error_m, abs=1e-6)


@pytest.mark.parametrize("problem", ["m_line", "m_free", "m_line_torque", "m_line_blend", *BUG2])
def test_duration_between_toppra_and_ruckig(results, problem):
    """The duration lies between toppra's (no jerk bound) and ruckig's (uniform limits), below it on curved paths."""
    d = {n: r.trajectory.duration for n, r in results[problem].items()}
    assert d["toppra"] < d["topp_jerk"] <= d["ruckig"] * (1 + 1e-9)
    if problem != "m_free":  # Cartesian lines, blends and arcs: the path's curvature varies along s
        assert d["topp_jerk"] < 0.8 * d["ruckig"]
    else:  # joint lines: q' is constant and the uniform limits are exact
        assert d["topp_jerk"] == pytest.approx(d["ruckig"], rel=1e-9)


def test_blend_within_reach_of_toppra_and_piecewise_ruckig(results):
    """On the blended M (2 mm corner radii) topp_jerk takes < 2 toppra times, and ruckig cut into pieces with
    their own limits (one uniform set took ~300 s) stays within 1.5 topp_jerk times."""
    d = {n: r.trajectory.duration for n, r in results["m_line_blend"].items()}
    assert d["topp_jerk"] < 2 * d["toppra"]
    assert d["topp_jerk"] < d["ruckig"] <= 1.5 * d["topp_jerk"]


def test_scp_on_joint_line_matches_closed_form(arm):
    """The SCP alone on a 1 rad move (2 rad/s, 7 rad/s^2, 50 rad/s^3) is within 0.3% of v/a + a/j + d/v."""
    motion = free_motion(arm, np.array([[0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0]]))
    res = _plan(arm, motion, Limits.from_robot(arm), "topp_jerk", exact_joint_lines=False)
    assert res.extras["method"] == ["scp"]
    exact = 2 / 7 + 7 / 50 + 1 / 2
    assert exact <= res.trajectory.duration <= exact * 1.003


@pytest.mark.parametrize("problem", ["m_line", "m_free"])
def test_huge_jerk_limit_approaches_toppra(arm, motions, results, problem):
    """With j = 1e6 rad/s^3 the duration comes within 1% of toppra's."""
    motion, _ = motions[problem]
    lim = Limits.from_robot(arm, jerk=1e6)
    res = _plan(arm, motion, lim, "topp_jerk", exact_joint_lines=False)
    assert verify(res.trajectory, arm, lim, PAYLOAD, motion, judge_jerk=True, judge_path=True).feasible
    assert res.trajectory.duration == pytest.approx(results[problem]["toppra"].trajectory.duration, rel=1e-2)


def test_tight_jerk_limit_still_feasible(arm, motions):
    """With j = 1 rad/s^3 (uniform limits get slow) the result is feasible and no slower than ruckig's."""
    motion, _ = motions["m_line"]
    lim = Limits.from_robot(arm, jerk=1.0)
    res = _plan(arm, motion, lim, "topp_jerk")
    rep = verify(res.trajectory, arm, lim, PAYLOAD, motion, judge_jerk=True, judge_path=True)
    assert res.status == Status.OK and rep.feasible, rep.violations
    assert res.trajectory.duration < _plan(arm, motion, lim, "ruckig").trajectory.duration


def test_fallback_to_ruckig_when_the_qps_fail(arm, motions, monkeypatch):
    """When every QP back-end fails the segment falls back to ruckig's feasible solution and says so."""
    def broken(*args, **kwargs):
        raise SolverError("QP back-end down (test)")

    monkeypatch.setattr(jerk_scp, "solve_qp", broken)
    motion, lim = motions["m_line"]
    one = type(motion)(motion.segments[:1], motion.joint_waypoints[:2], motion.cart_waypoints[:2],
                       motion.waypoint_tol[:2], None, (0, 1))
    res = _plan(arm, one, lim, "topp_jerk")
    assert res.status == Status.OK and res.extras["fallback"] == [1] and "fell back to ruckig" in res.message
    assert verify(res.trajectory, arm, lim, PAYLOAD, one, judge_jerk=True).feasible


def test_not_applicable_without_jerk_limit(arm, motions):
    """topp_jerk applies only when a jerk limit is given."""
    motion, lim = motions["m_line"]
    ctx = PlanContext(arm, motion, Limits.from_robot(arm), PAYLOAD)
    assert get_planner("topp_jerk").applies(ctx)
    no_jerk = Limits(lim.q_min, lim.q_max, lim.v_max, lim.a_max, None, None)
    assert not get_planner("topp_jerk").applies(PlanContext(arm, motion, no_jerk, PAYLOAD))


def test_interval_times_against_quadrature():
    """The closed-form interval time of a quadratic x(s) matches adaptive quadrature to 1e-9, near rest and flat too."""
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(300):
        h = 10 ** rng.uniform(-5, -1)
        near_rest = rng.random() < 0.3
        x0, x1 = rng.uniform(0, 1e-6 if near_rest else 1.0), rng.uniform(0, 1)
        if rng.random() < 0.2:
            x1 = x0 * (1 + 1e-3 * rng.normal())  # a flat chord: the curvature alone
        y0 = rng.uniform(0 if near_rest else -5, 5)
        y1 = 2 * (x1 - x0) / h - y0  # the trapezoid rule of the quadratic
        c = 0.5 * (y1 - y0) / h
        xs = lambda s: x0 + y0 * s + c * s**2  # noqa: E731
        low = min(xs(s) for s in np.linspace(0, h, 201)[1:-1])
        if low <= 0 or (low < min(x0, x1) and low < 1e-3 * max(x0, x1)):
            continue  # the profile (nearly) stops inside the interval
        # s = w^2 removes the near-singularity of 1 / sqrt(x) at a rest end
        ref, _ = quad(lambda w: 2 * w / np.sqrt(xs(w * w)), 0, np.sqrt(h), limit=400, epsabs=1e-15, epsrel=1e-12)
        got = jerk_time.interval_times(np.array([x0, x1]), np.array([y0, y1]), np.array([h]))[0]
        assert got == pytest.approx(ref, rel=1e-9)
        checked += 1
    assert checked > 100


def test_time_scaling_is_exact():
    """Slowing s(t) by k divides s_dot, s_ddot, s_dddot by k, k^2, k^3 at corresponding times."""
    rng = np.random.default_rng(3)
    p = PPoly(rng.normal(size=(6, 4)), np.array([0.0, 0.3, 0.7, 1.2, 2.0]))
    k = 1.37
    q = jerk_time.time_scaled(p, k)
    t = np.linspace(0, 2.0, 17)
    for nu in range(4):
        assert np.allclose(q(t * k, nu), p(t, nu) / k**nu)


def test_s_of_t_is_a_quintic_path_segment(results):
    """Every SCP segment is a PathSegment whose s(t) is a PPoly of degree 5 running over the whole path."""
    for seg in results["m_line"]["topp_jerk"].trajectory.segments:
        assert isinstance(seg, PathSegment) and seg.s_of_t.c.shape[0] == 6
        assert seg.s_of_t(seg.duration) == pytest.approx(seg.path.length, abs=1e-9)


def _rest_to_rest(d, v, a, j):
    """Minimum time of a 1-DoF rest-to-rest move of length d under |v|, |a|, |j| bounds, in closed form."""
    if v * j >= a * a:  # the acceleration bound can be reached before the velocity bound
        if d >= v * (v / a + a / j):
            return d / v + v / a + a / j  # cruise at v
        tj = a / j
        if d >= 2 * a * tj * tj:  # a reached, v not: d = a (ta^2 + 3 tj ta + 2 tj^2)
            ta = (-3 * tj + np.sqrt(tj * tj + 4 * d / a)) / 2
            return 4 * tj + 2 * ta
    else:  # v is reached by jerk alone
        tj = np.sqrt(v / j)
        if d >= 2 * v * tj:
            return d / v + 2 * tj
    return 4 * np.cbrt(d / (2 * j))  # jerk phases only


@pytest.mark.parametrize("d", [0.02, 0.3, 1.0])
def test_scp_rest_to_rest_against_closed_form(arm, d):
    """The SCP on a 1-joint move (2 rad/s, 7 rad/s^2, 50 rad/s^3) of 0.02 rad (jerk phases only), 0.3 rad
    (acceleration reached, velocity not) and 1 rad (cruise) is within 0.3% above the closed-form minimum time,
    and the verifier at 1 kHz passes it."""
    motion = free_motion(arm, np.array([[0, 0, 0, 0, 0], [d, 0, 0, 0, 0]]))
    lim = Limits.from_robot(arm)
    res = _plan(arm, motion, lim, "topp_jerk", exact_joint_lines=False)
    assert res.extras["method"] == ["scp"]
    exact = _rest_to_rest(d, 2.0, 7.0, 50.0)
    assert exact * (1 - 1e-9) <= res.trajectory.duration <= exact * 1.003
    assert verify(res.trajectory, arm, lim, PAYLOAD, motion, judge_jerk=True, dt=1e-3).feasible


def test_closed_form_reference_is_right():
    """The closed form itself: 1 rad at (2, 7, 50) is v/a + a/j + d/v; a pure jerk move of d takes 4 (d / 2j)^(1/3)
    and reaches no bound; the middle case is continuous with both neighbours."""
    assert _rest_to_rest(1.0, 2, 7, 50) == pytest.approx(2 / 7 + 7 / 50 + 1 / 2)
    assert _rest_to_rest(0.02, 2, 7, 50) == pytest.approx(4 * (0.02 / 100) ** (1 / 3))
    tj = 7 / 50
    for edge in (2 * 7 * tj * tj, 2 * (2 / 7 + tj)):  # where a is first reached, where v is first reached
        assert _rest_to_rest(edge * (1 - 1e-9), 2, 7, 50) == pytest.approx(_rest_to_rest(edge * (1 + 1e-9), 2, 7, 50))


def test_working_set_gives_the_full_qps_solution():
    """A QP with 600 random 4-column rows, solved on a working set grown from the rows near the start, has the
    solution OSQP finds with every row (to its 1e-5 tolerance), and violates no row."""
    from planner.timing.jerk_profile import ConstraintRows
    from planner.timing.qp import solve_qp

    rng = np.random.default_rng(11)
    n, m = 24, 600
    cols = np.sort(np.array([rng.choice(n, 4, replace=False) for _ in range(m)]), axis=1)
    rows = ConstraintRows(cols, rng.normal(size=(m, 4)), -rng.uniform(0.1, 1.0, m), rng.uniform(0.1, 1.0, m))
    diag, off = rng.uniform(0.5, 1.0, n), rng.uniform(-0.2, 0.2, n - 1)
    q = rng.normal(size=n) * 5  # the unconstrained optimum lies far outside: many rows bind
    P = jerk_scp._upper_band(diag, off)
    assert np.allclose(P.scipy().toarray(), np.triu(np.diag(diag) + np.diag(off, 1) + np.diag(off, -1)))
    import scipy.sparse as sp

    qp = (P, q, sp.csc_matrix(np.zeros((0, n))), np.zeros(0))
    lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
    x = jerk_scp._working_set("piqp", qp, rows, lb, ub, np.zeros(n), 0.05)
    ref = solve_qp("osqp", P.scipy(), q, qp[2], qp[3], rows.matrix(n).tocsc(), rows.lo, rows.up, lb, ub, np.zeros(n))
    assert np.min(rows.slack(x)) > -1e-7
    assert np.sum(rows.slack(ref) < 1e-4) > 5  # the test binds rows
    assert np.allclose(x, ref, atol=1e-3 * np.abs(ref).max())


def test_csc_matrices_match_scipy():
    """qp.Csc built from rows, from triplets and stacked holds the same matrix as scipy's own constructors."""
    import scipy.sparse as sp

    from planner.timing.qp import Csc

    rng = np.random.default_rng(5)
    m, n = 40, 12
    cols = np.array([rng.choice(n, 4, replace=False) for _ in range(m)])
    vals = rng.normal(size=(m, 4))
    ref = sp.csr_matrix((vals.ravel(), cols.ravel(), np.arange(0, 4 * m + 1, 4)), shape=(m, n)).toarray()
    a = Csc.from_rows(cols, vals, n)
    assert np.array_equal(a.scipy().toarray(), ref)
    assert all(np.all(np.diff(a.indices[a.indptr[j]:a.indptr[j + 1]]) > 0) for j in range(n))  # rows sorted
    r, c = np.nonzero(ref)
    perm = rng.permutation(len(r))
    b = Csc.from_coo((m, n), r[perm], c[perm], ref[r, c][perm])
    assert np.array_equal(b.indptr, a.indptr) and np.array_equal(b.indices, a.indices)
    stacked = b.vstack(a)
    assert np.array_equal(stacked.scipy().toarray(), np.vstack([ref, ref]))
    assert np.array_equal(stacked.indptr, sp.vstack([b.scipy(), a.scipy()], format="csc").indptr)
    wide = 40_000  # beyond 16-bit column numbers: the other sort key
    cols_w = cols * (wide // n)
    ref_w = sp.csr_matrix((vals.ravel(), cols_w.ravel(), np.arange(0, 4 * m + 1, 4)), shape=(m, wide)).tocsc()
    w = Csc.from_rows(cols_w, vals, wide)
    assert np.array_equal(w.indptr, ref_w.indptr) and np.array_equal(w.indices, ref_w.indices)
    assert np.array_equal(w.data, ref_w.data)


def test_project_is_the_orthogonal_projection_onto_the_equalities(arm, motions):
    """JerkProfile.project returns v - A'(AA')^-1 A v (dense numpy least squares): the equalities hold, and the
    change is orthogonal to their null space."""
    from planner.timing.jerk_grid import jerk_grid
    from planner.timing.jerk_profile import MARGIN, JerkProfile

    motion, lim = motions["m_line"]
    path = motion.segments[1]
    prof = JerkProfile(path, lim, arm, PAYLOAD, jerk_grid(path, lim, 20), MARGIN)
    A = prof.eq.matrix(prof.nv).toarray()
    v = np.random.default_rng(3).normal(size=prof.nv)
    ref = v - A.T @ np.linalg.solve(A @ A.T, A @ v)
    out = prof.project(v)
    assert np.allclose(out, ref, rtol=0, atol=1e-12 * np.abs(v).max())
    assert np.abs(A @ out).max() < 1e-12 * np.abs(A).max() * np.abs(v).max()
