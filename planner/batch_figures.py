"""A problem's figures as tasks on the batch's executor, beside the other problems.

A worker that solved a problem writes its CSVs and ``result.json`` into the problem's staging
folder and hands back its figures as :class:`~planner.plot.jobs.FigureJob` (small: the curves are
already thinned). The batch submits each figure as its own task, so that one problem's figures
are drawn by every worker at once, and renames the staging folder into place once the last is
drawn: a problem folder is still complete or absent, never half-drawn.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from planner.outputs import commit_folder

if TYPE_CHECKING:
    from planner.plot.jobs import FigureJob


def draw_figure(job: FigureJob) -> str | None:
    """Draw one figure (in a worker); None, or what went wrong, as text (never raises)."""
    try:
        job.draw()
    except Exception as e:  # a figure's bug fails its problem's folder, not the batch
        return f"figure {Path(job.path).name}: {type(e).__name__}: {e}"
    return None


def warm_up() -> None:
    """Import the drawing modules and draw a joint figure once (in a worker with nothing else to do)."""
    import planner.plot.comparison  # noqa: F401
    import planner.plot.tool_path  # noqa: F401
    from planner.plot.joints import warm_up as joints

    joints()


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


__all__ = ["ProblemFigures", "draw_figure", "task_key", "warm_idle", "warm_up"]
