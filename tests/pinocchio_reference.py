"""The one comparison with Pinocchio that the URDF and the DH model tests share."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def pin_q(model, q: np.ndarray) -> np.ndarray:
    """Pinocchio's configuration for joint values q: a continuous joint takes (cos q, sin q)."""
    out = np.zeros(model.nq)
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        v = q[joint.idx_v]
        out[joint.idx_q:joint.idx_q + joint.nq] = [np.cos(v), np.sin(v)] if joint.nq == 2 else [v]
    return out


def check_against(robot, model, fid, payload=None, n: int = 60, seed: int = 0) -> None:
    """FK, Jacobian, RNEA (one by one and vectorised), CRBA and the path-torque coefficients of ``robot``
    equal Pinocchio's to 1e-9 on ``n`` seeded random states."""
    data = model.createData()
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.q_min, robot.q_max, size=(n, robot.n_joints))
    QD = rng.uniform(-2.0, 2.0, size=Q.shape)
    QDD = rng.uniform(-5.0, 5.0, size=Q.shape)
    for q, qd, qdd in zip(Q, QD, QDD):
        qp = pin_q(model, q)
        pin.framesForwardKinematics(model, data, qp)
        np.testing.assert_allclose(robot.fk(q), data.oMf[fid].homogeneous, rtol=0, atol=1e-9)
        J = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(robot.jacobian(q), J, rtol=0, atol=1e-9)
        np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd, payload), pin.rnea(model, data, qp, qd, qdd),
                                   rtol=0, atol=1e-9)
        M = np.triu(pin.crba(model, data, qp))
        np.testing.assert_allclose(robot.mass_matrix(q, payload), M + np.triu(M, 1).T, rtol=0, atol=1e-9)
    ref = np.array([pin.rnea(model, data, pin_q(model, q), qd, qdd) for q, qd, qdd in zip(Q, QD, QDD)])
    np.testing.assert_allclose(robot.inverse_dynamics(Q, QD, QDD, payload), ref, rtol=0, atol=1e-9)
    # Along q(s) with q' = QD, q'' = QDD at s_dot = s_ddot = 1: qd = q', qdd = q'' + q'.
    a, b, c = robot.path_torque_coefficients(Q, QD, QDD, payload)
    ref = np.array([pin.rnea(model, data, pin_q(model, q), dq, ddq + dq) for q, dq, ddq in zip(Q, QD, QDD)])
    np.testing.assert_allclose(a + b + c, ref, rtol=0, atol=1e-9)
