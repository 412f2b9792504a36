"""Serial arms: CasADi forward kinematics, Jacobian and Newton-Euler dynamics from a model file.

Kinematics follow the proximal (modified) Denavit-Hartenberg convention of Craig,
*Introduction to Robotics*, 4th ed., §3.4 (eq. 3.6); inverse dynamics is the recursive
Newton-Euler algorithm of the same book, §6.5 (eq. 6.45-6.53), with gravity entered as a base
acceleration and the payload as a point mass at the tool point. Every ``casadi.Function`` is
built once per robot; ``*_map`` members evaluate whole grids (columns are samples).
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from planner.robot.spec import SerialSpec

BUCKET = 64   # mapped calls take a multiple of this many samples (the rest padded)
CHUNK = 1024  # samples per mapped call beyond which long inputs are split


def _inertia_matrix(inertia) -> np.ndarray:
    if isinstance(inertia, (int, float)):
        return float(inertia) * np.eye(3)
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _dh_transform(alpha, a, d, theta):
    """Craig eq. 3.6: RotX(alpha) TransX(a) RotZ(theta) TransZ(d), symbolic in theta."""
    ct, st = ca.cos(theta), ca.sin(theta)
    ca_, sa = np.cos(alpha), np.sin(alpha)
    if abs(ca_) < 1e-15:
        ca_ = 0.0
    if abs(sa) < 1e-15:
        sa = 0.0
    R = ca.vertcat(
        ca.horzcat(ct, -st, 0),
        ca.horzcat(st * ca_, ct * ca_, -sa),
        ca.horzcat(st * sa, ct * sa, ca_),
    )
    p = ca.vertcat(a, -sa * d, ca_ * d)
    return R, p


class SerialRobot:
    """A serial arm with revolute joints, modelled symbolically in CasADi.

    Attributes:
        name: Model name.
        spec: The validated model file.
        n_joints: Number of joints n.
        q_min, q_max: Joint position limits in [rad]. Shape (n,).
        v_max, a_max: Velocity and acceleration limits in [rad/s], [rad/s^2]. Shape (n,).
        j_max: Jerk limit in [rad/s^3], shape (n,), or None.
        tau_max: Torque limit in [N m], shape (n,), or None.
        payload: Default payload in [kg] at the tool point.
    """

    kind = "serial"

    def __init__(self, spec: SerialSpec, source: str = ""):
        self.spec = spec
        self.name = spec.name
        self.source = source
        n = len(spec.dh)
        self.n_joints = n
        lim = spec.limits
        self.q_min = np.array(lim.position_lower, float)
        self.q_max = np.array(lim.position_upper, float)
        self.v_max = np.broadcast_to(np.asarray(lim.velocity, float), (n,)).copy()
        self.a_max = np.broadcast_to(np.asarray(lim.acceleration, float), (n,)).copy()
        self.j_max = None if lim.jerk is None else np.broadcast_to(np.asarray(lim.jerk, float), (n,)).copy()
        self.tau_max = None if lim.torque is None else np.broadcast_to(np.asarray(lim.torque, float), (n,)).copy()
        self.payload = float(spec.payload)
        self.gravity = np.array(spec.gravity, float)
        self.tool = np.array(spec.tool, float)
        self.radii = np.array([link.radius for link in spec.links], float)
        self._build()

    def __repr__(self) -> str:
        return f"SerialRobot({self.name!r}, n_joints={self.n_joints})"

    # ------------------------------------------------------------------ symbolic model
    def _build(self) -> None:
        n = self.n_joints
        q = ca.SX.sym("q", n)
        qd = ca.SX.sym("qd", n)
        qdd = ca.SX.sym("qdd", n)
        m_pl = ca.SX.sym("payload")
        rows = [list(r) + [0.0] * (4 - len(r)) for r in self.spec.dh]
        local = [_dh_transform(al, a, d, q[i] + off) for i, (al, a, d, off) in enumerate(rows)]

        # Poses of every frame in the base frame.
        R0, p0 = ca.SX.eye(3), ca.SX.zeros(3)
        Rs, ps = [], []
        for R, p in local:
            p0 = p0 + R0 @ p
            R0 = R0 @ R
            Rs.append(R0)
            ps.append(p0)
        tool = ps[-1] + Rs[-1] @ self.tool
        T = ca.vertcat(ca.horzcat(Rs[-1], tool), ca.DM([[0, 0, 0, 1]]))
        self.fk_fun = ca.Function("fk", [q], [T], ["q"], ["T"])
        self.tool_fun = ca.Function("tool_position", [q], [tool], ["q"], ["p"])
        # Chain points: base origin, every frame origin, the tool point (for capsules).
        points = ca.horzcat(ca.SX.zeros(3), *ps, tool)
        self.points_fun = ca.Function("chain_points", [q], [ca.vec(points)], ["q"], ["points"])

        # Geometric Jacobian of the tool point: linear rows from z_i x (p_tool - p_i), angular z_i.
        Jv = ca.horzcat(*[ca.cross(Rs[i][:, 2], tool - ps[i]) for i in range(n)])
        Jw = ca.horzcat(*[Rs[i][:, 2] for i in range(n)])
        self.jacobian_fun = ca.Function("jacobian", [q], [ca.vertcat(Jv, Jw)], ["q"], ["J"])

        tau = self._rnea(local, q, qd, qdd, m_pl, ca.DM(self.gravity))
        self.id_fun = ca.Function("inverse_dynamics", [q, qd, qdd, m_pl], [tau], ["q", "qd", "qdd", "payload"], ["tau"])
        zeros = ca.DM.zeros(n)
        g = self._rnea(local, q, zeros, zeros, m_pl, ca.DM(self.gravity))
        self.gravity_fun = ca.Function("gravity_torque", [q, m_pl], [g], ["q", "payload"], ["g"])
        M = ca.horzcat(*[self._rnea(local, q, zeros, ca.DM(np.eye(n)[:, i]), m_pl, ca.DM.zeros(3)) for i in range(n)])
        self.mass_fun = ca.Function("mass_matrix", [q, m_pl], [M], ["q", "payload"], ["M"])
        # Along a path q(s): tau = a s_ddot + b s_dot^2 + c with a = M q', b = M q'' + C(q, q') q', c = g,
        # in one Function so that the three recursions share the frame poses.
        dq, ddq = ca.SX.sym("dq", n), ca.SX.sym("ddq", n)
        no_g = ca.DM.zeros(3)
        abc = ca.vertcat(self._rnea(local, q, zeros, dq, m_pl, no_g), self._rnea(local, q, dq, ddq, m_pl, no_g), g)
        self.path_torque_fun = ca.Function("path_torque_coefficients", [q, dq, ddq, m_pl], [abc],
                                           ["q", "dq", "ddq", "payload"], ["abc"])

    def _rnea(self, local, q, qd, qdd, m_pl, gravity):
        """Craig §6.5: outward velocities and accelerations, inward forces; tau_i = n_i . z_i."""
        n = self.n_joints
        z = ca.DM([0, 0, 1])
        w = ca.SX.zeros(3)
        dw = ca.SX.zeros(3)
        dv = -gravity  # a fictitious upward base acceleration stands in for gravity
        F, N, dvs, ws, dws = [], [], [], [], []
        for i in range(n):
            R, p = local[i]
            Rt = R.T
            dv = Rt @ (ca.cross(dw, p) + ca.cross(w, ca.cross(w, p)) + dv)
            dw = Rt @ dw + ca.cross(Rt @ w, qd[i] * z) + qdd[i] * z
            w = Rt @ w + qd[i] * z
            link = self.spec.links[i]
            c = ca.DM(link.com)
            Ic = ca.DM(_inertia_matrix(link.inertia))
            dvc = ca.cross(dw, c) + ca.cross(w, ca.cross(w, c)) + dv
            F.append(link.mass * dvc)
            N.append(Ic @ dw + ca.cross(w, Ic @ w))
            dvs.append(dv)
            ws.append(w)
            dws.append(dw)
        # Payload: a point mass at the tool point, rigidly attached to the last link.
        pt = ca.DM(self.tool)
        a_pl = ca.cross(dws[-1], pt) + ca.cross(ws[-1], ca.cross(ws[-1], pt)) + dvs[-1]
        f_pl = m_pl * a_pl
        f = f_pl
        nn = ca.cross(pt, f_pl)
        tau = []
        for i in reversed(range(n)):
            c = ca.DM(self.spec.links[i].com)
            if i + 1 < n:
                R, p = local[i + 1]
                f_child = R @ f
                n_child = R @ nn + ca.cross(p, f_child)
            else:
                f_child, n_child = f, nn
            f = f_child + F[i]
            nn = N[i] + n_child + ca.cross(c, F[i])
            tau.append(nn[2])
        return ca.vertcat(*reversed(tau))

    # ------------------------------------------------------------------ vectorised forms
    def _mapped(self, fun: ca.Function, n: int) -> ca.Function:
        cache = self.__dict__.setdefault("_map_cache", {})
        key = (fun.name(), n)
        if key not in cache:
            cache[key] = fun.map(n)
        return cache[key]

    def _call_mapped(self, fun: ca.Function, *columns: np.ndarray) -> np.ndarray:
        """Evaluate ``fun`` on N samples (arguments as (k, N) arrays), in mapped calls of bucketed size.

        Sizes are rounded up to a multiple of ``BUCKET``, so that a few mapped Functions (each
        ~0.6 ms to create, then cached) serve every grid instead of one new map per sample count,
        while padding costs less than one bucket; beyond ``CHUNK`` samples the calls are chunked.
        """
        N = columns[0].shape[1]
        if N > CHUNK:
            parts = [self._call_mapped(fun, *(c[:, i:i + CHUNK] for c in columns)) for i in range(0, N, CHUNK)]
            return np.concatenate(parts, axis=1)
        size = -(-N // BUCKET) * BUCKET
        f = self._mapped(fun, size)
        padded = [np.concatenate([c, np.repeat(c[:, -1:], size - N, axis=1)], axis=1) for c in columns]
        return np.asarray(f(*padded))[:, :N]

    # ------------------------------------------------------------------ numeric API
    def _joints(self, q) -> np.ndarray:
        """``q`` as floats, its last axis checked to hold one value per joint."""
        q = np.asarray(q, float)
        if q.ndim == 0 or q.shape[-1] != self.n_joints:
            raise ValueError(f"robot {self.name!r} has {self.n_joints} joints: expected shape ({self.n_joints},) or "
                             f"(N, {self.n_joints}), got {q.shape}")
        return q

    def fk(self, q) -> np.ndarray:
        """Tool frame in the base frame.

        Args:
            q: Joint positions in [rad]. Shape (n,).

        Returns:
            Homogeneous transform. Shape (4, 4).
        """
        return np.asarray(self.fk_fun(self._joints(q)))

    def tool_positions(self, Q) -> np.ndarray:
        """Tool points for many configurations. Q: shape (N, n) in [rad]; returns (N, 3) in [m]."""
        Q = np.atleast_2d(self._joints(Q))
        return self._call_mapped(self.tool_fun, Q.T).T

    def chain_points(self, Q) -> np.ndarray:
        """Base origin, frame origins and tool point. Q: (N, n); returns (N, n + 2, 3) in [m]."""
        Q = np.atleast_2d(self._joints(Q))
        out = self._call_mapped(self.points_fun, Q.T).T
        return out.reshape(len(Q), self.n_joints + 2, 3)

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian of the tool point, linear rows first. Shape (6, n)."""
        return np.asarray(self.jacobian_fun(self._joints(q)))

    def inverse_dynamics(self, q, qd, qdd, payload: float | None = None) -> np.ndarray:
        """Joint torques by recursive Newton-Euler, gravity and payload included.

        Args:
            q: Joint positions in [rad]. Shape (n,) or (N, n).
            qd: Joint velocities in [rad/s]. Same shape.
            qdd: Joint accelerations in [rad/s^2]. Same shape.
            payload: Point mass at the tool in [kg]; default the model's.

        Returns:
            Torques in [N m], shape (n,) or (N, n).
        """
        m = self.payload if payload is None else float(payload)
        q = self._joints(q)
        if q.ndim == 1:
            return np.asarray(self.id_fun(q, np.asarray(qd, float), np.asarray(qdd, float), m)).ravel()
        N = len(q)
        return self._call_mapped(self.id_fun, q.T, np.asarray(qd, float).T, np.asarray(qdd, float).T,
                                 np.full((1, N), m)).T

    def gravity_torque(self, q, payload: float | None = None) -> np.ndarray:
        """Static torques holding q against gravity in [N m]. q: (n,) or (N, n)."""
        m = self.payload if payload is None else float(payload)
        q = self._joints(q)
        if q.ndim == 1:
            return np.asarray(self.gravity_fun(q, m)).ravel()
        return self._call_mapped(self.gravity_fun, q.T, np.full((1, len(q)), m)).T

    def path_torque_coefficients(self, q, dq, ddq, payload: float | None = None):
        """a, b, c of tau = a s_ddot + b s_dot^2 + c along a path, from q(s), q'(s), q''(s).

        Args:
            q: Path positions in [rad]. Shape (N, n).
            dq: First path derivatives q'(s). Same shape.
            ddq: Second path derivatives q''(s). Same shape.
            payload: Point mass at the tool in [kg]; default the model's.

        Returns:
            (a, b, c), each shape (N, n), in [N m] per unit of s_ddot, s_dot^2 and 1.
        """
        m = self.payload if payload is None else float(payload)
        q = np.atleast_2d(self._joints(q))
        n = self.n_joints
        out = self._call_mapped(self.path_torque_fun, q.T, np.atleast_2d(np.asarray(dq, float)).T,
                                np.atleast_2d(np.asarray(ddq, float)).T, np.full((1, len(q)), m)).T
        return out[:, :n], out[:, n:2 * n], out[:, 2 * n:]

    def mass_matrix(self, q, payload: float | None = None) -> np.ndarray:
        """Joint-space inertia matrix M(q). Shape (n, n)."""
        m = self.payload if payload is None else float(payload)
        return np.asarray(self.mass_fun(self._joints(q), m))

    # ------------------------------------------------------------------ IK
    @property
    def ik_orients(self) -> bool:
        """Whether IK honours a tool pitch and roll (the analytic Lynxmotion IK); numeric IK is position-only."""
        return self.spec.ik == "lynxmotion"

    @cached_property
    def _ik(self):
        if self.ik_orients:
            from planner.robot.ik_lynxmotion import LynxmotionIK

            return LynxmotionIK(self)
        from planner.robot.ik_numeric import NumericIK

        return NumericIK(self)

    def ik(self, position, pitch: float | None = None, roll: float = 0.0, near=None) -> list[np.ndarray]:
        """Every inverse-kinematics branch within the joint limits.

        Args:
            position: Tool point in the base frame in [m]. Shape (3,).
            pitch: Tool pitch psi = q2 + q3 + q4 in [rad] (Lynxmotion); None lets IK choose it.
            roll: Tool roll q5 in [rad].
            near: Configuration in [rad], shape (n,), used where the solution is not unique
                (theta1 on the base axis) and to order numeric solutions.

        Returns:
            Joint configurations in [rad], each shape (n,), in the documented branch order.

        Raises:
            UnreachableError: the target is out of reach or blocked by a joint limit.
        """
        return self._ik.solve(np.asarray(position, float), pitch, roll, near)

    def ik_nearest(self, position, q_ref, pitch: float | None = None, roll: float = 0.0) -> np.ndarray:
        """The IK branch nearest ``q_ref`` (continuity along a path). Shapes (3,), (n,) -> (n,)."""
        sols = self.ik(position, pitch, roll, near=q_ref)
        q_ref = np.asarray(q_ref, float)
        return min(sols, key=lambda s: float(np.sum((s - q_ref) ** 2)))

    def choose_pitch(self, position) -> float:
        """Tool pitch that keeps IK farthest from joint limits and the reach boundary [rad]."""
        return self._ik.choose_pitch(np.asarray(position, float))

    def choose_common_pitch(self, points) -> tuple[float, np.ndarray] | None:
        """One tool pitch and IK branch for every point (k, 3): the pair that keeps the worst of them farthest
        from the joint limits and the reach boundary. Returns the pitch [rad] and the branch's configuration
        at the first point, or None if no pair reaches them all (or IK is position-only)."""
        if not self.ik_orients:
            return None
        return self._ik.choose_common_pitch(np.asarray(points, float))
