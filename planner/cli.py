"""The ``planner`` command: a thin layer over the Python API.

Exit codes: 0 every problem met its expected status; 1 some did not; 2 usage error; 3 some
problem files are invalid (the valid ones are still solved).
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from collections.abc import Callable
from pathlib import Path

from planner import __version__
from planner.errors import PlannerError
from planner.rows import SummaryRow


def _count(minimum: int) -> Callable[[str], int]:
    """An argparse type: an integer of at least ``minimum``."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if n < minimum:
            raise argparse.ArgumentTypeError(f"must be at least {minimum}, got {n}")
        return n
    return parse


def _seconds(text: str) -> float:
    """An argparse type: a positive, finite number of seconds."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not 0 < x < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return x


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="planner", description="Time-optimal, verified trajectories for robot arms.")
    p.add_argument("--version", action="version", version=f"planner {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("solve", help="solve problem files and write tables, trajectories and plots")
    s.add_argument("paths", nargs="+", metavar="PATH", help="problem files or folders")
    s.add_argument("--out", default="out", help="output folder (default: out/, ignored by git; the committed "
                   "results/ are regenerated with --out results/)")
    s.add_argument("--planners", help="comma-separated planner names, overriding the problems' lists")
    s.add_argument("--workers", type=_count(0), default=min(2, os.cpu_count() or 1),
                   help="local worker processes (0 or 1, or a single problem: in this process; default: up to 2)")
    s.add_argument("--scheduler", help="dask scheduler address, or 'local' for a LocalCluster")
    s.add_argument("--timeout", type=_seconds, help="per-problem time limit in seconds")
    s.add_argument("--resume", action="store_true", help="skip problems whose outputs are complete")
    s.add_argument("--no-plots", action="store_true", help="skip the figures")
    s.add_argument("--gzip", action="store_true", help="write <planner>.csv.gz instead of <planner>.csv")

    v = sub.add_parser("validate", help="check problem files without solving them")
    v.add_argument("paths", nargs="+", metavar="PATH", help="problem files or folders")

    c = sub.add_parser("verify", help="re-check a trajectory CSV against a problem's robot, limits and task "
                                      "(exit 0 feasible, 1 violates, 2 usage, 3 invalid problem or CSV)")
    c.add_argument("trajectory", metavar="TRAJECTORY", help="a trajectory CSV (.csv or .csv.gz)")
    c.add_argument("--problem", required=True, metavar="FILE", help="the problem file (.yaml)")
    c.add_argument("--judge-jerk", action="store_true", help="count the jerk limit in the verdict")
    c.add_argument("--judge-path", action="store_true", help="count the deviation from the task's path")

    r = sub.add_parser("report", help="print the summary table of an output folder")
    r.add_argument("dir", metavar="DIR", help="an output folder written by solve (its summary.csv)")

    w = sub.add_parser("workspace", help="sample and plot a serial arm's reachable workspace")
    w.add_argument("robot", help="model name or path")
    w.add_argument("--seed-ranges", action="store_true", help="the seed's +-90 deg plot ranges (its Figure 2)")
    w.add_argument("--samples", type=_count(2), default=15, help="samples per joint (at least 2)")
    w.add_argument("--out", default="out/workspace", help="output folder (default: out/workspace/)")

    a = sub.add_parser("animate", help="an animation of the arm following a solved trajectory (GIF or MP4, + PNG)")
    a.add_argument("dir", metavar="DIR", help="a problem folder written by solve, e.g. out/m_line")
    a.add_argument("--planner", help="which trajectory (default: the fastest feasible)")
    a.add_argument("--format", choices=("gif", "mp4"), default=None,
                   help="gif or mp4 (needs ffmpeg); default the --out file's suffix, else gif")
    a.add_argument("--fps", type=_count(1), default=20, help="frames per second, in real time (default 20)")
    a.add_argument("--out", help="the animation's path (default: DIR/animation_<planner>.<format>)")

    b = sub.add_parser("bench", help="benchmarks: write results/benchmarks.md and .csv")
    b.add_argument("--quick", action="store_true", help="a reduced run (under two minutes)")
    b.add_argument("--out", default="results", help="output folder")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except PlannerError as e:
        print(f"planner: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("planner: interrupted", file=sys.stderr)
        return 130


def _problem_files(paths: list[str]) -> list[Path] | None:
    """The problem files under ``paths``; None (after saying which) if any is missing or there are none."""
    from planner.problem import problem_paths

    files = problem_paths(paths)
    missing = [str(f) for f in files if not f.exists()]
    if missing:
        print(f"planner: error: no such problem file or folder: {', '.join(missing)}", file=sys.stderr)
        return None
    if not files:
        print(f"planner: error: no problem files (*.yaml, *.yml) in {' '.join(paths)}", file=sys.stderr)
        return None
    return files


def _solve(args) -> int:
    from planner.batch import run_batch, write_summary
    from planner.timing import PLANNERS

    files = _problem_files(args.paths)
    if files is None:
        return 2
    if Path(args.out).exists() and not Path(args.out).is_dir():
        print(f"planner: error: --out {args.out} is a file, not a folder", file=sys.stderr)
        return 2
    planners = None
    if args.planners:
        planners = [p.strip() for p in args.planners.split(",") if p.strip()]
        unknown = [p for p in planners if p not in PLANNERS]
        if unknown:
            print(f"planner: error: unknown planner(s) {', '.join(unknown)}; available: {', '.join(PLANNERS)}",
                  file=sys.stderr)
            return 2
    with _Progress(len(files)) as progress:
        batch = run_batch(files, args.out, planners, args.workers, args.scheduler, args.timeout, args.resume,
                          plots=not args.no_plots, progress=progress, compress=args.gzip, summary=True)
    if batch.interrupted:  # Ctrl-C: the finished problems' summary, no figure (it would take seconds)
        write_summary(batch, args.out, plots=False)
        print(f"planner: interrupted after {len(batch.met)}/{len(files)} problems; their summary is in "
              f"{Path(args.out) / 'summary.md'}; add --resume to carry on", file=sys.stderr)
        return batch.exit_code
    if sys.stdout.isatty():
        _print_table(batch.rows)
    for _, msg in batch.invalid:
        print(msg, file=sys.stderr)
    for name, why in batch.messages.items():
        if not batch.met.get(name, True):
            print(f"{name}: {why}", file=sys.stderr)
    n_ok = sum(batch.met.values())
    print(f"{n_ok}/{len(batch.met)} problems met their expected status; {len(batch.invalid)} invalid file(s); "
          f"{batch.elapsed_s:.1f} s; summary in {Path(args.out) / 'summary.md'}")
    return batch.exit_code


def _validate(args) -> int:
    from planner.errors import ProblemFileError
    from planner.problem import load_problem

    files = _problem_files(args.paths)
    if files is None:
        return 2
    bad = 0
    for f in files:
        try:
            p = load_problem(f)
            seen = p.foreseen
            print(f"{f}: ok ({p.task.kind}, robot {p.robot})" +
                  ("" if seen is None else f": {seen.status}, as expected — {seen.field}: {seen.message}"))
        except ProblemFileError as e:
            bad += 1
            print(str(e), file=sys.stderr)
    return 3 if bad else 0


def _verify(args) -> int:
    from planner.checks.command import run_verify

    return run_verify(args.trajectory, args.problem, args.judge_jerk, args.judge_path)


def _report(args) -> int:
    from planner.outputs import folder_rows

    d = Path(args.dir)
    md = d / "summary.md"
    if not md.exists():
        if not folder_rows(d):
            print(f"planner: error: {md} does not exist (run planner solve ... --out {d})", file=sys.stderr)
            return 2
        from planner.batch import BatchResult, write_summary

        write_summary(BatchResult(), d, plots=False)  # from the problem folders (a run stopped before its summary)
    print(md.read_text())
    return 0


def _workspace(args) -> int:
    from planner.tasks.workspace import run_workspace

    out = Path(args.out)
    summary = run_workspace(args.robot, args.seed_ranges, out, args.samples)
    print(workspace_text(summary, out))
    return 0


def workspace_text(summary: dict, out: Path) -> str:
    """A workspace summary for people: ranges, extent, reach, hull size and where the figure and numbers are."""
    ext = summary["extent"]
    ranges = "the seed's plot ranges (+-90 deg)" if summary["ranges"] == "seed" else "its joint limits"
    fixed = summary["fixed_joints"]
    held = ""
    if fixed:
        many = len(fixed) > 1
        held = f"; joint{'s' if many else ''} {', '.join(map(str, fixed))} held ({'they do' if many else 'it does'} " \
            "not move the tool point)"
    sh = ", ".join(f"{v:.3g}" for v in ext["shoulder"])
    size, what = summary["hull_size"], summary["hull_kind"]
    unit = "m^3" if what == "volume" else "m^2"
    grid = summary.get("sampling", "grid") == "grid"
    how = f"{summary['samples_per_joint']} samples per joint" if grid else \
        f"seeded uniform samples (a grid of {summary['samples_per_joint']} per joint would be larger)"
    lines = [f"{summary['robot']} workspace over {ranges}: {summary['n_points']} tool points, {how}{held}",
             *(f"  {axis}: {ext[axis][0]:+.3f} to {ext[axis][1]:+.3f} m" for axis in ("x", "y", "z")),
             f"  reach from the shoulder ({sh}) m: {ext['min_reach']:.3f} to {ext['max_reach']:.3f} m",
             f"  convex-hull {what}: {size:.3f} {unit} (an upper bound of the reachable {what})"]
    if summary["files"]:
        lines.append("figure and numbers: " + ", ".join(str(out / f) for f in summary["files"]))
    return "\n".join(lines)


def _animate(args) -> int:
    from planner.plot.animate import animate_folder

    anim, png = animate_folder(Path(args.dir), args.planner, None if args.out is None else Path(args.out),
                               args.fps, args.format)
    print(f"wrote {anim} ({anim.stat().st_size / 1e6:.2f} MB) and one frame as {png}")
    return 0


def _bench(args) -> int:
    from planner.bench import run_bench

    path = run_bench(Path(args.out), quick=args.quick)
    print(f"wrote {path}")
    return 0


def _print_table(rows: list[SummaryRow]) -> None:
    """Per problem on a terminal: its status, the fastest feasible planner with its duration and speed-up, and
    where the limits include jerk, the fastest feasible trajectory that also holds it."""
    from rich.console import Console
    from rich.table import Table

    from planner.report import off_path_mm
    from planner.verify import RATIO_TOL

    def timing(r: SummaryRow) -> str:
        speed = f" ×{r.speedup:.2f}" if r.speedup else ""
        mm = off_path_mm(r)
        off = f", joint space, {mm:.0f} mm off the lines" if mm is not None else ""
        return f"{r.planner} {r.duration_s:.3f} s{speed}{off}"

    problems: dict[str, list[SummaryRow]] = {}
    for r in rows:
        problems.setdefault(r.problem, []).append(r)
    table = Table(title="fastest feasible trajectory per problem (and within the jerk limit)")
    table.add_column("problem", min_width=8)
    for col in ("status", "as expected", "fastest"):
        table.add_column(col, no_wrap=True)  # a narrow terminal shortens the problem names instead
    for name, group in problems.items():
        timed = [r for r in group if r.feasible and r.duration_s is not None]
        best = min(timed, key=_duration) if timed else None
        smooth = [r for r in timed if r.max_jerk_ratio is not None and r.max_jerk_ratio <= 1 + RATIO_TOL]
        best_smooth = min(smooth, key=_duration) if smooth else None
        status = "feasible" if timed else group[0].status if len(group) == 1 else "infeasible"
        met = all(r.met_expected for r in group)
        expected = group[0].expected or "feasible"
        fastest = timing(best) if best else ""
        if best_smooth is not None and best_smooth is not best:  # the robot has a jerk limit toppra ignores
            fastest += f"\nwithin jerk: {best_smooth.planner} {best_smooth.duration_s:.3f} s"
        table.add_row(name, status, "yes" if met else f"[bold red]no[/], expected {expected}", fastest)
    Console().print(table)


def _duration(row: SummaryRow) -> float:
    """A row's duration in [s] to order rows by (infinite without a trajectory)."""
    return math.inf if row.duration_s is None else row.duration_s


_COMMANDS = {"solve": _solve, "validate": _validate, "verify": _verify, "report": _report, "workspace": _workspace,
             "bench": _bench, "animate": _animate}


class _Progress:
    """A rich progress bar on a terminal; plain lines otherwise."""

    def __init__(self, total: int):
        self.total = total
        self.count = 0
        self.tty = sys.stdout.isatty()
        self._bar = None

    def __enter__(self):
        if self.tty:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bar = Progress(TextColumn("[bold]solving"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                                 TextColumn("{task.description}"))
            self._bar.__enter__()
            self._task = self._bar.add_task("", total=self.total)
        return self

    def __call__(self, path: str, outcome: dict) -> None:
        self.count += 1
        name = outcome.get("name", Path(path).stem)
        status = outcome.get("status", "")
        met, expected = outcome.get("met"), outcome.get("expected")
        if met is None:
            mark = ""
        elif met:
            mark = ", as expected"
        else:
            mark = f", expected {expected}" if expected and expected != status else ", NOT as expected"
        if self._bar is not None:
            self._bar.update(self._task, advance=1, description=f"{name}: {status}{mark}")
        else:
            print(f"[{self.count}/{self.total}] {name}: {status}{mark}", flush=True)

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.__exit__(*exc)
        return False


def console() -> None:
    """The ``planner`` script: :func:`main`, then an exit without the interpreter's teardown.

    Every file is written and closed by then (the summary, the problem folders, the figures) and a
    pool's workers are gone; unloading the back ends (CasADi, toppra, URDF parsing) would take
    another second or more. Only the standard streams are left to flush.
    """
    try:
        code = main()
        sys.stdout.flush()
    except BrokenPipeError:  # the reader left (planner report out | head): stop quietly, as a shell tool does
        code = 128 + int(getattr(signal, "SIGPIPE", 13))
    try:
        sys.stderr.flush()
    except (OSError, ValueError):  # a closed pipe
        pass
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    console()
