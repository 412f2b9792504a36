"""Section 4: our toppra's duration and solve time against the grid size N.

``solve_segment`` (what the ``toppra`` planner runs per segment, self-check included) on
``grid_for(path, N)``: N uniform intervals merged with the spline path's knots. Durations are
given as ratios to the segment's converged optimum, times as ratios to N = 400 (the planner's
default for spline paths).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from planner.bench.optimum import REL_TOL, extrapolate, segment_optimum
from planner.bench.table import Row, ratio
from planner.limits import Limits
from planner.timing.toppra_ import grid_for, solve_segment

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath
    from planner.robot.chain import Payload
    from planner.robot.serial import SerialRobot

DEFAULT_N = 400


def convergence_rows(label: str, path: GeometricPath, limits: Limits, robot: SerialRobot, payload: float | Payload,
                     grid_sizes: list[int], repeats: int, n_max: int, optimum: tuple | None = None) -> list[Row]:
    """Rows ``duration_s``, ``solve_ms`` and ``grid_points`` for each N in ``grid_sizes`` on one path.

    ``optimum`` is the path's (duration, last change, extrapolated limit or None, final N) when
    already refined (:class:`~planner.bench.optimum.Optimum` ``segments``); else it is refined here.
    """
    if optimum is None:
        T, change, hist = segment_optimum(path, limits, robot, payload, n_max=n_max)
        optimum = (T, change, None if change < REL_TOL else extrapolate(hist), hist[-1][0])
    opt, change, limit, n_final = optimum
    rows = [Row("convergence", label, "optimum", "duration_s", opt),
            Row("convergence", label, "optimum", "last_change_pct", 100 * change),
            Row("convergence", label, "optimum", "n_final", float(n_final))]
    if limit is not None:
        rows.append(Row("convergence", label, "optimum", "extrapolated_duration_s", limit, limit / opt, "optimum"))
    sizes = sorted(set(grid_sizes) | {DEFAULT_N})
    times = {}
    for n in sizes:
        grid = grid_for(path, n)
        ms = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            seg, _ = solve_segment(path, limits, robot, payload, grid, 1)
            ms.append((time.perf_counter() - t0) * 1e3)
        times[n] = float(np.median(ms))
        rows += [Row("convergence", label, f"toppra N={n}", "duration_s", seg.duration, seg.duration / opt, "optimum"),
                 Row("convergence", label, f"toppra N={n}", "gap_to_optimum_pct", 100 * (seg.duration / opt - 1),
                     seg.duration / opt, "optimum"),
                 Row("convergence", label, f"toppra N={n}", "grid_points", float(len(grid)))]
    for n in sizes:
        rows.append(Row("convergence", label, f"toppra N={n}", "solve_ms", times[n], ratio(times[n], times[DEFAULT_N]),
                        f"N={DEFAULT_N}"))
    return rows
