"""Benchmark cases: the M problems from ``problems/`` and seeded random 5-DoF free paths.

A random case rests at five joint waypoints drawn uniformly in [-1.5, 1.5] rad (consecutive ones
at least 0.3 rad apart), under the model's v = 2 rad/s and a = 7 rad/s^2. Its torque twin keeps
the path and bounds each joint at 85% of the peak torque of our unconstrained ``toppra``
trajectory, raised where needed to stay a quarter of the way from the static gravity torque
along the path to that peak (so the bound is active and still holds the arm).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner.limits import Limits
from planner.timing import PlanContext

if TYPE_CHECKING:
    from planner.paths.motion import Motion
    from planner.robot.chain import Payload
    from planner.robot.serial import SerialRobot

PROBLEMS_DIR = Path(__file__).resolve().parents[2] / "problems"
M_PROBLEMS = ("m_free", "m_line", "m_line_blend", "m_line_torque")
V_MAX, A_MAX = 2.0, 7.0  # [rad/s], [rad/s^2] of the random cases
TORQUE_SHARE = 0.85      # bound = 85% of the unconstrained peak torque ...
GRAVITY_GAP = 0.25       # ... but at least g + 0.25 (peak - g)
TORQUE_FLOOR = 1e-2      # [N m] for joints that carry (almost) no torque


@dataclass(frozen=True)
class Case:
    """One path with its limits, as every method sees it.

    Attributes:
        name: Case name (``m_line``, ``rand07``, ``rand07+tau``).
        kind: ``m`` (a problem file), ``random`` or ``random+tau``.
        robot: The serial robot.
        motion: The geometry (:class:`~planner.paths.motion.Motion`).
        limits: Joint limits; ``tau_max`` set on torque cases.
        payload: A mass in [kg] at the tool point, or a :class:`~planner.robot.chain.Payload`.
        segment_time: Baseline time per segment in [s].
    """

    name: str
    kind: str
    robot: SerialRobot
    motion: Motion
    limits: Limits
    payload: float | Payload
    segment_time: float = 2.0

    @property
    def torque(self) -> bool:
        return self.limits.tau_max is not None

    def context(self) -> PlanContext:
        return PlanContext(self.robot, self.motion, self.limits, self.payload, self.segment_time, {})


def m_cases() -> list[Case]:
    """The M problems, loaded and built the way ``planner solve`` does."""
    from planner.problem import load_problem
    from planner.setup import build_setup

    out = []
    for name in M_PROBLEMS:
        problem = load_problem(PROBLEMS_DIR / f"{name}.yaml")
        c = build_setup(problem).context()
        out.append(Case(name, "m", c.robot, c.motion, c.limits, c.payload, problem.baseline.segment_time))
    return out


def random_waypoints(rng: np.random.Generator, n_joints: int = 5, k: int = 5, span: float = 1.5,
                     min_step: float = 0.3) -> np.ndarray:
    """``k`` joint waypoints in [-span, span] rad, consecutive ones at least ``min_step`` apart. Shape (k, n)."""
    Q = [rng.uniform(-span, span, n_joints)]
    while len(Q) < k:
        q = rng.uniform(-span, span, n_joints)
        if np.linalg.norm(q - Q[-1]) >= min_step:
            Q.append(q)
    return np.array(Q)


def random_case(index: int, seed: int = 2024, robot: SerialRobot | None = None) -> Case:
    """Random free path number ``index`` (reproducible from ``seed``), velocity and acceleration bounds only."""
    from planner.paths.motion import free_motion
    from planner.robot import load_robot

    robot = robot or load_robot("lynxmotion")
    rng = np.random.default_rng([seed, index])
    Q = random_waypoints(rng, robot.n_joints)
    limits = Limits.from_robot(robot, velocity=V_MAX, acceleration=A_MAX)
    return Case(f"rand{index:02d}", "random", robot, free_motion(robot, Q), limits, robot.payload)


def torque_bounds(case: Case, peak: np.ndarray) -> np.ndarray:
    """Per-joint torque bounds in [N m] for the torque twin of ``case``; ``peak`` from the unconstrained run."""
    s_all = [p.eval(np.linspace(0.0, p.length, 201)) for p in case.motion.segments if p.length > 1e-12]
    g = np.abs(case.robot.gravity_torque(np.vstack(s_all), case.payload)).max(axis=0)
    peak = np.asarray(peak, float)
    return np.maximum.reduce([TORQUE_SHARE * peak, g + GRAVITY_GAP * np.maximum(peak - g, 0.0),
                              np.full_like(peak, TORQUE_FLOOR)])


def with_torque(case: Case, tau_max: np.ndarray) -> Case:
    """The same path under torque bounds ``tau_max`` [N m]."""
    return replace(case, name=case.name + "+tau", kind="random+tau", limits=replace(case.limits, tau_max=tau_max))
