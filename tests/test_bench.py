"""The benchmark's pieces on tiny inputs: cases, methods, rows, CSV, header, report text (no timings asserted)."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

import planner
from planner.bench.aggregate import aggregate
from planner.bench.cases import Case, random_case, random_waypoints, torque_bounds, with_torque
from planner.bench.convergence import convergence_rows
from planner.bench.machine import PACKAGES, cpu_model, machine_info, package_versions
from planner.bench.methods import (
    FIXED,
    FIXED_TORQUE,
    README,
    README_TORQUE,
    knots,
    methods_for,
    pinocchio_model,
    run_method,
)
from planner.bench.micro import ruckig_us_per_calc
from planner.bench.quality import case_rows, run_case
from planner.bench.reading import reading
from planner.bench.report import to_markdown
from planner.bench.scaling import write_problems
from planner.bench.table import COLUMNS, Row, one, to_csv
from planner.limits import Limits
from planner.paths.motion import free_motion
from planner.verify import verify


@pytest.fixture(scope="module")
def arm():
    return planner.load_robot("lynxmotion")


@pytest.fixture(scope="module")
def one_random(arm):
    """Random path 0 through every method, once, with a coarse optimum."""
    return run_case(random_case(0, robot=arm), repeats=1, n_max=800)


def _short_case(arm, torque: bool = False) -> Case:
    Q = np.array([[0.2, -0.4, 0.6, -0.3, 0.1], [-0.6, 0.5, -0.2, 0.4, -0.5]])
    lim = Limits.from_robot(arm, velocity=2.0, acceleration=7.0)
    case = Case("short", "random", arm, free_motion(arm, Q), lim, arm.payload)
    if torque:
        base = run_method("toppra", case).trajectory
        rep = verify(base, arm, lim, arm.payload)
        case = with_torque(case, torque_bounds(case, rep.sizing.peak_torque))
    return case


def test_machine_header_names_cpu_cores_and_versions():
    """The header reads the CPU model, the core count and each package's version (numpy's equals numpy.__version__)."""
    info = machine_info()
    assert info["cpu"] == cpu_model() and info["cpu"]
    assert info["cores"] >= 1 and 1 <= info["usable_cores"] <= info["cores"]
    assert info["python"].split()[-1].count(".") == 2
    versions = package_versions()
    assert list(versions) == list(PACKAGES)
    assert versions["numpy"] == np.__version__
    assert versions["planner"] == planner.__version__
    assert versions["pinocchio"] != "not installed"


def test_csv_has_the_contract_columns_and_round_trips():
    """benchmarks.csv starts with section, case, method, metric, value, ratio, ratio_to; values read back equal."""
    rows = [Row("quality", "m_line", "toppra", "duration_s", 3.1189, None, ""),
            Row("solve_time", "m_line", README, "solve_ms", 80.0, 0.45, "toppra"),
            Row("micro", "x", "verify", "verify_ms_per_traj_s", float("nan"))]
    parsed = list(csv.reader(io.StringIO(to_csv(rows))))
    assert parsed[0] == COLUMNS == ["section", "case", "method", "metric", "value", "ratio", "ratio_to"]
    assert float(parsed[1][4]) == 3.1189 and parsed[1][5] == ""
    assert float(parsed[2][5]) == 0.45 and parsed[2][6] == "toppra"
    assert parsed[3][4] == ""


def test_random_waypoints_are_seeded_and_spread():
    """Random waypoints are reproducible, within [-1.5, 1.5] rad and at least 0.3 rad apart."""
    a = random_waypoints(np.random.default_rng([1, 2]))
    b = random_waypoints(np.random.default_rng([1, 2]))
    np.testing.assert_array_equal(a, b)
    assert a.shape == (5, 5) and np.all(np.abs(a) <= 1.5)
    assert np.all(np.linalg.norm(np.diff(a, axis=0), axis=1) >= 0.3)


def test_every_method_on_one_random_path(one_random):
    """Every method returns a trajectory; baselines take 2 s per segment; (b) starts and ends on the waypoints."""
    res = one_random
    Q = res.case.motion.joint_waypoints
    assert set(res.runs) == set(methods_for(res.case))
    assert {README, FIXED} <= set(res.runs) and README_TORQUE not in res.runs
    for m, run in res.runs.items():
        assert run.ok, (m, run.message)
        assert res.reports[m].duration_s > 0
    for m in ("lspb", "cubic", "spline"):
        assert res.runs[m].trajectory.duration == pytest.approx(2.0 * (len(Q) - 1))
    q, qd, *_ = res.runs[README].trajectory.evaluate(np.array([0.0, res.runs[README].trajectory.duration]))
    np.testing.assert_allclose(q, Q[[0, -1]], atol=1e-9)
    np.testing.assert_allclose(qd, 0.0, atol=1e-9)
    assert res.reports["toppra"].feasible
    assert res.optimum is not None and res.optimum.duration_s <= res.reports["toppra"].duration_s * (1 + 1e-9)


def test_case_rows_ratios_are_against_the_named_peer(one_random):
    """Each duration ratio equals the method's duration over ours; each gap is duration / optimum - 1."""
    rows = case_rows(one_random)
    ours = one(rows, case="rand00", method="toppra", metric="duration_s").value
    opt = one(rows, case="rand00", method="optimum", metric="duration_s").value
    for r in (r for r in rows if r.metric == "duration_s" and r.method not in ("toppra", "optimum")):
        assert r.ratio_to == "toppra" and r.ratio == pytest.approx(r.value / ours)
    for r in (r for r in rows if r.metric == "gap_to_optimum_pct"):
        d = one(rows, case="rand00", method=r.method, metric="duration_s").value
        assert r.value == pytest.approx(100 * (d / opt - 1))
    for r in (r for r in rows if r.metric.startswith("max_")):
        assert r.ratio == r.value and r.ratio_to == "limit"


def test_torque_twin_bounds_lie_between_gravity_and_peak(arm):
    """Torque bounds hold the arm (above the static gravity torque along the path) and are active (below the peak)."""
    case = random_case(3, robot=arm)
    rep = verify(run_method("toppra", case).trajectory, arm, case.limits, case.payload)
    peak = np.array(rep.sizing.peak_torque)
    tau = torque_bounds(case, peak)
    q = np.vstack([p.eval(np.linspace(0, p.length, 201)) for p in case.motion.segments])
    g = np.abs(arm.gravity_torque(q, case.payload)).max(axis=0)
    loaded = peak > 0.1
    assert np.all(tau[loaded] > g[loaded]) and np.all(tau[loaded] < peak[loaded])
    assert with_torque(case, tau).torque and not case.torque


def test_pinocchio_model_matches_our_dynamics(arm):
    """(c)'s inverse dynamics, Pinocchio's rnea on the model-file parameters, equals ours to 1e-9 N m."""
    import pinocchio as pin

    model = pinocchio_model(arm, arm.payload)
    data = model.createData()
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, qd, qdd = rng.uniform(-1.5, 1.5, 5), rng.uniform(-2, 2, 5), rng.uniform(-7, 7, 5)
        np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd), arm.inverse_dynamics(q, qd, qdd, arm.payload),
                                   atol=1e-9)


def test_readme_torque_forms_on_a_short_torque_case(arm):
    """(c) and (c') run on a torque-bounded joint line; the verifier reports their torque ratio."""
    case = _short_case(arm, torque=True)
    assert methods_for(case)[-1] == FIXED_TORQUE and README_TORQUE in methods_for(case)
    for m in (README_TORQUE, FIXED_TORQUE):
        run = run_method(m, case)
        assert run.ok, run.message
        rep = verify(run.trajectory, arm, case.limits, case.payload, case.motion, judge_path=True)
        assert rep.max_torque_ratio is not None and math.isfinite(rep.max_torque_ratio)


def test_knots_of_a_joint_line_are_its_ends(arm):
    """toppra's spline for a joint line goes through its two ends at s = 0 and s = length."""
    path = _short_case(arm).motion.segments[0]
    s, q = knots(path)
    np.testing.assert_allclose(s, [0.0, path.length])
    np.testing.assert_allclose(q, [path.q0, path.q1])


def test_convergence_on_a_joint_line_reaches_the_trapezoid(arm):
    """On a joint line the grid sweep's durations approach the optimum, and grid points are N + 1."""
    case = _short_case(arm)
    rows = convergence_rows("line", case.motion.segments[0], case.limits, arm, arm.payload, [50, 100], 1, 800)
    for n in (50, 100, 400):
        assert one(rows, method=f"toppra N={n}", metric="grid_points").value == n + 1
        assert one(rows, method=f"toppra N={n}", metric="duration_s").ratio == pytest.approx(1.0, abs=2e-3)
    assert one(rows, method="toppra N=400", metric="solve_ms").ratio == 1.0


def test_ruckig_timing_piece_runs():
    """The Ruckig timing returns a positive time per call and the share of calls that worked."""
    us, share = ruckig_us_per_calc(50, batches=2)
    assert us > 0 and 0 < share <= 1


def test_generated_batch_problems_are_valid(tmp_path):
    """The batch section's problem files load and name the planners cubic and toppra."""
    files = write_problems(tmp_path, 3)
    for f in files:
        p = planner.load_problem(f)
        assert p.task.kind == "free" and p.planners == ["cubic", "toppra"]
        assert 2 <= len(p.task.joint_waypoints) <= 3


def _synthetic(method_ratio: dict[str, tuple[float, float]], case: str) -> list[Row]:
    """Rows of one case: method -> (duration, max acceleration ratio)."""
    rows = []
    for m, (d, a) in method_ratio.items():
        rows += [Row("quality", case, m, "ok", 1.0), Row("quality", case, m, "duration_s", d, d / 3.0, "toppra"),
                 Row("quality", case, m, "max_vel_ratio", 0.9, 0.9, "limit"),
                 Row("quality", case, m, "max_acc_ratio", a, a, "limit"),
                 Row("quality", case, m, "feasible", float(a <= 1.0)),
                 Row("solve_time", case, m, "solve_ms", 10.0 if m == "toppra" else 20.0, 2.0, "toppra")]
    return rows


def test_reading_states_what_the_rows_show():
    """Counts and overshoots in the reading are the ones in the rows: (b) over on 1/2 by 10%, ours feasible on 2/2."""
    rows = (_synthetic({"toppra": (3.0, 0.9999), README: (2.99, 1.10)}, "rand00")
            + _synthetic({"toppra": (3.0, 0.9999), README: (2.99, 0.95)}, "rand01"))
    rows += aggregate(rows, "random", ["rand00", "rand01"], README)
    text = " ".join(reading(rows))
    assert "(b) overshoots on 1/2, by up to 10.0% in acceleration (rand00)" in text
    assert "our toppra is feasible on 2/2, and on 1/1 of the paths where (b) overshoots" in text
    assert "we are ahead" in text  # (b) took 2x our time


def test_markdown_has_every_section_and_the_header():
    """The report names the CPU and has sections 1-5; a run with no rows still renders."""
    header = {"machine": machine_info(), "versions": package_versions(), "started": "now", "wall_s": 1.0,
              "sections_s": {"M problems": 1.0},
              "settings": {"quick": True, "repeats": 3, "budget_s": 0.3, "n_random": 0}}
    md = to_markdown([], header)
    for h in ("## Machine and versions", "## 1.", "## 2.", "## 3.", "## 4.", "## 5."):
        assert h in md
    assert machine_info()["cpu"] in md and "--quick" in md


def test_speed_rows_put_each_solver_beside_its_peer():
    """Issue 13's solver rows: toppra over stock toppra, topp_jerk per segment over toppra's, ruckig over topp_jerk."""
    from planner.bench.speed import solver_rows, speed_table

    rows = [Row("solve_time", "m_line", "toppra", "solve_ms", 40.0), Row("solve_time", "m_line", "toppra_readme",
            "solve_ms", 16.0), Row("solve_time", "m_line", "topp_jerk", "solve_ms", 120.0),
            Row("quality", "m_line_blend", "ruckig", "duration_s", 5.5),
            Row("quality", "m_line_blend", "topp_jerk", "duration_s", 4.0)]
    got = {(r.case, r.method): r for r in solver_rows(rows, {"m_line": 4})}
    assert got[("m_line", "toppra")].ratio == pytest.approx(2.5)
    assert got[("m_line per segment", "topp_jerk")].value == pytest.approx(30.0)
    assert got[("m_line per segment", "topp_jerk")].ratio == pytest.approx(3.0)
    assert got[("m_line_blend", "ruckig")].ratio == pytest.approx(1.375)
    assert ("m_line_torque per segment", "topp_jerk") not in got
    assert "| m_line_blend (ruckig) | 5.5 s | 1.38x | topp_jerk |" in speed_table(list(got.values()))
