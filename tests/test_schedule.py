"""The batch's hand-out order: longest first, from a previous run's result.json."""

from __future__ import annotations

import json
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from planner import batch as batch_mod
from planner.batch import run_batch
from planner.schedule import longest_first, previous_cost
from planner.status import Status


def _previous(out: Path, name: str, solve_ms: list[float]) -> None:
    """A result.json as a previous run leaves it, with planners that took ``solve_ms`` each."""
    folder = out / name
    folder.mkdir(parents=True)
    planners = {f"p{i}": {"status": "ok", "solve_ms": ms, "duration_s": 1.0} for i, ms in enumerate(solve_ms)}
    (folder / "result.json").write_text(json.dumps({"problem": name, "planners": planners, "rows": []}))


def test_previous_cost_sums_the_planners_solve_times(tmp_path):
    _previous(tmp_path, "a", [250.0, 1500.0, 0.5])
    _previous(tmp_path, "analysis", [])
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "result.json").write_text("{not json")
    assert previous_cost(tmp_path / "a") == 1.7505
    assert previous_cost(tmp_path / "analysis") == 0.0
    assert previous_cost(tmp_path / "broken") is None
    assert previous_cost(tmp_path / "missing") is None


def test_longest_first_puts_unknown_then_longest(tmp_path):
    for name, ms in (("short", [10.0]), ("long", [3000.0, 900.0]), ("mid", [1200.0]), ("zero", []), ("tie", [1200.0])):
        _previous(tmp_path, name, ms)
    files = ["in/short.yaml", "in/new1.yaml", "in/long.yaml", "in/zero.yaml", "in/mid.yaml", "in/new2.yaml",
             "in/tie.yaml"]
    names = {f: Path(f).stem for f in files}
    assert longest_first(files, tmp_path, names) == [
        "in/new1.yaml", "in/new2.yaml",                 # never solved: may be long, given order kept
        "in/long.yaml", "in/mid.yaml", "in/tie.yaml",   # 3.9 s, then 1.2 s twice in the given order
        "in/short.yaml", "in/zero.yaml"]
    assert longest_first(files, None, names) == files  # no output folder: nothing to go by


def test_a_pool_receives_the_longest_problem_first(tmp_path, write_problem, monkeypatch):
    """run_batch hands problems to its executor longest first, by the previous run's result.json."""
    src = tmp_path / "in"
    for name in ("a", "b", "c", "d"):
        write_problem(src, name)
    out = tmp_path / "out"
    for name, ms in (("a", [5.0]), ("b", [50.0]), ("d", [20.0])):  # c: no previous result
        _previous(out, name, ms)
    order: list[str] = []
    lock = threading.Lock()

    def record(path, *args):
        with lock:
            order.append(Path(path).stem)
        return batch_mod._failure_row(Path(path).stem, Status.ERROR, "not solved (test)")

    monkeypatch.setattr(batch_mod, "_guarded", record)
    with ThreadPoolExecutor(max_workers=1) as pool:
        result = run_batch([src], out, workers=1, plots=False, executor=pool)
    assert order == ["c", "b", "d", "a"]
    assert [r.problem for r in result.rows] == ["a", "b", "c", "d"]  # the rows keep the files' order
