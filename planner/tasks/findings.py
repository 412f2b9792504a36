"""What a trajectory task's geometry tells before solving: waypoints beyond reach, joint waypoints
outside the limits, a blended path that reverses. Each is a :class:`Finding` naming the field and the
outcome solving would end in; :mod:`planner.precheck` turns them into file errors or expected outcomes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.errors import UnreachableError

if TYPE_CHECKING:
    from planner.robot.interface import SerialArm
    from planner.robot.serial import SerialRobot

_TURN_TOL = 1e-6  # [rad] a turn within this of pi is a reversal (as the blend builder judges it)


@dataclass(frozen=True)
class Finding:
    """One reason a problem cannot solve.

    Attributes:
        field: Dotted field with its index, e.g. ``task.waypoints[3]``.
        key: The field's key path in the file's line index, e.g. ``("task", "waypoints", 3)``.
        status: The outcome solving would end in: ``unreachable`` or ``infeasible``.
        message: Why, with the numbers and units.
    """

    field: str
    key: tuple
    status: str
    message: str


def reach(robot: SerialRobot, P: np.ndarray) -> list[Finding]:
    """The first waypoint beyond the arm's reach, by the robot's own orientation-independent check."""
    try:
        robot.check_reach(P)
    except UnreachableError as e:
        i = (e.index or 1) - 1
        return [Finding(f"task.waypoints[{i}]", ("task", "waypoints", i), "unreachable", str(e))]
    return []


def joint_limits(robot: SerialArm, Q: np.ndarray) -> list[Finding]:
    """Every joint waypoint (rows of ``Q`` in [rad]) outside the arm's joint limits."""
    out = []
    for i, q in enumerate(Q):
        if len(q) != robot.n_joints:  # reported by the loader's length check
            continue
        bad = np.flatnonzero((q < robot.q_min - 1e-12) | (q > robot.q_max + 1e-12))
        if len(bad):
            j = int(bad[0])
            out.append(Finding(
                f"task.joint_waypoints[{i}]", ("task", "joint_waypoints", i), "infeasible",
                f"joint {j + 1} = {q[j]:.4f} rad lies outside its limits [{robot.q_min[j]:.4f}, "
                f"{robot.q_max[j]:.4f}] rad"))
    return out


def reversals(P: np.ndarray) -> list[Finding]:
    keep = [0] + [i for i in range(1, len(P)) if np.linalg.norm(P[i] - P[i - 1]) > 1e-9]
    out = []
    for a, b, c in zip(keep, keep[1:], keep[2:]):
        d1, d2 = P[b] - P[a], P[c] - P[b]
        cos = float(d1 @ d2 / (np.linalg.norm(d1) * np.linalg.norm(d2)))
        if np.arccos(np.clip(cos, -1.0, 1.0)) > np.pi - _TURN_TOL:
            pt = ", ".join(f"{v:.4g}" for v in P[b])
            out.append(Finding(
                f"task.waypoints[{b}]", ("task", "waypoints", b), "infeasible",
                f"the path reverses at waypoint {b + 1} ({pt}) m (A -> B -> A), and a reversal cannot be blended "
                "with stop_at_waypoints: false; rest there (stop_at_waypoints: true)"))
    return out


__all__ = ["Finding", "reach", "joint_limits", "reversals"]
