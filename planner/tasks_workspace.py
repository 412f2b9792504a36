"""Moved to :mod:`planner.tasks.workspace`; this name stays for existing imports."""

from planner.tasks.workspace import run_workspace

__all__ = ["run_workspace"]
