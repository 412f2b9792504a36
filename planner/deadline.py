"""A per-problem time limit that long loops check, where no alarm signal can interrupt them.

``planner solve --timeout`` arms SIGALRM when a problem runs in a process's main thread (the
local pool). A dask worker runs its tasks in threads, where signals cannot reach: there the
batch sets a deadline instead, and the solver's loops (planner by planner, segment by segment,
iteration by iteration) call :func:`check`, which raises :class:`Timeout` once it has passed.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

_local = threading.local()


class Timeout(BaseException):
    """The problem's time is up. Not an ``Exception``, so that no back-end's ``except Exception`` swallows it."""


@contextmanager
def deadline(seconds: float | None) -> Iterator[None]:
    """Within the block, :func:`check` raises :class:`Timeout` after ``seconds`` (None: never)."""
    previous = getattr(_local, "at", None)
    _local.at = None if seconds is None else time.monotonic() + float(seconds)
    try:
        yield
    finally:
        _local.at = previous


def check() -> None:
    """Raise :class:`Timeout` if this thread's deadline has passed."""
    at = getattr(_local, "at", None)
    if at is not None and time.monotonic() > at:
        raise Timeout()
