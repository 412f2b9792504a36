"""The verifier's task-space check: tool speed, tool acceleration and liquid tilt from the samples.

A second opinion, not the planners' formulas: the tool velocity is the geometric Jacobian's
linear rows times q_dot (Craig §5.8, the Jacobian built from the frames' z-axes), the tool
acceleration J q_ddot + J_dot q_dot with J_dot q_dot by a central difference of J along q_dot,
the container axis the rotation of the forward kinematics applied to the tool-frame axis. The
norms and the angle are exact (no polyhedra): tilt = atan2(|e x c|, e . c) with e = a - g.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from planner.limits import TaskLimits

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot

STEP = 1e-6  # [s] the central difference of J along q_dot: J_dot q_dot to ~1e-11 relative


def _mapped_columns(robot, fun: ca.Function, q: np.ndarray) -> np.ndarray:
    """A matrix-valued function of q, flattened column-major, at every sample: (N, rows * cols)."""
    n = robot.n_joints
    key = f"_verify_{fun.name()}"
    flat = robot.__dict__.get(key)
    if flat is None:
        x = ca.SX.sym("q", n)
        flat = ca.Function(f"{fun.name()}_flat", [x], [ca.vec(fun(x))])
        robot.__dict__[key] = flat
    return robot.call_mapped(flat, q.T).T


def tool_motion(robot: SerialRobot, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                axis: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tool velocity [m/s], acceleration [m/s^2] and the container axis in the base frame, each (N, 3)."""
    n = robot.n_joints

    def jv(x):
        return _mapped_columns(robot, robot.jacobian_fun, x).reshape(len(x), n, 6).transpose(0, 2, 1)[:, :3]

    J = jv(q)
    v = np.einsum("nij,nj->ni", J, qd)
    dJ = (jv(q + STEP * qd) - jv(q - STEP * qd)) / (2 * STEP)
    a = np.einsum("nij,nj->ni", J, qdd) + np.einsum("nij,nj->ni", dJ, qd)
    T = _mapped_columns(robot, robot.fk_fun, q).reshape(len(q), 4, 4).transpose(0, 2, 1)
    c = T[:, :3, :3] @ np.asarray(axis, float)
    return v, a, c


def check_task_space(robot: SerialRobot, lim: TaskLimits | None, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                     qdd: np.ndarray, tol: float) -> tuple[dict, list[str]]:
    """Peak tool speed, tool acceleration and tilt ratios and the largest tilt in [deg], with violations.

    Args:
        lim: The task-space limits, or None (nothing judged; every value None).
        t: Sample times in [s]. Shape (N,).
        q, qd, qdd: Sampled joint positions, velocities, accelerations. Shape (N, n).
        tol: A ratio above 1 + tol is a violation.
    """
    out: dict[str, float | None] = {"max_tool_speed_ratio": None,
                                   "max_tool_acc_ratio": None, "max_tilt_ratio": None, "max_tilt_deg": None}
    if lim is None:
        return out, []
    v, a, c = tool_motion(robot, q, qd, qdd, lim.container_axis)
    e = a - np.asarray(robot.gravity, float)
    tilt = np.arctan2(np.linalg.norm(np.cross(e, c), axis=1), np.einsum("ij,ij->i", e, c))
    out["max_tilt_deg"] = float(np.degrees(tilt.max()))
    viol = []
    tool = None
    checks = (("max_tool_speed_ratio", "tool speed", np.linalg.norm(v, axis=1), lim.tool_speed, "m/s", 1.0),
              ("max_tool_acc_ratio", "tool acceleration", np.linalg.norm(a, axis=1), lim.tool_acceleration,
               "m/s^2", 1.0),
              ("max_tilt_ratio", "liquid tilt", tilt, lim.liquid_tilt, "deg", 180 / np.pi))
    for key, name, x, x_max, unit, show in checks:
        if x_max is None:
            continue
        r = x / x_max
        k = int(np.argmax(r))
        out[key] = float(r[k])
        if r[k] > 1 + tol:
            if tool is None:
                tool = robot.tool_positions(q)
            p = tool[k]
            viol.append(f"{name} {x[k] * show:.4g} {unit} at t = {t[k]:.3f} s (tool at ({p[0]:.3f}, {p[1]:.3f}, "
                        f"{p[2]:.3f}) m) exceeds {x_max * show:.4g} {unit} (ratio {r[k]:.4f})")
    return out, viol


__all__ = ["check_task_space", "tool_motion"]
