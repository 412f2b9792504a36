"""``dynamics``: the joint torques at one state (the seed's §6 question), beside the values the seed claims."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np

from planner.robot.chain import Payload
from planner.tasks.base import Fail, Setup, TaskKind
from planner.tasks.fields import Finite, Frozen

# The seed's claimed torques (§6, final results), which docs/seed-errata.md shows are not reproducible.
SEED_CLAIMED_TORQUE = (9.26, 40.28, 82.0)


class DynamicsTask(Frozen):
    """One state (scalars apply to every joint; omitted: 0) and optionally the torques to compare with."""

    kind: Literal["dynamics"]
    q: Finite | list[Finite] | None = None         # [rad] joint positions
    qd: Finite | list[Finite] | None = None        # [rad/s]
    qdd: Finite | list[Finite] | None = None       # [rad/s^2]
    claimed_torque: list[Finite] | None = None     # [N m] the values the seed claims


class Dynamics(TaskKind):
    name = "dynamics"
    schema = DynamicsTask
    trajectory = False
    rank = 5

    def check_robot(self, task: DynamicsTask, robot: Any, fail: Fail) -> None:
        for name in ("q", "qd", "qdd"):
            v = getattr(task, name)
            if isinstance(v, list) and len(v) != robot.n_joints:
                fail(name, f"expected 1 or {robot.n_joints} values, got {len(v)}")

    def build(self, setup: Setup) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The state (q [rad], qd [rad/s], qdd [rad/s^2]), each of shape (n,)."""
        n, t = setup.robot.n_joints, setup.task
        vec = lambda v: np.broadcast_to(np.asarray(0.0 if v is None else v, float), (n,)).copy()  # noqa: E731
        return vec(t.q), vec(t.qd), vec(t.qdd)

    def run(self, setup: Setup, out_dir: Path | None = None) -> tuple[str, str, dict]:
        return dynamics(setup)


def dynamics(setup: Setup) -> tuple[str, str, dict]:
    """Torques at one state by Newton-Euler, the static share, and the seed's claimed values beside them."""
    robot, t, payload = setup.robot, setup.task, setup.payload
    q, qd, qdd = setup.input
    n = robot.n_joints
    tau = robot.inverse_dynamics(q, qd, qdd, payload)
    static = robot.gravity_torque(q, payload)
    claimed = t.claimed_torque
    rows = []
    for j in range(n):
        rows.append({"joint": j + 1, "tau_Nm": float(tau[j]), "gravity_Nm": float(static[j]),
                     "claimed_Nm": None if claimed is None or j >= len(claimed) else float(claimed[j])})
    msg = "tau = (" + ", ".join(f"{x:.3f}" for x in tau) + ") N m, of which gravity (" + \
        ", ".join(f"{x:.3f}" for x in static) + ") N m"
    if claimed is not None:
        msg += "; the seed claims (" + ", ".join(f"{x:g}" for x in claimed) + ") N m"
    shown = payload.to_dict() if isinstance(payload, Payload) else payload
    extras = {"dynamics": {"q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist(), "payload": shown, "rows": rows}}
    return "computed", msg, extras


KIND = Dynamics()

__all__ = ["dynamics", "DynamicsTask", "KIND", "SEED_CLAIMED_TORQUE"]
