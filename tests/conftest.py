"""Fixtures shared by the problem-file, CLI and batch tests: small, cheap problem files.

A "free" problem moves the Lynxmotion arm between two joint configurations with the cubic
baseline and TOPPRA; it solves in about 0.1 s once the robot is loaded.
"""

from __future__ import annotations

from pathlib import Path

import pytest

# Line numbers matter: the loader tests assert them. Lines are numbered in the comments.
FREE_PROBLEM = """\
name: {name}
robot: lynxmotion
task:
  kind: free
  joint_waypoints:
    - [0.0, 0.5, -0.5, 0.0, 0.0]
    - [{q1_end}, 0.8, -0.9, 0.2, 0.3]
limits:
  velocity: {velocity}
  acceleration: 7.0
planners: [cubic, toppra]
expected: {{status: {status}}}
"""
#  1 name          5 joint_waypoints   9 velocity        12 expected
#  2 robot         6 first waypoint    10 acceleration
#  3 task          7 second waypoint   11 planners
#  4 kind          8 limits

# A free motion to a point 2 m out, beyond the arm's 1.2 m reach: unreachable before any planner runs.
UNREACHABLE = """\
name: far
robot: lynxmotion
task:
  kind: free
  waypoints:
    - [0.0, 0.5, 0.5]
    - [0.0, 2.0, 0.5]
planners: [cubic, toppra]
expected: {status: unreachable}
"""


@pytest.fixture
def free_problem_text():
    """``free_problem_text(name, status=..., q1_end=..., velocity=...)``: a cheap free-motion problem's YAML."""

    def make(name: str = "p", status: str = "feasible", q1_end: float = 0.5, velocity: float = 2.0) -> str:
        return FREE_PROBLEM.format(name=name, status=status, q1_end=q1_end, velocity=velocity)

    return make


@pytest.fixture
def write_problem(free_problem_text):
    """``write_problem(folder, name, text=None, **kw)``: write ``folder/name.yaml`` (default: a free problem)."""

    def write(folder: Path, name: str, text: str | None = None, **kw) -> Path:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{name}.yaml"
        path.write_text(free_problem_text(name, **kw) if text is None else text)
        return path

    return write


@pytest.fixture
def bad_problems(free_problem_text):
    """``bad_problems(folder)``: write one invalid file per kind of mistake; returns {path: exact error line}.

    Each expected line is ``<file>:<line>: <field>: <message>`` as the loader must report it.
    """
    from planner.robot import available_models

    def write(folder: Path) -> dict[Path, str]:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        base = free_problem_text("x")
        cases = {
            # name: (file text, line, field, message)
            "bad_unknown_key": (base.replace("  acceleration: 7.0", "  acceleration: 7.0\n  speed: 3.0"), 11,
                                "limits.speed", "unknown field; did you mean `tool_speed`? allowed: velocity, "
                                "acceleration, jerk, torque, tool_speed, tool_acceleration, liquid_tilt"),
            "bad_wrong_type": (base.replace("velocity: 2.0", "velocity: fast"), 9, "limits.velocity",
                               "Input should be a valid number, unable to parse string as a number, got 'fast'"),
            "bad_negative": (base.replace("velocity: 2.0", "velocity: -2"), 9, "limits.velocity",
                             "must be positive, got -2"),
            "bad_nan": (base.replace("velocity: 2.0", "velocity: .nan"), 9, "limits.velocity",
                        "must be finite, got nan"),
            "bad_no_waypoints": (base.replace("  joint_waypoints:\n    - [0.0, 0.5, -0.5, 0.0, 0.0]\n"
                                              "    - [0.5, 0.8, -0.9, 0.2, 0.3]\n", ""), 3, "task",
                                 "free needs waypoints (m) or joint_waypoints (rad)"),
            "bad_robot": (base.replace("robot: lynxmotion", "robot: nosuchbot"), 2, "robot",
                          f"robot 'nosuchbot' does not exist. Available: {', '.join(available_models())}"),
            "bad_yaml": (base.replace("velocity: 2.0", "velocity: 2.0: 3"), 9, "",
                         "malformed YAML: mapping values are not allowed here"),
        }
        out = {}
        for name, (text, line, field, message) in cases.items():
            assert text != base, f"{name}: the mistake was not applied"
            path = folder / f"{name}.yaml"
            path.write_text(text)
            out[path] = f"{path}:{line}: {field + ': ' if field else ''}{message}"
        return out

    return write
