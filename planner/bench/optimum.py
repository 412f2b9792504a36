"""The converged optimum: our toppra with the grid refined until the duration settles.

Per segment, ``parameterize`` without margin on ``grid_for(path, N)``, N doubling from 200
until the duration changes by less than 0.01% (or N reaches ``n_max``). With Interpolation
discretisation the duration falls roughly as 1/N towards the continuous optimum, so the last
change bounds the distance still to go by about the same amount.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.errors import PlannerError
from planner.timing.toppra_ import grid_for, parameterize

REL_TOL = 1e-4  # 0.01 %


@dataclass(frozen=True)
class Optimum:
    """Converged duration of a case.

    Attributes:
        duration_s: Sum over segments of the refined toppra duration in [s].
        converged: Every segment's last change was below 0.01%.
        last_change: Largest relative change of the last doubling over the segments.
        n_final: Largest N used.
    """

    duration_s: float
    converged: bool
    last_change: float
    n_final: int


def segment_optimum(path, limits, robot, payload: float, n_start: int = 200, n_max: int = 25600,
                    rel_tol: float = REL_TOL, segment: int = 1) -> tuple[float, float, int]:
    """Refined duration of one path rest to rest: (duration [s], last relative change, final N).

    Raises:
        PlannerError: toppra finds no parameterisation.
    """
    prev, change, n = None, float("inf"), n_start
    while True:
        s_t, _ = parameterize(path, limits, robot, payload, grid_for(path, n), segment, margin=0.0)
        T = float(s_t.x[-1])
        if prev is not None:
            change = abs(T - prev) / T
        if change < rel_tol or n >= n_max:
            return T, change, n
        prev, n = T, n * 2


def converged_duration(case, n_start: int = 200, n_max: int = 25600, rel_tol: float = REL_TOL) -> Optimum | None:
    """The converged optimum of ``case`` (segments summed), or None where toppra finds no parameterisation."""
    total, worst, n_used = 0.0, 0.0, 0
    for i, path in enumerate(case.motion.segments):
        if path.length <= 1e-12:
            continue
        try:
            T, change, n = segment_optimum(path, case.limits, case.robot, case.payload, n_start, n_max, rel_tol, i + 1)
        except PlannerError:
            return None
        total += T
        worst = max(worst, change)
        n_used = max(n_used, n)
    return Optimum(total, worst < rel_tol, worst, n_used)
