"""The problem set is the regression suite: each file's ``expected:`` block must hold."""

from pathlib import Path

import pytest

import planner

PROBLEMS = sorted((Path(__file__).resolve().parents[1] / "problems").glob("*.yaml"))


@pytest.mark.parametrize("path", PROBLEMS, ids=[p.stem for p in PROBLEMS])
def test_problem_meets_expected(path):
    """The problem's status (and message) is as expected; on feasible ones toppra and ruckig pass the verifier."""
    problem = planner.load_problem(path)
    result = planner.solve(problem)
    met, why = result.met_expected(problem.expected)
    assert met, why
    if problem.expected.status == "feasible" and result.outcomes:
        for name in ("toppra", "ruckig"):
            if name in result.outcomes:
                o = result.outcomes[name]
                assert o.feasible, (name, o.message, o.report and o.report.messages)
        toppra = result.outcomes.get("toppra")
        if toppra is not None:
            for o in result.outcomes.values():
                if o.feasible and o.planner != "ruckig_online":
                    assert toppra.duration_s <= o.duration_s * (1 + 1e-9), o.planner
