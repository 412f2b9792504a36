"""Claimed torques (a CSV's tau columns) against inverse dynamics of the sampled states.

The torques the verifier recomputes carry the error of the derivatives it feeds to inverse
dynamics: ``|M(q)| e_a`` from the acceleration error ``e_a`` and the change of the velocity terms
under ``qd +- e_v``. Claimed derivatives are known to their columns' rounding (1e-8 relative);
derivatives computed from the positions to the bounds of :mod:`planner.checks.fd`
(``e_v = 2 A h / 2``, ``e_a = 2 J h``: a central difference of q_dot and a hat mean of q_ddot).
The tolerance is that error plus the columns' own rounding and 1e-6 of the peak torque.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.checks.fd import CLAIM_REL, SAFETY, Differences, Mismatch, _window_max, _worst
from planner.robot.chain import Payload

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot


def _node_steps(t: np.ndarray) -> np.ndarray:
    h = np.diff(t)
    return np.maximum(np.r_[h[:1], h], np.r_[h, h[-1:]])[:, None]


def derivative_errors(t: np.ndarray, d: Differences, qd: np.ndarray, qdd: np.ndarray, delta: np.ndarray,
                      qd_claimed: bool, qdd_claimed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Error bounds of the velocities [rad/s] and accelerations [rad/s^2] fed to inverse dynamics. Shapes (N, n)."""
    h = _node_steps(t)
    N = len(t)
    if qd_claimed:
        e_v = CLAIM_REL * np.abs(qd)
    else:  # a[k] sits at sample k + 1
        e_v = SAFETY * _window_max(d.a, -2, 1, N) * h / 2 + 2 * delta / h
    if qdd_claimed:
        e_a = CLAIM_REL * np.abs(qdd)
    else:  # j[k] spans samples k .. k + 3
        e_a = SAFETY * _window_max(d.j, -3, 0, N) * h + 4 * delta / h**2
    return e_v, e_a


def torque_mismatch(robot: SerialRobot, t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                    payload: float | Payload,
                    tau: np.ndarray, tau_id: np.ndarray, e_v: np.ndarray, e_a: np.ndarray) -> Mismatch:
    """Worst |tau - tau_id| over its tolerance.

    Args:
        t: Sample times in [s]. Shape (N,).
        q, qd, qdd: The states inverse dynamics was evaluated at. Shape (N, n).
        payload: Payload in [kg].
        tau: Claimed torques in [N m]. Shape (N, n).
        tau_id: Inverse dynamics of (q, qd, qdd) in [N m]. Shape (N, n).
        e_v, e_a: Error bounds of qd and qdd (:func:`derivative_errors`). Shape (N, n).
    """
    n = q.shape[1]
    zero = np.zeros_like(q)
    g = robot.inverse_dynamics(q, zero, zero, payload)
    m_err = np.zeros_like(q)
    for k in range(n):  # |M| e_a, column by column: M e_k = ID(q, 0, e_k) - ID(q, 0, 0)
        e = zero.copy()
        e[:, k] = 1.0
        m_err += np.abs(robot.inverse_dynamics(q, zero, e, payload) - g) * e_a[:, k:k + 1]
    v_err = np.maximum(np.abs(robot.inverse_dynamics(q, qd + e_v, qdd, payload) - tau_id),
                       np.abs(robot.inverse_dynamics(q, qd - e_v, qdd, payload) - tau_id))
    tol = m_err + 2 * v_err + CLAIM_REL * np.abs(tau) + 1e-6 * np.abs(tau_id).max(axis=0) + 1e-9
    return _worst("tau", t, np.abs(tau - tau_id), tol)
