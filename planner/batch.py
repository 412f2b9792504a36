"""Many problems on one ``concurrent.futures.Executor``: a local process pool or a dask cluster.

A problem that fails, times out or kills its worker becomes a row with its status and message;
the others go on. A dead worker breaks a ``ProcessPoolExecutor``: the pool is rebuilt and the
problems that were lost with it are resubmitted once (a problem that kills two workers is
reported as such).
"""

from __future__ import annotations

import os
import shutil
import signal
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

from planner.deadline import Timeout, deadline
from planner.errors import PlannerError, ProblemFileError
from planner.problem import load_problem, problem_paths
from planner.status import Status, failure

SCHEDULER_TIMEOUT = 10  # [s] to connect to a dask scheduler


@dataclass
class BatchResult:
    """Rows of every problem, the invalid files, and per-problem verdicts."""

    rows: list = field(default_factory=list)
    invalid: list = field(default_factory=list)   # (path, message)
    met: dict = field(default_factory=dict)       # problem name -> met its expected status
    messages: dict = field(default_factory=dict)  # problem name -> why not
    elapsed_s: float = 0.0
    interrupted: bool = False                     # Ctrl-C: the rows are those of the problems finished

    @property
    def exit_code(self) -> int:
        if self.interrupted:
            return 130
        if self.invalid:
            return 3
        return 0 if all(self.met.values()) else 1


def solve_file(path: str, out: str | None, planners: list[str] | None, timeout: float | None = None,
               plots: bool = True, compress: bool = False) -> dict:
    """Load, solve and (if ``out``) write one problem file; runs inside a worker.

    ``compress`` writes the trajectories as ``<planner>.csv.gz``.

    Returns:
        ``{"name", "rows", "met", "why", "status"}`` — plain data, cheap to send back.
    """
    from planner.outputs import commit_folder, stage_folder, write_problem_outputs
    from planner.report import rows_for
    from planner.solve import solve

    problem = load_problem(path)
    # Written into a hidden staging folder, renamed into place once complete: an interrupted or
    # timed-out problem leaves no half-written folder (and an older complete one stays).
    stage = None if out is None else stage_folder(Path(out), problem.name)
    main = threading.current_thread() is threading.main_thread() and hasattr(signal, "SIGALRM")
    alarm_s = timeout if timeout and main else None  # [s] the alarm, or None (no limit, or not the main thread)
    use_alarm = alarm_s is not None
    alarm = {"armed": True, "fired": False}
    if alarm_s is not None:
        def _raise(signum, frame):
            if alarm["armed"]:
                alarm["fired"] = True
                raise Timeout()

        old = signal.signal(signal.SIGALRM, _raise)
        # Repeating: a back-end that turns the alarm's exception into its own error (SWIG's
        # argument conversion in CasADi does) meets the next one; ``fired`` decides the verdict.
        signal.setitimer(signal.ITIMER_REAL, alarm_s, 0.05)
    try:
        # Without the alarm (a dask worker's thread), the solver's loops check the deadline themselves.
        with deadline(None if use_alarm else timeout):
            # Analysis tasks draw their figures inside solve (into the staging folder); with --no-plots
            # they draw none (their summary still reaches result.json).
            result = solve(problem, planners, out_dir=stage if plots else None)
            rows = rows_for(result, problem.expected)
            if out is not None and stage is not None and not alarm["fired"]:  # timed out: not complete to --resume
                write_problem_outputs(problem, result, rows, Path(out), plots=plots, planners=planners,
                                      compress=compress, folder=stage)
                commit_folder(stage, Path(out) / problem.name)
    except BaseException as e:
        alarm["armed"] = False
        alarm["fired"] |= isinstance(e, Timeout)
        if not alarm["fired"]:
            raise
    finally:
        alarm["armed"] = False
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
        if stage is not None and stage.exists():  # not committed: timed out or failed
            shutil.rmtree(stage, ignore_errors=True)
    if alarm["fired"]:
        return _failure_row(problem.name, Status.TIMEOUT, f"timed out after {timeout:g} s", problem)
    met, why = result.met_expected(problem.expected)
    return {"name": problem.name, "rows": rows, "met": met, "why": why, "status": result.status,
            "expected": problem.expected.status}


def _failure_row(name: str, status: Status, message: str, problem=None) -> dict:
    exp = problem.expected.status if problem is not None and problem.expected is not None else ""
    row = {"problem": name, "planner": "", "status": status, "feasible": False, "expected": exp,
           "met_expected": False, "message": message}
    return {"name": name, "rows": [row], "met": False, "why": message, "status": status, "expected": exp}


def make_executor(workers: int, scheduler: str | None = None) -> tuple[Executor | None, Callable[[], None]]:
    """The executor seam: None (in-process) for 0 workers, a process pool, or a dask cluster.

    ``scheduler`` is a dask scheduler address, or ``local`` for a LocalCluster with ``workers``
    single-threaded worker processes. Returns the executor and a function that shuts it down.
    """
    if scheduler:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as e:
            raise PlannerError("--scheduler needs dask: pip install 'planner[dask]'") from e
        if scheduler == "local":
            cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster)
        else:
            try:
                cluster, client = None, Client(scheduler, timeout=SCHEDULER_TIMEOUT)
            except (OSError, TimeoutError) as e:
                raise PlannerError(f"cannot reach the dask scheduler at {scheduler} within {SCHEDULER_TIMEOUT} s: "
                                   f"{e}") from None
        executor = client.get_executor(pure=False)

        def close():
            client.close()
            if cluster is not None:
                cluster.close()

        return executor, close
    if workers <= 0:
        return None, lambda: None
    pool = _pool(workers)
    return pool, lambda: pool.shutdown(wait=True, cancel_futures=True)


def _pool(workers: int) -> ProcessPoolExecutor:
    """A local pool whose workers leave Ctrl-C to the parent, which stops them (:func:`_kill_pool`)."""
    return ProcessPoolExecutor(max_workers=max(1, workers), initializer=signal.signal,
                               initargs=(signal.SIGINT, signal.SIG_IGN))


def _kill_pool(pool: Executor) -> None:
    """Stop a process pool's workers now (SIGTERM), not after their current problems."""
    processes = list(getattr(pool, "_processes", None) or {})  # pid -> Process; private, hence the guard
    for pid in processes:
        try:
            os.kill(pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    pool.shutdown(wait=False, cancel_futures=True)


def run_batch(paths: Iterable[str | Path], out: str | Path | None = "results", planners: list[str] | None = None,
              workers: int = 1, scheduler: str | None = None, timeout: float | None = None, resume: bool = False,
              plots: bool = True, progress: Callable[[str, dict], None] | None = None,
              executor: Executor | None = None, compress: bool = False) -> BatchResult:
    """Solve every problem file under ``paths``.

    Args:
        paths: Problem files or folders.
        out: Output folder, or None to write nothing.
        planners: Planner names overriding the problems' lists.
        workers: Local worker processes (0: in this process).
        scheduler: dask scheduler address (or ``local``) instead of the local pool.
        timeout: Per-problem time limit in [s].
        resume: Skip problems whose outputs under ``out`` are complete and current.
        plots: Write the figures.
        progress: Called as ``progress(path, outcome)`` after each problem.
        executor: An executor to use as is (not shut down here).
        compress: Write the trajectories as ``<planner>.csv.gz`` instead of ``<planner>.csv``.
    """
    from planner.outputs import completed_rows, discard_stages

    t0 = time.perf_counter()
    batch = BatchResult()
    files = problem_paths(paths)
    todo: list[str] = []
    names: dict[str, Path] = {}
    for f in files:
        try:
            problem = load_problem(f)
            if problem.name in names:  # two files would write the same output folder
                raise ProblemFileError(str(f), "name", f"problem name {problem.name!r} is also used by "
                                       f"{names[problem.name]}; names must be unique in a batch")
            names[problem.name] = f
        except ProblemFileError as e:
            batch.invalid.append((str(f), str(e)))
            if progress:
                progress(str(f), {"status": "invalid file", "message": str(e)})
            continue
        if resume and out is not None:
            rows = completed_rows(Path(out) / problem.name, f, planners)
            if rows is not None:
                _collect(batch, {"name": problem.name, "rows": rows, "met": all(r.get("met_expected") for r in rows),
                                 "why": "", "status": Status.RESUMED})
                if progress:
                    progress(str(f), {"status": "skipped (complete)"})
                continue
        todo.append(str(f))

    args = (None if out is None else str(out), planners, timeout, plots, compress)
    own = executor is None
    close = lambda: None  # noqa: E731
    if own:
        executor, close = make_executor(workers, scheduler)
    try:
        if executor is None:
            for path in todo:
                _finish(batch, path, _guarded(path, *args), progress)
        else:
            _run_on(executor, todo, args, batch, progress, workers, rebuild=own and not scheduler)
    except KeyboardInterrupt:  # Ctrl-C: stop now, keep what finished; the caller writes the summary
        batch.interrupted = True
        if own and not scheduler:  # _run_on has stopped the pool's workers
            close = lambda: None  # noqa: E731
        if out is not None:
            discard_stages(Path(out))
    finally:
        if own:
            close()
    order = {p.stem: i for i, p in enumerate(files)}
    batch.rows.sort(key=lambda r: order.get(r["problem"], len(order)))
    batch.elapsed_s = time.perf_counter() - t0
    return batch


def _guarded(path: str, *args) -> dict:
    try:
        return solve_file(path, *args)
    except Timeout:  # the alarm struck after solve_file's own handler (while it was switching the alarm off)
        return _failure_row(Path(path).stem, Status.TIMEOUT, f"timed out after {args[2]:g} s")
    except Exception as e:  # one problem's failure (a bug, or our error outside solve) must not stop the batch
        status, message, _ = failure(e)
        return _failure_row(Path(path).stem, status, message)


def _run_on(executor: Executor, todo: list[str], args: tuple, batch: BatchResult, progress, workers: int,
            rebuild: bool) -> None:
    """Run ``todo`` on ``executor``. With ``rebuild`` (our own pool) a broken pool is replaced, and Ctrl-C
    stops the workers of the pool in use before it propagates."""
    pool = [executor]  # the pool in use: a rebuild replaces it
    try:
        _run_pending(pool, todo, args, batch, progress, workers, rebuild)
    except KeyboardInterrupt:
        if rebuild:
            _kill_pool(pool[0])
        raise
    if rebuild:
        pool[0].shutdown(wait=True)


def _run_pending(pool: list[Executor], todo: list[str], args: tuple, batch: BatchResult, progress, workers: int,
                 rebuild: bool) -> None:
    def fresh() -> Executor:
        pool[0].shutdown(wait=False, cancel_futures=True)
        pool[0] = _pool(workers)
        return pool[0]

    executor = pool[0]
    pending: dict[Future, str] = {executor.submit(_guarded, f, *args): f for f in todo}
    retried: set[str] = set()
    while pending:
        done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
        broken = []
        for fut in done:
            f = pending.pop(fut)
            try:
                _finish(batch, f, fut.result(), progress)
            except BrokenProcessPool:
                broken.append(f)
            except Exception as e:  # the executor itself failed on this task (e.g. a dask worker died)
                _finish(batch, f, _failure_row(Path(f).stem, Status.ERROR, f"worker failed: {type(e).__name__}: {e}"),
                        progress)
        if broken and not rebuild:  # not our pool: what it lost is reported, never dropped
            for f in broken:
                _finish(batch, f, _failure_row(Path(f).stem, Status.ERROR, "a worker process died"), progress)
        if broken and rebuild:
            # Every task still in the broken pool is lost with it: collect them, rebuild, resubmit once.
            for fut in list(pending):
                broken.append(pending.pop(fut))
            executor = fresh()
            # Lost a second time: run each alone, so that only a problem that kills a worker by
            # itself is blamed, not the ones that happened to be in flight beside it.
            for f in [f for f in broken if f in retried]:
                try:
                    _finish(batch, f, executor.submit(_guarded, f, *args).result(), progress)
                except BrokenProcessPool:
                    _finish(batch, f, _failure_row(Path(f).stem, Status.ERROR, "the worker process died (twice)"),
                            progress)
                    executor = fresh()
            for f in [f for f in broken if f not in retried]:
                retried.add(f)
                pending[executor.submit(_guarded, f, *args)] = f


def _finish(batch: BatchResult, path: str, outcome: dict, progress) -> None:
    _collect(batch, outcome)
    if progress:
        progress(path, outcome)


def _collect(batch: BatchResult, outcome: dict) -> None:
    batch.rows.extend(outcome["rows"])
    batch.met[outcome["name"]] = bool(outcome["met"])
    if outcome.get("why"):
        batch.messages[outcome["name"]] = outcome["why"]


def summary_rows(new_rows: list[dict], out: str | Path) -> list[dict]:
    """The rows of every problem in the output folder: ``new_rows`` (this run's), and for each other problem
    folder in ``out`` the rows of its ``result.json``, in problem-name order."""
    from planner.outputs import folder_rows

    fresh = {r["problem"] for r in new_rows}
    older = [r for name, rows in folder_rows(Path(out)).items() if name not in fresh for r in rows]
    return sorted(new_rows + older, key=lambda r: r["problem"])  # stable: each problem's planner order kept


def write_summary(batch: BatchResult, out: str | Path, plots: bool = True) -> None:
    """summary.csv and summary.md under ``out`` (atomic), plus the overview figure if ``plots``.

    They list every problem folder in ``out``, this run's rows replacing older ones of the same problem.
    """
    from planner.outputs import atomic_write
    from planner.report import to_csv, to_markdown

    out = Path(out)
    rows = summary_rows(batch.rows, out)
    atomic_write(out / "summary.csv", to_csv(rows))
    atomic_write(out / "summary.md", to_markdown(rows))
    if not plots:
        return
    try:
        from planner.plot.trajectory import plot_overview

        plot_overview([r for r in rows if r.get("duration_s") is not None], out / "overview.png")
    except ImportError:  # pragma: no cover - plots are optional
        pass


__all__ = ["run_batch", "solve_file", "make_executor", "write_summary", "summary_rows", "BatchResult"]
