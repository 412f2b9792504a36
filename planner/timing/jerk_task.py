"""Task-space limits in ``topp_jerk``'s profile problem (:mod:`planner.timing.jerk_profile`).

With u = s_ddot = x' / 2 the inner polyhedra of :mod:`planner.timing.task_space` are rows linear in
(x, x') at the constraint points, the tool speed a bound on x; the jerk phases from and to rest get
their largest x in closed form (speed, acceleration) or by bisection (tilt). Rows that cannot bind
inside the box the joint limits allow are left out: interior-point QPs stall on many near-parallel
duplicates (a polygon's sides along a straight line's motion).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.limits import TaskLimits
from planner.timing.jerk_profile import ConstraintRows
from planner.timing.task_space import cone_rows, essential_rows, path_coefficients, tilt_lambda_max, x_max

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath
    from planner.robot.serial import SerialRobot


def joint_box(d1: np.ndarray, d2: np.ndarray, v_max: np.ndarray, a_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A box |u| <= u_max, 0 <= x <= x_top holding every (s_ddot, s_dot^2) the joint limits allow at each point
    (q', q'' of shape (P, n)): x_top = min v^2 / q'^2, u_max = min (a + |q''| x_top) / |q'|. Shapes (P,)."""
    with np.errstate(divide="ignore"):
        x_top = np.min(np.where(np.abs(d1) > 1e-9, v_max**2 / d1**2, np.inf), axis=1)
        u_max = np.min(np.where(np.abs(d1) > 1e-9, (a_max + np.abs(d2) * x_top[:, None]) / np.abs(d1), np.inf),
                       axis=1)
    return u_max, x_top


def task_rows(robot: SerialRobot, path: GeometricPath, s_pts: np.ndarray, lim: TaskLimits, k: float,
              cols: np.ndarray, px: np.ndarray, py: np.ndarray,
              box: tuple[np.ndarray, np.ndarray]) -> list[ConstraintRows]:
    """The task-space limits at the constraint points, linear in (x, y) with u = y / 2: the inner polyhedra of
    the tool-acceleration and tilt cones, and the tool speed's bound on x (each limit times k). Rows that hold
    on the whole joint-limit ``box`` (u_max, x_top) are left out."""
    coef = path_coefficients(robot, path, s_pts, lim.container_axis)
    au, ax, c0 = cone_rows(coef, lim, np.asarray(robot.gravity, float), k)
    keep = essential_rows(au, ax, c0, *box)
    out = []
    for r in range(au.shape[1]):
        live = keep[:, r]
        vals = ax[live, r, None] * px[live] + 0.5 * au[live, r, None] * py[live]
        out.append(ConstraintRows(cols[live], vals, np.full(live.sum(), -np.inf), -c0[live, r]))
    xm = x_max(coef, lim, k)
    fin = np.isfinite(xm)
    if fin.any():
        out.append(ConstraintRows(cols[fin], px[fin] / xm[fin, None], np.zeros(fin.sum()), np.ones(fin.sum())))
    return out


def task_end_bounds(robot: SerialRobot, path: GeometricPath, s: np.ndarray, tau: np.ndarray, h: float, sign: float,
                    lim: TaskLimits, k: float,
                     cap: float) -> np.ndarray:
    """Largest x at the inner end of a jerk phase (see ``JerkProfile._end_bound``) under the task-space limits:
    v = p_s sqrt(x) tau^2 and a = x alpha with alpha = +-(2/3) p_s tau / h + p_ss tau^4; the tilt of
    x alpha - g by bisection on x in [0, cap]."""
    coef = path_coefficients(robot, path, s, lim.container_axis)
    t = tau[:, 0]
    alpha = sign * coef.p_s * (2 / 3) * t[:, None] / h + coef.p_ss * t[:, None] ** 4
    out = [np.full(len(s), cap)]
    with np.errstate(divide="ignore", invalid="ignore"):
        if lim.tool_speed is not None:
            out.append((k * lim.tool_speed) ** 2 / (np.einsum("ij,ij->i", coef.p_s, coef.p_s) * t**4))
        if lim.tool_acceleration is not None:
            out.append(k * lim.tool_acceleration / np.linalg.norm(alpha, axis=1))
    if lim.liquid_tilt is not None:
        theta = float(np.arctan(k * np.tan(lim.liquid_tilt)))
        out.append(tilt_lambda_max(alpha, coef.c, np.asarray(robot.gravity, float), theta, cap))
    return np.min(np.vstack(out), axis=0)


__all__ = ["joint_box", "task_end_bounds", "task_rows"]
