"""URDF models: the chain from a base link to a tool link, compiled to a :class:`~planner.robot.chain.Chain`.

The URDF is read with yourdfpy, without meshes and without a scene graph: a URDF whose meshes are
missing (``package://`` paths, as most are outside ROS) loads all the same. Each actuated joint on
the base -> tool path becomes a chain joint; fixed joints, locked joints and whole branches off the
path (a hand, its fingers) are folded into the link that carries them, their inertials merged by
the parallel-axis theorem. Joint limits come from ``<limit>``: ``lower``/``upper`` (continuous
joints: [-pi, pi]), ``velocity``, and ``effort`` as the torque limit; a model file's ``limits:``
overrides any of them and must supply ``acceleration``, which URDF has no field for.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner.deferred import deferred
from planner.errors import ModelFileError
from planner.robot.chain import Body, Chain, Joint, _axis_angle, transform
from planner.robot.serial import ArmData, payload_of, tool_pose_of
from planner.robot.spec import UrdfModelSpec

if TYPE_CHECKING:  # loaded where a URDF is read
    import yourdfpy

CONTINUOUS_RANGE = np.pi  # a continuous joint's position limits are [-pi, pi]: every angle once


class _Where:
    """Where an error is reported: the model file and its field lines, or the URDF alone."""

    def __init__(self, path: Path, lines: dict | None = None):
        self.path, self.lines = str(path), lines or {}

    def fail(self, field: str, message: str, *keys) -> ModelFileError:
        line = next((self.lines[k] for k in keys if k in self.lines), self.lines.get((field.split(".")[0],)))
        return ModelFileError(self.path, field, message, line)


def check_urdf(path: Path) -> None:
    """Every joint names an existing parent and child link; else ``file:line: joint 'j'.parent: ...``."""
    from lxml import etree

    try:
        root = etree.parse(str(path)).getroot()
    except (OSError, etree.XMLSyntaxError) as e:
        raise ModelFileError(str(path), "", f"not a readable URDF: {e}", getattr(e, "lineno", None)) from None
    if root.tag != "robot":
        raise ModelFileError(str(path), "", f"expected a <robot> root element, got <{root.tag}>", root.sourceline)
    names = [link.get("name") for link in root.findall("link")]
    for joint in root.findall("joint"):
        for tag in ("parent", "child"):
            el = joint.find(tag)
            link = None if el is None else el.get("link")
            if link not in names:
                raise ModelFileError(str(path), f"joint {joint.get('name')!r}.{tag}",
                                     f"link {link!r} does not exist. Available links: {', '.join(names)}",
                                     (el if el is not None else joint).sourceline)


def read_urdf(path: Path) -> yourdfpy.Robot:
    """The yourdfpy robot description of ``path`` (no meshes, no scene graph)."""
    with deferred("trimesh", shallow=("trimesh",)):  # meshes are not read: trimesh's package is not needed
        import yourdfpy

    check_urdf(path)
    try:
        urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception as e:  # yourdfpy raises plain exceptions of several types on a malformed file
        raise ModelFileError(str(path), "", f"not a readable URDF: {e}") from e
    return urdf.robot


def _motion(joint, value: float) -> np.ndarray:
    axis = _unit(joint.axis)
    if joint.type == "prismatic":
        return transform(p=axis * value)
    if joint.type in ("revolute", "continuous"):
        return transform(_axis_angle(axis, value))
    return np.eye(4)  # fixed (and planar/floating, which a serial arm does not have)


def _unit(axis) -> np.ndarray:
    a = np.asarray(axis if axis is not None else [1.0, 0.0, 0.0], float)
    return a / np.linalg.norm(a)


def _body(link) -> Body:
    inertial = link.inertial
    if inertial is None or inertial.mass is None:
        return Body()
    T = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, float)
    inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, float)
    return Body(float(inertial.mass), np.zeros(3), inertia).moved(T)


def leaves(robot: yourdfpy.Robot) -> list[str]:
    """Links without child joints, in file order."""
    parents = {j.parent for j in robot.joints}
    return [link.name for link in robot.links if link.name not in parents]


def root_link(robot: yourdfpy.Robot) -> str:
    """The link no joint has as its child (the first, in file order)."""
    children = {j.child for j in robot.joints}
    return next(link.name for link in robot.links if link.name not in children)


def compile_chain(robot: yourdfpy.Robot, base: str, tool_link: str, locked: dict[str, float], tool: np.ndarray,
                  where: _Where) -> tuple[Chain, list[yourdfpy.Joint]]:
    """The chain from ``base`` to ``tool_link`` and its URDF joints.

    Args:
        robot: yourdfpy robot description.
        base: Base link (its frame is the base frame).
        tool_link: Link whose frame, times ``tool``, is the tool frame.
        locked: Values of joints held fixed [rad or m]; others off the path default to 0, clamped.
        tool: Fixed tool offset from ``tool_link``. Shape (4, 4).
        where: Where errors are reported.

    Returns:
        (chain, the URDF joints of the chain in order).
    """
    by_child = {j.child: j for j in robot.joints}
    by_name = {j.name: j for j in robot.joints}
    children = defaultdict(list)
    for j in robot.joints:
        children[j.parent].append(j)
    path, link = [], tool_link
    while link != base:
        if link not in by_child:
            raise where.fail("tool_link", f"link {tool_link!r} is not below base_link {base!r}", ("tool_link",))
        path.append(by_child[link])
        link = by_child[link].parent
    path.reverse()
    for name in locked:
        if name not in by_name or by_name[name].type == "fixed":
            movable = [j.name for j in robot.joints if j.type != "fixed"]
            raise where.fail(f"locked_joints.{name}", f"no movable joint {name!r}. Movable joints: "
                             f"{', '.join(movable)}", ("locked_joints", name), ("locked_joints",))
    actuated = [j for j in path if j.type != "fixed" and j.name not in locked]
    if not actuated:
        raise where.fail("tool_link", f"no movable joint between {base!r} and {tool_link!r}", ("tool_link",))

    def value(j) -> float:
        if j.name in locked:
            return float(locked[j.name])
        if j.mimic is not None and j.mimic.joint in locked:
            return float(j.mimic.multiplier or 1.0) * float(locked[j.mimic.joint]) + float(j.mimic.offset or 0.0)
        lim = j.limit
        lo = -np.inf if lim is None or lim.lower is None or j.type == "continuous" else lim.lower
        hi = np.inf if lim is None or lim.upper is None or j.type == "continuous" else lim.upper
        return float(np.clip(0.0, lo, hi))

    names = {j.name for j in actuated}
    links = {link.name: link for link in robot.links}
    joints: list[Joint] = []
    bodies: dict[int, Body] = defaultdict(Body)
    tool_in_last = None
    stack = [(base, -1, np.eye(4))]  # (link, carrying chain joint, link frame in that joint's frame)
    while stack:
        name, carrier, T = stack.pop()
        bodies[carrier] = bodies[carrier] + _body(links[name]).moved(T)
        if name == tool_link:
            tool_in_last = T
        for j in children[name]:
            origin = T @ np.asarray(j.origin if j.origin is not None else np.eye(4), float)
            if j.name in names:
                joints.append(Joint(j.name, origin, _unit(j.axis), j.type))
                stack.append((j.child, len(joints) - 1, np.eye(4)))
            else:
                stack.append((j.child, carrier, origin @ _motion(j, value(j))))
    # Joint k + 1 lies below joint k's child, so the walk meets (and numbers) the joints in path order;
    # the tool link lies below the base (the path exists), so the walk meets it too.
    chain = Chain(tuple(joints), tuple(bodies[i] for i in range(len(joints))), np.asarray(tool_in_last) @ tool)
    return chain, actuated


def _per_joint(value, n: int, field: str, where: _Where) -> np.ndarray | None:
    if value is None:
        return None
    if isinstance(value, list) and len(value) != n:
        raise where.fail(f"limits.{field}", f"expected {n} entries (one per chain joint), got {len(value)}",
                         ("limits", field))
    return np.broadcast_to(np.asarray(value, float), (n,)).copy()


def _urdf_limits(joints, where: _Where) -> dict[str, np.ndarray | None]:
    """Position, velocity and torque limits from each joint's <limit>; None where a joint lacks one."""
    lo, hi, vel, eff = [], [], [], []
    for j in joints:
        lim = j.limit
        if j.type == "continuous" or lim is None or lim.lower is None or lim.upper is None:
            lo.append(-CONTINUOUS_RANGE)
            hi.append(CONTINUOUS_RANGE)
        else:
            lo.append(float(lim.lower))
            hi.append(float(lim.upper))
        vel.append(float(lim.velocity) if lim is not None and lim.velocity else np.nan)
        eff.append(float(lim.effort) if lim is not None and lim.effort else np.nan)
    v, e = np.array(vel), np.array(eff)
    return {"position_lower": np.array(lo), "position_upper": np.array(hi),
            "velocity": None if np.isnan(v).any() else v, "torque": None if np.isnan(e).any() else e}


def arm_from_urdf(urdf_path: Path, spec: UrdfModelSpec | None = None, model_path: Path | None = None,
                  lines: dict | None = None) -> ArmData:
    """Compile a URDF model file (``spec``) or, with ``spec`` None, a bare URDF (chain to its only leaf).

    Raises:
        ModelFileError: ``file:line: field: message`` for an unknown link or joint (the message lists
            the valid names), several leaves and no ``tool_link`` (it lists the leaves), limits of the
            wrong length, a URDF joint without a velocity limit and no override, or a model file
            without ``limits.acceleration``.
    """
    where = _Where(model_path or urdf_path, lines)
    robot = read_urdf(urdf_path)
    names = [link.name for link in robot.links]
    base = (spec.base_link if spec else None) or root_link(robot)
    if base not in names:
        raise where.fail("base_link", f"link {base!r} does not exist in {urdf_path.name}. Available links: "
                         f"{', '.join(names)}", ("base_link",))
    tool_link = spec.tool_link if spec else None
    if tool_link is None:
        below = [leaf for leaf in leaves(robot) if _is_below(robot, leaf, base)]
        if len(below) != 1:
            field = "tool_link" if spec else ""
            raise where.fail(field, f"the tree below {base!r} has {len(below)} leaves: name the tool link "
                             f"(tool_link in a model file), one of {', '.join(below)}", ("tool_link",))
        tool_link = below[0]
    elif tool_link not in names:
        raise where.fail("tool_link", f"link {tool_link!r} does not exist in {urdf_path.name}. Available links: "
                         f"{', '.join(names)}", ("tool_link",))
    tool = tool_pose_of(spec.tool) if spec else np.eye(4)
    chain, joints = compile_chain(robot, base, tool_link, dict(spec.locked_joints) if spec else {}, tool, where)
    n = chain.n
    lim = _urdf_limits(joints, where)
    given = spec.limits if spec else None
    out = {}
    for field in ("position_lower", "position_upper", "velocity", "acceleration", "jerk", "torque"):
        override = _per_joint(getattr(given, field), n, field, where) if given else None
        out[field] = override if override is not None else lim.get(field)
    if out["velocity"] is None:
        missing = [j.name for j in joints if j.limit is None or not j.limit.velocity]
        raise where.fail("limits.velocity", f"the URDF gives no <limit velocity> for {', '.join(missing)}: "
                         "set limits.velocity", ("limits", "velocity"), ("limits",))
    q_min, q_max = np.asarray(out["position_lower"], float), np.asarray(out["position_upper"], float)
    if np.any(q_min >= q_max):
        raise where.fail("limits", "position_lower must be below position_upper on every joint", ("limits",))
    home = 0.5 * (q_min + q_max) if spec is None or spec.home is None else np.array(spec.home, float)
    if len(home) != n:
        raise where.fail("home", f"expected {n} entries (one per chain joint: {', '.join(j.name for j in joints)}), "
                         f"got {len(home)}", ("home",))
    if np.any(home < q_min) or np.any(home > q_max):
        raise where.fail("home", "must lie within the joint limits", ("home",))
    radius = spec.radius if spec else 0.05
    if isinstance(radius, list) and len(radius) != n:
        raise where.fail("radius", f"expected {n} entries (one per link), got {len(radius)}", ("radius",))
    return ArmData(
        name=spec.name if spec else robot.name, chain=chain, q_min=q_min, q_max=q_max, v_max=out["velocity"],
        a_max=out["acceleration"], j_max=out["jerk"], tau_max=out["torque"], home=home,
        payload=payload_of(spec.payload) if spec else 0.0,
        gravity=np.array(spec.gravity if spec else [0.0, 0.0, -9.81], float),
        radii=np.broadcast_to(np.asarray(radius, float), (n,)).copy(), tool_pose=tool,
        seed_ranges=spec.seed_ranges if spec else None, urdf=str(urdf_path), base_link=base, tool_link=tool_link)


def _is_below(robot, link: str, base: str) -> bool:
    by_child = {j.child: j.parent for j in robot.joints}
    while link != base:
        if link not in by_child:
            return False
        link = by_child[link]
    return True
