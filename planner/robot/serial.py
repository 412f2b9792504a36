"""Serial arms: CasADi forward kinematics, Jacobian and Newton-Euler dynamics of a :class:`Chain`.

Every model source (DH rows of either convention, a URDF) compiles to one
:class:`~planner.robot.chain.Chain`; this module builds from it the tool frame and the geometric
Jacobian, and the dynamics through :mod:`planner.robot.newton_euler` (Craig's recursive
Newton-Euler algorithm). Every ``casadi.Function`` is built once per robot; ``*_map`` members
evaluate whole grids (columns are samples).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from planner.robot.chain import Chain, Payload, chain_from_dh, transform, xyz_rpy
from planner.robot.grid import call_dense
from planner.robot.ik_api import ArmIK
from planner.robot.newton_euler import N_PAYLOAD as N_PAYLOAD  # re-exported: its home was here
from planner.robot.newton_euler import clean_small, dynamics_functions
from planner.robot.spec import PayloadSpec, SerialSpec, ToolPose
from planner.robot.sx_numpy import GRID_MIN, GridEvaluators, column_form

if TYPE_CHECKING:
    from planner.robot.ik_lynxmotion import LynxmotionIK
    from planner.robot.ik_numeric import NumericIK

BUCKET = 64   # mapped calls take a multiple of this many samples (the rest padded)
CHUNK = 1024  # samples per mapped call beyond which long inputs are split


@dataclass(frozen=True)
class ArmData:
    """A serial arm as its source compiled it: the chain and every per-joint number (shapes (n,)).

    ``a_max`` is None only for a bare URDF, whose acceleration limits the problem must give; ``v_max``
    is never None once compiled (the type admits it for the compilers' per-joint helper).
    """

    name: str
    chain: Chain
    q_min: np.ndarray
    q_max: np.ndarray
    v_max: np.ndarray | None
    a_max: np.ndarray | None
    j_max: np.ndarray | None
    tau_max: np.ndarray | None
    home: np.ndarray
    payload: float | Payload
    gravity: np.ndarray
    radii: np.ndarray
    tool_pose: np.ndarray
    ik: str = "numeric"
    seed_ranges: object = None
    urdf: str | None = None
    base_link: str | None = None
    tool_link: str | None = None


def tool_pose_of(tool: Sequence[float] | ToolPose) -> np.ndarray:
    """A file's ``tool``: a point [x, y, z] or a pose {xyz, rpy}, as a transform. Shape (4, 4)."""
    if isinstance(tool, ToolPose):
        return xyz_rpy(tool.xyz, tool.rpy)
    return transform(p=np.asarray(tool, float))


def payload_of(value: float | PayloadSpec | Mapping[str, Any]) -> float | Payload:
    """A file's ``payload``: a mass stays a float; a mapping becomes a :class:`Payload`."""
    return float(value) if isinstance(value, (int, float)) else Payload.of(value)


def _per_joint(value, n: int) -> np.ndarray | None:
    return None if value is None else np.broadcast_to(np.asarray(value, float), (n,)).copy()


def arm_from_dh(spec: SerialSpec) -> ArmData:
    """Compile a DH model file."""
    n = len(spec.dh)
    lim = spec.limits
    tool = tool_pose_of(spec.tool)
    chain = chain_from_dh(spec.dh, spec.links, tool, spec.convention, spec.joint_types)
    q_min, q_max = np.array(lim.position_lower, float), np.array(lim.position_upper, float)
    home = 0.5 * (q_min + q_max) if spec.home is None else np.array(spec.home, float)
    return ArmData(spec.name, chain, q_min, q_max, _per_joint(lim.velocity, n), _per_joint(lim.acceleration, n),
                   _per_joint(lim.jerk, n), _per_joint(lim.torque, n), home, payload_of(spec.payload),
                   np.array(spec.gravity, float), np.array([link.radius for link in spec.links], float), tool,
                   spec.ik, spec.seed_ranges)


def _rotation(axis: np.ndarray, q):
    """Rotation by q about a unit axis (Rodrigues), symbolic; exact for the coordinate axes. Shape (3, 3)."""
    c, s = ca.cos(q), ca.sin(q)
    for k in range(3):
        if abs(abs(axis[k]) - 1.0) < 1e-15:
            sg = float(np.sign(axis[k]))
            i, j = (k + 1) % 3, (k + 2) % 3
            R = ca.SX.eye(3)
            R[i, i], R[j, j], R[j, i], R[i, j] = c, c, sg * s, -sg * s
            return R
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return ca.DM.eye(3) + s * ca.DM(K) + (1 - c) * ca.DM(K @ K)


def _columns(v: np.ndarray, N: int) -> np.ndarray:
    """``v`` (k,) repeated as N columns. Shape (k, N)."""
    return np.repeat(np.asarray(v, float)[:, None], N, axis=1)


class SerialRobot(ArmIK):
    """A serial arm modelled symbolically in CasADi from its :class:`~planner.robot.chain.Chain`.

    Satisfies :class:`~planner.robot.interface.SerialArm` (the IK through ``ik``).

    Attributes:
        name: Model name.
        spec: The validated model file (None for a bare URDF).
        source: The file the model was read from.
        chain: The compiled chain (joint origins, axes, merged bodies, tool frame).
        n_joints: Number of joints n.
        joint_types: "revolute", "continuous" or "prismatic" per joint.
        q_min, q_max: Joint position limits in [rad] (prismatic [m]). Shape (n,).
        v_max, a_max: Velocity and acceleration limits in [rad/s], [rad/s^2]. Shape (n,); a_max is
            None for a bare URDF (the problem's ``limits.acceleration`` supplies it).
        j_max: Jerk limit in [rad/s^3], shape (n,), or None.
        tau_max: Torque limit in [N m], shape (n,), or None.
        home: Rest posture and default IK seed in [rad], shape (n,); default mid-range.
        payload: Default payload: a mass in [kg] at the tool point, or a :class:`Payload`.
        gravity: Gravity in the base frame in [m/s^2]. Shape (3,).
        tool_pose: Tool frame in the last link's frame, as the file gives it. Shape (4, 4).
        tool: Its origin, the tool point, in [m]. Shape (3,).
        radii: Capsule radius of each link in [m] (clearance checks). Shape (n,).
        urdf, base_link, tool_link: The URDF file and the links the chain runs between (None for DH).
        base_point: Origin of joint 1's frame in the base frame in [m]. Shape (3,).
        reach: Upper bound on the tool's distance from ``base_point`` in [m].
    """

    kind = "serial"

    def __init__(self, spec: SerialSpec | ArmData, source: str = "", model_spec=None):
        data = arm_from_dh(spec) if isinstance(spec, SerialSpec) else spec
        self.spec = spec if isinstance(spec, SerialSpec) else model_spec
        self.name = data.name
        self.source = source
        self.chain = data.chain
        n = self.chain.n
        self.n_joints = n
        self.joint_types = tuple(j.kind for j in self.chain.joints)
        self.q_min, self.q_max = data.q_min, data.q_max
        if data.v_max is None:  # the compilers always give one (ArmData)
            raise ValueError(f"robot {data.name!r}: no velocity limits")
        self.v_max: np.ndarray = data.v_max
        self.a_max, self.j_max, self.tau_max = data.a_max, data.j_max, data.tau_max
        self.home = data.home
        self.payload = data.payload
        self.gravity = data.gravity
        self.tool_pose = data.tool_pose
        self.tool = data.tool_pose[:3, 3].copy()
        self.radii = data.radii
        self.seed_ranges = data.seed_ranges
        self.urdf, self.base_link, self.tool_link = data.urdf, data.base_link, data.tool_link
        self._ik_kind = data.ik
        self.base_point = self.chain.joints[0].origin[:3, 3].copy()
        self.reach = self.chain.reach(self.q_min, self.q_max)
        self._build()

    def _new_numeric_ik(self) -> NumericIK:
        from planner.robot.ik_numeric import NumericIK

        return NumericIK(self)

    def _new_analytic_ik(self) -> LynxmotionIK:
        from planner.robot.ik_lynxmotion import LynxmotionIK

        return LynxmotionIK(self)

    def __repr__(self) -> str:
        return f"SerialRobot({self.name!r}, n_joints={self.n_joints})"

    # ------------------------------------------------------------------ symbolic model
    def _local(self, q) -> list:
        """(R, p) of frame i in frame i - 1 for every joint, symbolic in q."""
        out = []
        for i, j in enumerate(self.chain.joints):
            Ro, po = ca.DM(j.origin[:3, :3]), ca.DM(j.origin[:3, 3])
            if j.prismatic:
                out.append((Ro, po + Ro @ ca.DM(clean_small(j.axis)) * q[i]))
            else:
                out.append((Ro @ _rotation(j.axis, q[i]), po))
        return out

    def _build(self) -> None:
        n = self.n_joints
        q = ca.SX.sym("q", n)
        local = self._local(q)

        # Poses of every frame in the base frame.
        R0, p0 = ca.SX.eye(3), ca.SX.zeros(3)
        Rs, ps = [], []
        for R, p in local:
            p0 = p0 + R0 @ p
            R0 = R0 @ R
            Rs.append(R0)
            ps.append(p0)
        Tt = self.chain.tool
        tool = ps[-1] + Rs[-1] @ ca.DM(Tt[:3, 3])
        Rt = Rs[-1] @ ca.DM(Tt[:3, :3])
        T = ca.vertcat(ca.horzcat(Rt, tool), ca.DM([[0, 0, 0, 1]]))
        self.fk_fun = ca.Function("fk", [q], [T], ["q"], ["T"])
        self.tool_fun = ca.Function("tool_position", [q], [tool], ["q"], ["p"])
        # Chain points: base origin, every joint frame's origin, the tool point (for capsules).
        points = ca.horzcat(ca.SX.zeros(3), *ps, tool)
        self.points_fun = ca.Function("chain_points", [q], [ca.vec(points)], ["q"], ["points"])

        # Geometric Jacobian of the tool frame: revolute [a x (p_tool - p_i); a], prismatic [a; 0].
        cols = []
        for i, j in enumerate(self.chain.joints):
            a = Rs[i] @ ca.DM(clean_small(j.axis))
            cols.append(ca.vertcat(a, ca.SX.zeros(3)) if j.prismatic else ca.vertcat(ca.cross(a, tool - ps[i]), a))
        self.jacobian_fun = ca.Function("jacobian", [q], [ca.horzcat(*cols)], ["q"], ["J"])

        self._q, self._local_sx = q, local
        # the symbolic Newton-Euler build is most of a robot's start-up: cached on disk per model
        from planner.robot.fcache import cache_key, cached_functions

        key = cache_key("point-payload dynamics", self.chain, np.asarray(self.gravity, float))
        for name, fun in cached_functions(key, lambda: self._dynamics(point=True)).items():
            setattr(self, name, fun)

    def _dynamics(self, point: bool) -> dict[str, ca.Function]:
        """The dynamics Functions (:func:`~planner.robot.newton_euler.dynamics_functions`)."""
        return dynamics_functions(self.chain, self._q, self._local_sx, self.gravity, point)

    @cached_property
    def _body_dynamics(self) -> dict[str, ca.Function]:
        return self._dynamics(point=False)

    def _dyn(self, key: str, payload) -> tuple[ca.Function, np.ndarray]:
        """The Function ``key`` for ``payload`` (None: the model's) and its payload argument."""
        p = Payload.of(self.payload if payload is None else payload)
        if not p.com.any() and not p.inertia.any():
            return getattr(self, key), np.array([p.mass])
        return self._body_dynamics[key], p.vector()

    # ------------------------------------------------------------------ vectorised forms
    def _mapped(self, fun: ca.Function, n: int) -> ca.Function:
        cache = self.__dict__.setdefault("_map_cache", {})
        key = (fun.name(), n)
        if key not in cache:
            cache[key] = fun.map(n)
        return cache[key]

    def call_mapped(self, fun: ca.Function, *columns: np.ndarray) -> np.ndarray:
        """Evaluate ``fun`` on N samples (arguments as (k, N) arrays), in mapped calls of bucketed size.

        Sizes are rounded up to a multiple of ``BUCKET``, so that a few mapped Functions (each
        ~0.6 ms to create, then cached) serve every grid instead of one new map per sample count,
        while padding costs less than one bucket; beyond ``CHUNK`` samples the calls are chunked.
        """
        N = columns[0].shape[1]
        if N >= GRID_MIN:  # long grids: each instruction once over all samples, by numpy
            grid = self.__dict__.setdefault("_grid_cache", GridEvaluators()).get(fun)
            if grid is not None and column_form(fun):
                return grid(*columns)[0]
        if N > CHUNK:
            parts = [self.call_mapped(fun, *(c[:, i:i + CHUNK] for c in columns)) for i in range(0, N, CHUNK)]
            return np.concatenate(parts, axis=1)
        size = -(-N // BUCKET) * BUCKET
        f = self._mapped(fun, size)
        padded = [np.concatenate([c, np.repeat(c[:, -1:], size - N, axis=1)], axis=1) for c in columns]
        return call_dense(f, padded)[:, :N]

    # ------------------------------------------------------------------ numeric API
    def _joints(self, q) -> np.ndarray:
        """``q`` as floats, its last axis checked to hold one value per joint."""
        q = np.asarray(q, float)
        if q.ndim == 0 or q.shape[-1] != self.n_joints:
            raise ValueError(f"robot {self.name!r} has {self.n_joints} joints: expected shape ({self.n_joints},) or "
                             f"(N, {self.n_joints}), got {q.shape}")
        return q

    def fk(self, q: ArrayLike) -> np.ndarray:
        """Tool frame in the base frame.

        Args:
            q: Joint positions in [rad]. Shape (n,).

        Returns:
            Homogeneous transform. Shape (4, 4).
        """
        return np.asarray(self.fk_fun(self._joints(q)))

    def tool_positions(self, Q: ArrayLike) -> np.ndarray:
        """Tool points for many configurations. Q: shape (N, n) in [rad]; returns (N, 3) in [m]."""
        Q = np.atleast_2d(self._joints(Q))
        return self.call_mapped(self.tool_fun, Q.T).T

    def chain_points(self, Q: ArrayLike) -> np.ndarray:
        """Base origin, frame origins and tool point. Q: (N, n); returns (N, n + 2, 3) in [m]."""
        Q = np.atleast_2d(self._joints(Q))
        out = self.call_mapped(self.points_fun, Q.T).T
        return out.reshape(len(Q), self.n_joints + 2, 3)

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobian of the tool point, linear rows first. Shape (6, n)."""
        return np.asarray(self.jacobian_fun(self._joints(q)))

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                         payload: float | Payload | None = None) -> np.ndarray:
        """Joint torques by recursive Newton-Euler, gravity and payload included.

        Args:
            q: Joint positions in [rad]. Shape (n,) or (N, n).
            qd: Joint velocities in [rad/s]. Same shape.
            qdd: Joint accelerations in [rad/s^2]. Same shape.
            payload: A mass in [kg] at the tool point, or a :class:`Payload`; default the model's.

        Returns:
            Torques in [N m] (prismatic joints: forces in [N]), shape (n,) or (N, n).
        """
        fun, pl = self._dyn("id_fun", payload)
        q = self._joints(q)
        if q.ndim == 1:
            return np.asarray(fun(q, np.asarray(qd, float), np.asarray(qdd, float), pl)).ravel()
        qd, qdd = np.asarray(qd, float), np.asarray(qdd, float)
        return self.call_mapped(fun, q.T, qd.T, qdd.T, _columns(pl, len(q))).T

    def gravity_torque(self, q: ArrayLike, payload: float | Payload | None = None) -> np.ndarray:
        """Static torques holding q against gravity in [N m]. q: (n,) or (N, n)."""
        fun, pl = self._dyn("gravity_fun", payload)
        q = self._joints(q)
        if q.ndim == 1:
            return np.asarray(fun(q, pl)).ravel()
        return self.call_mapped(fun, q.T, _columns(pl, len(q))).T

    def path_torque_coefficients(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike,
                                 payload: float | Payload | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """a, b, c of tau = a s_ddot + b s_dot^2 + c along a path, from q(s), q'(s), q''(s).

        Args:
            q: Path positions in [rad]. Shape (N, n).
            dq: First path derivatives q'(s). Same shape.
            ddq: Second path derivatives q''(s). Same shape.
            payload: A mass in [kg] at the tool point, or a :class:`Payload`; default the model's.

        Returns:
            (a, b, c), each shape (N, n), in [N m] per unit of s_ddot, s_dot^2 and 1.
        """
        fun, pl = self._dyn("path_torque_fun", payload)
        q = np.atleast_2d(self._joints(q))
        n = self.n_joints
        out = self.call_mapped(fun, q.T, np.atleast_2d(np.asarray(dq, float)).T,
                                np.atleast_2d(np.asarray(ddq, float)).T, _columns(pl, len(q))).T
        return out[:, :n], out[:, n:2 * n], out[:, 2 * n:]

    def mass_matrix(self, q: ArrayLike, payload: float | Payload | None = None) -> np.ndarray:
        """Joint-space inertia matrix M(q). Shape (n, n)."""
        fun, pl = self._dyn("mass_fun", payload)
        return np.asarray(fun(self._joints(q), pl))
