"""URDF models against Pinocchio built from the same URDF (pin.buildModelFromUrdf): forward kinematics,
Jacobian, inverse dynamics and mass matrix to 1e-9; fixed, locked and side bodies merged; payload bodies;
missing meshes; located errors for unknown links and ambiguous tool links."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import check_against, pin_q  # tests/ is on sys.path

from planner.errors import ModelFileError, ProblemFileError
from planner.problem import limits_for, load_problem
from planner.robot import MODELS_DIR, load_robot
from planner.robot.chain import Payload

ROBOTS = Path("/work/urdfs/cmeel.prefix/share/example-robot-data/robots")
UR5 = ROBOTS / "ur_description/urdf/ur5_robot.urdf"
Z1 = ROBOTS / "z1_description/urdf/z1.urdf"
XARM7 = ROBOTS / "xarm_description/urdf/xarm7.urdf"
PANDA_URDF = MODELS_DIR / "urdf/panda/panda.urdf"
needs_urdfs = pytest.mark.skipif(not UR5.exists(), reason="example-robot-data URDFs not extracted")


def rpy(r: float, p: float, y: float) -> np.ndarray:
    """R = Rz(y) Ry(p) Rx(r), written out from pinocchio's elementary rotations."""
    return pin.utils.rotate("z", y) @ pin.utils.rotate("y", p) @ pin.utils.rotate("x", r)


def reference(robot, urdf: Path, tool_link: str, tool: pin.SE3, locked: dict[str, float] | None = None,
              payload: Payload | None = None):
    """Pinocchio from the URDF: every joint off the arm's chain locked (at ``locked`` or 0, clamped), a
    ``tool`` frame at ``tool`` from ``tool_link``, and the payload appended as a body at that frame."""
    full = pin.buildModelFromUrdf(str(urdf))
    keep = [j.name for j in robot.chain.joints]
    q_ref = pin.neutral(full)
    lock = []
    for jid in range(1, full.njoints):
        name = full.names[jid]
        if name in keep:
            continue
        lock.append(jid)
        idx = full.joints[jid].idx_q
        value = (locked or {}).get(name, 0.0)
        q_ref[idx] = np.clip(value, full.lowerPositionLimit[idx], full.upperPositionLimit[idx])
    model = pin.buildReducedModel(full, lock, q_ref) if lock else full
    assert [model.names[i] for i in range(1, model.njoints)] == keep
    parent = model.frames[model.getFrameId(tool_link, pin.BODY)]
    placement = parent.placement * tool
    fid = model.addFrame(pin.Frame("tool", parent.parentJoint, model.getFrameId(tool_link, pin.BODY), placement,
                                   pin.FrameType.OP_FRAME))
    if payload is not None:
        model.appendBodyToJoint(parent.parentJoint, pin.Inertia(payload.mass, payload.com, payload.inertia), placement)
    return model, fid


def model_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    return path


def test_panda_model_matches_pinocchio():
    """models/panda.yaml (hand merged into link 7, fingers locked, TCP tool pose) equals Pinocchio from its URDF."""
    robot = load_robot("panda")
    assert robot.n_joints == 7 and robot.joint_types == ("revolute",) * 7
    tool = pin.SE3(rpy(0, 0, -np.pi / 4), np.array([0, 0, 0.1034]))
    model, fid = reference(robot, PANDA_URDF, "panda_link8", tool)
    check_against(robot, model, fid)
    # The tool frame is the URDF's own panda_hand_tcp frame.
    data = model.createData()
    q = robot.home
    pin.framesForwardKinematics(model, data, pin_q(model, q))
    np.testing.assert_allclose(robot.fk(q), data.oMf[model.getFrameId("panda_hand_tcp")].homogeneous, atol=1e-12)


def test_panda_limits_from_urdf_and_model_file():
    """Position, velocity and torque from the URDF's <limit>; acceleration and jerk from the model file."""
    robot = load_robot("panda")
    full = pin.buildModelFromUrdf(str(PANDA_URDF))
    np.testing.assert_allclose(robot.q_min, full.lowerPositionLimit[:7])
    np.testing.assert_allclose(robot.q_max, full.upperPositionLimit[:7])
    np.testing.assert_allclose(robot.v_max, full.velocityLimit[:7])
    np.testing.assert_allclose(robot.tau_max, [87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_allclose(robot.a_max, [15, 7.5, 10, 12.5, 15, 20, 20])
    np.testing.assert_allclose(robot.j_max, [7500, 3750, 5000, 6250, 7500, 10000, 10000])
    np.testing.assert_allclose(robot.home, [0, -0.785, 0, -2.356, 0, 1.571, 0.785])


@needs_urdfs
def test_panda_locked_fingers_and_payload_body(tmp_path):
    """Fingers locked open at 0.03 m (bodies beyond a locked joint) and a payload body off the tool axis."""
    path = model_file(tmp_path, f"""name: p
kind: serial
urdf: {PANDA_URDF}
tool_link: panda_hand
tool: {{xyz: [0.01, -0.02, 0.1], rpy: [0.3, -0.2, 0.5]}}
locked_joints: {{panda_finger_joint1: 0.03, panda_finger_joint2: 0.03}}
limits: {{acceleration: 10.0}}
payload: {{mass: 1.5, com: [0.02, 0.01, 0.05], inertia: [0.004, 0.005, 0.006, 0.0005, -0.0003, 0.0002]}}
""")
    robot = load_robot(path)
    pl = Payload.of({"mass": 1.5, "com": [0.02, 0.01, 0.05], "inertia": [0.004, 0.005, 0.006, 0.0005, -0.0003, 0.0002]})
    tool = pin.SE3(rpy(0.3, -0.2, 0.5), np.array([0.01, -0.02, 0.1]))
    model, fid = reference(robot, PANDA_URDF, "panda_hand", tool,
                           {"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.03}, pl)
    check_against(robot, model, fid, seed=1)
    # The same payload given as an argument equals the model's default.
    q = robot.home
    np.testing.assert_allclose(robot.gravity_torque(q, pl), robot.gravity_torque(q), rtol=0, atol=1e-12)


@needs_urdfs
def test_ur5_urdf_matches_pinocchio(tmp_path):
    """ur5_robot.urdf from world to tool0 (fixed joints ee_fixed_joint, world_joint) with a point payload."""
    path = model_file(tmp_path, f"""name: ur5
kind: serial
urdf: {UR5}
tool_link: tool0
tool: [0.0, 0.0, 0.05]
limits: {{acceleration: 3.0}}
payload: 2.0
""")
    robot = load_robot(path)
    model, fid = reference(robot, UR5, "tool0", pin.SE3(np.eye(3), np.array([0, 0, 0.05])),
                           payload=Payload(2.0))
    check_against(robot, model, fid, seed=2)
    np.testing.assert_allclose(robot.tau_max, [150, 150, 150, 28, 28, 28])


@needs_urdfs
@pytest.mark.parametrize("urdf", [Z1, XARM7], ids=["z1", "xarm7"])
def test_bare_urdf_chain_to_only_leaf_matches_pinocchio(urdf):
    """A bare URDF loads as the chain to its only leaf; it equals Pinocchio with the same frame."""
    from planner.robot.urdf import leaves, read_urdf

    robot = load_robot(urdf)
    leaf = leaves(read_urdf(urdf))
    assert len(leaf) == 1 and robot.a_max is None
    model, fid = reference(robot, urdf, leaf[0], pin.SE3.Identity())
    check_against(robot, model, fid, seed=3)


PRISMATIC = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="carriage"><inertial><origin xyz="0.01 0.02 0.03" rpy="0.1 0.2 0.3"/><mass value="2.0"/>
    <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.04"/></inertial>
    <visual><geometry><mesh filename="package://nowhere/meshes/carriage.stl"/></geometry></visual></link>
  <link name="arm"><inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="1.0"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><mesh filename="/does/not/exist.stl"/></geometry></collision></link>
  <link name="wrist"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial></link>
  <link name="flange"><inertial><mass value="0.2"/>
    <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/>
    <origin xyz="0.1 0 0.2" rpy="0 0.3 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.3" upper="0.4" effort="200" velocity="0.5"/></joint>
  <joint name="turn" type="revolute"><parent link="carriage"/><child link="arm"/>
    <origin xyz="0 0.05 0.1" rpy="0.4 0 -0.2"/><axis xyz="0 1 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <joint name="spin" type="continuous"><parent link="arm"/><child link="wrist"/>
    <origin xyz="0.4 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="1 0 0"/>
    <limit effort="10" velocity="3"/></joint>
  <joint name="mount" type="fixed"><parent link="wrist"/><child link="flange"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.5"/></joint>
</robot>
"""


def test_prismatic_any_axis_and_missing_meshes(tmp_path):
    """Prismatic, revolute (skew axis) and continuous joints with rpy origins; meshes that do not exist."""
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(PRISMATIC)
    robot = load_robot(urdf)
    assert robot.joint_types == ("prismatic", "revolute", "continuous")
    np.testing.assert_allclose(robot.q_min, [-0.3, -2.0, -np.pi])
    np.testing.assert_allclose(robot.q_max, [0.4, 2.0, np.pi])
    np.testing.assert_allclose(robot.tau_max, [200, 50, 10])
    np.testing.assert_allclose(robot.v_max, [0.5, 2, 3])
    model, fid = reference(robot, urdf, "flange", pin.SE3.Identity())
    check_against(robot, model, fid, seed=4)


def test_link_name_typo_in_urdf_is_located(tmp_path):
    """A joint naming a link that does not exist: file:line of the URDF, the joint, and the link names."""
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(PRISMATIC.replace('<parent link="carriage"/>', '<parent link="carriage_"/>'))
    with pytest.raises(ModelFileError) as err:
        load_robot(urdf)
    line = next(i for i, text in enumerate(urdf.read_text().splitlines(), 1) if "carriage_" in text)
    assert str(err.value).startswith(f"{urdf}:{line}: joint 'turn'.parent: link 'carriage_' does not exist")
    assert "Available links: base, carriage, arm, wrist, flange" in str(err.value)


def test_tool_link_typo_in_model_file_is_located(tmp_path):
    """A tool_link that is not in the URDF: model file:line: tool_link: the message lists the links."""
    (tmp_path / "slider.urdf").write_text(PRISMATIC)
    path = model_file(tmp_path, "name: s\nkind: serial\nurdf: slider.urdf\ntool_link: flang\n"
                                "limits: {acceleration: 1}\n")
    with pytest.raises(ModelFileError) as err:
        load_robot(path)
    assert str(err.value).startswith(f"{path}:4: tool_link: link 'flang' does not exist")
    assert "Available links: base, carriage, arm, wrist, flange" in str(err.value)


def test_several_leaves_list_them(tmp_path):
    """The Panda's tree (fingers, TCP) has three leaves: without tool_link the error names them."""
    path = model_file(tmp_path, f"name: p\nkind: serial\nurdf: {PANDA_URDF}\nlimits: {{acceleration: 1}}\n")
    with pytest.raises(ModelFileError) as err:
        load_robot(path)
    msg = str(err.value)
    assert "tool_link" in msg and "panda_hand_tcp, panda_leftfinger, panda_rightfinger" in msg
    with pytest.raises(ModelFileError, match="panda_hand_tcp, panda_leftfinger, panda_rightfinger"):
        load_robot(PANDA_URDF)


def test_model_file_without_acceleration_leaves_it_to_the_problem(tmp_path):
    """A URDF model file without limits.acceleration loads as a bare URDF does (none); a problem on it must give
    them: without, it is a located error; with, it loads and plans at them."""
    (tmp_path / "slider.urdf").write_text(PRISMATIC)
    path = model_file(tmp_path, "name: s\nkind: serial\nurdf: slider.urdf\nlimits: {jerk: 10}\n")
    assert load_robot(path).a_max is None
    task = f"robot: {path}\ntask: {{kind: free, joint_waypoints: [[0, 0, 0], [0.2, 1.0, 1.0]]}}\n"
    bad = tmp_path / "bad.yaml"
    bad.write_text(task)
    with pytest.raises(ProblemFileError, match=r"bad.yaml:1: limits.acceleration: required: robot .* gives no "
                                               r"acceleration limits \(a URDF has none"):
        load_problem(bad)
    ok = tmp_path / "ok.yaml"
    ok.write_text(task + "limits: {acceleration: 2.0}\n")
    problem = load_problem(ok)
    assert list(limits_for(problem, problem.robot_model()).a_max) == [2.0, 2.0, 2.0]


def test_bare_urdf_in_a_problem_needs_acceleration(tmp_path):
    """robot: slider.urdf in a problem file loads; without limits.acceleration the problem is rejected."""
    (tmp_path / "slider.urdf").write_text(PRISMATIC)
    task = "task: {kind: free, joint_waypoints: [[0, 0, 0], [0.2, 1.0, 1.0]]}\n"
    ok = tmp_path / "ok.yaml"
    ok.write_text("robot: slider.urdf\n" + task + "limits: {acceleration: 2.0}\n")
    problem = load_problem(ok)
    assert problem.robot_model().joint_types == ("prismatic", "revolute", "continuous")
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: slider.urdf\n" + task)
    with pytest.raises(ProblemFileError, match=r"bad.yaml:1: limits.acceleration: required"):
        load_problem(bad)


@needs_urdfs
def test_bench_pinocchio_model_of_a_bare_urdf():
    """The bench's toppra + Pinocchio model of a bare URDF (z1) equals our dynamics."""
    from planner.bench.methods import pinocchio_model

    robot = load_robot(Z1)
    assert robot.urdf == str(Z1.resolve()) and robot.base_link == "world" and robot.tool_link is not None
    model = pinocchio_model(robot, 1.0)
    data = model.createData()
    rng = np.random.default_rng(26)
    for q in rng.uniform(robot.q_min, robot.q_max, size=(20, robot.n_joints)):
        qd, qdd = rng.uniform(-2, 2, robot.n_joints), rng.uniform(-5, 5, robot.n_joints)
        np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd), robot.inverse_dynamics(q, qd, qdd, 1.0),
                                   rtol=0, atol=1e-9)


def test_ik_on_a_long_prismatic_axis(tmp_path):
    """Numeric IK treats a prismatic joint as a length: on a 10 m slide (wider than a turn) the round trip
    pose -> q -> pose holds to 1e-9 m and the slide stays in its range, unshifted by 2 pi."""
    urdf = tmp_path / "gantry.urdf"
    urdf.write_text(PRISMATIC.replace('lower="-0.3" upper="0.4"', 'lower="-5" upper="5"'))
    robot = load_robot(urdf)
    rng = np.random.default_rng(7)
    for slide in (4.6, -4.2, 3.3):
        q = np.array([slide, rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)])
        p = robot.fk(q)[:3, 3]
        sols = robot.ik(p, seed=q + np.array([0.3, 0.2, -0.2]))
        assert sols, f"no IK solution for slide {slide}"
        for s in sols:
            assert -5 - 1e-12 <= s[0] <= 5 + 1e-12
            np.testing.assert_allclose(robot.fk(s)[:3, 3], p, atol=1e-9)
        assert min(abs(s[0] - slide) for s in sols) < 0.5
