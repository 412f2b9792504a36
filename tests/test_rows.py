"""Summary rows as typed records: :class:`~planner.rows.SummaryRow` keeps summary.csv, summary.md and
result.json as the code before it wrote them. The references are the committed ``results/`` (each
problem's ``result.json``, ``summary.csv`` and ``summary.md``), written by the dict-based rows."""

from __future__ import annotations

import dataclasses
import json
import pickle
import shutil
from pathlib import Path

import pytest
from conftest import UNREACHABLE

from planner.batch import run_batch
from planner.cli import main
from planner.errors import InfeasibleError
from planner.outputs import completed_rows, file_hash
from planner.problem import load_problem
from planner.report import COLUMNS, rows_for, to_csv
from planner.rows import EXTRA_COLUMNS, SummaryRow
from planner.solve import solve
from planner.status import Status
from planner.timing import PLANNERS, Planner

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "results"
COMMITTED = sorted(RESULTS.glob("*/result.json"))


def _committed_rows() -> list[dict]:
    return [r for f in COMMITTED for r in json.loads(f.read_text())["rows"]]


def _committed_shapes() -> set[tuple[str, ...]]:
    """The key sequences of the committed rows (a planner's verified row, an unverified one, a problem's only row)."""
    return {tuple(r) for r in _committed_rows()}


class _Stuck(Planner):
    """A planner that finds no trajectory (our InfeasibleError): a planner's row without the verifier's fields."""

    name = "stuck"

    def _plan(self, ctx):
        raise InfeasibleError("joint 2 too slow", joint=2)


def test_the_fields_are_the_committed_summary_header_in_order():
    """SummaryRow's first fields are summary.csv's header as committed, name for name; the first 14 are COLUMNS."""
    header = (RESULTS / "summary.csv").read_text().splitlines()[0].split(",")
    names = [f.name for f in dataclasses.fields(SummaryRow)]
    assert names[:len(header)] == header == COLUMNS + EXTRA_COLUMNS
    assert header[:14] == COLUMNS


def test_committed_rows_read_back_to_the_same_json():
    """Every row of every committed result.json (all three shapes) reads as a SummaryRow and writes back to
    the same keys, in the same order, with the same values."""
    rows = _committed_rows()
    assert len(_committed_shapes()) >= 3 and len(rows) > 50
    for d in rows:
        row = SummaryRow.from_dict(d)
        assert isinstance(row.status, Status) and row.problem == d["problem"]
        assert json.dumps(row.to_dict()) == json.dumps(d)


def test_a_row_round_trips_through_dict_and_pickle():
    """A row with every field set, and the batch's failure row, come back equal from to_dict/from_dict and from
    pickle (the worker pool's transport); a row is frozen."""
    values = {"str": "link 3", "bool": True, "float": 0.25}
    full = SummaryRow(problem="p", planner="toppra", status=Status.VIOLATES, **{
        f.name: values[next(t for t in ("bool", "float", "str") if t in str(f.type))]
        for f in dataclasses.fields(SummaryRow) if f.name not in ("problem", "planner", "status")})
    failure = SummaryRow(problem="p", planner="", status=Status.TIMEOUT, met_expected=False, expected="feasible",
                         message="timed out after 8 s")
    for row in (full, failure, SummaryRow(problem="q", planner="lspb", status=Status.FEASIBLE, baseline=True)):
        assert SummaryRow.from_dict(json.loads(json.dumps(row.to_dict()))) == row
        assert pickle.loads(pickle.dumps(row)) == row
    assert list(failure.to_dict()) == ["problem", "planner", "status", "feasible", "expected", "met_expected",
                                       "message"]  # the batch's failure row as it was written
    with pytest.raises(dataclasses.FrozenInstanceError):
        full.problem = "other"  # type: ignore[misc]


@pytest.mark.parametrize(("data", "match"), [
    ({"problem": "p", "planner": "x", "status": "feasible", "speed": 1.0}, "unknown keys"),
    ({"problem": "p", "status": "feasible"}, "missing"),
    ({"problem": "p", "planner": "x", "status": "fine"}, "not a valid Status"),
    ({"problem": "p", "planner": "x", "status": "feasible", "duration_s": "8"}, "duration_s"),
    ({"problem": "p", "planner": "x", "status": "feasible", "feasible": 1}, "feasible"),
    ({"problem": "p", "planner": "x", "status": "feasible", "duration_s": True}, "duration_s"),
])
def test_from_dict_rejects_what_is_not_a_row(data, match):
    """An unknown key, a missing one, an unknown status or a value of the wrong type is a ValueError."""
    with pytest.raises(ValueError, match=match):
        SummaryRow.from_dict(data)


def test_from_dict_takes_json_integers_as_floats():
    """A JSON integer in a float field (``8`` for 8 s) reads as a float: the row is typed, its cells the same."""
    row = SummaryRow.from_dict({"problem": "p", "planner": "x", "status": "feasible", "duration_s": 8})
    assert type(row.duration_s) is float and row.csv_cells()[4] == "8"


def test_rows_for_writes_the_committed_shapes(tmp_path, write_problem, monkeypatch):
    """rows_for's rows (verified, a planner without a trajectory, a problem no planner ran) write result.json keys
    in one of the committed files' key sequences."""
    monkeypatch.setitem(PLANNERS, "stuck", _Stuck)
    free = load_problem(write_problem(tmp_path, "p"))
    result = solve(free, planners=["cubic", "toppra", "stuck"])
    rows = rows_for(result, free.expected)
    far = load_problem(write_problem(tmp_path, "far", text=UNREACHABLE))
    rows += rows_for(solve(far), far.expected)
    shapes = [tuple(r.to_dict()) for r in rows]
    assert len(set(shapes)) == 3 and set(shapes) <= _committed_shapes()
    assert [r.status for r in rows] == ["feasible", "feasible", "infeasible", "unreachable"]
    assert rows[1].speedup == pytest.approx(rows[1].baseline_s / rows[1].duration_s)
    assert rows[1].peak_torque_Nm == max(result.outcomes["toppra"].report.sizing.peak_torque)
    assert rows[1].min_clearance_m is None and rows[1].path_judged is True  # no obstacles; toppra follows the path


def test_report_regenerates_the_committed_summary_from_the_result_files(tmp_path, capsys):
    """``planner report`` on a folder holding only the committed result.json files writes summary.csv and
    summary.md equal, character for character, to the committed ones, and prints the latter."""
    for f in COMMITTED:
        (tmp_path / f.parent.name).mkdir()
        shutil.copy(f, tmp_path / f.parent.name / f.name)
    assert main(["report", str(tmp_path)]) == 0
    assert (tmp_path / "summary.csv").read_text() == (RESULTS / "summary.csv").read_text()
    assert (tmp_path / "summary.md").read_text() == (RESULTS / "summary.md").read_text()
    assert capsys.readouterr().out == (RESULTS / "summary.md").read_text() + "\n"


def test_resume_reads_the_committed_m_line_result(tmp_path):
    """``--resume`` keeps results/m_line (a file written by the dict-based rows) without solving: the batch's
    rows are the file's, typed, and its summary.csv lines are the committed summary.csv's m_line lines."""
    source = ROOT / "problems" / "m_line.yaml"
    data = json.loads((RESULTS / "m_line" / "result.json").read_text())
    data["source_hash"] = file_hash(source)  # current whatever edits the problem file had since results/ was run
    (tmp_path / "m_line").mkdir()
    (tmp_path / "m_line" / "result.json").write_text(json.dumps(data, indent=2) + "\n")
    assert completed_rows(tmp_path / "m_line", source) == [SummaryRow.from_dict(r) for r in data["rows"]]

    batch = run_batch([source], tmp_path, workers=0, resume=True, plots=False)
    assert [r.to_dict() for r in batch.rows] == data["rows"] and batch.met == {"m_line": True}
    committed = [ln for ln in (RESULTS / "summary.csv").read_text().splitlines() if ln.startswith("m_line,")]
    assert to_csv(batch.rows).splitlines()[1:] == committed
    assert not (tmp_path / "m_line" / "toppra.csv").exists()  # not solved again


def test_a_result_file_whose_rows_do_not_read_is_solved_again(tmp_path):
    """A result.json row with an unknown status is not a completed run: ``completed_rows`` gives None."""
    source = ROOT / "problems" / "m_line.yaml"
    data = json.loads((RESULTS / "m_line" / "result.json").read_text())
    data["source_hash"] = file_hash(source)
    data["rows"][0]["status"] = "splendid"
    (tmp_path / "m_line").mkdir()
    (tmp_path / "m_line" / "result.json").write_text(json.dumps(data))
    assert completed_rows(tmp_path / "m_line", source) is None
