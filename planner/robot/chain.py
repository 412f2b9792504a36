"""The one internal form of a serial arm: every model source (DH rows, URDF) compiles to a :class:`Chain`.

Joint i moves frame i relative to frame i - 1 by ``T_i(q_i) = origin_i · motion_i(q_i)``, where
``origin_i`` is fixed and ``motion_i`` rotates about (revolute, continuous) or translates along
(prismatic) the unit ``axis_i`` given in the frame after ``origin_i``. Body i is everything rigidly
carried by joint i, merged (mass, centre of mass, inertia about it by the parallel-axis theorem;
Featherstone, *Rigid Body Dynamics Algorithms*, 2008, §2.13) and expressed in frame i. The tool
frame is ``tool`` in frame n.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.robot.interface import JointType

if TYPE_CHECKING:
    from planner.robot.spec import PayloadSpec


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), as URDF's ``rpy`` (fixed axes x, y, z). Shape (3, 3)."""
    roll, pitch, yaw = (float(v) for v in rpy)
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def transform(R: np.ndarray | None = None, p: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
    """Homogeneous transform from a rotation (3, 3) and a translation (3,) in [m]. Shape (4, 4)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def xyz_rpy(xyz: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    """URDF's ``<origin xyz rpy>`` as a transform. Shape (4, 4)."""
    return transform(rpy_matrix(rpy), xyz)


def inertia_matrix(inertia: float | Sequence[float]) -> np.ndarray:
    """A file's inertia: a scalar I (isotropic, diag(I, I, I)) or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] in [kg m^2]."""
    if isinstance(inertia, (int, float)):
        return float(inertia) * np.eye(3)
    ixx, iyy, izz, ixy, ixz, iyz = (float(v) for v in inertia)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclass(frozen=True)
class Body:
    """A rigid body's inertial parameters in some frame.

    Attributes:
        mass: Mass in [kg].
        com: Centre of mass in [m]. Shape (3,).
        inertia: Inertia about the centre of mass in [kg m^2], axes of the frame. Shape (3, 3).
    """

    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def moved(self, T: np.ndarray) -> Body:
        """The same body expressed in the frame in which ``T`` (4, 4) gives this body's frame."""
        R = T[:3, :3]
        return Body(self.mass, T[:3, :3] @ self.com + T[:3, 3], R @ self.inertia @ R.T)

    def __add__(self, other: Body) -> Body:
        """Two bodies in the same frame merged into one (parallel-axis theorem)."""
        m = self.mass + other.mass
        if m <= 0.0:
            return Body(0.0, np.zeros(3), self.inertia + other.inertia)
        c = (self.mass * self.com + other.mass * other.com) / m
        out = self.inertia + other.inertia
        for b in (self, other):
            d = b.com - c
            out = out + b.mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
        return Body(m, c, out)


@dataclass(frozen=True)
class Payload:
    """A payload rigidly held by the tool.

    Attributes:
        mass: Mass in [kg].
        com: Centre of mass in the tool frame in [m]. Shape (3,).
        inertia: Inertia about the centre of mass, tool-frame axes, in [kg m^2]. Shape (3, 3).
    """

    mass: float
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    @classmethod
    def of(cls, value: float | Payload | PayloadSpec | Mapping[str, Any]) -> Payload:
        """A Payload from a mass in [kg] (a point mass at the tool point), a Payload, or a file's mapping."""
        if isinstance(value, Payload):
            return value
        if isinstance(value, (int, float)):
            return cls(float(value))
        get = value.get if isinstance(value, dict) else lambda k, d=None: getattr(value, k, d)
        return cls(float(get("mass", 0.0)), np.asarray(get("com", [0.0, 0.0, 0.0]), float),
                   inertia_matrix(get("inertia", 0.0)))

    def vector(self) -> np.ndarray:
        """[m, cx, cy, cz, Ixx, Iyy, Izz, Ixy, Ixz, Iyz]: the 10 numbers the CasADi Functions take."""
        I = self.inertia
        return np.r_[self.mass, self.com, I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]

    def to_dict(self) -> dict:
        """The payload as a file would give it (inertia as six numbers)."""
        v = self.vector()
        return {"mass": float(v[0]), "com": [float(x) for x in v[1:4]], "inertia": [float(x) for x in v[4:]]}


@dataclass(frozen=True)
class Joint:
    """One actuated joint of a chain.

    Attributes:
        name: Joint name (URDF) or "joint i" (DH).
        origin: Fixed transform from the previous joint's moving frame (or the base). Shape (4, 4).
        axis: Unit axis of motion in the frame after ``origin``. Shape (3,).
        kind: "revolute", "continuous" or "prismatic".
    """

    name: str
    origin: np.ndarray
    axis: np.ndarray
    kind: JointType = "revolute"

    @property
    def prismatic(self) -> bool:
        return self.kind == "prismatic"


@dataclass(frozen=True)
class Chain:
    """A serial chain: joints, the bodies they carry, and the tool frame.

    Attributes:
        joints: The n actuated joints, base to tool.
        bodies: Body i in frame i (after joint i's motion). Length n.
        tool: Tool frame in frame n. Shape (4, 4).
    """

    joints: tuple[Joint, ...]
    bodies: tuple[Body, ...]
    tool: np.ndarray

    @property
    def n(self) -> int:
        return len(self.joints)

    def fk_numpy(self, q: Sequence[float]) -> list[np.ndarray]:
        """Frames 1..n and the tool frame in the base frame, by a plain product (no CasADi). Each (4, 4)."""
        T, out = np.eye(4), []
        for j, qi in zip(self.joints, q):
            motion = transform(p=j.axis * qi) if j.prismatic else transform(_axis_angle(j.axis, qi))
            T = T @ j.origin @ motion
            out.append(T)
        return [*out, T @ self.tool]

    def reach(self, q_min: np.ndarray, q_max: np.ndarray) -> float:
        """Upper bound on the tool's distance from joint 1's origin in [m]."""
        r = sum(float(np.linalg.norm(j.origin[:3, 3])) for j in self.joints[1:])
        r += float(np.linalg.norm(self.tool[:3, 3]))
        return r + sum(max(abs(lo), abs(hi)) for j, lo, hi in zip(self.joints, q_min, q_max) if j.prismatic)


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation about a unit axis. Shape (3, 3)."""
    k = np.asarray(axis, float)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _clean(T: np.ndarray) -> np.ndarray:
    """Round entries within 1e-15 of 0 or +-1 (cos(pi/2) = 6e-17) so that CasADi drops exact zeros."""
    T = T.copy()
    for v in (0.0, 1.0, -1.0):
        T[np.abs(T - v) < 1e-15] = v
    return T


def chain_from_dh(rows: Sequence[Sequence[float]], links: Sequence, tool: np.ndarray,
                  convention: str = "modified", joint_types: Sequence[str] | None = None) -> Chain:
    """Compile DH rows to a chain.

    Args:
        rows: Modified (Craig, *Introduction to Robotics*, §3.4, eq. 3.6) rows
            [alpha_{i-1}, a_{i-1}, d_i, theta_offset_i], frame i = RotX(alpha) TransX(a) RotZ(theta) TransZ(d);
            or standard rows [d_i, theta_offset_i, a_i, alpha_i], frame i = RotZ(theta) TransZ(d) TransX(a) RotX(alpha)
            (Spong, Hutchinson, Vidyasagar, *Robot Modeling and Control*, §3.2). Lengths in [m], angles in [rad].
        links: Per link ``mass``, ``com`` and ``inertia`` in link i's frame of the convention.
        tool: Tool frame in frame n of the convention. Shape (4, 4).
        convention: "modified" or "standard".
        joint_types: "revolute" (q adds to theta) or "prismatic" (q adds to d) per row; default all revolute.

    Returns:
        The chain, joint axes along z.
    """
    n = len(rows)
    kinds = list(joint_types) if joint_types is not None else ["revolute"] * n
    z = np.array([0.0, 0.0, 1.0])
    bodies = [Body(float(link.mass), np.asarray(link.com, float), inertia_matrix(link.inertia)) for link in links]
    joints: list[Joint] = []
    if convention == "modified":
        for i, row in enumerate(rows):
            alpha, a, d, off = (list(row) + [0.0])[:4]
            origin = transform(rot_x(alpha), [a, 0.0, 0.0]) @ transform(rot_z(off), [0.0, 0.0, d])
            joints.append(Joint(f"joint {i + 1}", _clean(origin), z, kinds[i]))  # type: ignore[arg-type]
        return Chain(tuple(joints), tuple(bodies), np.asarray(tool, float))
    # Standard: joint i moves about z_{i-1}; the fixed rest of row i, F_i = RotZ(off) TransZ(d) TransX(a) RotX(alpha),
    # leads to link frame i and becomes joint i + 1's origin (or, for the last row, part of the tool).
    fixed = [_clean(transform(rot_z(off)) @ transform(p=[0.0, 0.0, d]) @ transform(p=[a, 0.0, 0.0])
                    @ transform(rot_x(alpha))) for d, off, a, alpha in rows]
    for i in range(n):
        joints.append(Joint(f"joint {i + 1}", np.eye(4) if i == 0 else fixed[i - 1], z, kinds[i]))  # type: ignore[arg-type]
    bodies = [b.moved(F) for b, F in zip(bodies, fixed)]
    return Chain(tuple(joints), tuple(bodies), _clean(fixed[-1]) @ np.asarray(tool, float))
