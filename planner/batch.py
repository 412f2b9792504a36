"""Many problems on one ``concurrent.futures.Executor``: a local process pool or a dask cluster.

A problem that fails, times out or kills its worker becomes a row with its status and message;
the others go on. A dead worker breaks a ``ProcessPoolExecutor``: the pool is rebuilt and the
problems that were lost with it are resubmitted once (a problem that kills two workers is
reported as such).
"""

from __future__ import annotations

import shutil
import signal
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from pathlib import Path

from planner.batch_figures import FigurePool, ProblemFigures, draw_figure, task_key, warm_idle
from planner.batch_summary import summary_rows, write_summary
from planner.deadline import Timeout, deadline
from planner.errors import ProblemFileError
from planner.executors import kill_pool, local_pool, make_executor
from planner.problem import load_problem, problem_paths
from planner.rows import SummaryRow
from planner.schedule import longest_first
from planner.status import Status, failure


@dataclass
class BatchResult:
    """Rows of every problem, the invalid files, and per-problem verdicts."""

    rows: list[SummaryRow] = field(default_factory=list)
    invalid: list[tuple[str, str]] = field(default_factory=list)  # (path, message)
    met: dict[str, bool] = field(default_factory=dict)            # problem name -> met its expected status
    messages: dict[str, str] = field(default_factory=dict)        # problem name -> why not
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
               plots: bool = True, compress: bool = False, defer_figures: bool = False) -> dict:
    """Load, solve and (if ``out``) write one problem file; runs inside a worker.

    ``compress`` writes the trajectories as ``<planner>.csv.gz``. ``defer_figures`` returns the figures
    undrawn, with the staging folder, as ``figures``, ``stage``, ``folder`` (:mod:`planner.batch_figures`).

    Returns:
        ``{"name", "rows", "met", "why", "status", "expected"}``: the rows as
        :class:`~planner.rows.SummaryRow`, the rest plain data; cheap to send back.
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
    figures: list | None = [] if defer_figures and plots else None
    deferred = False  # the staging folder handed over with its figures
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
                                      compress=compress, folder=stage, figures=figures)
                deferred = bool(figures)  # then renamed by the batch once its figures are drawn
                if not deferred:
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
        deferred = deferred and not alarm["fired"]
        if stage is not None and stage.exists() and not deferred:  # not committed: timed out or failed
            shutil.rmtree(stage, ignore_errors=True)
    if alarm["fired"]:
        return _failure_row(problem.name, Status.TIMEOUT, f"timed out after {timeout:g} s", problem)
    met, why = result.met_expected(problem.expected)
    handed = {"figures": figures, "stage": str(stage), "folder": str(Path(str(out)) / problem.name)} if deferred else {}
    return {"name": problem.name, "rows": rows, "met": met, "why": why, "status": result.status,
            "expected": problem.expected.status, **handed}


def _failure_row(name: str, status: Status, message: str, problem=None, expected: str = "") -> dict:
    exp = problem.expected.status if problem is not None and problem.expected is not None else expected
    row = SummaryRow(problem=name, planner="", status=status, feasible=False, expected=exp, met_expected=False,
                     message=message)
    return {"name": name, "rows": [row], "met": False, "why": message, "status": status, "expected": exp}


def run_batch(paths: Iterable[str | Path], out: str | Path | None = "results", planners: list[str] | None = None,
              workers: int = 1, scheduler: str | None = None, timeout: float | None = None, resume: bool = False,
              plots: bool = True, progress: Callable[[str, dict], None] | None = None,
              executor: Executor | None = None, compress: bool = False, summary: bool = False) -> BatchResult:
    """Solve every problem file under ``paths``.

    Args:
        paths: Problem files or folders.
        out: Output folder, or None to write nothing.
        planners: Planner names overriding the problems' lists.
        workers: Local worker processes (0 or 1, or a single problem to solve: in this process, which
            saves a pool's start-up; its figures are then drawn by a :class:`~planner.batch_figures.FigurePool`
            unless ``workers`` is 0).
        scheduler: dask scheduler address (or ``local``) instead of the local pool.
        timeout: Per-problem time limit in [s].
        resume: Skip problems whose outputs under ``out`` are complete and current.
        plots: Write the figures.
        progress: Called as ``progress(path, outcome)`` after each problem.
        executor: An executor to use as is (not shut down here).
        compress: Write the trajectories as ``<planner>.csv.gz`` instead of ``<planner>.csv``.
        summary: Also write the summary under ``out`` (:func:`write_summary`; its overview figure on the
            workers, while they are up), unless interrupted.
    """
    from planner.outputs import discard_stages

    t0 = time.perf_counter()
    batch = BatchResult()
    files = problem_paths(paths)
    todo, names = _todo(files, out, planners, resume, batch, progress, plots)
    args = (None if out is None else str(out), planners, timeout, plots, compress)
    own = executor is None
    close = lambda: None  # noqa: E731
    if own and (scheduler or (workers > 1 and len(todo) > 1)):  # else a pool's start-up would cost more than it gives
        executor, close = make_executor(workers, scheduler)
    if executor is not None:  # the longest first, so that the short ones fill the end (planner.schedule)
        todo = longest_first(todo, out, names)
    figure_pool = FigurePool() if executor is None and workers > 0 and out is not None and plots and todo else None
    order = {p.stem: i for i, p in enumerate(files)}
    try:
        if executor is None:
            _run_here(todo, args, batch, progress, figure_pool)
            live = None if figure_pool is None else figure_pool.executor
        else:
            live = _run_on(executor, todo, args, batch, progress, workers, rebuild=own and not scheduler)
        batch.rows.sort(key=lambda r: order.get(r.problem, len(order)))  # (again below if interrupted)
        if summary and out is not None:
            write_summary(batch, out, plots, live)
        if live is not None and live is not executor:  # a rebuilt pool (the figure pool closes below)
            live.shutdown(wait=True)
    except KeyboardInterrupt:  # Ctrl-C: stop now, keep what finished; the caller writes the summary
        batch.interrupted = True
        if own and not scheduler:  # _run_on has stopped the pool's workers
            close = lambda: None  # noqa: E731
        if figure_pool is not None:
            figure_pool.close(kill=True)
        if out is not None:
            discard_stages(Path(out))
    finally:
        if figure_pool is not None:
            figure_pool.close()
        if own:
            close()
    batch.rows.sort(key=lambda r: order.get(r.problem, len(order)))
    batch.elapsed_s = time.perf_counter() - t0
    return batch


def _todo(files: list[Path], out, planners: list[str] | None, resume: bool, batch: BatchResult,
          progress, plots: bool = False) -> tuple[list[str], dict[str, str]]:
    """The problem files to solve: each valid (the invalid and duplicate names reported into ``batch``), and
    with ``resume`` not complete and current under ``out`` (with ``plots``, figures drawn; those complete are
    collected from their folders); and the
    problem name of each file."""
    from planner.outputs import completed_rows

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
            rows = completed_rows(Path(out) / problem.name, f, planners, plots)
            if rows is not None:
                _collect(batch, {"name": problem.name, "rows": rows, "met": all(r.met_expected for r in rows),
                                 "why": "", "status": Status.RESUMED})
                if progress:
                    progress(str(f), {"status": "skipped (complete)"})
                continue
        todo.append(str(f))
    return todo, {str(p): n for n, p in names.items()}


def _run_here(todo: list[str], args: tuple, batch: BatchResult, progress, figures: FigurePool | None = None) -> None:
    """Run ``todo`` in this process, one after the other; their figures on ``figures`` if given (each
    problem is reported once its figures are drawn).

    Ctrl-C is recorded as well as raised, and raised again after the problem it struck: a back end
    that turns the ``KeyboardInterrupt`` into its own error (SWIG's argument conversion in CasADi
    does) must not make the batch carry on.
    """
    hit = {"sigint": False}

    def _interrupt(signum, frame):
        hit["sigint"] = True
        raise KeyboardInterrupt

    ours = threading.current_thread() is threading.main_thread() and \
        signal.getsignal(signal.SIGINT) is signal.default_int_handler  # not where Ctrl-C is ignored or handled
    old = signal.signal(signal.SIGINT, _interrupt) if ours else None
    try:
        for i, f in enumerate(todo):
            outcome = _guarded(f, *args, figures is not None)
            if hit["sigint"]:
                raise KeyboardInterrupt
            waiting, jobs = ProblemFigures.take(f, outcome)
            if waiting is None:
                _finish(batch, f, outcome, progress)
            if figures is None:
                continue
            if waiting is not None:
                figures.hand(waiting, jobs)
            for complete in figures.finished(wait=i == len(todo) - 1):
                _finish(batch, complete.path, complete.complete(_figure_failure), progress)
    finally:
        if ours:
            signal.signal(signal.SIGINT, old)


def _figure_failure(name: str, why: str, expected: str) -> dict:
    """The row of a problem whose figure failed."""
    return _failure_row(name, Status.ERROR, why, expected=expected)


def _guarded(path: str, *args) -> dict:
    try:
        return solve_file(path, *args)
    except Timeout:  # the alarm struck after solve_file's own handler (while it was switching the alarm off)
        return _failure_row(Path(path).stem, Status.TIMEOUT, f"timed out after {args[2]:g} s")
    except Exception as e:  # one problem's failure (a bug, or our error outside solve) must not stop the batch
        status, message, _ = failure(e)
        return _failure_row(Path(path).stem, status, message)


def _run_on(executor: Executor, todo: list[str], args: tuple, batch: BatchResult, progress, workers: int,
            rebuild: bool) -> Executor:
    """Run ``todo`` on ``executor``; returns the executor in use at the end. With ``rebuild`` (our own pool)
    a broken pool is replaced, and Ctrl-C stops the workers of the pool in use before it propagates."""
    pool = [executor]  # the pool in use: a rebuild replaces it
    try:
        _run_pending(pool, todo, args, batch, progress, workers, rebuild)
    except KeyboardInterrupt:
        if rebuild:
            kill_pool(pool[0])
        raise
    return pool[0]


def _run_pending(pool: list[Executor], todo: list[str], args: tuple, batch: BatchResult, progress, workers: int,
                 rebuild: bool) -> None:
    """Solve ``todo`` on ``pool[0]``, each problem's figures as tasks of their own (:mod:`planner.batch_figures`);
    on our own pool at most ``workers + 1`` problems queue, so that solved problems' figures go first."""
    from concurrent.futures.process import BrokenProcessPool  # with multiprocessing: only when a pool runs

    def fresh() -> Executor:
        pool[0].shutdown(wait=False, cancel_futures=True)
        pool[0] = local_pool(workers)
        return pool[0]

    executor = pool[0]
    solve_args = (*args, True)  # defer_figures
    queue, limit = list(todo), workers + 1 if rebuild else len(todo)
    pending: dict[Future, str | tuple[ProblemFigures, object]] = {}  # a problem file, or (its figures, a FigureJob)
    retried: set = set()

    def submit(task) -> None:
        pending[executor.submit(_guarded, task, *solve_args) if isinstance(task, str)
                else executor.submit(draw_figure, task[1])] = task

    def done(task, value) -> None:  # a problem solved (its figures submitted), or a figure drawn (None or why not)
        if isinstance(task, str):
            waiting, jobs = ProblemFigures.take(task, value)
            for job in jobs:
                submit((waiting, job))
            if waiting is None:
                _finish(batch, task, value, progress)
        elif task[0].drawn(value):
            _finish(batch, task[0].path, task[0].complete(_figure_failure), progress)

    def lost(task, message: str) -> None:  # a task the executor lost: its problem fails
        if not isinstance(task, str):
            return done(task, f"figure {task[1].path.name}: {message}")
        _finish(batch, task, _failure_row(Path(task).stem, Status.ERROR, message), progress)

    if rebuild and args[0] is not None and args[3]:  # out and plots
        warm_idle(executor, workers - len(queue))
    while queue or pending:
        while queue and sum(isinstance(t, str) for t in pending.values()) < limit:
            submit(queue.pop(0))
        finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
        broken = []
        for fut in finished:
            task = pending.pop(fut)
            try:
                value = fut.result()
            except BrokenProcessPool:
                broken.append(task)
                continue
            except Exception as e:  # the executor itself failed on this task (e.g. a dask worker died)
                lost(task, f"worker failed: {type(e).__name__}: {e}")
                continue
            done(task, value)
        if broken and not rebuild:  # not our pool: what it lost is reported, never dropped
            for task in broken:
                lost(task, "a worker process died")
        if broken and rebuild:
            # Every task still in the broken pool is lost with it: collect them, rebuild, resubmit once.
            for fut in list(pending):
                broken.append(pending.pop(fut))
            executor = fresh()
            # A problem lost a second time runs alone, so that only a problem that kills a worker by
            # itself is blamed, not the ones that happened to be in flight beside it.
            for task in [t for t in broken if task_key(t) in retried]:
                if not isinstance(task, str):  # a figure lost twice is not drawn a third time
                    lost(task, "the worker process died (twice)")
                    continue
                try:
                    done(task, executor.submit(_guarded, task, *solve_args).result())
                except BrokenProcessPool:
                    lost(task, "the worker process died (twice)")
                    executor = fresh()
            for task in [t for t in broken if task_key(t) not in retried]:
                retried.add(task_key(task))
                submit(task)


def _finish(batch: BatchResult, path: str, outcome: dict, progress) -> None:
    _collect(batch, outcome)
    if progress:
        progress(path, outcome)


def _collect(batch: BatchResult, outcome: dict) -> None:
    batch.rows.extend(outcome["rows"])
    batch.met[outcome["name"]] = bool(outcome["met"])
    if outcome.get("why"):
        batch.messages[outcome["name"]] = outcome["why"]


__all__ = ["run_batch", "solve_file", "make_executor", "write_summary", "summary_rows", "BatchResult"]
