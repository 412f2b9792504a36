"""Geometric checks of a problem file that need the robot but no solving: what ``validate`` can tell.

Each finding names the field, the outcome solving would end in (``unreachable``, ``infeasible``)
and why: a Cartesian waypoint beyond the arm's reach, a joint waypoint outside the joint limits,
a blended path that reverses (A -> B -> A). A problem whose ``expected:`` status is that outcome
is a deliberate example of it (``m_seed`` expects ``unreachable``) and stays valid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.errors import ProblemFileError, UnreachableError

_TURN_TOL = 1e-6  # [rad] a turn within this of pi is a reversal (as the blend builder judges it)


@dataclass(frozen=True)
class Finding:
    """One reason a problem cannot solve.

    Attributes:
        field: Dotted field with its index, e.g. ``task.waypoints[3]``.
        key: The field's key path in the file's line index, e.g. ``("task", "waypoints", 3)``.
        status: The outcome solving would end in: ``unreachable`` or ``infeasible``.
        message: Why, with the numbers and units.
    """

    field: str
    key: tuple
    status: str
    message: str


def findings(problem, robot) -> list[Finding]:
    """Every geometric reason the (serial-arm) problem cannot solve, cheapest first; [] if none."""
    task = problem.task
    if getattr(robot, "kind", "") != "serial" or task.kind not in ("free", "line", "bug2"):
        return []
    found = []
    P = None if task.waypoints is None else np.array([w[:3] for w in task.waypoints], float)  # rows may add rpy
    if P is not None:
        found += _reach(robot, P)
    if task.joint_waypoints is not None:
        found += _joint_limits(robot, np.asarray(task.joint_waypoints, float))
    if task.kind == "line" and not task.stop_at_waypoints and P is not None:
        found += _reversals(P)
    return found


def check(problem, robot, path, lines: dict) -> Finding | None:
    """Raise the first finding whose outcome the problem does not expect, as a file error.

    Returns:
        The first finding the problem expects (it is an example of that outcome), or None.

    Raises:
        ProblemFileError: ``file:line: field: message``.
    """
    foreseen = None
    for f in findings(problem, robot):
        if f.status == problem.expected.status:
            foreseen = foreseen or f
            continue
        raise ProblemFileError(str(path), f.field, f"{f.message}: the task is {f.status} (if that is the point, "
                               f"say so with expected: {{status: {f.status}}})", _line(lines, f.key))
    return foreseen


def _line(lines: dict, key: tuple) -> int | None:
    for n in range(len(key), 0, -1):
        if key[:n] in lines:
            return lines[key[:n]]
    return None


def _reach(robot, P: np.ndarray) -> list[Finding]:
    """The first waypoint beyond the arm's reach, by the robot's own orientation-independent check."""
    try:
        robot.check_reach(P)
    except UnreachableError as e:
        i = (e.index or 1) - 1
        return [Finding(f"task.waypoints[{i}]", ("task", "waypoints", i), "unreachable", str(e))]
    return []


def _joint_limits(robot, Q: np.ndarray) -> list[Finding]:
    out = []
    for i, q in enumerate(Q):
        if len(q) != robot.n_joints:  # reported by the loader's length check
            continue
        bad = np.flatnonzero((q < robot.q_min - 1e-12) | (q > robot.q_max + 1e-12))
        if len(bad):
            j = int(bad[0])
            out.append(Finding(
                f"task.joint_waypoints[{i}]", ("task", "joint_waypoints", i), "infeasible",
                f"joint {j + 1} = {q[j]:.4f} rad lies outside its limits [{robot.q_min[j]:.4f}, "
                f"{robot.q_max[j]:.4f}] rad"))
    return out


def _reversals(P: np.ndarray) -> list[Finding]:
    keep = [0] + [i for i in range(1, len(P)) if np.linalg.norm(P[i] - P[i - 1]) > 1e-9]
    out = []
    for a, b, c in zip(keep, keep[1:], keep[2:]):
        d1, d2 = P[b] - P[a], P[c] - P[b]
        cos = float(d1 @ d2 / (np.linalg.norm(d1) * np.linalg.norm(d2)))
        if np.arccos(np.clip(cos, -1.0, 1.0)) > np.pi - _TURN_TOL:
            pt = ", ".join(f"{v:.4g}" for v in P[b])
            out.append(Finding(
                f"task.waypoints[{b}]", ("task", "waypoints", b), "infeasible",
                f"the path reverses at waypoint {b + 1} ({pt}) m (A -> B -> A), and a reversal cannot be blended "
                "with stop_at_waypoints: false; rest there (stop_at_waypoints: true)"))
    return out


__all__ = ["Finding", "findings", "check"]
