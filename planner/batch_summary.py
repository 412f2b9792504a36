"""A batch's summary: ``summary.csv`` and ``summary.md`` over every problem folder of the output, and the
overview figure."""

from __future__ import annotations

from concurrent.futures import Executor
from pathlib import Path
from typing import TYPE_CHECKING

from planner.batch_figures import draw_on, drawn
from planner.errors import PlannerError
from planner.rows import SummaryRow

if TYPE_CHECKING:  # pragma: no cover
    from planner.batch import BatchResult


def summary_rows(new_rows: list[SummaryRow], out: str | Path) -> list[SummaryRow]:
    """The rows of every problem in the output folder: ``new_rows`` (this run's), and for each other problem
    folder in ``out`` the rows of its ``result.json``, in problem-name order."""
    from planner.outputs import folder_rows

    fresh = {r.problem for r in new_rows}
    older = [r for name, rows in folder_rows(Path(out)).items() if name not in fresh for r in rows]
    return sorted(new_rows + older, key=lambda r: r.problem)  # stable: each problem's planner order kept


def write_summary(batch: BatchResult, out: str | Path, plots: bool = True, executor: Executor | None = None) -> None:
    """summary.csv and summary.md under ``out`` (atomic), plus the overview figure if ``plots``
    (drawn on ``executor`` if given, else here).

    They list every problem folder in ``out``, this run's rows replacing older ones of the same problem.
    """
    from planner.outputs import atomic_write
    from planner.plot.jobs import FigureJob
    from planner.report import to_csv, to_markdown

    out = Path(out)
    rows = summary_rows(batch.rows, out)
    overview = FigureJob("overview", out / "overview.png", ([r for r in rows if r.duration_s is not None],))
    drawing = draw_on(executor, overview) if plots else None
    atomic_write(out / "summary.csv", to_csv(rows))
    atomic_write(out / "summary.md", to_markdown(rows))
    error = None if drawing is None else drawn(drawing, overview)
    if error:
        raise PlannerError(error)


__all__ = ["summary_rows", "write_summary"]
