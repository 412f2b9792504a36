"""Task kinds: what a problem asks of the robot. One module per kind, found here.

A kind module defines ``KIND``, a :class:`~planner.tasks.base.TaskKind` holding the kind's schema
(the fields only it accepts), its checks, what it builds from a :class:`~planner.tasks.base.Setup`
(a Motion, or an analysis's input) and, for analyses, how it runs. Adding a kind is adding one
module to this folder: the registry imports every module here and keeps those with a ``KIND``.
Modules without one (``base``, ``fields``, ``findings``, ``trajectory``) are shared parts.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Annotated, Any, Union

from pydantic import Field

from planner.errors import UnknownNameError
from planner.tasks.base import Setup, TaskKind


def discover(package: str = __name__, path: list[str] | None = None) -> dict[str, TaskKind]:
    """Every kind in ``package`` (one ``KIND`` per module), ordered by rank, then name.

    Args:
        package: The package to search (default this one).
        path: Its folders (default this package's ``__path__``).
    """
    found = []
    for info in pkgutil.iter_modules(__path__ if path is None else path):
        kind = getattr(importlib.import_module(f"{package}.{info.name}"), "KIND", None)
        if isinstance(kind, TaskKind):
            found.append(kind)
    found.sort(key=lambda k: (k.rank, k.name))
    return {k.name: k for k in found}


def task_union(kinds: dict[str, TaskKind]) -> Any:
    """The pydantic type of a ``task:`` section: the kinds' schemas, told apart by ``kind``."""
    schemas = tuple(k.schema for k in kinds.values())
    return Annotated[Union[schemas], Field(discriminator="kind")]  # noqa: UP007 (a runtime tuple of members)


KINDS: dict[str, TaskKind] = discover()
"""Every task kind by name, trajectory kinds first."""

TASK_KINDS: tuple[str, ...] = tuple(KINDS)
TRAJECTORY_TASKS: tuple[str, ...] = tuple(name for name, k in KINDS.items() if k.trajectory)
TaskSpec = task_union(KINDS)


def get_kind(name: str) -> TaskKind:
    """A kind by its ``kind:`` name."""
    try:
        return KINDS[name]
    except KeyError:
        raise UnknownNameError("task kind", name, list(KINDS)) from None


def kind_of(task: Any) -> TaskKind:
    """The kind of a validated task."""
    return get_kind(task.kind)


__all__ = ["KINDS", "TASK_KINDS", "TRAJECTORY_TASKS", "TaskSpec", "TaskKind", "Setup", "discover", "get_kind",
           "kind_of", "task_union"]
