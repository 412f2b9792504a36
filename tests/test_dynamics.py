"""Serial-arm dynamics (CasADi Newton-Euler) against Pinocchio, built here from the model file, and
against the seed's planar 3R numbers as corrected in docs/seed-errata.md (§6)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from planner.robot import load_robot

MODELS = ["lynxmotion", "planar3r"]


def inertia_about_com(inertia) -> np.ndarray:
    """The file's inertia (scalar isotropic or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]) as a 3x3 matrix."""
    if isinstance(inertia, (int, float)):
        return float(inertia) * np.eye(3)
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def pinocchio_model(robot, payload: float | None = None) -> pin.Model:
    """A Pinocchio model from the model-file parameters of ``robot``.

    Joint i is a revolute Z joint placed by the modified DH row (Craig eq. 3.6):
    RotX(alpha) TransX(a) TransZ(d) RotZ(offset), then RotZ(q_i). The payload is a point mass on
    the last body at the tool point.
    """
    spec = robot.spec
    model = pin.Model()
    parent = 0
    for i, (row, link) in enumerate(zip(spec.dh, spec.links)):
        alpha, a, d = row[:3]
        offset = row[3] if len(row) > 3 else 0.0
        placement = (
            pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3))
            * pin.SE3(np.eye(3), np.array([a, 0.0, d]))
            * pin.SE3(pin.utils.rotate("z", offset), np.zeros(3))
        )
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        inertia = pin.Inertia(link.mass, np.array(link.com, float), inertia_about_com(link.inertia))
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    m_pl = spec.payload if payload is None else payload
    model.appendBodyToJoint(parent, pin.Inertia(m_pl, np.array(spec.tool, float), np.zeros((3, 3))),
                            pin.SE3.Identity())
    model.gravity = pin.Motion(np.array(spec.gravity, float), np.zeros(3))
    return model


def random_states(robot, rng: np.random.Generator, n: int):
    """Positions within limits, velocities and accelerations beyond the limits (a stricter test)."""
    k = robot.n_joints
    q = rng.uniform(robot.q_min, robot.q_max, size=(n, k))
    qd = rng.uniform(-3.0, 3.0, size=(n, k))
    qdd = rng.uniform(-10.0, 10.0, size=(n, k))
    return q, qd, qdd


@pytest.mark.parametrize("name", MODELS)
def test_inverse_dynamics_matches_pinocchio(name):
    """RNEA torques equal pin.rnea on 200 random states to 1e-9 N m, one sample at a time."""
    robot = load_robot(name)
    model = pinocchio_model(robot)
    data = model.createData()
    for q, qd, qdd in zip(*random_states(robot, np.random.default_rng(10), 200)):
        tau = robot.inverse_dynamics(q, qd, qdd)
        assert tau.shape == (robot.n_joints,)
        np.testing.assert_allclose(tau, pin.rnea(model, data, q, qd, qdd), rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", MODELS)
def test_inverse_dynamics_vectorised_matches_pinocchio(name):
    """The (N, n) form of inverse_dynamics and gravity_torque equals pin.rnea row by row."""
    robot = load_robot(name)
    model = pinocchio_model(robot)
    data = model.createData()
    Q, QD, QDD = random_states(robot, np.random.default_rng(11), 300)
    tau = robot.inverse_dynamics(Q, QD, QDD)
    g = robot.gravity_torque(Q)
    assert tau.shape == Q.shape and g.shape == Q.shape
    ref = np.array([pin.rnea(model, data, q, qd, qdd) for q, qd, qdd in zip(Q, QD, QDD)])
    ref_g = np.array([pin.computeGeneralizedGravity(model, data, q) for q in Q])
    np.testing.assert_allclose(tau, ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(g, ref_g, rtol=0, atol=1e-9)


@pytest.mark.parametrize("payload", [0.0, 2.5])
def test_payload_argument_matches_pinocchio(payload):
    """An explicit payload replaces the file's 0.9 kg: torques equal Pinocchio's with that point mass."""
    robot = load_robot("lynxmotion")
    model = pinocchio_model(robot, payload)
    data = model.createData()
    for q, qd, qdd in zip(*random_states(robot, np.random.default_rng(12), 50)):
        np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd, payload=payload),
                                   pin.rnea(model, data, q, qd, qdd), rtol=0, atol=1e-9)
        np.testing.assert_allclose(robot.gravity_torque(q, payload=payload),
                                   pin.computeGeneralizedGravity(model, data, q), rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", MODELS)
def test_path_torque_coefficients_match_pinocchio(name):
    """a s_ddot + b s_dot^2 + c equals pin.rnea at q, q' s_dot, q'' s_dot^2 + q' s_ddot (the toppra form)."""
    robot = load_robot(name)
    model = pinocchio_model(robot, payload=0.4)
    data = model.createData()
    rng = np.random.default_rng(12)
    q, dq, ddq = random_states(robot, rng, 100)
    a, b, c = robot.path_torque_coefficients(q, dq, ddq, payload=0.4)
    for k in range(len(q)):
        sd, sdd = rng.uniform(0.0, 2.0), rng.uniform(-5.0, 5.0)
        ref = pin.rnea(model, data, q[k], dq[k] * sd, ddq[k] * sd**2 + dq[k] * sdd)
        np.testing.assert_allclose(a[k] * sdd + b[k] * sd**2 + c[k], ref, rtol=0, atol=1e-9)
        np.testing.assert_allclose(c[k], pin.computeGeneralizedGravity(model, data, q[k]), rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", MODELS)
def test_mass_matrix_matches_crba(name):
    """M(q) equals pin.crba (symmetrised from its upper triangle) on 100 random configurations."""
    robot = load_robot(name)
    model = pinocchio_model(robot)
    data = model.createData()
    rng = np.random.default_rng(13)
    for q in rng.uniform(robot.q_min, robot.q_max, size=(100, robot.n_joints)):
        M = robot.mass_matrix(q)
        ref = np.triu(pin.crba(model, data, q))
        ref = ref + np.triu(ref, 1).T
        assert M.shape == (robot.n_joints, robot.n_joints)
        np.testing.assert_allclose(M, ref, rtol=0, atol=1e-9)
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", MODELS)
def test_gravity_matches_pinocchio(name):
    """gravity_torque(q) equals pin.computeGeneralizedGravity on 100 random configurations."""
    robot = load_robot(name)
    model = pinocchio_model(robot)
    data = model.createData()
    rng = np.random.default_rng(14)
    for q in rng.uniform(robot.q_min, robot.q_max, size=(100, robot.n_joints)):
        np.testing.assert_allclose(robot.gravity_torque(q), pin.computeGeneralizedGravity(model, data, q),
                                   rtol=0, atol=1e-9)


def test_planar3r_seed_torques():
    """Seed §6 state (q = 0, qd = 2 rad/s, qdd = 7 rad/s^2, 0.9 kg pint): the docs/seed-errata.md torques."""
    robot = load_robot("planar3r")
    q, qd, qdd = np.zeros(3), np.full(3, 2.0), np.full(3, 7.0)
    np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), [97.867, 49.542, 11.903], rtol=0, atol=1e-3)
    np.testing.assert_allclose(robot.gravity_torque(q), [41.006, 16.971, 2.747], rtol=0, atol=1e-3)
    model = pinocchio_model(robot)
    data = model.createData()
    np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd), [97.867, 49.542, 11.903], rtol=0, atol=1e-3)
    # Coriolis and centrifugal terms vanish at q = 0: tau = M qdd + g.
    np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd),
                               robot.mass_matrix(q) @ qdd + robot.gravity_torque(q), rtol=0, atol=1e-9)


def planar_to_arm(q, qd, qdd):
    """Embed planar 3R states (N, 3) into the 5-DoF arm: theta1 = theta5 = 0, theta4 = q3 - pi/2."""
    q, qd, qdd = (np.atleast_2d(x) for x in (q, qd, qdd))
    N = len(q)
    Q, QD, QDD = np.zeros((N, 5)), np.zeros((N, 5)), np.zeros((N, 5))
    Q[:, 1:4], QD[:, 1:4], QDD[:, 1:4] = q, qd, qdd
    Q[:, 3] -= np.pi / 2
    return Q, QD, QDD


def test_arm_reduces_to_planar3r_at_seed_state():
    """With theta1 fixed the 5-DoF arm's joints 2-4 carry the planar 3R torques at the seed state."""
    arm, planar = load_robot("lynxmotion"), load_robot("planar3r")
    q, qd, qdd = np.zeros(3), np.full(3, 2.0), np.full(3, 7.0)
    Q, QD, QDD = planar_to_arm(q, qd, qdd)
    tau = arm.inverse_dynamics(Q[0], QD[0], QDD[0])
    np.testing.assert_allclose(tau[1:4], planar.inverse_dynamics(q, qd, qdd), rtol=0, atol=1e-9)
    np.testing.assert_allclose(tau[1:4], [97.867, 49.542, 11.903], rtol=0, atol=1e-3)
    np.testing.assert_allclose(arm.gravity_torque(Q[0])[1:4], [41.006, 16.971, 2.747], rtol=0, atol=1e-3)


def test_arm_reduces_to_planar3r_at_random_states():
    """The same reduction holds on 200 random planar states (vectorised forms of both models)."""
    arm, planar = load_robot("lynxmotion"), load_robot("planar3r")
    rng = np.random.default_rng(15)
    q = rng.uniform(-np.pi, np.pi, size=(200, 3))
    qd = rng.uniform(-3.0, 3.0, size=(200, 3))
    qdd = rng.uniform(-10.0, 10.0, size=(200, 3))
    tau = arm.inverse_dynamics(*planar_to_arm(q, qd, qdd))
    np.testing.assert_allclose(tau[:, 1:4], planar.inverse_dynamics(q, qd, qdd), rtol=0, atol=1e-9)
