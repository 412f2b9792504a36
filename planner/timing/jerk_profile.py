"""The discretised jerk-limited TOPP problem on x(s) = s_dot^2 and its sequential convex programming.

Sequential convex programming on the TOPP profile x(s) = s_dot^2, the scheme of Debrouwere et
al., "Time-Optimal Path Following for Robots With Convex-Concave Constraints Using Sequential
Convex Programming", IEEE T-RO 29(6), 2013, §III-IV, started below TOPPRA's profile (Pham & Pham,
T-RO 2018).

On a grid s_0 .. s_N the unknowns are x_i and y_i = x'(s_i) = 2 s_ddot_i; x(s) is quadratic on each
interval (x'' = z_i = (y_{i+1} - y_i) / h_i), so s_ddot is continuous and the jerk bounded. Then
q_dot = q' sqrt(x), q_ddot = q'' x + q' x' / 2 and tau = a x' / 2 + b x + c are linear in (x, y), and
q_dddot = sqrt(x) L with L = q''' x + 1.5 q'' x' + 0.5 q' z. The jerk bound |L| <= j / sqrt(x) has a
convex right-hand side: its tangent at the current profile is below it everywhere, so each QP is
an inner approximation and its solution is feasible for the true discretised constraints
(Debrouwere §IV-B). The objective is the travel time T = sum 2 h / (sqrt(x_i) + sqrt(x_{i+1})),
convex in x, taken to second order, with a proximal term and a trust region x in
[x_k / rho, rho x_k]; a backtracking line search keeps every iterate feasible and T decreasing.
The QPs go to PIQP (interior point, shipped with CasADi), or to OSQP through qpsolvers (about
ten times slower here: ADMM needs thousands of iterations on these nearly degenerate
vertex-like optima); OSQP also stands in when PIQP fails.

A quadratic x(s) cannot leave rest in finite time (x ~ s^2 gives s ~ e^t), so the two end
intervals are jerk phases s = J t^3 / 6 from and to rest: y_1 = 4 x_1 / (3 h_0), and x_1 is bounded
so that every limit holds along the phase (all terms scale with x_1 or x_1^1.5). Each end
interval is as long as the 1-DoF jerk phase at the local path-parameter limits, so that on a
joint line the grid holds the time-optimal phase exactly.
"""

from __future__ import annotations

from typing import cast

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from planner import deadline
from planner.errors import SolverError
from planner.limits import Limits
from planner.robot.chain import Payload
from planner.timing.path_torque import torque_coefficients
from planner.timing.qp import solve_qp

MARGIN = 5e-4        # relative margin on every limit inside the QPs
N_GRID = 100         # uniform grid intervals per segment (denser spline knots are added)
MAX_ITER = 40
REL_TOL = 2e-4       # stop when an iteration improves the duration by less than this share
REFINE_RATIO = 1.1   # a second pass splits intervals across which s_dot changes by more than 10%
START_RATIO = 10.0   # trust region of the first QP: x within [x0 / 10, 10 x0] of the guess


def jerk_grid(path, limits: Limits, n: int = N_GRID) -> np.ndarray:
    """Grid on [0, L]: the two end intervals as long as the 1-DoF jerk phases from and to rest at
    the local path-parameter limits (J = min j / |q'| for t = min(A / J, sqrt(V / J))), ``n`` uniform
    intervals between them, and a spline path's knots where they are denser than usual (blends,
    where the path's third derivative is large and changes fast)."""
    L = path.length
    j_max = cast(np.ndarray, limits.j_max)  # set: topp_jerk plans only with a jerk limit

    def phase(s0: float) -> float:
        d1 = np.abs(path.eval(np.array([s0]), 1)[0])
        act = d1 > 1e-9
        V, A, J = (float(np.min(lim[act] / d1[act])) for lim in (limits.v_max, limits.a_max, j_max))
        t = min(A / J, np.sqrt(V / J))
        return float(np.clip(J * t**3 / 6, 1e-6 * L, L / 8))

    h0, h1 = phase(0.0), phase(L)
    g = np.linspace(h0, L - h1, n + 1)
    knots = getattr(path, "s_knots", None)
    if knots is not None and len(knots) > 2:
        k = np.asarray(knots, float)
        gap = np.minimum(np.diff(k, prepend=-np.inf), np.diff(k, append=np.inf))
        dense = k[(gap < 0.5 * min(L / n, float(np.median(np.diff(k))))) & (k > h0) & (k < L - h1)]
        g = np.union1d(g, dense)
    g = g[np.concatenate([[True], np.diff(g) > 1e-9 * L])]
    return np.concatenate([[0.0], g, [L]])


class _Rows:
    """Constraint rows lo <= sum_k vals[r, k] v[cols[r, k]] <= up, each on one interval's four unknowns."""

    def __init__(self, cols: np.ndarray, vals: np.ndarray, lo: np.ndarray, up: np.ndarray):
        self.cols, self.vals, self.lo, self.up = cols, vals, lo, up

    @staticmethod
    def stack(parts: list[_Rows]) -> _Rows:
        return _Rows(*(np.concatenate([getattr(p, k) for p in parts]) for k in ("cols", "vals", "lo", "up")))

    def __matmul__(self, v: np.ndarray) -> np.ndarray:
        return np.einsum("rk,rk->r", self.vals, v[self.cols])

    def matrix(self, nv: int) -> sp.csr_matrix:
        """The rows as a sparse (rows, nv) matrix, explicit zeros kept (one pattern per profile)."""
        n = len(self.lo)
        return sp.csr_matrix((self.vals.ravel(), self.cols.ravel(), np.arange(0, 4 * n + 1, 4)), shape=(n, nv))


class JerkProfile:
    """The discretised problem on one path: constraint data, QP rows and the travel time.

    Variables v = [x_0 .. x_N, y_0 .. y_N]. Velocity, acceleration and torque are imposed at the
    grid points 1 .. N-1 and the middles of the interior intervals; the jerk at both ends and the
    middle of every interior interval, with that interval's z.
    """

    def __init__(self, path, limits: Limits, robot, payload: float | Payload, s: np.ndarray, margin: float,
                 qp_solver: str = "piqp"):
        self.qp_solver, self._conic = qp_solver, None
        self._lu: spla.SuperLU | None = None
        self.s, self.h = s, np.diff(s)
        N = self.N = len(s) - 1
        if N < 4:
            raise SolverError(f"topp_jerk: the grid needs at least 4 intervals, got {N}")
        self.nv = 2 * (N + 1)
        k = 1.0 - margin
        self.v_max, self.a_max, self.j_max = limits.v_max * k, limits.a_max * k, cast(np.ndarray, limits.j_max) * k
        self.tau_max = None if limits.tau_max is None else limits.tau_max * k
        self.task, self.margin = limits.task, margin
        h, inner, grid = self.h, np.arange(1, N - 1), np.arange(1, N)
        # points: grid point g as the end of interval g - 1, then the middles of the inner intervals
        iv = np.concatenate([grid - 1, inner])
        frac = np.concatenate([np.ones(N - 1), np.full(N - 2, 0.5)])
        self.p_cols, self.p_x, self.p_y, _ = self._point(iv, frac)
        s_pts = s[iv] + frac * h[iv]
        d1, d2 = (path.eval(s_pts, o) for o in (1, 2))
        tiny = 1e-9
        rows = []
        with np.errstate(divide="ignore"):
            xmax = np.min(np.where(np.abs(d1) > tiny, self.v_max**2 / d1**2, np.inf), axis=1)
        fin = np.isfinite(xmax)
        rows.append(_Rows(self.p_cols[fin], self.p_x[fin] / xmax[fin, None], np.zeros(fin.sum()), np.ones(fin.sum())))
        one = np.ones(len(s_pts))
        for j in np.flatnonzero((np.abs(d1).max(0) + np.abs(d2).max(0)) > tiny).tolist():
            vals = (d2[:, j, None] * self.p_x + 0.5 * d1[:, j, None] * self.p_y) / self.a_max[j]
            rows.append(_Rows(self.p_cols, vals, -one, one))
        if self.tau_max is not None:
            a, b, c = torque_coefficients(robot, path, s_pts, payload)
            for j in range(a.shape[1]):
                vals = (b[:, j, None] * self.p_x + 0.5 * a[:, j, None] * self.p_y) / self.tau_max[j]
                rows.append(_Rows(self.p_cols, vals, (-self.tau_max[j] - c[:, j]) / self.tau_max[j],
                                  (self.tau_max[j] - c[:, j]) / self.tau_max[j]))
        if limits.task is not None:
            from planner.timing.jerk_task import joint_box, task_rows

            rows += task_rows(robot, path, s_pts, limits.task, k, self.p_cols, self.p_x, self.p_y,
                               joint_box(d1, d2, self.v_max, self.a_max))
        self.lin = _Rows.stack(rows)
        self.lin = _Rows(*(getattr(self.lin, k)[np.abs(self.lin.vals).max(axis=1) > 0]
                           for k in ("cols", "vals", "lo", "up")))
        # jerk points: start, middle and end of each interior interval, just inside it (the path's
        # third derivative jumps at spline knots)
        ivj, fj = np.tile(inner, 3), np.repeat([1e-6, 0.5, 1 - 1e-6], len(inner))
        self.j_cols, self.j_x, self.j_y, self.j_z = self._point(ivj, fj)
        s_j = s[ivj] + fj * h[ivj]
        self.j1, self.j2, self.j3 = (path.eval(s_j, o) for o in (1, 2, 3))
        self.jerk_joints = np.flatnonzero(
            (np.abs(self.j1).max(0) + np.abs(self.j2).max(0) + np.abs(self.j3).max(0)) > tiny)
        # equalities: the end jerk phases and the trapezoid rule of each interior quadratic
        cols = np.vstack([self._cols(np.array([0])), self._cols(inner), self._cols(np.array([N - 1]))])
        vals = np.vstack([[0.0, -4 / (3 * h[0]), 0.0, 1.0],
                          np.column_stack([-1 / h[inner], 1 / h[inner], -0.5 * np.ones(N - 2), -0.5 * np.ones(N - 2)]),
                          [4 / (3 * h[-1]), 0.0, 1.0, 0.0]])
        self.eq = _Rows(cols, vals, np.zeros(N), np.zeros(N))
        # bounds: rest at both ends; x >= 0; the end intervals' jerk phases bound x_1 and x_{N-1}
        self.lb = np.concatenate([np.zeros(N + 1), np.full(N + 1, -np.inf)])
        self.ub = np.full(self.nv, np.inf)
        self.lb[[0, N, N + 1, 2 * N + 1]] = self.ub[[0, N, N + 1, 2 * N + 1]] = 0.0
        self.ub[1] = self._end_bound(path, robot, payload, True)
        self.ub[N - 1] = self._end_bound(path, robot, payload, False)

    def _cols(self, i: np.ndarray) -> np.ndarray:
        """The unknowns of intervals i: x_i, x_{i+1}, y_i, y_{i+1}. Shape (len(i), 4)."""
        N = self.N
        return np.column_stack([i, i + 1, N + 1 + i, N + 2 + i])

    def _point(self, i: np.ndarray, f: np.ndarray | float):
        """Columns and weights giving x, x' and z at the fractions f of intervals i, from
        x = (1 - f) x_i + f x_{i+1} + (z / 2) s (s - h) with s = f h and z = (y_{i+1} - y_i) / h."""
        f = np.broadcast_to(np.asarray(f, float), i.shape)
        h, zero = self.h[i], np.zeros(i.shape)
        c = h * f * (f - 1) / 2
        ax = np.column_stack([1 - f, f, -c, c])
        ay = np.column_stack([zero, zero, 1 - f, f])
        az = np.column_stack([zero, zero, -1 / h, 1 / h])
        return self._cols(i), ax, ay, az

    def _end_bound(self, path, robot, payload: float | Payload, start: bool) -> float:
        """Largest x at the inner end of the jerk phase s = J t^3 / 6 from (or to) rest that keeps
        every limit on it. With tau = t / t_1: s_dot = sqrt(x) tau^2, s_ddot = +-(2/3) (x / h) tau,
        s_dddot = (2/9) x^1.5 / h^2, so v^2 and a scale with x, the jerk with x^1.5."""
        h = self.h[0] if start else self.h[-1]
        sign = 1.0 if start else -1.0
        tau = np.linspace(0.0, 1.0, 33)[:, None]
        s = h * tau[:, 0] ** 3 if start else self.s[-1] - h * tau[:, 0] ** 3
        d1, d2, d3 = (path.eval(s, o) for o in (1, 2, 3))
        bounds = []
        with np.errstate(divide="ignore", invalid="ignore"):
            bounds.append(self.v_max**2 / (d1**2 * tau**4))
            bounds.append(self.a_max / np.abs(d2 * tau**4 + sign * d1 * (2 / 3) * tau / h))
            jerk = np.abs(d1 * (2 / 9) / h**2 + sign * 2 * d2 * tau**3 / h + d3 * tau**6)
            bounds.append((self.j_max / jerk) ** (2 / 3))
            if self.tau_max is not None:
                a, b, c = torque_coefficients(robot, path, s, payload)
                k = sign * a * (2 / 3) * tau / h + b * tau**4
                bounds.append(np.where(k > 0, (self.tau_max - c) / k, (self.tau_max + c) / -k))
        x1 = float(np.nanmin(np.where(np.concatenate(bounds) > 0, np.concatenate(bounds), np.nan)))
        if self.task is not None:
            from planner.timing.jerk_task import task_end_bounds

            x1 = float(np.min(task_end_bounds(robot, path, s, tau, h, sign, self.task, 1.0 - self.margin, x1)))
        return x1

    # -- the travel time and its second-order model ------------------------------------------------
    def duration(self, x: np.ndarray) -> float:
        r = np.sqrt(np.maximum(x, 0.0))
        h = self.h
        with np.errstate(divide="ignore"):
            return float(3 * h[0] / r[1] + 3 * h[-1] / r[-2] + np.sum(2 * h[1:-1] / (r[1:-2] + r[2:-1])))

    def time_model(self, x: np.ndarray, floor: float):
        """Gradient, Hessian diagonal and Hessian (i, i+1) band of the duration in x (x floored).

        Shapes (N+1,), (N+1,), (N,).
        """
        N, h = self.N, self.h
        xf = np.maximum(x, floor)
        r = np.sqrt(xf)
        g, diag, off = np.zeros(N + 1), np.zeros(N + 1), np.zeros(N)
        for e, hi in ((1, h[0]), (N - 1, h[-1])):  # the jerk phases: 3 h / sqrt(x)
            g[e] += -1.5 * hi * xf[e] ** -1.5
            diag[e] += 2.25 * hi * xf[e] ** -2.5
        i = np.arange(1, N - 1)
        a, b, ra, rb, hi = xf[i], xf[i + 1], r[i], r[i + 1], h[i]
        S = ra + rb
        np.add.at(g, i, -hi / (S**2 * ra))
        np.add.at(g, i + 1, -hi / (S**2 * rb))
        np.add.at(diag, i, hi / (S**3 * a) + 0.5 * hi / (S**2 * a**1.5))
        np.add.at(diag, i + 1, hi / (S**3 * b) + 0.5 * hi / (S**2 * b**1.5))
        off[i] = hi / (S**3 * ra * rb)
        return g, diag, off

    # -- the jerk rows, linearised about xbar --------------------------------------------------------
    def jerk_rows(self, xbar: np.ndarray) -> _Rows:
        """|L| <= j (1.5 / sqrt(xb) - 0.5 x / xb^1.5) at every jerk point, two rows per joint, times
        sqrt(xb) / j: (w / j) L + 0.5 x / xb <= 1.5 and (w / j) L - 0.5 x / xb >= -1.5."""
        w, P = np.sqrt(xbar)[:, None], len(xbar)
        tang = 0.5 / xbar[:, None] * self.j_x
        parts = []
        for j in self.jerk_joints:
            L = (self.j3[:, j, None] * self.j_x + 1.5 * self.j2[:, j, None] * self.j_y
                 + 0.5 * self.j1[:, j, None] * self.j_z) * (w / self.j_max[j])
            parts += [_Rows(self.j_cols, L + tang, np.full(P, -np.inf), np.full(P, 1.5)),
                      _Rows(self.j_cols, L - tang, np.full(P, -1.5), np.full(P, np.inf))]
        return _Rows.stack(parts)

    def jerk_x(self, v: np.ndarray) -> np.ndarray:
        """x at the jerk points."""
        return np.einsum("rk,rk->r", self.j_x, v[self.j_cols])

    def jerk_ratio(self, v: np.ndarray) -> np.ndarray:
        """|q_dddot| / j_max at every jerk point and joint, for the profile v."""
        vc = v[self.j_cols]
        x = np.maximum(np.einsum("rk,rk->r", self.j_x, vc), 0.0)
        xd, z = np.einsum("rk,rk->r", self.j_y, vc), np.einsum("rk,rk->r", self.j_z, vc)
        L = self.j3 * x[:, None] + 1.5 * self.j2 * xd[:, None] + 0.5 * self.j1 * z[:, None]
        return np.abs(np.sqrt(x)[:, None] * L) / self.j_max

    def project(self, v: np.ndarray) -> np.ndarray:
        """The nearest profile satisfying the equalities exactly (QP solutions hold them to ~1e-9)."""
        A = self.eq.matrix(self.nv)
        if self._lu is None:
            self._lu = spla.splu((A @ A.T).tocsc())
        return v - A.T @ self._lu.solve(A @ v)

    def worst(self, v: np.ndarray) -> float:
        """Largest constraint ratio of the discretised (not linearised) problem; <= 1 is feasible."""
        r = self.lin @ v
        lin = np.max(np.maximum(r - self.lin.up, self.lin.lo - r)) + 1.0
        jer = float(self.jerk_ratio(v).max()) if len(self.jerk_joints) else 0.0
        N = self.N
        bnd = max(v[1] / self.ub[1], v[N - 1] / self.ub[N - 1])
        neg = -min(0.0, float(v[: N + 1].min())) / max(1e-300, float(v[: N + 1].max()))
        return float(max(lin, jer, bnd, 1.0 + neg))


def _solve_qp(prof: JerkProfile, v_lin: np.ndarray, v_k: np.ndarray, floor: float, mu: float, rho: float,
              beta: float = 1.0) -> np.ndarray:
    """One convex subproblem about v_k, the jerk bound linearised about v_lin.

    Variables are scaled by the current profile (x ~ X, x' ~ max(|x'_k|, X / distance to the
    nearer end)) and rows by their largest coefficient. Objective: the second-order model of
    T / T_k, its curvature weighted by beta <= 1, plus (mu / N) |x / X - x_k / X|^2, which keeps
    the QP strongly convex; x stays within [x_k / rho, rho x_k] at the interior grid points.
    Every matrix keeps one sparsity pattern per profile, so the PIQP solver object is built once.
    """
    N, nv = prof.N, prof.nv
    x_k = v_k[: N + 1]
    g, hd, ho = prof.time_model(x_k, floor)
    X = np.maximum(x_k, max(floor, 1e-6 * x_k.max()))
    dist = np.maximum(np.minimum(prof.s, prof.s[-1] - prof.s), np.concatenate([prof.h[:1], prof.h]))
    dv = np.concatenate([X, np.maximum(np.abs(v_k[N + 1:]), X / dist)])
    T_k = prof.duration(np.maximum(x_k, floor))
    diag = np.concatenate([beta * X**2 * hd / T_k + mu / N, np.full(N + 1, 1e-6 / N)])
    off = beta * X[:-1] * X[1:] * ho / T_k
    i = np.arange(N)
    P = sp.csc_matrix((np.concatenate([diag, off, off]),
                       (np.concatenate([np.arange(nv), i, i + 1]), np.concatenate([np.arange(nv), i + 1, i]))),
                      shape=(nv, nv))
    vs = v_k / dv
    q = np.concatenate([g * X / T_k, np.zeros(N + 1)]) - P @ vs
    rows = _Rows.stack([prof.lin, prof.jerk_rows(np.maximum(prof.jerk_x(v_lin), floor)), prof.eq])
    vals = rows.vals * dv[rows.cols]
    rn = np.abs(vals).max(axis=1)
    rows = _Rows(rows.cols, vals / rn[:, None], rows.lo / rn, rows.up / rn)
    lb, ub = prof.lb / dv, prof.ub / dv
    if np.isfinite(rho):
        inner = np.arange(1, N)
        lb[inner] = np.minimum(1.0 / rho, ub[inner])
        ub[inner] = np.minimum(ub[inner], rho)
    try:
        return solve_qp(prof.qp_solver, P, q, rows.matrix(nv), rows.lo, rows.up, lb, ub, vs, prof) * dv
    except SolverError as e:
        if prof.qp_solver == "osqp" or "INFEASIBLE" in str(e).upper():  # OSQP would not do better
            raise
        # OSQP stands in for a numerical failure
        return solve_qp("osqp", P, q, rows.matrix(nv), rows.lo, rows.up, lb, ub, vs, prof) * dv


def _restore(prof: JerkProfile, v: np.ndarray, tol: float) -> np.ndarray:
    """Scale a profile down (x by lam, y by lam) until the discretised problem holds to ``tol``."""
    if prof.worst(v) <= tol:
        return v
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if prof.worst(v * mid) <= tol else (lo, mid)
    if lo == 0.0:
        raise SolverError("topp_jerk: no feasible scaling of the QP solution")
    return v * lo


def start_profile(prof: JerkProfile, path, limits: Limits, x_toppra: np.ndarray) -> np.ndarray:
    """A guess: TOPPRA's profile and the jerk bound at constant speed (|q'''| s_dot^3 <= j), each
    point's s_dot then capped by what pure path jerk J = min j / |q'| allows from every other:
    s_dot(s) <= s_dot(s_k) + (J / 2) (6 |s - s_k| / J)^(2/3) (from s = v t + J t^3 / 6 after a speed
    minimum). The rest ends give the jerk phases; slow corners their jerk-limited approaches."""
    s = prof.s
    d1, d3 = np.abs(path.eval(s, 1)), np.abs(path.eval(s, 3))
    with np.errstate(divide="ignore"):
        J = float(np.min(np.where(d1.max(0) > 1e-9, limits.j_max / d1.max(0), np.inf)))
        x_j = np.min(np.where(d3 > 1e-9, (limits.j_max / d3) ** (2 / 3), np.inf), axis=1)
    g = np.sqrt(np.maximum(np.minimum(x_toppra, x_j), 0.0))
    g[0] = g[-1] = 0.0
    reach = J / 2 * (6 * np.abs(s[:, None] - s[None, :]) / J) ** (2 / 3)
    return np.min(g[None, :] + reach, axis=1) ** 2


def optimize_profile(prof: JerkProfile, x0: np.ndarray | None = None, v0: np.ndarray | None = None,
                     max_iter: int = MAX_ITER, rel_tol: float = REL_TOL):
    """SCP from the start profile ``x0`` (x' by differences) or ``v0`` (x and x'). Returns v and detail.

    Each QP keeps x within [x_k / rho, rho x_k] (a trust region in ratio: the quadratic model of
    1 / sqrt(x) holds only near x_k, and x -> 0 at one point would cost a time the model does not
    see); rho grows after full steps and shrinks after backtracking. Far below the optimum the
    Newton step on T ~ x^(-1/2) grows x by at most 5/3: after full steps that still gain 2%, the
    model's curvature is weighted down (beta) so that the trust region sets the step.
    """
    N = prof.N
    if v0 is None:
        if x0 is None:
            raise ValueError("optimize_profile: give x0 or v0")
        xs = np.maximum(x0, 0.0)
        xs[0] = xs[-1] = 0.0
        y0 = np.gradient(xs, prof.s)
        y0[0] = y0[-1] = 0.0
        v0 = np.concatenate([xs, y0])
    v_k = v0
    floor = max(1e-14, 1e-9 * float(v0[: N + 1].max()))
    tol = 1.0 + MARGIN / 2
    solves = 0
    for rho in (START_RATIO, np.inf):  # the guess may be far above the jerk-feasible profile somewhere
        solves += 1
        try:
            v = _restore(prof, prof.project(_solve_qp(prof, v_k, v_k, floor, 0.1, rho)), tol)
            break
        except SolverError:
            if rho == np.inf:
                raise
    history, mu, rho, beta = [prof.duration(v[: N + 1])], 0.1, 4.0, 1.0
    it = 1
    for it in range(2, max_iter + 1):  # noqa: B007 - the count is returned
        deadline.check()
        cand = prof.project(_solve_qp(prof, v, v, floor, mu, rho, beta))
        solves += 1
        d = cand - v
        T0, accepted = history[-1], None
        for alpha in (1.0, 0.5, 0.25):
            trial = v + alpha * d
            if prof.worst(trial) <= tol:
                T = prof.duration(trial[: N + 1])
                if T < T0:
                    accepted = (trial, T, alpha)
                    break
        if accepted is None:
            rho, beta = 1.0 + (rho - 1.0) / 4, 1.0
            if rho < 1.01:
                break
            continue
        v, T, alpha = accepted
        history.append(T)
        if alpha == 1.0:
            rho = min(16.0, 1.0 + (rho - 1.0) * 2)
            beta = max(1 / 64, beta / 4) if T0 - T > 0.02 * T else beta
        else:
            rho, beta = 1.0 + (rho - 1.0) / 2, min(1.0, beta * 4)
        if T0 - T < rel_tol * T:
            break
    return v, {"iterations": it, "qp_solves": solves, "history": history}


def refine_grid(prof: JerkProfile, v: np.ndarray, ratio: float = REFINE_RATIO) -> np.ndarray:
    """The grid with every inner interval across which s_dot changes by more than ``ratio`` split
    into pieces that change it by about ``ratio`` each."""
    N, s, h, x = prof.N, prof.s, prof.h, np.maximum(v[: prof.N + 1], 1e-300)
    r = np.abs(np.log(x[1:] / x[:-1])) / 2
    parts = np.ones(N, int)
    parts[1:-1] = np.clip(np.ceil(r[1:-1] / np.log(ratio)), 1, 16).astype(int)
    f = np.concatenate([np.arange(k) / k for k in parts])
    i = np.repeat(np.arange(N), parts)
    return np.append(s[i] + f * h[i], s[-1])


def repair_grid(prof: JerkProfile, path, bad_s: np.ndarray) -> np.ndarray:
    """The grid with the inner intervals holding (or next to) a path position ``bad_s`` where the
    dense check found a limit exceeded split at the spline knots inside them, else halved."""
    N, s = prof.N, prof.s
    i = np.unique(np.clip(np.searchsorted(s, bad_s, side="right") - 1, 1, N - 2))
    i = np.unique(np.clip(np.concatenate([i - 1, i, i + 1]), 1, N - 2))
    knots = np.asarray(getattr(path, "s_knots", []), float)
    k = np.searchsorted(s, knots, side="right") - 1
    new = [knots[np.isin(k, i) & (knots - s[np.clip(k, 0, N)] > 1e-9 * s[-1])]]
    bare = np.setdiff1d(i, k[np.isin(k, i)])
    new.append((s[bare] + s[bare + 1]) / 2)
    return np.union1d(s, np.concatenate(new))


def restrict(prof: JerkProfile, v: np.ndarray, s_new: np.ndarray) -> np.ndarray:
    """The profile on a finer grid ``s_new`` (holding every old point): the same quadratics, so the
    equalities still hold."""
    N, s, h = prof.N, prof.s, prof.h
    x, y = np.maximum(v[: N + 1], 0.0), v[N + 1:]
    i = np.clip(np.searchsorted(s, s_new, side="right") - 1, 0, N - 1)
    sig = s_new - s[i]
    z = np.diff(y) / h
    x_new, y_new = x[i] + y[i] * sig + 0.5 * z[i] * sig**2, y[i] + z[i] * sig
    x_new[-1] = y_new[-1] = 0.0
    return np.concatenate([x_new, y_new])
