"""`validate` runs the cheap geometric checks (reach, joint limits, blended reversals) as file errors,
a file that expects that outcome stays valid, and verdicts read as sentences: "invalid, as expected",
`computed` for analyses, a message shared by every planner said once, baselines off the lines named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planner.cli import main
from planner.problem import load_problem
from planner.report import read_csv

ROOT = Path(__file__).resolve().parents[1]
SHOULDER = np.array([0.0, 0.0, 0.2])  # models/lynxmotion.yaml: d1
REACH = 1.2                           # L1 + L2 + L3
Q2_MAX = np.deg2rad(150.0)            # models/lynxmotion.yaml: joints 2-4 within +-150 deg

REACH_FILE = """\
robot: lynxmotion
task:
  kind: line
  waypoints:
    - [0.0, 0.3, 0.45]
    - [0.0, 1.5, 0.45]
{expected}"""
JOINTS_FILE = """\
robot: lynxmotion
task:
  kind: free
  joint_waypoints:
    - [0.0, 0.5, -0.5, 0.0, 0.0]
    - [0.5, 2.8, -0.9, 0.2, 0.3]
{expected}"""
REVERSAL_FILE = """\
robot: lynxmotion
task:
  kind: line
  waypoints:
    - [0.0, 0.3, 0.45]
    - [0.0, 0.8, 0.45]
    - [0.0, 0.3, 0.45]
  stop_at_waypoints: false
  blend_tolerance: 0.01
{expected}"""


def run(argv: list) -> int:
    try:
        return main([str(a) for a in argv])
    except SystemExit as e:
        return e.code


def _write(tmp_path: Path, name: str, template: str, expected: str = "") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(template.format(expected=expected))
    return path


def _reach_message() -> str:
    dist = np.linalg.norm(np.array([0.0, 1.5, 0.45]) - SHOULDER)
    return (f"task.waypoints[1]: point 2 (0, 1.5, 0.45) is {dist:.4f} m from the shoulder (0, 0, 0.2); the reach is "
            f"{REACH:.2f} m (L1 + L2 + L3): the task is unreachable (if that is the point, say so with "
            "expected: {status: unreachable})")


CASES = {
    "reach": (REACH_FILE, 6, _reach_message()),
    "joint_limits": (JOINTS_FILE, 6, f"task.joint_waypoints[1]: joint 2 = 2.8000 rad lies outside its limits "
                     f"[{-Q2_MAX:.4f}, {Q2_MAX:.4f}] rad: the task is infeasible (if that is the point, say so with "
                     "expected: {status: infeasible})"),
    "reversal": (REVERSAL_FILE, 6, "task.waypoints[1]: the path reverses at waypoint 2 (0, 0.8, 0.45) m (A -> B -> A), "
                 "and a reversal cannot be blended with stop_at_waypoints: false; rest there (stop_at_waypoints: "
                 "true): the task is infeasible (if that is the point, say so with expected: {status: infeasible})"),
}


@pytest.mark.parametrize("case", CASES)
def test_validate_reports_geometric_errors_as_file_errors(tmp_path, capsys, case):
    """Out of reach, a joint waypoint beyond its limit, a blended reversal: exit 3, `file:line: field: message`."""
    template, line, message = CASES[case]
    path = _write(tmp_path, case, template)
    assert run(["validate", path]) == 3
    assert capsys.readouterr().err.splitlines() == [f"{path}:{line}: {message}"]


@pytest.mark.parametrize("case", CASES)
def test_solve_reports_them_as_invalid_files(tmp_path, capsys, case):
    """`solve` on such a file exits 3 (not 1, not a ValueError) and writes no problem folder."""
    template, line, message = CASES[case]
    path = _write(tmp_path, case, template)
    out = tmp_path / "out"
    assert run(["solve", path, "--out", out, "--workers", "0", "--no-plots"]) == 3
    err = capsys.readouterr().err
    assert f"{path}:{line}: {message}" in err.splitlines() and "Traceback" not in err
    assert not [p for p in out.iterdir() if p.is_dir()]


@pytest.mark.parametrize("case, status", [("reach", "unreachable"), ("joint_limits", "infeasible"),
                                          ("reversal", "infeasible")])
def test_a_file_expecting_the_outcome_stays_valid(tmp_path, capsys, case, status):
    """With `expected:` naming that outcome, the file is valid, said to be "<status>, as expected", and solves so."""
    template, _, message = CASES[case]
    path = _write(tmp_path, case, template, f"expected: {{status: {status}}}\n")
    assert run(["validate", path]) == 0
    out = capsys.readouterr().out
    assert f": {status}, as expected — " in out and message.split(": the task is")[0] in out
    assert run(["solve", path, "--out", tmp_path / "out", "--workers", "0", "--no-plots"]) == 0
    assert f"{path.stem}: {status}, as expected" in capsys.readouterr().out


def test_shipped_m_seed_is_unreachable_as_expected(capsys):
    """`validate problems/` passes, and names m_seed's point 4 as unreachable, as expected."""
    assert run(["validate", ROOT / "problems"]) == 0
    (line,) = [ln for ln in capsys.readouterr().out.splitlines() if "m_seed" in ln]
    dist = np.linalg.norm(np.array([0.0, 1.0, 1.0]) - SHOULDER)
    assert ": unreachable, as expected — task.waypoints[3]: point 4 (0, 1, 1) is" in line
    assert f"{dist:.4f} m from the shoulder" in line


def test_a_message_every_planner_shares_is_said_once(tmp_path):
    """A joint waypoint beyond its limit fails every planner at its own time: one message, as the problem's."""
    path = _write(tmp_path, "joints", JOINTS_FILE, "expected: {status: infeasible}\n")
    out = tmp_path / "out"
    assert run(["solve", path, "--out", out, "--workers", "0", "--no-plots"]) == 0
    md = (out / "summary.md").read_text()
    shared = f"position limit on joint 2: q = 2.8000 rad outside [{-Q2_MAX:.4f}, {Q2_MAX:.4f}]"
    assert md.count(shared) == 1 and f"- every planner: {shared}" in md
    rows = read_csv((out / "summary.csv").read_text())
    assert len(rows) > 1 and all(r["status"] == "violates" for r in rows)


def test_bug2_goal_inside_reads_invalid_as_expected(tmp_path, capsys):
    """The progress line says "invalid, as expected", not "invalid ok"."""
    assert run(["solve", ROOT / "problems" / "bug2_goal_inside.yaml", "--out", tmp_path, "--workers", "0",
                "--no-plots"]) == 0
    assert "[1/1] bug2_goal_inside: invalid, as expected" in capsys.readouterr().out.splitlines()


def test_analysis_tasks_are_computed(tmp_path):
    """dynamics_seed is `computed`; `feasible` on an analysis still counts; `computed` on a line task is an error."""
    from planner.errors import ProblemFileError
    from planner.solve import solve

    problem = load_problem(ROOT / "problems" / "dynamics_seed.yaml")
    assert problem.expected.status == "computed"
    result = solve(problem)
    assert result.status == "computed" and result.met_expected(problem.expected) == (True, "")
    alias = tmp_path / "alias.yaml"
    alias.write_text((ROOT / "problems" / "dynamics_seed.yaml").read_text().replace("status: computed",
                                                                                      "status: feasible"))
    old = load_problem(alias)
    assert solve(old).met_expected(old.expected) == (True, "")
    wrong = _write(tmp_path, "wrong", REACH_FILE.replace("1.5, 0.45", "0.8, 0.45"), "expected: {status: computed}\n")
    with pytest.raises(ProblemFileError, match=r"wrong\.yaml:7: expected\.status: computed is the outcome of analysis"):
        load_problem(wrong)


def test_baselines_off_the_lines_are_marked_with_the_deviation(tmp_path):
    """On a line task the cubic baseline is "feasible in joint space, N mm off the lines", N its tool's largest
    distance from the segment (numpy); toppra, which follows the line, is plain "feasible"."""
    import csv

    from planner.robot import load_robot

    path = _write(tmp_path, "line", REACH_FILE.replace("1.5, 0.45", "0.8, 0.45"),
                  "planners: [cubic, toppra]\n")
    out = tmp_path / "out"
    assert run(["solve", path, "--out", out, "--workers", "0", "--no-plots"]) == 0
    with open(out / "line" / "cubic.csv") as f:
        data = np.array([[float(v) for v in row] for row in list(csv.reader(f))[1:]])
    tool = load_robot("lynxmotion").tool_positions(data[:, 1:6])
    a, b = np.array([0.0, 0.3, 0.45]), np.array([0.0, 0.8, 0.45])
    s = np.clip((tool - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    mm = np.linalg.norm(tool - (a + s[:, None] * (b - a)), axis=1).max() * 1e3
    assert mm > 1.0
    md = (out / "summary.md").read_text()
    assert f"| cubic | ✅ feasible in joint space, {mm:.0f} mm off the lines |" in md
    assert "| toppra | ✅ feasible |" in md


def test_terminal_names_the_fastest_trajectory_within_the_jerk_limit(tmp_path, write_problem, capsys):
    """With a jerk limit (the model's 50 rad/s^3), the table names toppra as fastest and, beside it, the fastest
    trajectory whose verified jerk holds the limit, each with its duration in s."""
    from planner.batch import run_batch
    from planner.cli import _print_table

    path = write_problem(tmp_path / "in", "p")
    path.write_text(path.read_text().replace("planners: [cubic, toppra]", "planners: [cubic, toppra, ruckig]"))
    batch = run_batch([path], None, workers=0, plots=False)
    by = {r.planner: r for r in batch.rows}
    assert by["toppra"].max_jerk_ratio > 1 >= by["ruckig"].max_jerk_ratio - 1e-6
    smooth = min((r for r in batch.rows if r.feasible and r.max_jerk_ratio <= 1 + 1e-6),
                 key=lambda r: r.duration_s)
    assert smooth.planner != "toppra"
    capsys.readouterr()
    _print_table(batch.rows)
    lines = capsys.readouterr().out.splitlines()
    i = next(i for i, ln in enumerate(lines) if ln.strip("│ ").startswith("p "))
    assert f"toppra {by['toppra'].duration_s:.3f} s ×{by['toppra'].speedup:.2f}" in lines[i]
    assert f"within jerk: {smooth.planner} {smooth.duration_s:.3f} s" in lines[i + 1]
