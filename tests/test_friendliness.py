"""Small things a new user meets: "did you mean" for typos in problem and model files, `torque: null`
switching a model's torque bound off, and `planner workspace` printing a summary for people."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planner.cli import main
from planner.errors import ModelFileError, ProblemFileError
from planner.problem import limits_for, load_problem
from planner.robot import load_robot

ROOT = Path(__file__).resolve().parents[1]
LINE = """\
robot: {robot}
task:
  kind: {kind}
  {waypoints}:
    - [0.0, 0.3, 0.45]
    - [0.0, 0.8, 0.45]
{limits}"""


def line_problem(tmp_path: Path, robot="lynxmotion", kind="line", waypoints="waypoints", limits="") -> Path:
    path = tmp_path / "p.yaml"
    path.write_text(LINE.format(robot=robot, kind=kind, waypoints=waypoints, limits=limits))
    return path


@pytest.mark.parametrize("change, line, message", [
    (dict(waypoints="waypoint"), 4,
     "task.waypoint: unknown field; did you mean `waypoints`? allowed: kind, waypoints,"),
    (dict(kind="lin"), 3, "task.kind: Input should be 'free', 'line', 'bug2'"),
    (dict(robot="lynxmotoin"), 1, "robot: robot 'lynxmotoin' does not exist; did you mean `lynxmotion`? Available:"),
    (dict(limits="limits:\n  acceleraton: 3.0\n"), 8, "limits.acceleraton: unknown field; did you mean "
                                                         "`acceleration`? allowed: velocity,"),
], ids=["field", "kind", "robot", "limit"])
def test_did_you_mean_in_problem_files(tmp_path, change, line, message):
    """A mistyped field, kind or robot names the closest valid one."""
    path = line_problem(tmp_path, **change)
    with pytest.raises(ProblemFileError) as e:
        load_problem(path)
    assert str(e.value).startswith(f"{path}:{line}: {message}")
    if change.get("kind"):
        assert str(e.value).endswith("got 'lin'; did you mean `line`?")


def test_no_guess_for_a_word_unlike_any_field(tmp_path):
    """A field like none of the valid ones gets the list of fields only, no guess."""
    path = line_problem(tmp_path, limits="limits:\n  colour: 3.0\n")
    with pytest.raises(ProblemFileError, match=r"limits\.colour: unknown field; allowed: velocity") as e:
        load_problem(path)
    assert "did you mean" not in str(e.value)


def test_did_you_mean_in_model_files(tmp_path):
    """A mistyped field in a robot model file names the closest valid one, with file and line."""
    text = (ROOT / "models" / "lynxmotion.yaml").read_text().replace("  velocity: 2.0", "  velocty: 2.0")
    model = tmp_path / "arm.yaml"
    model.write_text(text)
    line = text.splitlines().index(next(ln for ln in text.splitlines() if ln.startswith("  velocty:"))) + 1
    with pytest.raises(ModelFileError) as e:
        load_robot(model)
    assert str(e.value).startswith(f"{model}:{line}: limits.velocty: unknown field; did you mean `velocity`?")


def _arm_with_torque(tmp_path: Path) -> Path:
    text = (ROOT / "models" / "lynxmotion.yaml").read_text()
    text = text.replace("  jerk: 50.0", "  jerk: 50.0\n  torque: [80.0, 60.0, 30.0, 10.0, 10.0]", 1)
    model = tmp_path / "arm_torque.yaml"
    model.write_text(text.replace("name: lynxmotion", "name: arm_torque"))
    return model


def test_torque_null_switches_the_model_bound_off(tmp_path):
    """`torque: null` drops a model's torque bound; omitted keeps it; a value replaces it."""
    model = _arm_with_torque(tmp_path)
    cases = {"": [80.0, 60.0, 30.0, 10.0, 10.0], "limits:\n  torque: null\n": None,
             "limits:\n  torque: 12.0\n": [12.0] * 5}
    for limits, expected in cases.items():
        problem = load_problem(line_problem(tmp_path, robot=model.name, limits=limits))
        tau_max = limits_for(problem, problem.robot_model()).tau_max
        assert (tau_max is None) if expected is None else np.array_equal(tau_max, expected), limits
        if expected is None:
            assert problem.resolved()["limits"]["torque"] is None


def test_torque_null_solves_as_without_a_bound(tmp_path):
    """With `torque: null`, toppra's duration equals the same task's on the model without a torque bound."""
    from planner.solve import solve

    model = _arm_with_torque(tmp_path)
    plain = solve(load_problem(line_problem(tmp_path, limits="planners: [toppra]\n")))
    bounded = load_problem(line_problem(tmp_path, robot=model.name, limits="planners: [toppra]\n"))
    off = load_problem(line_problem(tmp_path, robot=model.name, limits="limits:\n  torque: null\nplanners: [toppra]\n"))
    res_off, res_bounded = solve(off), solve(bounded)
    assert res_off.outcomes["toppra"].report.max_torque_ratio is None
    assert res_bounded.outcomes["toppra"].report.max_torque_ratio is not None
    assert res_off.outcomes["toppra"].duration_s == pytest.approx(plain.outcomes["toppra"].duration_s, rel=1e-9)


def test_workspace_prints_a_summary_for_people(tmp_path, capsys):
    """`planner workspace` prints the extent in m, the hull size with its unit and the files, not JSON."""
    assert main(["workspace", "lynxmotion", "--samples", "9", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert not out.lstrip().startswith("{")
    assert "reach from the shoulder (0, 0, 0.2) m: " in out
    assert "convex-hull volume:" in out and "m^3" in out
    assert str(tmp_path / "workspace_lynxmotion_limits.png") in out
    for axis in ("x", "y", "z"):
        assert f"  {axis}: " in out
    assert "6561 tool points, 9 samples per joint; joint 5 held" in out  # 9^4: a grid


def test_workspace_of_a_seven_joint_arm_says_its_samples_are_random(tmp_path, capsys):
    """The Panda's 6 moving joints at 15 samples each would be 1.1e7 points: seeded uniform samples instead,
    and the summary says so (not "15 samples per joint")."""
    assert main(["workspace", "panda", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "200000 tool points, seeded uniform samples (a grid of 15 per joint would be larger)" in out
