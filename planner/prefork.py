"""Get the batch's parent process ready before its process pool forks.

A forked worker starts with the parent's memory: every module the parent has imported is free
to it, every module it imports later it pays for itself. The parent of a batch has imported the
problem files' stack (the robots are loaded to validate the problems), but the modules that solve
and verify are imported on first use, so each worker paid for them again: about 0.8 s of CPU a
worker, mostly scipy.sparse, scipy.sparse.linalg and scipy.spatial (measured on this project's 25
problems). Importing them once here, before the fork, pays that once.

Only a ``fork`` start method profits; under ``spawn`` or ``forkserver`` this is skipped.
"""

from __future__ import annotations

import importlib
import multiprocessing

# Imported on first use by a solve: the solve stack and what it imports lazily inside functions.
SOLVE_STACK = (
    "planner.solve",        # the planners' registry, the verifier and its checks
    "planner.report",
    "planner.outputs",
    "planner.robot.ik_path",
    "planner.timing.jerk_task",
    "scipy.sparse",         # planner.timing.jerk_scp and planner.timing.qp, inside functions
    "scipy.sparse.linalg",  # planner.timing.jerk_profile, inside a function
    "scipy.spatial",        # planner.robot.workspace, inside a function
)


def forks() -> bool:
    """Whether a new local process pool forks this process (the start method is ``fork``)."""
    # allow_none: asking must not fix the start method (a later set_start_method would then fail)
    method = multiprocessing.get_start_method(allow_none=True) or multiprocessing.get_all_start_methods()[0]
    return method == "fork"


def import_solve_stack(modules: tuple[str, ...] = SOLVE_STACK) -> list[str]:
    """Import ``modules`` into this process when pools fork it; those that fail to import are skipped.

    Returns:
        The modules imported (or already there); empty when pools do not fork.
    """
    if not forks():
        return []
    done = []
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:  # an optional back end missing: its worker reports it, as before
            continue
        done.append(name)
    return done


__all__ = ["SOLVE_STACK", "forks", "import_solve_stack"]
