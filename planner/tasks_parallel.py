"""Moved to :mod:`planner.tasks.parallel_workspace`; this name stays for existing imports."""

from planner.tasks.parallel_workspace import REFINEMENTS, run_parallel_workspace

__all__ = ["run_parallel_workspace", "REFINEMENTS"]
