"""Each shipped problem pins its headline number one-sidedly (``max_duration`` on trajectory tasks
that have one, ``min_area_mm2`` on parallel workspaces), and a result beyond the pin fails."""

from pathlib import Path

import pytest

import planner
from planner.errors import ProblemFileError
from planner.problem import Expected
from planner.solve import SolveResult

PROBLEMS = sorted((Path(__file__).resolve().parents[1] / "problems").glob("*.yaml"))


def test_every_problem_with_a_headline_number_pins_it():
    """Feasible trajectory problems carry max_duration, parallel workspaces min_area_mm2, nothing else either."""
    for path in PROBLEMS:
        p = planner.load_problem(path)
        feasible_motion = p.expected.status == "feasible" and p.task.kind in ("free", "line", "bug2")
        assert (p.expected.max_duration is not None) == feasible_motion, path.name
        assert (p.expected.min_area_mm2 is not None) == (p.task.kind == "parallel_workspace"), path.name


def test_a_result_beyond_the_pin_fails():
    """An area 1 mm^2 under min_area_mm2 fails, at it passes; a missing area fails too."""
    res = SolveResult("p", "parallel_workspace", "computed", "", {}, extras={"parallel": {"area_mm2": 64975.0}})
    assert not res.met_expected(Expected(status="computed", min_area_mm2=64976))[0]
    assert res.met_expected(Expected(status="computed", min_area_mm2=64975))[0]
    bare = SolveResult("p", "parallel_workspace", "computed", "", {})
    met, why = bare.met_expected(Expected(status="computed", min_area_mm2=1.0))
    assert not met and "area" in why


def test_min_area_on_a_motion_task_is_a_file_error(tmp_path, free_problem_text):
    """min_area_mm2 on a free task is reported at its line."""
    text = free_problem_text("p").replace("expected: {status: feasible}",
                                          "expected:\n  status: feasible\n  min_area_mm2: 10")
    f = tmp_path / "p.yaml"
    f.write_text(text)
    with pytest.raises(ProblemFileError, match=r"p.yaml:14: expected.min_area_mm2: only a parallel_workspace"):
        planner.load_problem(f)
