"""Outcomes: one vocabulary, and the one place where an exception becomes an outcome.

A planner's answer (:class:`~planner.timing.PlanResult`), a problem's verdict
(:class:`~planner.solve.SolveResult`) and a batch row all say how they ended with a
:class:`Status`. It is a ``str`` enum: a status compares equal to its string and is written as
it (``Status.FEASIBLE == "feasible"``, ``f"{Status.FEASIBLE}"`` is ``feasible``), so summary.csv,
result.json and every existing comparison keep their strings.

:func:`failure` maps an exception to its status and message. The planner wrapper
(:meth:`~planner.timing.Planner.plan`), :func:`~planner.solve.solve` and the batch all use it, so
that one error has one status wherever it is caught.
"""

from __future__ import annotations

import enum
import logging
import traceback
from typing import Any, NamedTuple

from planner.deadline import Timeout
from planner.errors import (
    InfeasibleError,
    ObstacleError,
    PathError,
    PlannerError,
    UnreachableError,
    UnreachableGoalError,
)

_log = logging.getLogger(__name__)


class Status(str, enum.Enum):
    """How a planner, a problem or a batch row ended.

    A planner answers ``ok`` (it returned a trajectory), ``not_applicable`` or a failure. A problem
    is ``feasible`` (some planner's trajectory passed the verifier), ``computed`` (an analysis task
    ran) or a failure. A summary row of a planner is ``feasible``, ``violates`` (the verifier
    rejected its trajectory) or the planner's failure. ``resumed`` marks a batch's problem whose
    complete outputs were kept.
    """

    OK = "ok"
    NOT_APPLICABLE = "not_applicable"
    FEASIBLE = "feasible"
    VIOLATES = "violates"
    COMPUTED = "computed"
    INFEASIBLE = "infeasible"
    UNREACHABLE = "unreachable"
    INVALID = "invalid"
    FAILED = "failed"
    ERROR = "error"
    TIMEOUT = "timeout"
    RESUMED = "resumed"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:  # Python 3.12 formats a mixed-in enum by its name otherwise
        return format(self.value, spec)


_BY_ERROR: tuple[tuple[type[BaseException] | tuple[type[BaseException], ...], Status], ...] = (
    ((InfeasibleError, PathError), Status.INFEASIBLE),
    ((UnreachableError, UnreachableGoalError), Status.UNREACHABLE),
    (ObstacleError, Status.INVALID),
    (PlannerError, Status.FAILED),
)
"""Our errors by status, most specific first: the first match decides."""


class Failure(NamedTuple):
    """An exception as an outcome.

    Attributes:
        status: The mapped status.
        message: What failed: our error's own message; for an unexpected exception its type,
            message and where it was raised (``file:line``).
        extras: ``{"error": type name}``, and ``"traceback"`` (the formatted traceback) for an
            unexpected exception.
    """

    status: Status
    message: str
    extras: dict[str, Any]


def failure(exc: BaseException) -> Failure:
    """The status and message of an exception.

    :class:`~planner.errors.PlannerError` subclasses map to their status (infeasible, unreachable,
    invalid, else failed) with their own message; a :class:`~planner.deadline.Timeout` is a timeout.
    Any other exception is a bug somewhere: status ``error``, and its traceback is kept in the
    extras and logged, not lost.

    Args:
        exc: The exception caught.

    Returns:
        A :class:`Failure` ``(status, message, extras)``.
    """
    name = type(exc).__name__
    if isinstance(exc, Timeout):
        return Failure(Status.TIMEOUT, "timed out", {"error": name})
    for types, status in _BY_ERROR:
        if isinstance(exc, types):
            return Failure(status, str(exc), {"error": name})
    where = traceback.extract_tb(exc.__traceback__)
    at = f" ({where[-1].filename}:{where[-1].lineno})" if where else ""
    trace = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    _log.warning("unexpected %s: %s\n%s", name, exc, trace)
    return Failure(Status.ERROR, f"{name}: {exc}{at}", {"error": name, "traceback": trace})


__all__ = ["Failure", "Status", "failure"]
