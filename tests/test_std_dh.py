"""Standard-DH models (models/ur5e.yaml), prismatic DH joints, full tool poses and payload bodies against
independent references: a plain numpy DH product, finite differences, and Pinocchio built from the DH rows."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import check_against  # tests/ is on sys.path

from planner.robot import available_models, load_robot
from planner.robot.chain import Payload


def rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def rpy(r: float, p: float, y: float) -> np.ndarray:
    """Rz(y) Ry(p) Rx(r) as a (4, 4) transform."""
    cy, sy, cp, sp = np.cos(y), np.sin(y), np.cos(p), np.sin(p)
    Ry = np.array([[cp, 0, sp, 0], [0, 1, 0, 0], [-sp, 0, cp, 0], [0, 0, 0, 1.0]])
    Rz = np.array([[cy, -sy, 0, 0], [sy, cy, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    return Rz @ Ry @ rx(r)


def fk_standard(rows, q, kinds=None, tool=None) -> np.ndarray:
    """Spong's standard DH: RotZ(theta) TransZ(d) TransX(a) RotX(alpha) per row, theta = q + offset
    (revolute) or d + q (prismatic). Shape (4, 4)."""
    T = np.eye(4)
    for i, ((d, off, a, alpha), qi) in enumerate(zip(rows, q)):
        prismatic = kinds is not None and kinds[i] == "prismatic"
        theta, dd = (off, d + qi) if prismatic else (off + qi, d)
        T = T @ rz(theta) @ trans(0, 0, dd) @ trans(a, 0, 0) @ rx(alpha)
    return T if tool is None else T @ tool


def fk_modified(rows, q, kinds=None, tool=None) -> np.ndarray:
    """Craig's modified DH: RotX(alpha) TransX(a) RotZ(theta) TransZ(d) per row. Shape (4, 4)."""
    T = np.eye(4)
    for i, ((alpha, a, d, off), qi) in enumerate(zip(rows, q)):
        prismatic = kinds is not None and kinds[i] == "prismatic"
        theta, dd = (off, d + qi) if prismatic else (off + qi, d)
        T = T @ rx(alpha) @ trans(a, 0, 0) @ rz(theta) @ trans(0, 0, dd)
    return T if tool is None else T @ tool


def inertia3(inertia) -> np.ndarray:
    if isinstance(inertia, (int, float)):
        return float(inertia) * np.eye(3)
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def pinocchio_standard(spec, tool: np.ndarray, payload: Payload | None = None) -> tuple[pin.Model, int]:
    """Pinocchio from standard DH rows: joint i turns (or slides) about z_{i-1}; link i's frame, where its
    inertial is given, sits at RotZ(offset) TransZ(d) TransX(a) RotX(alpha) from the joint; joint i + 1 there."""
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    kinds = spec.joint_types or ["revolute"] * len(spec.dh)
    for i, ((d, off, a, alpha), link) in enumerate(zip(spec.dh, spec.links)):
        joint = pin.JointModelPZ() if kinds[i] == "prismatic" else pin.JointModelRZ()
        parent = model.addJoint(parent, joint, placement, f"joint{i + 1}")
        placement = pin.SE3(rz(off) @ trans(0, 0, d) @ trans(a, 0, 0) @ rx(alpha))
        model.appendBodyToJoint(parent, pin.Inertia(link.mass, np.array(link.com, float), inertia3(link.inertia)),
                                placement)
    tool_placement = placement * pin.SE3(tool)
    fid = model.addFrame(pin.Frame("tool", parent, 0, tool_placement, pin.FrameType.OP_FRAME))
    if payload is not None:
        model.appendBodyToJoint(parent, pin.Inertia(payload.mass, payload.com, payload.inertia), tool_placement)
    model.gravity = pin.Motion(np.array(spec.gravity, float), np.zeros(3))
    return model, fid


def pinocchio_modified(spec, tool: np.ndarray, payload: Payload | None = None) -> tuple[pin.Model, int]:
    """Pinocchio from modified DH rows: joint i at RotX(alpha) TransX(a) TransZ(d) RotZ(offset) (revolute)."""
    model = pin.Model()
    parent = 0
    kinds = spec.joint_types or ["revolute"] * len(spec.dh)
    for i, (row, link) in enumerate(zip(spec.dh, spec.links)):
        alpha, a, d, off = (list(row) + [0.0])[:4]
        joint = pin.JointModelPZ() if kinds[i] == "prismatic" else pin.JointModelRZ()
        parent = model.addJoint(parent, joint, pin.SE3(rx(alpha) @ trans(a, 0, d) @ rz(off)), f"joint{i + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(link.mass, np.array(link.com, float), inertia3(link.inertia)),
                                pin.SE3.Identity())
    fid = model.addFrame(pin.Frame("tool", parent, 0, pin.SE3(tool), pin.FrameType.OP_FRAME))
    if payload is not None:
        model.appendBodyToJoint(parent, pin.Inertia(payload.mass, payload.com, payload.inertia), pin.SE3(tool))
    model.gravity = pin.Motion(np.array(spec.gravity, float), np.zeros(3))
    return model, fid


def test_ur5e_fk_matches_numpy_standard_dh():
    """ur5e FK equals the plain standard-DH product on 200 random configurations, to 1e-12 m."""
    robot = load_robot("ur5e")
    rng = np.random.default_rng(20)
    for q in rng.uniform(robot.q_min, robot.q_max, size=(200, 6)):
        np.testing.assert_allclose(robot.fk(q), fk_standard(robot.spec.dh, q), rtol=0, atol=1e-12)


def test_ur5e_zero_pose():
    """At q = 0 the UR5e flange sits at (a2 + a3, -(d4 + d6), d1 - d5) = (-0.8172, -0.2329, 0.0628) m."""
    np.testing.assert_allclose(load_robot("ur5e").fk(np.zeros(6))[:3, 3], [-0.8172, -0.2329, 0.0628], atol=1e-12)


def test_ur5e_jacobian_matches_finite_differences():
    """Linear rows: central differences of the tool point; angular rows: of R, from dR R^T = [w]x."""
    robot = load_robot("ur5e")
    rng = np.random.default_rng(21)
    h = 1e-6
    for q in rng.uniform(robot.q_min, robot.q_max, size=(20, 6)):
        J = robot.jacobian(q)
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            Tp, Tm = robot.fk(q + e), robot.fk(q - e)
            np.testing.assert_allclose(J[:3, j], (Tp[:3, 3] - Tm[:3, 3]) / (2 * h), atol=1e-8)
            W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ robot.fk(q)[:3, :3].T
            np.testing.assert_allclose(J[3:, j], [W[2, 1], W[0, 2], W[1, 0]], atol=1e-8)


@pytest.mark.parametrize("payload", [None, 3.0, Payload(3.0, np.array([0.01, -0.02, 0.05]),
                                                        np.diag([0.004, 0.005, 0.003]))])
def test_ur5e_dynamics_matches_pinocchio(payload):
    """ur5e RNEA, Jacobian and mass matrix equal Pinocchio built from its standard DH rows (payloads too)."""
    robot = load_robot("ur5e")
    model, fid = pinocchio_standard(robot.spec, np.eye(4), None if payload is None else Payload.of(payload))
    check_against(robot, model, fid, payload, seed=22)


def test_ur5e_published_numbers():
    """The model carries UR's torque limits and the URDF-free standard DH of its data sheet."""
    robot = load_robot("ur5e")
    np.testing.assert_allclose(robot.tau_max, [150, 150, 150, 28, 28, 28])
    assert robot.spec.convention == "standard"
    assert [link.mass for link in robot.spec.links] == [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]


MODEL = """name: slide3
kind: serial
convention: {convention}
dh:
{rows}
joint_types: [revolute, prismatic, revolute]
tool: {{xyz: [0.05, -0.02, 0.1], rpy: [0.3, -0.4, 0.7]}}
limits:
  position_lower: [-3.0, -0.2, -2.5]
  position_upper: [3.0, 0.3, 2.5]
  velocity: 1.0
  acceleration: 2.0
links:
  - {{mass: 1.5, com: [0.02, 0.01, 0.1], inertia: [0.02, 0.03, 0.01, 0.001, -0.002, 0.0005]}}
  - {{mass: 2.0, com: [0.1, 0.0, -0.05], inertia: 0.01}}
  - {{mass: 0.8, com: [0.0, 0.03, 0.05], inertia: [0.004, 0.005, 0.002, 0.0, 0.0003, 0.0]}}
payload: {{mass: 0.7, com: [0.01, 0.02, 0.03], inertia: [0.001, 0.002, 0.003, 0.0001, 0.0, -0.0002]}}
gravity: [0.0, 0.0, -9.81]
"""
ROWS = {
    "standard": "  - [0.3, 0.1, 0.05, 1.5707963267948966]\n  - [0.1, -0.3, 0.25, -0.4]\n  - [0.02, 0.2, 0.1, 0.8]",
    "modified": "  - [0.0, 0.0, 0.3, 0.1]\n  - [1.5707963267948966, 0.05, 0.1, -0.3]\n  - [-0.4, 0.25, 0.02, 0.2]",
}


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_prismatic_joint_tool_pose_and_payload_body(tmp_path: Path, convention: str):
    """A prismatic middle joint, a full {xyz, rpy} tool pose and a {mass, com, inertia} payload, in either
    convention: FK against the numpy DH product, dynamics against Pinocchio built from the rows."""
    path = tmp_path / "slide3.yaml"
    path.write_text(MODEL.format(convention=convention, rows=ROWS[convention]))
    robot = load_robot(path)
    assert robot.joint_types == ("revolute", "prismatic", "revolute")
    tool = trans(0.05, -0.02, 0.1) @ rpy(0.3, -0.4, 0.7)
    fk = fk_standard if convention == "standard" else fk_modified
    rng = np.random.default_rng(23)
    for q in rng.uniform(robot.q_min, robot.q_max, size=(50, 3)):
        np.testing.assert_allclose(robot.fk(q), fk(robot.spec.dh, q, robot.spec.joint_types, tool), atol=1e-12)
    build = pinocchio_standard if convention == "standard" else pinocchio_modified
    model, fid = build(robot.spec, tool, Payload.of(robot.spec.payload.model_dump()))
    check_against(robot, model, fid, seed=24)


def test_point_tool_still_a_point():
    """Today's tool: [x, y, z] keeps meaning a point in the last frame (planar3r's tip L3 = 0.2 along x3)."""
    robot = load_robot("planar3r")
    np.testing.assert_allclose(robot.tool_pose, trans(0.2, 0, 0))
    np.testing.assert_allclose(robot.fk(np.zeros(3))[:3, 3], [1.2, 0, 0], atol=1e-12)


# Which test file checks each shipped serial model against an independent reference.
COVERED = {"lynxmotion": "test_dynamics.py", "planar3r": "test_dynamics.py", "ur5e": "test_std_dh.py",
           "panda": "test_urdf.py"}


def test_every_shipped_serial_model_is_checked():
    """Every serial model in models/ is one of those checked against Pinocchio (a new model needs a test)."""
    serial = [m for m in available_models() if getattr(load_robot(m), "kind", "") == "serial"]
    assert sorted(serial) == sorted(COVERED)


@pytest.mark.parametrize("name", ["ur5e", "panda"])
def test_bench_pinocchio_model_of_new_arms(name):
    """The bench's toppra + Pinocchio model (from the URDF or the DH rows) equals our dynamics with a payload body."""
    from planner.bench.methods import pinocchio_model

    robot = load_robot(name)
    pl = Payload(2.0, np.array([0.0, 0.01, 0.04]), np.diag([0.002, 0.003, 0.001]))
    model = pinocchio_model(robot, pl)
    data = model.createData()
    rng = np.random.default_rng(25)
    for q in rng.uniform(robot.q_min, robot.q_max, size=(20, robot.n_joints)):
        qd, qdd = rng.uniform(-2, 2, robot.n_joints), rng.uniform(-5, 5, robot.n_joints)
        np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd), robot.inverse_dynamics(q, qd, qdd, pl),
                                   rtol=0, atol=1e-9)


def test_problem_payload_body(tmp_path: Path):
    """A problem's payload {mass, com, inertia} reaches the dynamics (vs Pinocchio); a misspelt key is located."""
    from planner.errors import ProblemFileError
    from planner.problem import load_problem

    text = ("robot: ur5e\npayload: {mass: 3.0, com: [0.0, 0.02, 0.06], inertia: 0.004}\n"
            "task: {kind: free, joint_waypoints: [[0, -1.5, 1.5, -1.5, -1.5, 0], [0.5, -1.0, 1.0, -1.0, -1.0, 0.5]]}\n")
    path = tmp_path / "p.yaml"
    path.write_text(text)
    problem = load_problem(path)
    assert problem.resolved()["payload"] == {"mass": 3.0, "com": [0.0, 0.02, 0.06],
                                             "inertia": [0.004, 0.004, 0.004, 0.0, 0.0, 0.0]}
    robot = problem.robot_model()
    model, fid = pinocchio_standard(robot.spec, np.eye(4), Payload(3.0, np.array([0, 0.02, 0.06]), 0.004 * np.eye(3)))
    data = model.createData()
    q, qd, qdd = np.array([0.1, -1.2, 1.1, -0.9, -1.3, 0.4]), np.full(6, 0.5), np.full(6, -1.0)
    np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd, problem.payload), pin.rnea(model, data, q, qd, qdd),
                               rtol=0, atol=1e-9)
    path.write_text(text.replace("mass: 3.0", "mas: 3.0"))
    with pytest.raises(ProblemFileError, match=r"p.yaml:2: payload"):
        load_problem(path)
