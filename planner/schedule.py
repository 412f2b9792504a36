"""The order a batch hands its problems out in: longest first, from the previous run's solve times.

With a few workers the batch ends when its slowest worker does. Handing out the longest problems
first (Graham's LPT rule) leaves the short ones to fill the gaps at the end, which keeps that
makespan within 4/3 of the best possible. A problem's length is estimated from the ``result.json``
that an earlier run left in the output folder: the sum of its planners' ``solve_ms``. A problem
without one (new, or never completed) goes first, since it may be long; analysis tasks, which run
no planner, estimate to zero and go last.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

from planner.outputs import RESULT_FILE


def previous_cost(folder: Path) -> float | None:
    """The solve time a previous run recorded for a problem, in [s], or None when there is none.

    Args:
        folder: The problem's output folder (``<out>/<problem name>``).

    Returns:
        The sum of the planners' ``solve_ms`` in its ``result.json``, in [s]; None when the file is
        missing or does not read as such a record.
    """
    try:
        data = json.loads((Path(folder) / RESULT_FILE).read_text())
        planners = data.get("planners") or {}
        return sum(float(p.get("solve_ms") or 0.0) for p in planners.values()) / 1000.0
    except (OSError, ValueError, TypeError, AttributeError):
        return None


def longest_first(files: Sequence[str], out: str | Path | None, names: Mapping[str, str]) -> list[str]:
    """``files`` reordered for a pool: unknown costs first, then by previous solve time, longest first.

    Ties (and all files, when ``out`` is None) keep their given order.

    Args:
        files: Problem files to hand out.
        out: The batch's output folder, where a previous run may have left ``<name>/result.json``.
        names: Problem name of each file in ``files``.
    """
    if out is None:
        return list(files)
    costs = {f: previous_cost(Path(out) / names[f]) if f in names else None for f in files}
    # sorted is stable: equal keys keep the given order
    return sorted(files, key=lambda f: (costs[f] is not None, -(costs[f] or 0.0)))


__all__ = ["longest_first", "previous_cost"]
