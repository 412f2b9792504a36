"""Inverse kinematics along a sampled path: every sample continues from the previous one.

A predictor-corrector continuation (Allgower and Georg, *Introduction to Numerical Continuation
Methods*, 2003, §2): from q_{k-1}, one Newton step of the task error towards target k, whose
pseudo-inverse part is the predictor q_{k-1} + J^+ dx, then ``corrections`` chord Newton steps (the
Jacobian of q_{k-1}, factorised once by a symbolic Cholesky of J J^T, with the error of the new point).
Redundant arms (n > m task rows) also move in the null space of J, by the projected gradient
(I - J^+ J) z of Liegeois (IEEE T-SMC 1977), z = -g ds ((q - q_rest) + 4 push(q)), which draws the arm
towards its start posture and away from the outer tenth of every joint range, g in [1/m] per metre
of path so that the result does not depend on the sampling step. The whole step is ONE CasADi
Function, run over the path by ``Function.mapaccum`` (sequential in C, no Python loop); only where a
sample fails (error left, a jump, a limit passed) does the slower robust solve run: the step split in
16, then damped least squares with the joint limits as an active set, from the previous sample.

A sample that still fails makes the path unreachable, with the sample, its point and why: outside the
workspace, a joint limit, or a singularity (the task Jacobian's smallest singular value).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from planner.errors import UnreachableError
from planner.robot.ik_numeric import CONVERGED, NumericIK

BUCKET = 64            # mapaccum lengths are rounded up to a multiple of this (padding repeats the last target)
SUBSTEPS = 16          # a failed sample is retried in this many sub-steps
SINGULAR = 1e-3        # smallest singular value of the task Jacobian treated as singular
NULL_GAIN = 20.0       # [1/m] null-space gain g per metre of path
JUMP_RAD = 0.15        # [rad] a joint step above max(JUMP_RAD, JUMP_PER_M ds) is a jump
JUMP_PER_M = 25.0      # [rad/m]


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(v) + 0.0:.4g}" for v in p) + ")"


def _cholesky_solver(A, m: int):
    """x = A^-1 b for a symmetric positive definite SX matrix A (m, m), by one symbolic Cholesky factorisation."""
    L: list[list[Any]] = [[None] * m for _ in range(m)]
    inv_d: list[Any] = [None] * m
    for j in range(m):
        d = A[j, j] - sum((L[j][k] ** 2 for k in range(j)), ca.SX(0))
        L[j][j] = ca.sqrt(d)
        inv_d[j] = 1 / L[j][j]
        for i in range(j + 1, m):
            L[i][j] = (A[i, j] - sum((L[i][k] * L[j][k] for k in range(j)), ca.SX(0))) * inv_d[j]

    def solve(b: Any) -> Any:
        y: list[Any] = [None] * m
        for i in range(m):
            y[i] = (b[i] - sum((L[i][k] * y[k] for k in range(i)), ca.SX(0))) * inv_d[i]
        x: list[Any] = [None] * m
        for i in reversed(range(m)):
            x[i] = (y[i] - sum((L[k][i] * x[k] for k in range(i + 1, m)), ca.SX(0))) * inv_d[i]
        return ca.vertcat(*x)

    return solve


class PathIK:
    """IK of a sampled path in one task mode, for one robot.

    Args:
        ik: The robot's :class:`~planner.robot.ik_numeric.NumericIK`.
        mode: ``position``, ``axis`` or ``pose``.
        corrections: Pure Newton steps after the predictor step.

    Attributes:
        task: The :class:`~planner.robot.ik_numeric.TaskSpace`; ``task.jacobian(q, target)`` is J_task,
            for path derivatives q' = J^+ x'.
        step: CasADi Function (q_prev, target, q_rest, ds) -> (q, [error, max |q - q_prev|, upper triangle
            of J J^T at q_prev]).
    """

    def __init__(self, ik: NumericIK, mode: str, corrections: int = 3):
        self.ik = ik
        self.mode = mode
        self.task = ik.task(mode)
        self.step = self._build(corrections)
        self._accum: dict[int, ca.Function] = {}

    def _build(self, corrections: int) -> ca.Function:
        n, m, task = self.ik.n, self.task.dim, self.task
        q_prev = ca.SX.sym("q_prev", n)
        tgt = ca.SX.sym("target", task.target_sym.shape[0])
        rest = ca.SX.sym("q_rest", n)
        ds = ca.SX.sym("ds")
        e0, J = task.error(q_prev, tgt), task.jacobian(q_prev, tgt)
        if m <= n:  # minimum-norm steps J^T (J J^T)^-1 e
            A = J @ J.T
            solve = _cholesky_solver(A + 1e-14 * ca.SX.eye(m), m)  # factorised once

            def pinv(v):
                return J.T @ solve(v)
        else:  # more task rows than joints (a pose on a 5-joint arm): Gauss-Newton (J^T J)^-1 J^T e
            A = J.T @ J
            solve = _cholesky_solver(A + 1e-14 * ca.SX.eye(n), n)

            def pinv(v):
                return solve(J.T @ v)

        dq = -pinv(e0)
        if m < n:
            lo, hi = self.ik.q_min, self.ik.q_max
            span = np.minimum(hi - lo, 2 * np.pi)
            margin = ca.DM(0.1 * span)
            push = ca.fmax(0, margin - (q_prev - ca.DM(lo))) - ca.fmax(0, margin - (ca.DM(hi) - q_prev))
            z = -NULL_GAIN * ds * ((q_prev - rest) - 4 * push)
            dq = dq + z - pinv(J @ z)
        q = q_prev + dq
        for _ in range(corrections):  # chord Newton: J of the previous sample, error of the new point
            q = q - pinv(task.error(q, tgt))
        err = ca.norm_2(task.error(q, tgt))
        jump = ca.mmax(ca.fabs(q - q_prev))
        # A's eigenvalues are the squared singular values of J at q_prev: the smallest by three steps of
        # inverse iteration with the factorisation at hand, then its Rayleigh quotient (never below it)
        k = A.shape[0]
        v = ca.DM(np.linspace(1.0, 0.4, k) / np.linalg.norm(np.linspace(1.0, 0.4, k)))
        for _ in range(3):
            w = solve(v)
            v = w / ca.norm_2(w)
        sigma = ca.sqrt(ca.fmax(ca.dot(v, A @ v), 0))
        return ca.Function(f"ik_path_step_{self.mode}", [q_prev, tgt, rest, ds], [q, ca.vertcat(err, jump, sigma)],
                           ["q_prev", "target", "q_rest", "ds"], ["q", "error_jump_sigma"], {"cse": True})

    def _run(self, q0: np.ndarray, targets: np.ndarray, rest: np.ndarray, ds: np.ndarray):
        """mapaccum over the samples: (N, n) configurations, (N,) errors, (N,) joint steps and (N,)
        estimates (from above) of the smallest singular value of J at the previous sample."""
        N = len(targets)
        size = -(-N // BUCKET) * BUCKET
        if size not in self._accum:
            self._accum[size] = self.step.mapaccum(f"ik_path_{self.mode}_{size}", size)
        pad = size - N
        T = np.vstack([targets, np.repeat(targets[-1:], pad, axis=0)]).T
        D = np.concatenate([ds, np.zeros(pad)])[None, :]
        Q, aux = self._accum[size](q0, T, np.repeat(rest[:, None], size, axis=1), D)
        aux = aux.full()[:, :N]
        return Q.full().T[:N], aux[0], aux[1], aux[2]

    def _bad(self, Q: np.ndarray, err: np.ndarray, jump: np.ndarray, ds: np.ndarray) -> np.ndarray:
        inside = np.all((Q >= self.ik.q_min - 1e-12) & (Q <= self.ik.q_max + 1e-12), axis=1)
        return ~(np.isfinite(err) & (err < CONVERGED) & (jump <= np.maximum(JUMP_RAD, JUMP_PER_M * ds)) & inside)

    def track(self, targets: np.ndarray, q0: ArrayLike, s: np.ndarray, points: np.ndarray,
              q_rest: ArrayLike | None = None) -> np.ndarray:
        """Configurations along the path, the first one ``q0``.

        Args:
            targets: Task targets per sample (:meth:`TaskSpace.target`). Shape (N, 3) or (N, 12).
            q0: Configuration at the first sample in [rad], which must reach targets[0]. Shape (n,).
            s: Arc length of each sample in [m]. Shape (N,).
            points: Tool point of each sample in [m], for messages. Shape (N, 3).
            q_rest: Posture the null-space motion draws towards in [rad]; default ``q0``.

        Returns:
            Joint configurations in [rad]. Shape (N, n).

        Raises:
            UnreachableError: a sample outside the workspace, past a joint limit, or at a singularity;
                ``index`` is its 1-based sample number.
        """
        targets = np.asarray(targets, float)
        N = len(targets)
        q0 = np.asarray(q0, float)
        rest = q0 if q_rest is None else np.asarray(q_rest, float)
        ds = np.concatenate([[0.0], np.diff(np.asarray(s, float))])
        Q = np.empty((N, self.ik.n))
        sig = np.full(N, np.inf)  # at the previous sample's configuration
        Q[0] = q0
        k = 1
        while k < N:
            Qk, err, jump, sk = self._run(Q[k - 1], targets[k:], rest, ds[k:])
            bad = self._bad(Qk, err, jump, ds[k:])
            first = int(np.argmax(bad)) if bad.any() else len(Qk)
            Q[k:k + first] = Qk[:first]
            sig[k:k + first] = sk[:first]
            k += first
            if k < N:
                Q[k] = self._repair(Q[k - 1], targets[k - 1], targets[k], rest, ds[k], k, s[k], points[k])
                k += 1
        # sig[k] belongs to Q[k - 1]; the last configuration is checked on its own. Estimates near the
        # threshold are replaced by the exact smallest singular value.
        sig = np.append(sig[1:], np.inf)
        for k in np.flatnonzero(sig < 10 * SINGULAR).tolist() + [N - 1]:
            sig[k] = np.linalg.svd(np.asarray(self.task.jacobian(Q[k], targets[min(k + 1, N - 1)])),
                                   compute_uv=False)[-1]
        k = int(np.argmin(sig))
        if sig[k] < SINGULAR:
            raise UnreachableError(
                f"sample {k + 1} at s = {s[k]:.4f} m, point {_fmt(points[k])}: the path passes a singularity "
                f"(smallest singular value of the task Jacobian {sig[k]:.2e})", point=points[k], index=k + 1,
                distance=float(np.linalg.norm(points[k] - self.ik.base)), reach=self.ik.reach)
        return Q

    def _interp(self, t0: np.ndarray, t1: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Targets between t0 and t1 at fractions u (rotations re-orthonormalised). Shape (len(u), t)."""
        T = (1 - u)[:, None] * t0 + u[:, None] * t1
        if self.mode == "pose":
            for row in T:
                U, _, Vt = np.linalg.svd(row[3:].reshape(3, 3).T)
                row[3:] = (U @ Vt).T.ravel()
        return T

    def _repair(self, q_prev, t_prev, t_k, rest, ds_k, k, s_k, p_k) -> np.ndarray:
        """The robust solve of sample k from q_prev: 16 sub-steps, else clamped damped least squares."""
        u = np.linspace(0.0, 1.0, SUBSTEPS + 1)[1:]
        Qs, err, jump, _ = self._run(q_prev, self._interp(t_prev, t_k, u), rest, np.full(SUBSTEPS, ds_k / SUBSTEPS))
        if not self._bad(Qs, err, jump, np.full(SUBSTEPS, ds_k / SUBSTEPS)).any():
            return Qs[-1]
        sols = self.ik._run(self.mode, t_k, q_prev[None, :], q_prev)
        if sols and np.max(np.abs(sols[0] - q_prev)) <= max(JUMP_RAD, JUMP_PER_M * ds_k):
            return sols[0]
        raise UnreachableError(f"sample {k + 1} at s = {s_k:.4f} m, point {_fmt(p_k)}: {self._why(q_prev, t_k, p_k)}",
                               point=p_k, index=k + 1, distance=float(np.linalg.norm(p_k - self.ik.base)),
                               reach=self.ik.reach)

    def _why(self, q_prev: np.ndarray, t_k: np.ndarray, p_k: np.ndarray) -> str:
        """Why the path cannot continue past q_prev: the workspace, a joint limit or a singularity."""
        out = self.ik.out_of_reach(p_k)
        if out is not None:
            return "the path leaves the workspace: the point " + out[len(_fmt(p_k)) + 1:]
        sig = np.linalg.svd(np.asarray(self.task.jacobian(q_prev, t_k)), compute_uv=False)[-1]
        if sig < 10 * SINGULAR:
            return f"the path passes a singularity (smallest singular value of the task Jacobian {sig:.2e})"
        step = self.ik._step(self.mode)  # damped least squares, clamped at the joint limits
        q, err = q_prev, np.inf
        for _ in range(20):
            q, e = step(q, t_k)
            q, err = q.full().ravel(), float(e)
        at = np.minimum(np.abs(q - self.ik.q_min), np.abs(self.ik.q_max - q))
        j = int(np.argmin(at))
        if at[j] < 1e-9:
            lim = self.ik.q_min[j] if abs(q[j] - self.ik.q_min[j]) < abs(q[j] - self.ik.q_max[j]) else self.ik.q_max[j]
            return (f"the path hits a joint limit (joint {j + 1} held at its limit {lim:.4f} rad leaves a task "
                    f"error of {err:.2e})")
        return (f"no IK solution continues the path from the previous sample (a branch jump; smallest singular "
                f"value {sig:.2e})")


__all__ = ["PathIK"]
