"""Analysis tasks that are not trajectories: workspaces and the seed's dynamics question."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planner.setup import payload_for

# The seed's claimed torques (§6, final results), which docs/seed-errata.md shows are not reproducible.
SEED_CLAIMED_TORQUE = (9.26, 40.28, 82.0)


def run_analysis(problem, robot, out_dir: Path | None = None) -> tuple[str, str, dict]:
    """Run a workspace, parallel_workspace or dynamics task; returns (status, message, extras)."""
    kind = problem.task.kind
    if kind == "workspace":
        from planner.tasks_workspace import run_workspace

        summary = run_workspace(robot.source or robot.name, problem.task.seed_ranges, out_dir,
                                problem.task.samples_per_joint)
        ext = summary["extent"]
        msg = f"max reach {ext['max_reach']:.4f} m from the shoulder over {summary['n_points']} samples"
        return "computed", msg, {"workspace": summary}
    if kind == "parallel_workspace":
        from planner.tasks_parallel import run_parallel_workspace

        t = problem.task
        summary = run_parallel_workspace(robot, t.orientation, t.grid, out_dir, center=t.center)
        return "computed", f"area {summary['area_mm2']:.0f} mm^2 at a = {t.orientation:.4f} rad", {"parallel": summary}
    if kind == "dynamics":
        return dynamics(problem, robot)
    raise ValueError(kind)


def dynamics(problem, robot) -> tuple[str, str, dict]:
    """Torques at one state by Newton-Euler, the static share, and the seed's claimed values beside them."""
    n = robot.n_joints
    t = problem.task
    vec = lambda v, d: np.broadcast_to(np.asarray(d if v is None else v, float), (n,)).copy()  # noqa: E731
    q, qd, qdd = vec(t.q, 0.0), vec(t.qd, 0.0), vec(t.qdd, 0.0)
    payload = payload_for(problem, robot)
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
    extras = {"dynamics": {"q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist(), "payload": payload, "rows": rows}}
    return "computed", msg, extras
