"""Geometric checks of a problem file that need the robot but no solving: what ``validate`` can tell.

Each finding names the field, the outcome solving would end in (``unreachable``, ``infeasible``)
and why: a Cartesian waypoint beyond the arm's reach, a joint waypoint outside the joint limits,
a blended path that reverses (A -> B -> A). A problem whose ``expected:`` status is that outcome
is a deliberate example of it (``m_seed`` expects ``unreachable``) and stays valid. Which checks
apply is the task kind's business (:meth:`~planner.tasks.base.TaskKind.findings`).
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from planner.errors import ProblemFileError
from planner.robot.interface import SerialArm
from planner.tasks import kind_of
from planner.tasks.findings import Finding

if TYPE_CHECKING:  # problem.py imports this module
    from planner.problem import Problem


def findings(problem: Problem, robot: object) -> list[Finding]:
    """Every geometric reason the (serial-arm) problem cannot solve, cheapest first; [] if none.

    ``robot`` is the problem's loaded robot: a serial arm is checked, any other robot has no findings.
    """
    if not isinstance(robot, SerialArm):
        return []
    return kind_of(problem.task).findings(problem.task, robot)


def check(problem: Problem, robot: object, path: str | os.PathLike, lines: dict) -> Finding | None:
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


__all__ = ["Finding", "findings", "check"]
