"""Numeric inverse kinematics of the tool position for any serial model.

Damped least squares (Levenberg-Marquardt; Wampler, IEEE SMC 1986; Buss, "Introduction to inverse
kinematics with Jacobian transpose, pseudoinverse and damped least squares methods", 2004, §5)
on the tool point only, with the error-dependent damping lambda^2 = lambda_0^2 + |e|^2 of
Yamashita and Fukushima (2001), which converges quadratically near a solution. One CasADi step
function is built per robot and mapped over a batch of starts: a seeded set of configurations
within the joint limits, their mid-point and ``near`` when given.

Only the position is solved for: ``pitch`` and ``roll`` are ignored (a redundant model returns a
few members of its self-motion family, one per distinct converged start), and
:meth:`NumericIK.choose_pitch` returns nan; a problem file that sets ``task.tool_pitch`` or
``task.tool_roll`` for such a robot is rejected when it is loaded. Planar models (for instance ``planar3r``, whose tool
moves in the plane z = 0) are detected from their Jacobians; targets off that plane raise.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from planner.errors import UnreachableError

TWO_PI = 2.0 * np.pi


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(v) + 0.0:.4g}" for v in p) + ")"


def _wrap(a):
    return (np.asarray(a) + np.pi) % TWO_PI - np.pi


class NumericIK:
    """Position-only numeric IK for a :class:`~planner.robot.serial.SerialRobot`.

    Args:
        robot: The serial robot (its ``tool_fun`` and ``jacobian_fun`` are used).
        n_starts: Number of seeded random starts within the joint limits.
        seed: Seed of the starts, so that results are reproducible.
        max_iter: Iterations of damped least squares per solve.
        tol: Position error in [m] below which a start has converged.
        damping: Base damping lambda_0 in [m].
        max_step: Largest joint step per iteration in [rad].

    Attributes:
        base: Origin of the first joint's frame in [m], fixed in the base. Shape (3,).
        reach: Upper bound on the tool's distance from ``base`` in [m] (sum of the constant
            distances between successive frame origins and the tool offset).
        plane_normal: Unit normal of the plane the tool moves in, shape (3,), or None.
    """

    def __init__(self, robot, n_starts: int = 16, seed: int = 0, max_iter: int = 200, tol: float = 1e-12,
                 damping: float = 1e-4, max_step: float = 0.5):
        self.robot = robot
        self.n = robot.n_joints
        self.q_min = np.asarray(robot.q_min, float)
        self.q_max = np.asarray(robot.q_max, float)
        self.max_iter = max_iter
        self.tol = tol
        rng = np.random.default_rng(seed)
        mid = 0.5 * (self.q_min + self.q_max)
        self._starts = np.vstack([mid, rng.uniform(self.q_min, self.q_max, size=(n_starts, self.n))])
        self._block = 10
        self._step = self._build_step(damping, max_step, self._block)
        self._step_maps: dict[int, ca.Function] = {}

        self.base = np.asarray(robot.base_point, float)
        self.reach = float(robot.reach)

        J = np.hstack([robot.jacobian(q)[:3] for q in self._starts])
        u, s, _ = np.linalg.svd(J)
        if s[-1] < 1e-9 * max(s[0], 1.0):
            self.plane_normal = u[:, -1]
            self._plane_offset = float(self.plane_normal @ robot.fk(mid)[:3, 3])
        else:
            self.plane_normal = None
            self._plane_offset = 0.0

    def _build_step(self, damping: float, max_step: float, block: int) -> ca.Function:
        """``block`` damped least-squares steps, each projected onto the joint limits (as angles)."""
        q0 = ca.SX.sym("q", self.n)
        target = ca.SX.sym("target", 3)
        q = q0
        for _ in range(block):
            e = target - self.robot.tool_fun(q)
            J = self.robot.jacobian_fun(q)[:3, :]
            lam2 = damping**2 + ca.sumsqr(e)
            dq = J.T @ ca.solve(J @ J.T + lam2 * ca.SX.eye(3), e)
            # Active set: a joint resting on a limit and pushed outwards drops out of the step.
            Jf = ca.horzcat(*[J[:, j] * self._free(q[j], dq[j], j) for j in range(self.n)])
            dq = Jf.T @ ca.solve(Jf @ Jf.T + lam2 * ca.SX.eye(3), e)
            dq = dq * ca.fmin(1.0, max_step / (ca.mmax(ca.fabs(dq)) + 1e-300))
            q = self._project(q + dq)
        err = ca.norm_2(target - self.robot.tool_fun(q))
        return ca.Function("dls_steps", [q0, target], [q, err], ["q", "target"], ["q_next", "error"])

    def _free(self, qj, dqj, j: int):
        """1 unless joint j sits on a limit (range below a turn) and dqj points out of the range."""
        lo, hi = float(self.q_min[j]), float(self.q_max[j])
        if hi - lo >= TWO_PI:
            return 1
        eps = 1e-12
        return 1 - ca.logic_or(ca.logic_and(qj >= hi - eps, dqj > 0), ca.logic_and(qj <= lo + eps, dqj < 0))

    def _project(self, q):
        """Nearest angle within [q_min, q_max] on the circle: whole turns first, then the nearer limit."""
        out = []
        for j in range(self.n):
            lo, hi = float(self.q_min[j]), float(self.q_max[j])
            w = lo + ca.fmod(ca.fmod(q[j] - lo, TWO_PI) + TWO_PI, TWO_PI)  # in [lo, lo + 2 pi)
            if hi - lo >= TWO_PI:
                out.append(w)
            else:
                out.append(ca.if_else(w <= hi, w, ca.if_else(w - hi < lo + TWO_PI - w, hi, lo)))
        return ca.vertcat(*out)

    def _step_map(self, k: int) -> ca.Function:
        if k not in self._step_maps:
            self._step_maps[k] = self._step.map(k)
        return self._step_maps[k]

    def _into_limits(self, Q: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """Shift each joint by whole turns to the representative within its limits nearest ``ref``."""
        shifts = np.arange(-2, 3) * TWO_PI
        cand = Q[..., None] + shifts  # (K, n, 5)
        inside = (cand >= self.q_min[:, None] - 1e-12) & (cand <= self.q_max[:, None] + 1e-12)
        cost = np.where(inside, np.abs(cand - ref[..., None]), np.inf)
        best = np.take_along_axis(cand, np.argmin(cost, axis=-1)[..., None], axis=-1)[..., 0]
        return np.where(np.isfinite(cost.min(axis=-1)), best, Q)

    def solve(self, position, pitch=None, roll: float = 0.0, near=None) -> list[np.ndarray]:
        """Joint configurations within the limits that put the tool at ``position``.

        Args:
            position: Tool point in the base frame in [m]. Shape (3,). Planar models need the
                point in their plane (z = 0 for ``planar3r``).
            pitch: Ignored (position-only IK).
            roll: Ignored (position-only IK).
            near: Configuration in [rad], shape (n,): an extra start, and the order of the result.

        Returns:
            Distinct solutions, each shape (n,) in [rad], sorted by distance to ``near`` (or, without
            ``near``, to the middle of the joint ranges).

        Raises:
            UnreachableError: beyond the reach bound, off the plane of a planar model, or no start
                converged to a configuration within the joint limits.
        """
        position = np.asarray(position, float).reshape(3)
        dist = float(np.linalg.norm(position - self.base))
        name = self.robot.name
        if dist > self.reach + 1e-12:
            raise UnreachableError(
                f"{name}: point {_fmt(position)} is {dist:.4f} m from the first joint at {_fmt(self.base)}; "
                f"the arm reaches at most {self.reach:.4f} m",
                point=position, distance=dist, reach=self.reach,
            )
        if self.plane_normal is not None:
            off = float(self.plane_normal @ position) - self._plane_offset
            if abs(off) > 1e-9:
                raise UnreachableError(
                    f"{name}: point {_fmt(position)} is {abs(off):.4g} m off the plane the tool moves in "
                    f"(normal {_fmt(self.plane_normal)}); planar targets need the out-of-plane coordinate "
                    f"{self._plane_offset:.4g}",
                    point=position, distance=dist, reach=self.reach,
                )
        ref = 0.5 * (self.q_min + self.q_max) if near is None else np.asarray(near, float).reshape(self.n)
        Q = self._starts if near is None else np.vstack([ref, self._starts])
        Q = Q.copy()
        k = len(Q)
        step = self._step_map(k)
        targets = np.repeat(position[:, None], k, axis=1)
        err = np.linalg.norm(self.robot.tool_positions(Q) - position, axis=1)
        active = err >= self.tol
        for _ in range(0, self.max_iter, self._block):
            Qn, e = step(Q.T, targets)
            e = np.asarray(e).ravel()
            Q = np.where(active[:, None], np.asarray(Qn).T, Q)
            e = np.where(active, np.nan_to_num(e, nan=np.inf), err)
            # Converged starts stop; so do those that gained less than 10 % over a whole block.
            active &= (e >= self.tol) & (e < 0.9 * err)
            err = e
            if not active.any():
                break
        err = np.linalg.norm(self.robot.tool_positions(Q) - position, axis=1)
        Q = self._into_limits(Q, ref)
        ok = (err < 1e-10) & np.all((Q >= self.q_min - 1e-12) & (Q <= self.q_max + 1e-12), axis=1)
        if not ok.any():
            raise UnreachableError(
                f"{name}: no IK solution for point {_fmt(position)} within the joint limits from {k} starts; "
                f"closest tool position was {err.min():.3g} m away",
                point=position, distance=dist, reach=self.reach,
            )
        sols = Q[ok][np.argsort(np.linalg.norm(Q[ok] - ref, axis=1), kind="stable")]
        out: list[np.ndarray] = []
        for q in sols:
            if all(np.max(np.abs(_wrap(q - s))) > 1e-6 for s in out):
                out.append(q.copy())
        return out

    def choose_pitch(self, position) -> float:
        """Position-only IK has no pitch to choose: returns nan, which :meth:`solve` ignores."""
        return float("nan")
