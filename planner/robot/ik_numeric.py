"""Numeric inverse kinematics of any serial model: tool position (3-D), tool axis (5-D) or full pose (6-D).

Damped least squares (Levenberg-Marquardt; Wampler, IEEE SMC 1986; Buss, "Introduction to inverse
kinematics with Jacobian transpose, pseudoinverse and damped least squares methods", 2004, §5)
on a task error e(q), with the error-dependent damping lambda^2 = lambda_0^2 + |e|^2 of Yamashita
and Fukushima (2001), which converges quadratically near a solution. The task errors
(:class:`TaskSpace`) and their exact Jacobians are CasADi expressions:

- ``position``: p(q) - p*, in the plane of a planar model (the rows its tool can move along);
- ``axis``: p(q) - p* and (b1 . z(q), b2 . z(q)), b1, b2 orthonormal to the target axis a, so that
  only the tool z-axis is held and the rotation about it stays free; z . a > 0 is checked;
- ``pose``: p(q) - p* and (1/2) sum_i r*_i x r_i over the columns of R* and R(q) (Luh, Walker and
  Paul, IEEE T-AC 1980), the rotation vector of R R*^T to first order; the geodesic angle is
  checked after convergence.

One step function per task is built per robot and mapped over a batch of starts: ``seed`` first
(the solution reached from it is the one returned when it converges), else a seeded set of
configurations within the joint limits and their mid-point. Along paths, :mod:`planner.robot.ik_path`
continues sample by sample instead. Planar models (``planar3r``, whose tool moves in z = 0) are
detected from their Jacobians; position targets off that plane raise.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from planner.errors import UnreachableError
from planner.robot.so3 import rotation_angle

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot

TWO_PI = 2.0 * np.pi
MODES = ("position", "axis", "pose")
CONVERGED = 1e-10  # [m, rad] task error below which a solution counts


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(v) + 0.0:.4g}" for v in p) + ")"


def _wrap(a):
    return (np.asarray(a) + np.pi) % TWO_PI - np.pi


def axis_basis(axis: ArrayLike) -> np.ndarray:
    """Unit ``axis`` a and two unit vectors b1, b2 completing it to an orthonormal frame. (3,) -> (3, 3)
    with columns (b1, b2, a)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    helper = np.eye(3)[int(np.argmin(np.abs(a)))]
    b1 = np.cross(a, helper)
    b1 /= np.linalg.norm(b1)
    return np.column_stack([b1, np.cross(a, b1), a])


class TaskSpace:
    """A task error e(q, target) and its Jacobian, as CasADi Functions, for one robot and one mode.

    Targets are flat vectors: ``position`` p (3); ``axis`` p, b1, b2, a (12); ``pose`` p, R column by
    column (12). :meth:`target` builds them.

    Attributes:
        mode: ``position``, ``axis`` or ``pose``.
        dim: Number of task rows m (2 or 3 for position, 5 for axis, 6 for pose).
        error: CasADi Function (q, target) -> e, shape (m,).
        jacobian: CasADi Function (q, target) -> de/dq, shape (m, n), exact, from the geometric Jacobian.
    """

    def __init__(self, robot: SerialRobot, mode: str, plane_basis: np.ndarray):
        if mode not in MODES:
            raise ValueError(f"unknown IK mode {mode!r}; expected one of {', '.join(MODES)}")
        self.mode = mode
        n = robot.n_joints
        q = ca.SX.sym("q", n)
        tgt = ca.SX.sym("target", 3 if mode == "position" else 12)
        T = robot.fk_fun(q)
        p, R = T[:3, 3], T[:3, :3]
        Jg = robot.jacobian_fun(q)  # geometric: linear rows, then angular
        Jv, Jw = Jg[:3, :], Jg[3:, :]
        dp = p - tgt[:3]
        if mode == "position":
            B = ca.DM(plane_basis)
            e, J = B.T @ dp, B.T @ Jv
        elif mode == "axis":
            z, b1, b2 = R[:, 2], tgt[3:6], tgt[6:9]
            # d(b . z) = b . (w x z) = (z x b) . w
            e = ca.vertcat(dp, ca.dot(b1, z), ca.dot(b2, z))
            J = ca.vertcat(Jv, ca.cross(z, b1).T @ Jw, ca.cross(z, b2).T @ Jw)
        else:
            Rt = ca.reshape(tgt[3:12], 3, 3)
            w = sum(ca.cross(Rt[:, i], R[:, i]) for i in range(3)) / 2
            e = ca.vertcat(dp, w)
            # d w = (1/2) sum_i r*_i x (omega x r_i) = (1/2) (tr(R*^T R) I - R R*^T) omega
            L = (ca.trace(Rt.T @ R) * ca.SX.eye(3) - R @ Rt.T) / 2
            J = ca.vertcat(Jv, L @ Jw)
        self.dim = int(e.shape[0])
        self.q_sym, self.target_sym, self.e_sym = q, tgt, e
        self.J_sym = J
        self.error = ca.Function(f"task_error_{mode}", [q, tgt], [e], ["q", "target"], ["e"])
        self.jacobian = ca.Function(f"task_jacobian_{mode}", [q, tgt], [self.J_sym], ["q", "target"], ["J"])

    @staticmethod
    def target(mode: str, position: ArrayLike, rotation: ArrayLike | None = None,
               axis: ArrayLike | None = None) -> np.ndarray:
        """The flat target vector of a task: shape (3,) or (12,)."""
        p = np.asarray(position, float).reshape(3)
        if mode == "position":
            return p
        if mode == "axis":
            if axis is None:
                raise ValueError("an axis task needs its axis")
            B = axis_basis(axis)
            return np.concatenate([p, B[:, 0], B[:, 1], B[:, 2]])
        return np.concatenate([p, np.asarray(rotation, float).reshape(3, 3).T.ravel()])


class NumericIK:
    """Numeric IK for a :class:`~planner.robot.serial.SerialRobot`, in any of the three task modes.

    Args:
        robot: The serial robot (its ``fk_fun``, ``jacobian_fun``, ``base_point`` and ``reach`` are used).
        n_starts: Number of seeded random starts within the joint limits.
        seed: Seed of the starts, so that results are reproducible.
        max_iter: Iterations of damped least squares per solve.
        tol: Task error below which a start has converged.
        damping: Base damping lambda_0.
        max_step: Largest joint step per iteration in [rad].

    Attributes:
        base: The robot's ``base_point`` (origin of joint 1's frame) in [m]. Shape (3,).
        reach: The robot's ``reach``: upper bound on the tool's distance from ``base`` in [m].
        plane_normal: Unit normal of the plane the tool moves in, shape (3,), or None.
    """

    def __init__(self, robot: SerialRobot, n_starts: int = 16, seed: int = 0, max_iter: int = 200, tol: float = 1e-12,
                 damping: float = 1e-4, max_step: float = 0.5):
        self.robot = robot
        self.n = robot.n_joints
        self.q_min = np.asarray(robot.q_min, float)
        self.q_max = np.asarray(robot.q_max, float)
        # prismatic joints are lengths: clamped into their range, never shifted by whole turns
        self.prismatic = np.array([t == "prismatic" for t in getattr(robot, "joint_types", ())] or [False] * self.n)
        self.max_iter = max_iter
        self.tol = tol
        self._damping, self._max_step = damping, max_step
        rng = np.random.default_rng(seed)
        self.mid = 0.5 * (self.q_min + self.q_max)
        self._starts = np.vstack([self.mid, rng.uniform(self.q_min, self.q_max, size=(n_starts, self.n))])
        self._more_starts = rng.uniform(self.q_min, self.q_max, size=(8 * n_starts, self.n))  # when those fail
        self._block = 10
        self._steps: dict[str, ca.Function] = {}
        self._step_maps: dict[tuple[str, int], ca.Function] = {}
        self._tasks: dict[str, TaskSpace] = {}

        self.base = np.asarray(robot.base_point, float)
        self.reach = float(robot.reach)

        J = np.hstack([robot.jacobian(q)[:3] for q in self._starts])
        u, s, _ = np.linalg.svd(J)
        rank = int(np.sum(s > 1e-9 * max(s[0], 1.0)))
        self.plane_basis = u[:, :rank]
        self.plane_normal: np.ndarray | None = None
        if rank < 3:
            self.plane_normal = u[:, -1]
            self._plane_offset = float(self.plane_normal @ robot.fk(self.mid)[:3, 3])
        else:
            self._plane_offset = 0.0

    # ------------------------------------------------------------------ tasks and steps
    def task(self, mode: str) -> TaskSpace:
        """The task error and Jacobian of ``mode`` (built once)."""
        if mode not in self._tasks:
            self._tasks[mode] = TaskSpace(self.robot, mode, self.plane_basis)
        return self._tasks[mode]

    @staticmethod
    def mode_of(rotation: ArrayLike | None = None, axis: ArrayLike | None = None) -> str:
        """``pose`` with a rotation, ``axis`` with an axis, else ``position``."""
        if rotation is not None and axis is not None:
            raise ValueError("give a tool orientation or a tool axis, not both")
        return "pose" if rotation is not None else "axis" if axis is not None else "position"

    def _step(self, mode: str) -> ca.Function:
        """``block`` damped least-squares steps, each projected onto the joint limits (as angles).

        One step is an SX Function, called ``block`` times by an MX one: the same operations as one
        unrolled SX graph of the block (the same values), built ten times faster (0.03 s against 0.4 s
        for the Panda's pose), at about a tenth more per evaluation.
        """
        if mode in self._steps:
            return self._steps[mode]
        task = self.task(mode)
        q = ca.SX.sym("q", self.n)
        target = ca.SX.sym("target", task.target_sym.shape[0])
        m = task.dim
        e = -task.error(q, target)
        J = task.jacobian(q, target)
        lam2 = self._damping**2 + ca.sumsqr(e)
        dq = J.T @ ca.solve(J @ J.T + lam2 * ca.SX.eye(m), e)
        # Active set: a joint resting on a limit and pushed outwards drops out of the step.
        Jf = ca.horzcat(*[J[:, j] * self._free(q[j], dq[j], j) for j in range(self.n)])
        dq = Jf.T @ ca.solve(Jf @ Jf.T + lam2 * ca.SX.eye(m), e)
        dq = dq * ca.fmin(1.0, self._max_step / (ca.mmax(ca.fabs(dq)) + 1e-300))
        one = ca.Function(f"dls_step_{mode}", [q, target], [self._project(q + dq)])
        error = ca.Function(f"dls_error_{mode}", [q, target], [ca.norm_2(task.error(q, target))])
        q0, goal = ca.MX.sym("q", self.n), ca.MX.sym("target", task.target_sym.shape[0])
        qk = q0
        for _ in range(self._block):
            qk = one(qk, goal)
        self._steps[mode] = ca.Function(f"dls_steps_{mode}", [q0, goal], [qk, error(qk, goal)], ["q", "target"],
                                        ["q_next", "error"])
        return self._steps[mode]

    def _free(self, qj, dqj, j: int):
        """1 unless joint j sits on a limit (range below a turn) and dqj points out of the range."""
        lo, hi = float(self.q_min[j]), float(self.q_max[j])
        if hi - lo >= TWO_PI and not self.prismatic[j]:
            return 1
        eps = 1e-12
        return 1 - ca.logic_or(ca.logic_and(qj >= hi - eps, dqj > 0), ca.logic_and(qj <= lo + eps, dqj < 0))

    def _project(self, q):
        """Nearest angle within [q_min, q_max] on the circle: whole turns first, then the nearer limit."""
        out = []
        for j in range(self.n):
            lo, hi = float(self.q_min[j]), float(self.q_max[j])
            if self.prismatic[j]:
                out.append(ca.fmin(ca.fmax(q[j], lo), hi))
                continue
            w = lo + ca.fmod(ca.fmod(q[j] - lo, TWO_PI) + TWO_PI, TWO_PI)  # in [lo, lo + 2 pi)
            if hi - lo >= TWO_PI:
                out.append(w)
            else:
                out.append(ca.if_else(w <= hi, w, ca.if_else(w - hi < lo + TWO_PI - w, hi, lo)))
        return ca.vertcat(*out)

    def _step_map(self, mode: str, k: int) -> ca.Function:
        if (mode, k) not in self._step_maps:
            self._step_maps[(mode, k)] = self._step(mode).map(k)
        return self._step_maps[(mode, k)]

    def _into_limits(self, Q: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """Shift each joint by whole turns to the representative within its limits nearest ``ref``."""
        shifts = np.where(self.prismatic[:, None], 0.0, np.arange(-2, 3) * TWO_PI)  # (n, 5)
        cand = Q[..., None] + shifts  # (K, n, 5)
        inside = (cand >= self.q_min[:, None] - 1e-12) & (cand <= self.q_max[:, None] + 1e-12)
        cost = np.where(inside, np.abs(cand - ref[..., None]), np.inf)
        best = np.take_along_axis(cand, np.argmin(cost, axis=-1)[..., None], axis=-1)[..., 0]
        return np.where(np.isfinite(cost.min(axis=-1)), best, Q)

    # ------------------------------------------------------------------ checks
    def out_of_reach(self, position: ArrayLike) -> str | None:
        """Why ``position`` (3,) in [m] cannot be reached whatever the orientation, or None."""
        position = np.asarray(position, float).reshape(3)
        dist = float(np.linalg.norm(position - self.base))
        if dist > self.reach + 1e-12:
            return (f"{_fmt(position)} is {dist:.4f} m from the first joint at {_fmt(self.base)}; the arm reaches "
                    f"at most {self.reach:.4f} m")
        if self.plane_normal is not None:
            off = float(self.plane_normal @ position) - self._plane_offset
            if abs(off) > 1e-9:
                return (f"{_fmt(position)} is {abs(off):.4g} m off the plane the tool moves in (normal "
                        f"{_fmt(self.plane_normal)}); planar targets need the out-of-plane coordinate "
                        f"{self._plane_offset:.4g}")
        return None

    def pose_errors(self, Q: np.ndarray, mode: str, target: np.ndarray) -> np.ndarray:
        """Largest of the position error [m] and the orientation error [rad] of each row of Q (K, n)."""
        T = np.array([self.robot.fk(q) for q in Q])
        out = np.linalg.norm(T[:, :3, 3] - target[:3], axis=1)
        if mode == "position" and self.plane_normal is not None:
            out = np.linalg.norm((T[:, :3, 3] - target[:3]) @ self.plane_basis, axis=1)
        if mode == "axis":
            z, a = T[:, :3, 2], target[9:12]
            out = np.maximum(out, np.arctan2(np.linalg.norm(np.cross(z, a), axis=1), z @ a))
        elif mode == "pose":
            out = np.maximum(out, rotation_angle(T[:, :3, :3], target[3:12].reshape(3, 3).T))
        return out

    # ------------------------------------------------------------------ solve
    def solve(self, position: ArrayLike, rotation: ArrayLike | None = None, axis: ArrayLike | None = None,
              seed: ArrayLike | None = None) -> list[np.ndarray]:
        """Joint configurations within the limits that reach the target.

        Args:
            position: Tool point in the base frame in [m]. Shape (3,). Planar models need the point
                in their plane (z = 0 for ``planar3r``).
            rotation: Tool orientation in the base frame, shape (3, 3), for the full pose; or None.
            axis: Base-frame direction the tool z-axis must point along, shape (3,); or None.
            seed: Configuration in [rad], shape (n,), the start of the solve; default the middle of
                the joint ranges.

        Returns:
            The solution reached from ``seed`` when it converges (one configuration); otherwise the
            distinct solutions from the seeded starts (17, then 128 more if none converges), sorted by
            distance to ``seed``. Each (n,) in [rad].

        Raises:
            UnreachableError: beyond the reach bound, off the plane of a planar model, or no start
                converged to a configuration within the joint limits.
        """
        position = np.asarray(position, float).reshape(3)
        dist = float(np.linalg.norm(position - self.base))
        why = self.out_of_reach(position)
        name = self.robot.name
        if why is not None:
            raise UnreachableError(f"{name}: point {why}", point=position, distance=dist, reach=self.reach)
        mode = self.mode_of(rotation, axis)
        target = TaskSpace.target(mode, position, rotation, axis)
        ref = self.mid if seed is None else np.asarray(seed, float).reshape(self.n)
        sols = self._run(mode, target, ref[None, :], ref)
        if sols:
            return sols[:1]
        sols = self._run(mode, target, self._starts, ref) or self._run(mode, target, self._more_starts, ref)
        if not sols:
            what = {"position": "point", "axis": "point and tool axis", "pose": "pose"}[mode]
            raise UnreachableError(
                f"{name}: no IK solution for {what} {_fmt(position)} within the joint limits from "
                f"{1 + len(self._starts) + len(self._more_starts)} starts", point=position, distance=dist,
                reach=self.reach)
        return sols

    def _run(self, mode: str, target: np.ndarray, Q: np.ndarray, ref: np.ndarray) -> list[np.ndarray]:
        """Damped least squares from every row of Q; the converged, distinct ones sorted by distance to ref."""
        Q = Q.copy()
        k = len(Q)
        step = self._step_map(mode, k)
        targets = np.repeat(target[:, None], k, axis=1)
        err = np.full(k, np.inf)
        active = np.ones(k, bool)
        for _ in range(0, self.max_iter, self._block):
            Qn, e = step(Q.T, targets)
            e = np.nan_to_num(np.asarray(e).ravel(), nan=np.inf)
            Q = np.where(active[:, None], np.asarray(Qn).T, Q)
            e = np.where(active, e, err)
            # Converged starts stop; so do those that gained less than 10 % over a whole block.
            active &= (e >= self.tol) & (e < 0.9 * err)
            err = e
            if not active.any():
                break
        Q = self._into_limits(Q, ref)
        ok = np.all((Q >= self.q_min - 1e-12) & (Q <= self.q_max + 1e-12), axis=1) & (err < 1e-6)
        if not ok.any():
            return []
        ok[ok] = self.pose_errors(Q[ok], mode, target) < CONVERGED
        order = np.argsort(np.linalg.norm(Q - ref, axis=1), kind="stable")
        if k == 1:
            order = np.array([0])
        out: list[np.ndarray] = []
        for q in Q[order][ok[order]]:
            if all(np.max(np.abs(np.where(self.prismatic, q - s, _wrap(q - s)))) > 1e-6 for s in out):
                out.append(q.copy())
        return out

    def choose_pitch(self, position: ArrayLike) -> float:
        """Numeric IK has no pitch to choose: returns nan."""
        return float("nan")


__all__ = ["NumericIK", "TaskSpace", "axis_basis", "MODES"]
