"""``planner bench``: every section in one run, written to ``benchmarks.md`` and ``benchmarks.csv``."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from planner.bench.aggregate import aggregate, verify_cost
from planner.bench.cases import PROBLEMS_DIR, m_cases
from planner.bench.convergence import convergence_rows
from planner.bench.machine import machine_info, package_versions
from planner.bench.methods import README, README_TORQUE
from planner.bench.micro import end_to_end, ik_path_rows, ruckig_us_per_calc
from planner.bench.quality import case_rows, random_pair, run_case
from planner.bench.table import Row, ratio, to_csv


@dataclass(frozen=True)
class Settings:
    """How much a run measures.

    Attributes:
        n_random: Random free paths (each also with torque bounds).
        repeats: Solves per method and case (medians); after two, stop once ``budget_s`` [s] is spent.
        n_max: Largest N of the optimum's grid refinement.
        batch_problems: Generated problems per batch configuration.
        grid_sizes: N of the convergence sweep.
        ruckig_calls: Ruckig calculations timed.
        e2e_repeats: Runs of m_line end to end.
    """

    quick: bool
    n_random: int
    repeats: int
    budget_s: float
    n_max: int
    batch_problems: int
    grid_sizes: tuple
    ruckig_calls: int
    e2e_repeats: int


FULL = Settings(False, 50, 5, 1.0, 51200, 200, (50, 100, 200, 500, 1000, 2000, 5000), 100_000, 3)
QUICK = Settings(True, 8, 2, 0.2, 1600, 40, (50, 100, 200, 500, 1000, 2000), 10_000, 1)


def _say(msg: str) -> None:
    print(f"bench: {msg}", file=sys.stderr, flush=True)


class _Clock:
    """Wall time per section, kept in the header."""

    def __init__(self, say):
        self.say, self.times, self._name, self._t = say, {}, None, time.perf_counter()

    def section(self, name: str | None) -> None:
        now = time.perf_counter()
        if self._name is not None:
            self.times[self._name] = now - self._t
            self.say(f"{self._name}: {now - self._t:.1f} s")
        self._name, self._t = name, now


def measure(settings: Settings, say: Callable[[str], None] = _say) -> tuple[list[Row], dict]:
    """Run every section; the rows and the header (machine, versions, settings, wall time)."""
    from planner.robot import load_robot

    t_start = time.perf_counter()
    header: dict[str, Any] = {"machine": machine_info(), "versions": package_versions(), "settings": asdict(settings),
              "started": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}
    rows: list[Row] = []
    results = []
    clock = _Clock(say)

    clock.section("M problems")
    by_name = {}
    for case in m_cases():
        res = run_case(case, settings.repeats, settings.n_max, settings.budget_s)
        by_name[case.name] = res
        results.append(res)
        rows += case_rows(res, by_name.get("m_line") if case.name == "m_line_torque" else None)

    clock.section(f"{settings.n_random} random paths, with and without torque bounds")
    robot = load_robot("lynxmotion")
    plain, torque = [], []
    for i in range(settings.n_random):
        base, twin = random_pair(i, settings.repeats, settings.n_max, settings.budget_s, robot)
        results.append(base)
        rows += case_rows(base)
        plain.append(base.case.name)
        if twin is not None:
            results.append(twin)
            rows += case_rows(twin, base)
            torque.append(twin.case.name)
    per_path = list(rows)
    rows += aggregate(per_path, "random", plain, README) + aggregate(per_path, "random+tau", torque, README_TORQUE)

    clock.section("ruckig per calculation, verifier cost, m_line end to end, IK along a Panda line")
    us, worked = ruckig_us_per_calc(settings.ruckig_calls)
    seg_ms = [res.runs["toppra"].median_ms / len(res.case.motion.segments) for res in results
              if res.case.kind == "random" and "toppra" in res.runs]
    peer = float(np.median(seg_ms)) * 1e3 if seg_ms else None  # [us]
    rows += [Row("micro", f"{settings.ruckig_calls} random 5-DoF states", "ruckig", "us_per_calculate", us,
                 ratio(us, peer), "toppra per free-motion segment (random paths, median)"),
             Row("micro", f"{settings.ruckig_calls} random 5-DoF states", "ruckig", "working_share", worked)]
    vc = verify_cost(results)
    if vc is not None:
        rows.append(vc)
    rows += end_to_end(PROBLEMS_DIR / "m_line.yaml", settings.e2e_repeats)
    rows += ik_path_rows(settings.repeats)

    clock.section("convergence against the grid size")
    for label, res, k in (("m_line segment 2", by_name["m_line"], 1), ("m_line_blend", by_name["m_line_blend"], 0)):
        c = res.case
        n_conv = max(settings.n_max, 2 * max(settings.grid_sizes))  # refine beyond the sweep's largest N
        opt = res.optimum.segments[k] if res.optimum is not None else None
        if opt is not None and opt[1] >= 1e-4 and opt[3] < n_conv:
            opt = None  # stopped at the quick run's cap: refine again further
        rows += convergence_rows(label, c.motion.segments[k], c.limits, c.robot, c.payload, list(settings.grid_sizes),
                                 settings.repeats, n_conv, opt)

    clock.section("task-space limits against uniform slowing")
    from planner.bench.task_space import task_space_rows

    rows += task_space_rows(settings.repeats)

    clock.section(f"batch scaling, {settings.batch_problems} problems")
    from planner.bench.scaling import run_scaling

    rows += run_scaling(settings.batch_problems)
    clock.section("speed at the limit: start-up, whole solves, peers, results/ size")
    from planner.bench.speed import speed_rows

    segments = {name: len(res.case.motion.segments) for name, res in by_name.items()}
    rows += speed_rows(rows, segments, settings.e2e_repeats + 2, whole_suite=not settings.quick)
    clock.section(None)
    header["sections_s"] = clock.times
    header["wall_s"] = time.perf_counter() - t_start
    return rows, header


def bench_files(out: Path, quick: bool = False) -> tuple[Path, Path]:
    """The .md and .csv a run writes: ``benchmarks.*``, or ``benchmarks_quick.*`` for a quick run (which must
    not overwrite the committed full run)."""
    stem = "benchmarks_quick" if quick else "benchmarks"
    return Path(out) / f"{stem}.md", Path(out) / f"{stem}.csv"


def run_bench(out: Path, quick: bool = False) -> Path:
    """Measure everything and write ``out/benchmarks.md`` and ``out/benchmarks.csv`` (``--quick``:
    ``benchmarks_quick.*``, leaving the full run's files alone); prints the speed table; returns the .md path."""
    from planner.bench.report import to_markdown
    from planner.bench.speed import speed_table
    from planner.outputs import atomic_write

    rows, header = measure(QUICK if quick else FULL)
    md, csv_path = bench_files(out, quick)
    atomic_write(csv_path, to_csv(rows))
    atomic_write(md, to_markdown(rows, header))
    print(speed_table(rows))
    return md
