"""A problem's figures drawn as tasks of the batch's process pool, or of the figure pool of a problem
solved in-process: the same files, pixel for pixel, as drawn in-process (the figures each worker
reuses keep nothing of the previous drawing); a figure that fails makes its problem an error row and
leaves no folder, while the others complete; a figure no pool can take is drawn in-process."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from conftest import UNREACHABLE
from PIL import Image

from planner import batch as batch_mod
from planner.batch import run_batch
from planner.batch_figures import FigurePool, draw_figure, draw_on, drawn


def _draw_failing_comparison(job):
    """draw_figure, except that problem b's comparison figure is of an unknown kind (its drawing raises)."""
    if job.kind == "comparison" and Path(job.path).parent.name.startswith(".b."):
        job = dataclasses.replace(job, kind="no such kind")
    return draw_figure(job)


def _files(folder: Path) -> dict[str, list[str]]:
    return {d.name: sorted(f.name for f in d.iterdir()) for d in sorted(folder.iterdir()) if d.is_dir()}


def test_pool_figures_equal_the_in_process_ones(tmp_path, write_problem):
    """Three problems with figures and one unreachable (no trajectory, no figure) on 2 workers and in-process:
    the same folders and files, every PNG pixel-identical, no staging folder left."""
    src = tmp_path / "in"
    for name, q1 in (("a", 0.5), ("b", -0.4), ("c", 1.2)):
        write_problem(src, name, q1_end=q1)
    write_problem(src, "far", text=UNREACHABLE)
    ref = run_batch([src], tmp_path / "o0", workers=0)
    pool = run_batch([src], tmp_path / "o2", workers=2)
    assert ref.exit_code == pool.exit_code == 0 and pool.met == ref.met
    files = _files(tmp_path / "o0")
    assert _files(tmp_path / "o2") == files and "toppra.png" in files["a"]
    assert files["far"] == ["problem.json", "result.json"]  # no trajectory, no figure: committed by its worker
    for name, names in files.items():
        for f in names:
            if f.endswith(".png"):
                a = np.asarray(Image.open(tmp_path / "o0" / name / f).convert("RGB"))
                b = np.asarray(Image.open(tmp_path / "o2" / name / f).convert("RGB"))
                assert a.shape == b.shape and np.array_equal(a, b), f"{name}/{f}"


def test_a_failing_figure_fails_its_problem(tmp_path, write_problem, monkeypatch):
    """Problem b's comparison figure raises on a worker: b is an error row naming the figure, its folder
    absent and its staging folder removed; a and c complete with every figure."""
    src = tmp_path / "in"
    for name, q1 in (("a", 0.5), ("b", -0.4), ("c", 1.2)):
        write_problem(src, name, q1_end=q1)
    monkeypatch.setattr(batch_mod, "draw_figure", _draw_failing_comparison)
    out = tmp_path / "out"
    b = run_batch([src], out, workers=2)
    (row,) = [r for r in b.rows if r.problem == "b"]
    assert row.status == "error" and row.message.startswith("figure comparison.png: ValueError: unknown")
    assert row.expected == "feasible" and b.met == {"a": True, "b": False, "c": True} and b.exit_code == 1
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["a", "c"]
    assert {"toppra.png", "tool_path.png", "comparison.png", "result.json"} <= set(_files(out)["c"])


def _pngs(folder: Path) -> dict[str, np.ndarray]:
    return {str(f.relative_to(folder)): np.asarray(Image.open(f).convert("RGB")) for f in sorted(folder.rglob("*.png"))}


def test_one_problem_draws_on_the_figure_pool(tmp_path, write_problem, monkeypatch):
    """One problem on 2 workers is solved here and drawn on a FigurePool, which also draws the summary's
    overview: the same files as all in-process, every PNG pixel-identical, the pool's workers gone after."""
    src = write_problem(tmp_path / "in", "a", q1_end=0.5)
    made = []
    monkeypatch.setattr(batch_mod, "FigurePool", lambda: made.append(FigurePool()) or made[-1])
    ref = run_batch([src], tmp_path / "o0", workers=0, summary=True)
    assert not made  # workers=0: everything in this process
    pool = run_batch([src], tmp_path / "o2", workers=2, summary=True)
    assert len(made) == 1 and ref.exit_code == pool.exit_code == 0
    assert _files(tmp_path / "o2") == _files(tmp_path / "o0")
    a, b = _pngs(tmp_path / "o0"), _pngs(tmp_path / "o2")
    assert sorted(a) == sorted(b) and "overview.png" in a and "a/toppra.png" in a
    for name in a:
        assert a[name].shape == b[name].shape and np.array_equal(a[name], b[name]), name
    with pytest.raises(RuntimeError):  # shut down
        made[0].executor.submit(int)


def test_no_plots_starts_no_figure_pool(tmp_path, write_problem, monkeypatch):
    """--no-plots on one problem with workers: no figure pool is made and no PNG is written."""
    src = write_problem(tmp_path / "in", "a")

    def refuse():
        raise AssertionError("a figure pool was made with plots off")

    monkeypatch.setattr(batch_mod, "FigurePool", refuse)
    b = run_batch([src], tmp_path / "out", workers=2, plots=False, summary=True)
    assert b.exit_code == 0 and (tmp_path / "out" / "summary.csv").exists()
    assert not list((tmp_path / "out").rglob("*.png"))


def test_a_figure_the_pool_cannot_take_is_drawn_here(tmp_path):
    """draw_on a shut-down pool, and on no pool, draws the figure in this process: a finished future, the PNG."""
    from concurrent.futures import ProcessPoolExecutor

    from planner.plot.jobs import FigureJob
    from planner.rows import SummaryRow

    closed = ProcessPoolExecutor(1)
    closed.shutdown()
    rows = [SummaryRow(problem="p", planner="toppra", duration_s=2.0, feasible=True, baseline=False, status="feasible")]
    for executor, name in ((closed, "a.png"), (None, "b.png")):
        job = FigureJob("comparison", tmp_path / name, (rows,))
        future = draw_on(executor, job)
        assert future.done() and drawn(future, job) is None and (tmp_path / name).stat().st_size > 1000
