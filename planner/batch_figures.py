"""A problem's figures as tasks on worker processes, beside the other problems.

A worker that solved a problem writes its CSVs and ``result.json`` into the problem's staging
folder and hands back its figures as :class:`~planner.plot.jobs.FigureJob` (small: the curves are
already thinned). The batch submits each figure as its own task, so that one problem's figures
are drawn by every worker at once, and renames the staging folder into place once the last is
drawn: a problem folder is still complete or absent, never half-drawn.

Problems solved in the command's own process (a single problem, or one worker) hand their figures
to a :class:`FigurePool` instead: two processes started before the first solve, which import
matplotlib and warm up on the other core while it runs.
"""

from __future__ import annotations

import shutil
import signal
import threading
from collections.abc import Callable
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planner.executors import kill_pool
from planner.outputs import commit_folder
from planner.plot.jobs import FigureJob, draw_figure, warm_up

FIGURE_WORKERS = 2  # the figure pool's processes: this machine's cores
# What the figure pool's fork server imports once, before it forks the workers (a failed import is skipped).
PRELOAD = ["planner.plot.preload"]


@dataclass
class ProblemFigures:
    """One problem waiting for its figures: the outcome to report, its staging and final folders."""

    path: str                 # the problem file
    outcome: dict             # what solve_file returned, reported once the figures are drawn
    stage: Path
    folder: Path
    left: int                 # figures not drawn yet
    errors: list[str] = field(default_factory=list)

    @classmethod
    def take(cls, path: str, outcome: dict) -> tuple[ProblemFigures | None, list]:
        """Split an outcome into its waiting problem and figure jobs (None and []: nothing to wait for)."""
        jobs = outcome.pop("figures", None)
        if not jobs:
            return None, []
        return cls(path, outcome, Path(outcome.pop("stage")), Path(outcome.pop("folder")), len(jobs)), jobs

    def drawn(self, error: str | None) -> bool:
        """Count one figure as done (``error``: it failed); True once all are."""
        self.left -= 1
        if error:
            self.errors.append(error)
        return self.left == 0

    def complete(self, failure_row: Callable[[str, str, str], dict]) -> dict:
        """Rename the staging folder into place and return the outcome; after a failed figure, remove
        it and return ``failure_row(name, message, expected)``."""
        if self.errors:
            shutil.rmtree(self.stage, ignore_errors=True)
            return failure_row(self.outcome["name"], "; ".join(self.errors), self.outcome.get("expected", ""))
        commit_folder(self.stage, self.folder)
        return self.outcome


def task_key(task: str | tuple[ProblemFigures, Any]) -> str | tuple[str, str]:
    """A batch task's identity across a pool rebuild: its problem file, or (problem file, figure file).

    ``task`` is a problem file or (its figures, a :class:`~planner.plot.jobs.FigureJob`); the job is typed Any
    until the batch's queue says FigureJob (it holds ``object`` today).
    """
    return task if isinstance(task, str) else (task[0].path, str(task[1].path))


def warm_idle(executor: Executor, idle: int) -> None:
    """Have ``idle`` workers that no problem will occupy get ready to draw (:func:`warm_up`)."""
    for _ in range(idle):
        executor.submit(warm_up)


class FigurePool:
    """Worker processes that draw the figures of the problems this process solves.

    Made before the first solve: the workers are forked from a fork server that imports the drawing
    modules and draws an empty figure once (:mod:`planner.plot.preload`), and each warms up
    (:func:`~planner.plot.jobs.warm_up`), all while this process solves: a thread waits for the server
    (the pool cannot fork a worker before the server has loaded). A problem's figures are then
    drawn side by side while the next problem solves. A figure the pool cannot draw (it failed to
    start, or a worker died) is drawn in this process instead.
    """

    def __init__(self, workers: int = FIGURE_WORKERS) -> None:
        import multiprocessing  # (and the process pool) only when figures are drawn
        from concurrent.futures import ProcessPoolExecutor

        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(PRELOAD)
        self.executor: Executor = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                                      initializer=signal.signal,
                                                      initargs=(signal.SIGINT, signal.SIG_IGN))
        self._waiting: list[tuple[ProblemFigures, list[tuple[Future, FigureJob]]]] = []
        self._starting = threading.Thread(target=_start, args=(self.executor, workers), daemon=True)
        self._starting.start()

    def hand(self, waiting: ProblemFigures, jobs: list[FigureJob]) -> None:
        """Submit a problem's figures (:meth:`ProblemFigures.take`)."""
        self._starting.join()
        self._waiting.append((waiting, [(draw_on(self.executor, job), job) for job in jobs]))

    def finished(self, wait: bool = False) -> list[ProblemFigures]:
        """The problems whose figures are all drawn, in the order handed (with ``wait``, all of them)."""
        done = []
        while self._waiting and (wait or all(f.done() for f, _ in self._waiting[0][1])):
            waiting, futures = self._waiting.pop(0)
            for future, job in futures:
                waiting.drawn(drawn(future, job))
            done.append(waiting)
        return done

    def close(self, kill: bool = False) -> None:
        """Stop the workers: after their figures, or now (``kill``: Ctrl-C)."""
        if kill:
            kill_pool(self.executor)
        else:
            self.executor.shutdown(wait=True)


def _start(executor: Executor, workers: int) -> None:
    """Start the pool's workers and have them warm up (in a thread: this waits for the fork server)."""
    try:
        warm_idle(executor, workers)
    except Exception:  # noqa: S110  the pool did not start: its figures are drawn in the command's process
        pass


def draw_on(executor: Executor | None, job: FigureJob) -> Future:
    """``draw_figure(job)`` on ``executor``; without one, or if it cannot take the job (a broken or shut-down
    pool), drawn here, as a finished future."""
    if executor is not None:
        try:
            return executor.submit(draw_figure, job)
        except Exception:  # noqa: S110  drawn here instead
            pass
    future: Future = Future()
    future.set_result(draw_figure(job))
    return future


def drawn(future: Future, job: FigureJob) -> str | None:
    """A figure's outcome (:func:`draw_figure`'s) from :func:`draw_on`'s future; drawn here if the pool lost it."""
    try:
        return future.result()
    except Exception:  # the pool broke (a worker died): this process still has the figure's data
        return draw_figure(job)


__all__ = ["FIGURE_WORKERS", "FigurePool", "ProblemFigures", "draw_figure", "draw_on", "drawn", "task_key",
           "warm_idle", "warm_up"]
