"""Sections 1 and 2: every method on every case, verified at 1 kHz, and its solve time.

Rows per case and method: ``duration_s`` (ratio to our toppra), ``gap_to_optimum_pct`` (ratio
to the converged optimum), the verifier's ``max_vel_ratio``, ``max_acc_ratio``,
``max_torque_ratio`` (already ratios to the limit), ``feasible`` (1/0) and ``solve_ms`` (median
over the repeats, ratio to our toppra). Torque cases add ``torque_cost``: the solve time over
the same method's on the same path without torque bounds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from planner.bench.cases import Case, random_case, torque_bounds, with_torque
from planner.bench.methods import README, README_TORQUE, Run, methods_for, run_method
from planner.bench.optimum import Optimum, converged_duration
from planner.bench.table import Row, ratio
from planner.verify import Report, verify

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot

OURS = "toppra"


@dataclass
class CaseResult:
    """Runs, verifier reports and the optimum of one case."""

    case: Case
    runs: dict = field(default_factory=dict)
    reports: dict = field(default_factory=dict)
    verify_ms: dict = field(default_factory=dict)
    pass_ms: list = field(default_factory=list)
    optimum: Optimum | None = None


def run_case(case: Case, repeats: int, n_max: int, budget_s: float = 1.0) -> CaseResult:
    """Every method on ``case`` (up to ``repeats`` solves each), one verification each, and the optimum."""
    res = CaseResult(case)
    for m in methods_for(case):
        run = run_method(m, case, repeats, budget_s)
        res.runs[m] = run
        if run.trajectory is not None:
            t0 = time.perf_counter()
            res.reports[m] = verify(run.trajectory, case.robot, case.limits, case.payload, case.motion,
                                    judge_jerk=run.claims_jerk, judge_path=run.follows_path)
            res.verify_ms[m] = (time.perf_counter() - t0) * 1e3
    if OURS in res.runs:
        res.pass_ms = [one_pass_ms(case) for _ in range(min(repeats, 3))]
    res.optimum = converged_duration(case, n_max=n_max)
    return res


def one_pass_ms(case: Case) -> float:
    """Wall time in [ms] of one ``parameterize`` per segment on the ``toppra`` planner's grids (no self-check)."""
    from planner.paths.base import JointLine
    from planner.timing.toppra_ import grid_for, parameterize

    grids = [(p, grid_for(p, 100 if isinstance(p, JointLine) else 400)) for p in case.motion.segments
             if p.length > 1e-12]
    t0 = time.perf_counter()
    for i, (path, grid) in enumerate(grids):
        parameterize(path, case.limits, case.robot, case.payload, grid, i + 1)
    return (time.perf_counter() - t0) * 1e3


def random_pair(index: int, repeats: int, n_max: int, budget_s: float = 1.0,
                robot: SerialRobot | None = None) -> tuple[CaseResult, CaseResult | None]:
    """Random case ``index`` and its torque twin (bounds from our unconstrained toppra's peak torque)."""
    base = run_case(random_case(index, robot=robot), repeats, n_max, budget_s)
    rep = base.reports.get(OURS)
    if rep is None:
        return base, None
    twin = with_torque(base.case, torque_bounds(base.case, rep.sizing.peak_torque))
    return base, run_case(twin, repeats, n_max, budget_s)


def case_rows(res: CaseResult, base: CaseResult | None = None) -> list[Row]:
    """The rows of one case; ``base`` is the same path without torque bounds (for ``torque_cost``)."""
    rows: list[Row] = []
    name = res.case.name
    ours_rep: Report | None = res.reports.get(OURS)
    ours_run: Run | None = res.runs.get(OURS)
    opt = res.optimum
    if opt is not None:
        rows += [Row("quality", name, "optimum", "duration_s", opt.duration_s,
                     ratio(opt.duration_s, ours_rep.duration_s if ours_rep else None), OURS),
                 Row("quality", name, "optimum", "converged", float(opt.converged)),
                 Row("quality", name, "optimum", "last_change_pct", 100 * opt.last_change),
                 Row("quality", name, "optimum", "n_final", float(opt.n_final))]
        if opt.extrapolated_s is not None:
            rows.append(Row("quality", name, "optimum", "extrapolated_duration_s", opt.extrapolated_s,
                            ratio(opt.extrapolated_s, ours_rep.duration_s if ours_rep else None), OURS))
    for m, run in res.runs.items():
        rep = res.reports.get(m)
        rows.append(Row("quality", name, m, "ok", float(run.ok)))
        if rep is not None:
            d = rep.duration_s
            rows.append(Row("quality", name, m, "duration_s", d,
                            None if m == OURS else ratio(d, ours_rep.duration_s if ours_rep else None), OURS))
            if opt is not None:
                rows.append(Row("quality", name, m, "gap_to_optimum_pct", 100 * (d / opt.duration_s - 1),
                                d / opt.duration_s, "optimum"))
            rows += [Row("quality", name, m, "max_vel_ratio", rep.max_vel_ratio, rep.max_vel_ratio, "limit"),
                     Row("quality", name, m, "max_acc_ratio", rep.max_acc_ratio, rep.max_acc_ratio, "limit")]
            if rep.max_torque_ratio is not None:
                rows.append(Row("quality", name, m, "max_torque_ratio", rep.max_torque_ratio, rep.max_torque_ratio,
                                "limit"))
            rows.append(Row("quality", name, m, "feasible", float(rep.feasible)))
        if run.solve_ms:
            rows.append(Row("solve_time", name, m, "solve_ms", run.median_ms,
                            None if m == OURS else ratio(run.median_ms, ours_run.median_ms if ours_run else None),
                            "" if m == OURS else OURS))
    if res.pass_ms and ours_run is not None and ours_run.solve_ms:
        v = float(np.median(res.pass_ms))
        rows.append(Row("solve_time", name, OURS, "one_pass_ms", v, ratio(v, ours_run.median_ms), "toppra solve_ms"))
    if base is not None:
        for m, peer in ((OURS, OURS), (README_TORQUE, README)):
            if m in res.runs and peer in base.runs and res.runs[m].solve_ms:
                r = ratio(res.runs[m].median_ms, base.runs[peer].median_ms)
                rows.append(Row("solve_time", name, m, "torque_cost", r if r is not None else float("nan"), r,
                                f"{peer} on {base.case.name} (no torque bound)"))
    return rows
