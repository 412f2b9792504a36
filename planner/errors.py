"""Exceptions raised by planner.

Every error derives from :class:`PlannerError` and carries the evidence as typed
attributes, so that callers can react to it without parsing messages.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path


class PlannerError(Exception):
    """Root of every error raised by planner."""


class ModelFileError(PlannerError):
    """A robot model file is missing, malformed or has an invalid field.

    Attributes:
        path: The model file.
        field: Dotted name of the offending field, or "" for the whole file.
        line: 1-based line of the field in the file, or None when unknown.
    """

    def __init__(self, path: str, field: str, message: str, line: int | None = None):
        self.path = str(path)
        self.field = field
        self.line = line
        where = f"{self.path}:{line}" if line else self.path
        super().__init__(f"{where}: {field + ': ' if field else ''}{message}")


class ProblemFileError(PlannerError):
    """A problem file is malformed or has an invalid field.

    Attributes:
        path: The problem file.
        field: Dotted name of the offending field, or "" for the whole file.
        line: 1-based line of the field, or None when unknown.
        detail: The message without the location prefix.
    """

    def __init__(self, path: str, field: str, message: str, line: int | None = None):
        self.path = str(path)
        self.field = field
        self.line = line
        self.detail = message
        where = f"{self.path}:{line}" if line else self.path
        super().__init__(f"{where}: {field + ': ' if field else ''}{message}")


class UnknownNameError(PlannerError, KeyError):
    """A name (robot, planner, ...) that does not exist.

    Attributes:
        kind: What was looked up ("robot", "planner", ...).
        name: The name asked for.
        available: The valid alternatives.
        resolved: For a path, the file it was looked for as; else None.
    """

    def __init__(self, kind: str, name: str, available: Sequence[str], resolved: Path | None = None):
        self.kind = kind
        self.name = name
        self.available = list(available)
        self.resolved = resolved
        super().__init__(f"{kind} '{name}' does not exist. Available: {', '.join(self.available) or '(none)'}")

    def __str__(self) -> str:  # KeyError would quote the message
        return self.args[0]


class UnreachableError(PlannerError):
    """A Cartesian target that the robot cannot reach.

    Attributes:
        point: The target position in [m]. Shape (3,).
        index: 1-based index of the point in its task, or None.
        distance: Distance of the target from the shoulder in [m], or None.
        reach: Largest reach from the shoulder in [m], or None.
        joint: 1-based joint whose limit blocks the target, or None.
    """

    def __init__(self, message: str, point=None, index: int | None = None, distance: float | None = None,
                 reach: float | None = None, joint: int | None = None):
        self.point = point
        self.index = index
        self.distance = distance
        self.reach = reach
        self.joint = joint
        super().__init__(message)


class PathError(PlannerError):
    """A geometric path that cannot be built or followed (branch jump, singularity, sharp corner).

    Attributes:
        segment: 1-based segment index, or None.
        point: The Cartesian or joint point where it fails, or None.
    """

    def __init__(self, message: str, segment: int | None = None, point=None):
        self.segment = segment
        self.point = point
        super().__init__(message)


class InfeasibleError(PlannerError):
    """No trajectory along the path satisfies the limits.

    Attributes:
        joint: 1-based joint that fails, or None.
        s: Path position where it fails, or None.
        t: Time in [s] where it fails, or None.
    """

    def __init__(self, message: str, joint: int | None = None, s: float | None = None, t: float | None = None):
        self.joint = joint
        self.s = s
        self.t = t
        super().__init__(message)


class ObstacleError(PlannerError):
    """Start or goal inside an (inflated) obstacle, or an obstacle that makes the task invalid.

    Attributes:
        obstacle: 0-based index of the obstacle in the problem.
    """

    def __init__(self, message: str, obstacle: int | None = None):
        self.obstacle = obstacle
        super().__init__(message)


class SolverError(PlannerError):
    """A back-end (toppra, ruckig, CasADi, OSQP) failed; the original error is chained."""


class UnreachableGoalError(PlannerError):
    """Bug2's boundary walk came back to its hit point: no path to the goal exists.

    Attributes:
        pillars: 0-based indices of the pillars whose (inflated) boundary was walked.
        hit_point: Where the walk began and ended, in [m]. Shape (2,).
        goal: The goal in [m]. Shape (2,).
        turn: The boundary-following direction, "left" or "right".
    """

    def __init__(self, message: str, pillars: Sequence[int], hit_point, goal=None, turn: str | None = None):
        self.pillars = tuple(int(i) for i in pillars)
        self.hit_point = hit_point
        self.goal = goal
        self.turn = turn
        super().__init__(message)
