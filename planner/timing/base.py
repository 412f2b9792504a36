"""The planner interface: a planner takes a motion and limits and returns a :class:`PlanResult`.

``Status`` lives in :mod:`planner.status` and is re-exported here.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from planner.limits import Limits
from planner.ppoly import PPoly
from planner.robot.chain import Payload
from planner.status import Status, failure
from planner.trajectory import Trajectory

if TYPE_CHECKING:  # annotations only: importing them here would load the path builders with every planner
    from planner.paths.motion import Motion
    from planner.robot.serial import SerialRobot


@dataclass(frozen=True)
class PlanContext:
    """Everything a planner may read.

    Attributes:
        robot: The serial robot (CasADi model).
        motion: The geometric task (:class:`~planner.paths.motion.Motion`).
        limits: Joint limits.
        payload: A mass in [kg] at the tool point, or a :class:`~planner.robot.chain.Payload`.
        segment_time: Baseline time per segment in [s].
        options: Planner options by planner name (e.g. ``{"lspb": {"accel_factor": 1.5}}``).
    """

    robot: SerialRobot
    motion: Motion
    limits: Limits
    payload: float | Payload
    segment_time: float = 2.0
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class PlanResult:
    """One planner's answer. Never None: failures carry a status and a message.

    Attributes:
        planner: Planner name.
        status: Outcome.
        trajectory: The trajectory, or None unless status is OK.
        message: Human-readable detail (what limited, what failed, fallbacks taken).
        solve_ms: Wall time of the planner in [ms].
        follows_path: The planner claims to follow the geometric path exactly (path error judged).
        claims_jerk: The planner claims the jerk limit (jerk judged).
        extras: Back-end detail (grid size, scale factors, iterations ...).
    """

    planner: str
    status: Status
    trajectory: Trajectory | None = None
    message: str = ""
    solve_ms: float = 0.0
    follows_path: bool = False
    claims_jerk: bool = False
    extras: dict = field(default_factory=dict)


class Planner:
    """Base class: subclasses set ``name``, ``follows_path``, ``claims_jerk`` and implement ``_plan``."""

    name: str = ""
    follows_path: bool = False
    claims_jerk: bool = False
    baseline: bool = False

    def applies(self, ctx: PlanContext) -> bool:
        """Whether the planner applies to this task (e.g. jerk planners need a jerk limit)."""
        return True

    def plan(self, ctx: PlanContext) -> PlanResult:
        """Run the planner, timing it; an exception becomes its status (:func:`planner.status.failure`)."""
        t0 = time.perf_counter()
        traj: Trajectory | None
        try:
            traj, message, extras = self._plan(ctx)
            status = Status.OK
        except Exception as e:  # a bug in one planner must not take the other planners' results with it
            traj = None
            status, message, extras = failure(e)
        ms = (time.perf_counter() - t0) * 1e3
        return PlanResult(self.name, status, traj, message, ms, self.follows_path, self.claims_jerk, extras)

    def _plan(self, ctx: PlanContext) -> tuple[Trajectory, str, dict]:  # pragma: no cover - interface
        raise NotImplementedError


def merge_ppolys(polys: list[PPoly]) -> PPoly:
    """Stack scalar piecewise polynomials (degree <= 3, same domain) into one (n,)-valued PPoly.

    The union of the breakpoints is taken; on each piece every input is a polynomial, so its
    Taylor expansion at the piece start (taken at the piece midpoint, away from jumps) is exact.
    """
    breaks = np.unique(np.concatenate([p.x for p in polys]))
    breaks = breaks[np.concatenate([[True], np.diff(breaks) > 1e-12])]
    breaks[-1] = max(p.x[-1] for p in polys)
    h = np.diff(breaks)
    mid = breaks[:-1] + h / 2
    c = np.zeros((4, len(h), len(polys)))
    for j, p in enumerate(polys):
        d = [p(mid, k) for k in range(4)]  # value, 1st, 2nd, 3rd derivative at midpoints
        x = -h / 2  # from midpoint back to piece start
        c[3, :, j] = d[0] + d[1] * x + d[2] * x**2 / 2 + d[3] * x**3 / 6
        c[2, :, j] = d[1] + d[2] * x + d[3] * x**2 / 2
        c[1, :, j] = (d[2] + d[3] * x) / 2
        c[0, :, j] = d[3] / 6
    return PPoly(c, breaks)
