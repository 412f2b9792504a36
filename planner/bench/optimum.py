"""The converged optimum: our toppra with the grid refined until the duration settles.

Per segment, ``parameterize`` without margin on ``grid_for(path, N)``, N doubling from 200
until the duration changes by less than 0.01% (or N reaches ``n_max``). The duration falls
towards the continuous optimum as N grows; where the cap stops the refinement first, the limit
is also estimated by a geometric extrapolation of the last three refinements (the changes
shrinking by a constant factor), reported as such.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from planner.errors import PlannerError
from planner.limits import Limits
from planner.timing.toppra_ import grid_for, parameterize

if TYPE_CHECKING:
    from planner.bench.cases import Case
    from planner.paths.base import GeometricPath
    from planner.robot.chain import Payload
    from planner.robot.serial import SerialRobot

REL_TOL = 1e-4  # 0.01 %


@dataclass(frozen=True)
class Optimum:
    """Converged duration of a case.

    Attributes:
        duration_s: Sum over segments of the refined toppra duration in [s].
        converged: Every segment's last change was below 0.01%.
        last_change: Largest relative change of the last doubling over the segments.
        n_final: Largest N used.
        extrapolated_s: Sum over segments of the extrapolated limit in [s] (the refined duration
            where a segment converged or its changes do not shrink), or None when all converged.
        segments: Per segment: (refined duration [s], last change, extrapolated limit or None, final N).
    """

    duration_s: float
    converged: bool
    last_change: float
    n_final: int
    extrapolated_s: float | None = None
    segments: tuple = ()


def extrapolate(history: list[tuple[int, float]]) -> float | None:
    """Limit of durations T(N), T(2N), T(4N) whose changes shrink geometrically; None if they do not."""
    if len(history) < 3:
        return None
    (_, t1), (_, t2), (_, t3) = history[-3:]
    d1, d2 = t1 - t2, t2 - t3
    if d1 <= 0 or d2 <= 0 or d2 >= d1:
        return None
    r = d2 / d1
    return t3 - d2 * r / (1 - r)


def segment_optimum(path: GeometricPath, limits: Limits, robot: SerialRobot, payload: float | Payload,
                    n_start: int = 200, n_max: int = 51200, rel_tol: float = REL_TOL,
                    segment: int = 1) -> tuple[float, float, list[tuple[int, float]]]:
    """Refined duration of one path rest to rest: (duration [s], last relative change, [(N, duration)]).

    Raises:
        PlannerError: toppra finds no parameterisation.
    """
    history: list[tuple[int, float]] = []
    change, n = float("inf"), n_start
    while True:
        s_t, _ = parameterize(path, limits, robot, payload, grid_for(path, n), segment, margin=0.0)
        T = float(s_t.x[-1])
        if history:
            change = abs(T - history[-1][1]) / T
        history.append((n, T))
        if change < rel_tol or n >= n_max:
            return T, change, history
        n *= 2


def converged_duration(case: Case, n_start: int = 200, n_max: int = 51200, rel_tol: float = REL_TOL) -> Optimum | None:
    """The converged optimum of ``case`` (segments summed), or None where toppra finds no parameterisation."""
    total, extrap, worst, n_used, all_ok = 0.0, 0.0, 0.0, 0, True
    segs: list[tuple[float, float, float | None, int]] = []
    for i, path in enumerate(case.motion.segments):
        if path.length <= 1e-12:
            segs.append((0.0, 0.0, None, 0))
            continue
        try:
            T, change, hist = segment_optimum(path, case.limits, case.robot, case.payload, n_start, n_max, rel_tol,
                                              i + 1)
        except PlannerError:
            return None
        ok = change < rel_tol
        limit = None if ok else extrapolate(hist)
        segs.append((T, change, limit, hist[-1][0]))
        total += T
        extrap += limit if limit is not None else T
        all_ok &= ok
        worst = max(worst, change)
        n_used = max(n_used, hist[-1][0])
    return Optimum(total, all_ok, worst, n_used, None if all_ok else extrap, tuple(segs))
