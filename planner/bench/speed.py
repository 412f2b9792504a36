"""Section 6, speed at the limit (issue 13): start-up, whole solves, our solvers against their peers,
and the size of the committed ``results/``, each measured in this run with its peer beside it.

The wall-time rows run ``planner`` in fresh interpreters (what a user waits for); the solver rows
are read off the M problems' rows of section 1, so that both sides of every ratio come from the
same run.
"""

from __future__ import annotations

import compileall
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from planner.bench.table import Row, one, ratio

REPO = Path(__file__).resolve().parents[2]
RESULTS_TARGET_MB = 15.0


def _wall(cmd: list[str], repeats: int) -> float:
    """Median wall time of a command in [s] (its output discarded)."""
    return _timed(cmd, repeats)[0]


def _timed(cmd: list[str], repeats: int) -> tuple[float, float]:
    """Median wall time and median CPU time (user + system, children included) of a command in [s].

    On a shared machine the CPU time is the steadier figure: wall time also counts what other
    processes took from the cores. Only processes waited for count (a worker pool's do).
    """
    walls, cpus = [], []
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=REPO, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        walls.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def _compile_bytecode() -> None:
    """Write planner's bytecode, as an install or any run without PYTHONDONTWRITEBYTECODE does: a process
    that starts without it compiles every module from source again (about 0.35 s of each solve here)."""
    compileall.compile_dir(str(REPO / "planner"), quiet=1)


def _solve_cmd(target: str, out: Path, plots: bool) -> list[str]:
    cmd = [sys.executable, "-m", "planner.cli", "solve", target, "--out", str(out)]
    return cmd + ([] if plots else ["--no-plots"])


def _planner_s(out: Path) -> float:
    """Sum of every planner's own solve time in an output folder's result.json files, in [s]."""
    total = 0.0
    for f in out.glob("*/result.json"):
        total += sum(p.get("solve_ms") or 0.0 for p in json.loads(f.read_text())["planners"].values()) / 1e3
    return total


def startup_rows(repeats: int, whole_suite: bool) -> list[Row]:
    """Import time, ``planner solve`` on m_line with and without figures, optionally ``problems/`` (2 workers)."""
    rows = []
    _compile_bytecode()
    bare = _wall([sys.executable, "-c", "pass"], repeats)
    imp = _wall([sys.executable, "-c", "import planner"], repeats)
    rows.append(Row("speed", "import planner", "python -c", "wall_s", imp, ratio(imp, bare), "python -c pass"))
    with tempfile.TemporaryDirectory(prefix="planner-bench-") as tmp:
        cases = [("problems/m_line.yaml", Path(tmp) / "one", "m_line")]
        if whole_suite:
            cases.append(("problems", Path(tmp) / "all", "problems/"))
        for target, out, label in cases:
            walls, cpus = {}, {}
            n = 1 if label == "problems/" else repeats
            for plots in (False, True):
                walls[plots], cpus[plots] = _timed(_solve_cmd(target, out, plots), n)
            planners = _planner_s(out)
            rows.append(Row("speed", f"planner solve {label} --no-plots", "planner solve", "wall_s", walls[False],
                            ratio(walls[False], planners), "the planners' own time"))
            rows.append(Row("speed", f"planner solve {label}", "planner solve", "wall_s", walls[True],
                            ratio(walls[True], walls[False]), "--no-plots"))
            rows.append(Row("speed", f"planner solve {label} --no-plots", "planner solve, CPU time", "cpu_s",
                            cpus[False], ratio(cpus[False], planners), "the planners' own time"))
            # No CPU row with figures: the figure server's processes end unreaped at exit, uncounted.
    return rows


def solver_rows(rows: list[Row], segments: dict[str, int]) -> list[Row]:
    """Our solvers against their peers, from the M problems' rows of this run (``segments``: per case)."""
    out = []
    ours, stock = one(rows, case="m_line", method="toppra", metric="solve_ms"), \
        one(rows, case="m_line", method="toppra_readme", metric="solve_ms")
    if ours and stock:
        out.append(Row("speed", "m_line", "toppra", "solve_ms", ours.value, ratio(ours.value, stock.value),
                       "toppra as its README shows"))
    for case in ("m_line", "m_line_torque"):
        n = segments.get(case, 1)
        jerk, tra = one(rows, case=case, method="topp_jerk", metric="solve_ms"), \
            one(rows, case=case, method="toppra", metric="solve_ms")
        if jerk:
            per = jerk.value / n
            out.append(Row("speed", f"{case} per segment", "topp_jerk", "solve_ms", per,
                           ratio(per, tra.value / n) if tra else None, "toppra per segment"))
    ruck, jerk = one(rows, case="m_line_blend", method="ruckig", metric="duration_s"), \
        one(rows, case="m_line_blend", method="topp_jerk", metric="duration_s")
    if ruck and jerk:
        out.append(Row("speed", "m_line_blend", "ruckig", "duration_s", ruck.value, ratio(ruck.value, jerk.value),
                       "topp_jerk"))
    return out


def results_size_rows() -> list[Row]:
    """Bytes of ``results/`` committed at HEAD, against the 15 MB target."""
    try:
        listing = subprocess.run(["git", "ls-tree", "-r", "-l", "HEAD", "results"], cwd=REPO, capture_output=True,
                                 text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return []
    size = sum(int(line.split()[3]) for line in listing.splitlines() if line.split()[3].isdigit()) / 1e6
    return [Row("speed", "results/ in git (HEAD)", "git", "size_MB", size, ratio(size, RESULTS_TARGET_MB),
                f"target {RESULTS_TARGET_MB:g} MB")]


def speed_rows(rows: list[Row], segments: dict[str, int], repeats: int, whole_suite: bool) -> list[Row]:
    """Every row of issue 13's table."""
    return startup_rows(repeats, whole_suite) + solver_rows(rows, segments) + results_size_rows()


def speed_table(rows: list[Row]) -> str:
    """The speed rows as a Markdown table: what, the figure, the ratio to its peer."""
    lines = ["| what | value | ratio | peer |", "|---|---:|---:|---|"]
    for r in rows:
        if r.section != "speed":
            continue
        unit = r.metric.rsplit("_", 1)[-1]
        value = f"{r.value * 1e3:.0f} ms" if unit == "s" and r.value < 1 else f"{r.value:.3g} {unit}"
        lines.append(f"| {r.case} ({r.method}) | {value} | {'' if r.ratio is None else f'{r.ratio:.2f}x'} | "
                     f"{r.ratio_to} |")
    return "\n".join(lines)
