"""Recursive Newton-Euler dynamics of a :class:`~planner.robot.chain.Chain`, symbolic in CasADi.

Craig, *Introduction to Robotics*, 4th ed., §6.5 (eq. 6.45-6.53): outward velocities and
accelerations, inward forces and moments, generalised to any joint axis and to prismatic joints
(eq. 6.47, 6.49). Gravity enters as a fictitious upward base acceleration, the payload as a rigid
body on the last link. :func:`dynamics_functions` builds from it the ``casadi.Function`` s a
:class:`~planner.robot.serial.SerialRobot` evaluates: inverse dynamics, gravity torque, mass matrix
and the path-torque coefficients.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from planner.robot.chain import Chain

N_PAYLOAD = 10  # [m, com (3), inertia (6)]: the payload argument of the dynamics Functions

Sym = ca.SX | ca.DM
"""A CasADi expression: symbolic (SX) or numeric (DM)."""

Frame = tuple[Sym, Sym]
"""(R, p): a frame's rotation (3, 3) and origin (3,) in its parent's frame."""


def clean_small(v: np.ndarray) -> np.ndarray:
    """``v`` as floats with entries below 1e-15 in magnitude set to 0 (exact coordinate axes)."""
    v = np.asarray(v, float).copy()
    v[np.abs(v) < 1e-15] = 0.0
    return v


def payload_body(chain: Chain, pl: Sym) -> tuple[Sym, Sym, Sym]:
    """Payload mass [kg], centre of mass [m] (3,) and inertia about it [kg m^2] (3, 3) in the last
    link's frame, from its tool-frame 10-vector ``pl`` = [m, com (3), Ixx, Iyy, Izz, Ixy, Ixz, Iyz]."""
    Tt = chain.tool
    Rt = ca.DM(Tt[:3, :3])
    I = ca.vertcat(ca.horzcat(pl[4], pl[7], pl[8]), ca.horzcat(pl[7], pl[5], pl[9]),
                   ca.horzcat(pl[8], pl[9], pl[6]))
    return pl[0], ca.DM(Tt[:3, 3]) + Rt @ pl[1:4], Rt @ I @ Rt.T


def rnea(chain: Chain, local: Sequence[Frame], qd: Sym, qdd: Sym, pl: Sym, gravity: Sym) -> ca.SX:
    """Joint torques tau_i = n_i . a_i (prismatic: f_i . a_i) by Craig §6.5.

    Args:
        chain: The arm's joints and link bodies.
        local: Each joint's frame in its parent's frame at the symbolic q, one per joint.
        qd: Joint velocities in [rad/s]. Shape (n,).
        qdd: Joint accelerations in [rad/s^2]. Shape (n,).
        pl: Payload 10-vector in the tool frame (:func:`payload_body`).
        gravity: Gravity in the base frame in [m/s^2]. Shape (3,).

    Returns:
        Torques in [N m] (prismatic joints: forces in [N]). Shape (n,).
    """
    n = chain.n
    joints, bodies = chain.joints, chain.bodies
    w = ca.SX.zeros(3)
    dw = ca.SX.zeros(3)
    dv = -gravity  # a fictitious upward base acceleration stands in for gravity
    F, N = [], []
    m_pl, c_pl, I_pl = payload_body(chain, pl)
    for i in range(n):
        R, p = local[i]
        Rt = R.T
        a = ca.DM(clean_small(joints[i].axis))
        dv = Rt @ (ca.cross(dw, p) + ca.cross(w, ca.cross(w, p)) + dv)
        if joints[i].prismatic:
            w = Rt @ w
            dw = Rt @ dw
            dv = dv + 2 * ca.cross(w, qd[i] * a) + qdd[i] * a
        else:
            dw = Rt @ dw + ca.cross(Rt @ w, qd[i] * a) + qdd[i] * a
            w = Rt @ w + qd[i] * a
        body = bodies[i]
        c, Ic = ca.DM(body.com), ca.DM(body.inertia)
        Fi = body.mass * (ca.cross(dw, c) + ca.cross(w, ca.cross(w, c)) + dv)
        Ni = Ic @ dw + ca.cross(w, Ic @ w) + ca.cross(c, Fi)  # moment about frame i's origin
        if i == n - 1:  # the payload rides on the last body
            Fp = m_pl * (ca.cross(dw, c_pl) + ca.cross(w, ca.cross(w, c_pl)) + dv)
            Fi = Fi + Fp
            Ni = Ni + I_pl @ dw + ca.cross(w, I_pl @ w) + ca.cross(c_pl, Fp)
        F.append(Fi)
        N.append(Ni)
    f, nn = ca.SX.zeros(3), ca.SX.zeros(3)
    tau = []
    for i in reversed(range(n)):
        if i + 1 < n:
            R, p = local[i + 1]
            f_child = R @ f
            n_child = R @ nn + ca.cross(p, f_child)
        else:
            f_child, n_child = f, nn
        f = f_child + F[i]
        nn = N[i] + n_child
        a = ca.DM(clean_small(joints[i].axis))
        tau.append(ca.dot(f, a) if joints[i].prismatic else ca.dot(nn, a))
    return ca.vertcat(*reversed(tau))


def dynamics_functions(chain: Chain, q: ca.SX, local: Sequence[Frame], gravity: np.ndarray,
                       point: bool) -> dict[str, ca.Function]:
    """The dynamics Functions ``id_fun``, ``gravity_fun``, ``mass_fun`` and ``path_torque_fun``.

    Their ``payload`` argument is a mass [kg] at the tool point if ``point``, else the 10-vector
    [m, com (3), inertia (6)] in the tool frame (130 more operations on a 5-joint arm).

    Args:
        chain: The arm.
        q: The symbolic joint positions the frames ``local`` are built on. Shape (n,).
        local: Each joint's frame in its parent's frame at ``q``.
        gravity: Gravity in the base frame in [m/s^2]. Shape (3,).
        point: Payload as a point mass (True) or as a rigid body (False).
    """
    n = chain.n
    qd = ca.SX.sym("qd", n)
    qdd = ca.SX.sym("qdd", n)
    pl = ca.SX.sym("payload", 1 if point else N_PAYLOAD)
    body = ca.vertcat(pl, ca.DM.zeros(N_PAYLOAD - 1)) if point else pl
    sfx = "" if point else "_body"
    g0 = ca.DM(gravity)
    out = {}
    tau = rnea(chain, local, qd, qdd, body, g0)
    out["id_fun"] = ca.Function("inverse_dynamics" + sfx, [q, qd, qdd, pl], [tau],
                                ["q", "qd", "qdd", "payload"], ["tau"])
    zeros = ca.DM.zeros(n)
    g = rnea(chain, local, zeros, zeros, body, g0)
    out["gravity_fun"] = ca.Function("gravity_torque" + sfx, [q, pl], [g], ["q", "payload"], ["g"])
    M = ca.horzcat(*[rnea(chain, local, zeros, ca.DM(np.eye(n)[:, i]), body, ca.DM.zeros(3)) for i in range(n)])
    out["mass_fun"] = ca.Function("mass_matrix" + sfx, [q, pl], [M], ["q", "payload"], ["M"])
    # Along a path q(s): tau = a s_ddot + b s_dot^2 + c with a = M q', b = M q'' + C(q, q') q', c = g,
    # in one Function so that the three recursions share the frame poses.
    dq, ddq = ca.SX.sym("dq", n), ca.SX.sym("ddq", n)
    no_g = ca.DM.zeros(3)
    abc = ca.vertcat(rnea(chain, local, zeros, dq, body, no_g), rnea(chain, local, dq, ddq, body, no_g), g)
    out["path_torque_fun"] = ca.Function("path_torque_coefficients" + sfx, [q, dq, ddq, pl], [abc],
                                         ["q", "dq", "ddq", "payload"], ["abc"])
    return out


__all__ = ["N_PAYLOAD", "clean_small", "dynamics_functions", "payload_body", "rnea"]
