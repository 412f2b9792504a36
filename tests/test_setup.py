"""The problem is worked out once (issue 14): a frozen Setup, read by solve, outputs and ``planner verify``."""

from __future__ import annotations

import dataclasses
import io

import numpy as np
import pytest

import planner.setup
from planner.checks.command import run_verify
from planner.outputs import write_problem_outputs
from planner.problem import load_problem
from planner.report import rows_for
from planner.solve import solve


def _counting(monkeypatch, module, name: str) -> list:
    """Replace ``module.name`` by a wrapper that records each call; returns the list of calls."""
    calls: list = []
    real = getattr(module, name)

    def wrapper(*args, **kwargs):
        calls.append(args)
        return real(*args, **kwargs)

    monkeypatch.setattr(module, name, wrapper)
    return calls


def test_solve_and_outputs_resolve_limits_once(tmp_path, write_problem, monkeypatch):
    """solve + write_problem_outputs resolve the limits and load the robot once, however many planners run."""
    problem = load_problem(write_problem(tmp_path, "p"))
    limits = _counting(monkeypatch, planner.setup, "limits_for")
    payloads = _counting(monkeypatch, planner.setup, "payload_for")
    robots = _counting(monkeypatch, type(problem), "robot_model")
    result = solve(problem)
    write_problem_outputs(problem, result, rows_for(result, problem.expected), tmp_path / "out", plots=False)
    assert result.status == "feasible" and len(result.outcomes) == 2
    assert (len(limits), len(payloads), len(robots)) == (1, 1, 1)
    assert result.setup is not None and result.motion is result.setup.input
    assert (tmp_path / "out" / "p" / "toppra.csv").exists()


def test_setup_is_frozen_and_holds_the_problems_values(tmp_path, write_problem):
    """The Setup cannot be changed; its limits are the problem's over the model's (velocity 1.5, the
    model's acceleration 7.0 kept per joint as the file gives it), its payload the model's (none given)."""
    problem = load_problem(write_problem(tmp_path, "p", velocity=1.5))
    setup = planner.setup.build_setup(problem)
    with pytest.raises(dataclasses.FrozenInstanceError):
        setup.payload = 1.0  # type: ignore[misc]
    assert np.array_equal(setup.limits.v_max, np.full(5, 1.5))
    assert np.array_equal(setup.limits.a_max, np.full(5, 7.0))
    assert setup.payload == setup.robot.payload
    assert np.allclose(setup.motion.joint_waypoints, [[0.0, 0.5, -0.5, 0.0, 0.0], [0.5, 0.8, -0.9, 0.2, 0.3]])


def test_problem_payload_and_torque_null_override_the_model(tmp_path, write_problem, free_problem_text):
    """``payload: {mass, com}`` becomes a Payload and ``torque: null`` removes the model's torque bound."""
    text = free_problem_text("p").replace("  acceleration: 7.0\n", "  acceleration: 7.0\n  torque: null\n")
    text += "payload: {mass: 0.4, com: [0.0, 0.0, 0.05]}\n"
    setup = planner.setup.build_setup(load_problem(write_problem(tmp_path, "p", text=text)))
    assert setup.limits.tau_max is None
    assert setup.payload.mass == 0.4 and np.array_equal(setup.payload.com, [0.0, 0.0, 0.05])


def test_planner_verify_reads_the_setup(tmp_path, write_problem, monkeypatch):
    """``planner verify`` works the problem out once too, and passes the trajectory ``planner solve`` wrote."""
    path = write_problem(tmp_path, "p")
    problem = load_problem(path)
    result = solve(problem, ["toppra"])
    write_problem_outputs(problem, result, rows_for(result, problem.expected), tmp_path / "out", plots=False)
    limits = _counting(monkeypatch, planner.setup, "limits_for")
    out = io.StringIO()
    assert run_verify(tmp_path / "out" / "p" / "toppra.csv", path, out=out, err=io.StringIO()) == 0
    assert len(limits) == 1 and out.getvalue().rstrip().endswith("feasible")


LINE_THROUGH_A_PILLAR = """\
name: line_pillar
robot: lynxmotion
task:
  kind: line
  waypoints: [[0.0, 0.3, 0.45], [0.0, 0.8, 0.45]]
  tool_pitch: 0.0
  stop_at_waypoints: true
obstacles:
  - cylinder: {center: [CENTRE_X, 0.55], radius: 0.05}
planners: [toppra, lspb]
"""


@pytest.mark.parametrize("centre_x, hit", [(0.0, True), (0.3, False)])
def test_pillars_of_a_line_task_are_judged(tmp_path, centre_x, hit):
    """A line task's pillars reach the verifier: a line through a pillar's axis (the tool passes its centre:
    clearance -r) violates for every planner; a pillar 0.3 m beside the line's middle (clearance 0.3 - r)
    is judged and passes."""
    path = tmp_path / "line_pillar.yaml"
    path.write_text(LINE_THROUGH_A_PILLAR.replace("CENTRE_X", str(centre_x)))
    result = solve(load_problem(path))
    for name in ("toppra", "lspb"):
        report = result.outcomes[name].report
        kinds = {v.kind for v in report.violations}
        assert ("clearance_tool" in kinds) is hit
        assert report.min_clearance_tool_m == pytest.approx(-0.05 if hit else 0.25, abs=2e-4)
    assert (result.status.value == "infeasible") is hit


def test_no_planner_that_applies_is_said_so(tmp_path, write_problem, free_problem_text):
    """Asked only for planners that do not apply, a problem is ``not_applicable`` with each planner's reason,
    not ``infeasible`` with an empty message."""
    path = tmp_path / "p.yaml"
    path.write_text(free_problem_text("p").replace("[cubic, toppra]", "[ruckig_online]"))
    result = solve(load_problem(path))
    assert result.status.value == "not_applicable"
    assert result.message == "no planner asked for applies to this free task: ruckig_online: does not apply to " \
                             "this task"
    assert result.met_expected(load_problem(path).expected)[0] is False
