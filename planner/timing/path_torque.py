"""Joint torque along a geometric path, shared by the planners that bound it.

Along a path q(s), Newton-Euler's tau = M(q) q_ddot + C(q, q_dot) q_dot + g(q) becomes
tau(s) = a(s) s_ddot + b(s) s_dot^2 + c(s) with a = M q', b = M q'' + C(q, q') q', c = g(q)
(Pham & Pham, T-RO 2018, sec. II): linear in (s_ddot, s_dot^2), the form TOPP constraints take.
:func:`torque_coefficients` reads a, b, c off the robot's CasADi model on a whole grid;
:func:`static_torque_check` says where gravity alone is already too much, so that no planner
searches for a time scaling that cannot exist. Used by ``toppra``, ``topp_jerk`` and ``ruckig``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import InfeasibleError
from planner.robot.chain import Payload

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot
    from planner.trajectory import PathLike


def torque_coefficients(robot: SerialRobot, path: PathLike, s: np.ndarray,
                        payload: float | Payload) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """a(s), b(s), c(s) of tau = a s_ddot + b s_dot^2 + c on the grid ``s``; each shape (N, n)."""
    q, dq, ddq = (path.eval(s, k) for k in range(3))
    return robot.path_torque_coefficients(q, dq, ddq, payload)


def static_torque_check(robot: SerialRobot, path: PathLike, tau_max: np.ndarray | None,
                        payload: float | Payload | None, segment: int, s: ArrayLike | None = None,
                        g: np.ndarray | None = None) -> None:
    """Raise InfeasibleError where gravity alone exceeds a torque bound along the path.

    Checked at ``s`` (default 501 points) with gravity torques ``g`` there when already known;
    nothing to check without torque bounds (``tau_max`` None).
    """
    if tau_max is None:
        return
    s = np.linspace(0.0, path.length, 501) if s is None else np.asarray(s, float)
    if g is None:
        g = robot.gravity_torque(path.eval(s), payload)
    ratio = np.abs(g) / tau_max
    k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    if ratio[k, j] > 1.0:
        p = robot.tool_positions(path.eval(s[[k]]))[0]
        raise InfeasibleError(
            f"segment {segment}: holding the arm against gravity needs |tau{j + 1}| = {abs(g[k, j]):.3f} N m at "
            f"s = {s[k]:.4f} (tool at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m), above its bound {tau_max[j]:.3f} N m: "
            "no trajectory can follow this path", joint=j + 1, s=float(s[k]))


__all__ = ["static_torque_check", "torque_coefficients"]
