"""One status vocabulary: an exception maps to one status wherever it is caught (planner, solve, batch),
and no exception type escapes solve()."""

from __future__ import annotations

import typing
from pathlib import Path

import pytest

import planner.paths.motion as motion_mod
from planner import batch as batch_mod
from planner.batch import run_batch
from planner.deadline import Timeout
from planner.errors import (
    InfeasibleError,
    ModelFileError,
    ObstacleError,
    PathError,
    SolverError,
    UnknownNameError,
    UnreachableError,
    UnreachableGoalError,
)
from planner.problem import Expected, load_problem
from planner.report import rows_for, to_csv
from planner.rows import SummaryRow
from planner.solve import solve
from planner.status import Status, failure
from planner.timing import PLANNERS, Planner


def _path_bug(*args, **kwargs):
    raise ValueError("a plain ValueError from the path builder")


class _Boom(Planner):
    """A planner with a bug: its ``_plan`` raises a plain ``ZeroDivisionError``."""

    name = "boom"

    def _plan(self, ctx):
        raise ZeroDivisionError("division by zero inside a planner")


class _Stuck(Planner):
    """A planner that raises our InfeasibleError."""

    name = "stuck"

    def _plan(self, ctx):
        raise InfeasibleError("joint 2 too slow", joint=2)


def test_status_is_its_string():
    """A status compares equal to, formats as and is written to CSV as its plain string."""
    assert Status.FEASIBLE == "feasible" and str(Status.VIOLATES) == "violates"
    assert f"{Status.NOT_APPLICABLE}" == "not_applicable" and f"{Status.OK:>4}" == "  ok"
    assert {Status.ERROR} == {"error"} and Status("timeout") is Status.TIMEOUT
    assert to_csv([SummaryRow(problem="p", planner="", status=Status.COMPUTED)]).splitlines()[1].startswith(
        "p,,computed,")


def test_every_expected_status_is_a_status():
    """The statuses a problem file may expect are all in the one vocabulary."""
    allowed = set(typing.get_args(Expected.model_fields["status"].annotation))
    assert "computed" in allowed and allowed <= {s.value for s in Status}


def test_timing_status_is_the_one_enum():
    """planner.timing.Status (and timing.base.Status) is planner.status.Status."""
    from planner.timing import Status as TimingStatus
    from planner.timing.base import Status as BaseStatus

    assert TimingStatus is Status and BaseStatus is Status


@pytest.mark.parametrize("exc, status", [
    (InfeasibleError("x"), Status.INFEASIBLE),
    (PathError("x"), Status.INFEASIBLE),
    (UnreachableError("x"), Status.UNREACHABLE),
    (UnreachableGoalError("x", pillars=[0], hit_point=(0.0, 0.0)), Status.UNREACHABLE),
    (ObstacleError("x", obstacle=0), Status.INVALID),
    (SolverError("x"), Status.FAILED),
    (ModelFileError("m.yaml", "links", "x"), Status.FAILED),
    (UnknownNameError("planner", "nope", ["cubic"]), Status.FAILED),
    (Timeout(), Status.TIMEOUT),
    (ValueError("x"), Status.ERROR),
])
def test_failure_maps_each_error_to_its_status(exc, status):
    """Our errors map to their status with their own message; any other exception to error."""
    got = failure(exc)
    assert got.status is status and got.extras["error"] == type(exc).__name__
    if status not in (Status.ERROR, Status.TIMEOUT):
        assert got.message == str(exc)


def test_an_unexpected_exception_keeps_its_traceback():
    """An unexpected exception's message names its type, text and where it was raised; the traceback is kept."""
    try:
        _path_bug()
    except ValueError as e:
        got = failure(e)
    assert got.status is Status.ERROR
    assert got.message.startswith("ValueError: a plain ValueError from the path builder (")
    assert f"{Path(__file__).name}:" in got.message
    assert "Traceback (most recent call last)" in got.extras["traceback"] and "_path_bug" in got.extras["traceback"]


def test_solve_turns_a_plain_value_error_in_path_building_into_a_status(tmp_path, write_problem, monkeypatch):
    """solve() on a problem whose path building raises ValueError returns an error result, it does not raise."""
    problem = load_problem(write_problem(tmp_path, "p"))
    monkeypatch.setattr(motion_mod, "free_motion", _path_bug)
    result = solve(problem)
    assert result.status is Status.ERROR and result.status == "error"
    assert result.message.startswith("ValueError: a plain ValueError from the path builder")
    assert "_path_bug" in result.extras["traceback"] and result.outcomes == {}
    (row,) = rows_for(result, problem.expected)
    assert row.status == "error" and row.feasible is False and row.met_expected is False


def test_a_planner_bug_is_an_error_outcome_and_the_others_still_run(tmp_path, write_problem, monkeypatch):
    """A planner whose _plan raises ZeroDivisionError is an error row; our InfeasibleError an infeasible one;
    the problem is still solved by the others."""
    monkeypatch.setitem(PLANNERS, "boom", _Boom)
    monkeypatch.setitem(PLANNERS, "stuck", _Stuck)
    result = solve(load_problem(write_problem(tmp_path, "p")), planners=["boom", "stuck", "toppra"])
    assert result.status == Status.FEASIBLE
    boom, stuck = result.outcomes["boom"], result.outcomes["stuck"]
    assert boom.status is Status.ERROR and boom.message.startswith("ZeroDivisionError: division by zero")
    assert "ZeroDivisionError" in boom.extras["traceback"]
    assert stuck.status is Status.INFEASIBLE and stuck.message == "joint 2 too slow"
    rows = {r.planner: r.status for r in rows_for(result)}
    assert rows == {"boom": "error", "stuck": "infeasible", "toppra": "feasible"}


def test_batch_rows_use_the_same_vocabulary(tmp_path, write_problem, monkeypatch):
    """In a batch, solve's error result is the problem's row; an error raised around solve maps as failure()
    maps it; every row status is a Status."""
    folder = tmp_path / "in"
    for name in ("a", "b"):
        write_problem(folder, name)
    monkeypatch.setattr(motion_mod, "free_motion", _path_bug)
    b = run_batch([folder], tmp_path / "out", workers=0, plots=False)
    assert {r.problem: r.status for r in b.rows} == {"a": "error", "b": "error"}
    assert all("got error: ValueError: a plain ValueError" in r.message for r in b.rows)
    assert b.exit_code == 1 and not any(b.met.values())

    for exc in (PathError("corner too sharp"), UnreachableGoalError("trapped", [0], (0.0, 0.0)),
                SolverError("toppra failed"), KeyError("k")):
        def raise_it(*args, exc=exc):
            raise exc
        monkeypatch.setattr(batch_mod, "solve_file", raise_it)
        (row,) = batch_mod._guarded(str(folder / "a.yaml"), None, None, None, False, False)["rows"]
        assert row.status is failure(exc).status and row.message == failure(exc).message
    assert all(r.status is Status(r.status) for r in b.rows)
