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
[x_k / rho, rho x_k]; a backtracking line search keeps every iterate feasible and T decreasing
(:mod:`planner.timing.jerk_scp`). The QPs go to PIQP (interior point), or to OSQP through
qpsolvers (about ten times slower here: ADMM needs thousands of iterations on these nearly
degenerate vertex-like optima); OSQP also stands in when PIQP fails.

A quadratic x(s) cannot leave rest in finite time (x ~ s^2 gives s ~ e^t), so the two end
intervals are jerk phases s = J t^3 / 6 from and to rest: y_1 = 4 x_1 / (3 h_0), and x_1 is bounded
so that every limit holds along the phase (all terms scale with x_1 or x_1^1.5). Each end
interval is as long as the 1-DoF jerk phase at the local path-parameter limits, so that on a
joint line the grid holds the time-optimal phase exactly.
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np

from planner.errors import SolverError
from planner.limits import Limits
from planner.robot.chain import Payload

MARGIN = 5e-4        # relative margin on every limit inside the QPs
END_TAU = np.linspace(0.0, 1.0, 33)  # samples of each end jerk phase, in its time over its duration [1]


class ConstraintRows:
    """Constraint rows lo <= sum_k vals[r, k] v[cols[r, k]] <= up, each on one interval's four unknowns."""

    def __init__(self, cols: np.ndarray, vals: np.ndarray, lo: np.ndarray, up: np.ndarray):
        self.cols, self.vals, self.lo, self.up = cols, vals, lo, up

    @staticmethod
    def stack(parts: list[ConstraintRows]) -> ConstraintRows:
        return ConstraintRows(*(np.concatenate([getattr(p, k) for p in parts]) for k in ("cols", "vals", "lo", "up")))

    def __matmul__(self, v: np.ndarray) -> np.ndarray:
        return np.einsum("rk,rk->r", self.vals, v[self.cols])

    def take(self, keep: np.ndarray) -> ConstraintRows:
        """The rows where ``keep`` (a mask or indices)."""
        return ConstraintRows(self.cols[keep], self.vals[keep], self.lo[keep], self.up[keep])

    def slack(self, v: np.ndarray) -> np.ndarray:
        """Distance of each row to its nearer bound at v (negative: violated)."""
        r = self @ v
        return np.minimum(self.up - r, r - self.lo)

    def matrix(self, nv: int) -> Any:
        """The rows as a scipy sparse CSR (rows, nv) matrix, explicit zeros kept."""
        import scipy.sparse as sp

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
        self.qp_solver = qp_solver
        self._ldl: tuple[list[float], list[float], list[float]] | None = None  # A A' factored, for ``project``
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
        # jerk points: start, middle and end of each interior interval, just inside it (the path's
        # third derivative jumps at spline knots); then the two end phases' samples (``_end_bound``)
        ivj, fj = np.tile(inner, 3), np.repeat([1e-6, 0.5, 1 - 1e-6], len(inner))
        s_j = s[ivj] + fj * h[ivj]
        s_end = (h[0] * END_TAU**3, s[-1] - h[-1] * END_TAU**3)
        # the path and, under torque bounds, its torque coefficients, each evaluated once on every point
        parts = [s_pts, s_j, *s_end]
        at = np.cumsum([len(u) for u in parts])[:-1]
        s_all = np.concatenate(parts)
        upto = getattr(path, "eval_upto", None)
        d = [np.split(e, at) for e in (upto(s_all, 4) if upto else [path.eval(s_all, o) for o in range(4)])]
        q = d.pop(0)
        if self.tau_max is not None:
            with_tau = [0, 2, 3]  # s_pts and the end phases
            abc = robot.path_torque_coefficients(*(np.concatenate([u[i] for i in with_tau]) for u in (q, d[0], d[1])),
                                                 payload)
            cut = np.cumsum([len(parts[i]) for i in with_tau])[:-1]
            tau_pts, tau_end0, tau_end1 = (tuple(x) for x in zip(*(np.split(c, cut) for c in abc)))
        d1, d2 = d[0][0], d[1][0]
        tiny = 1e-9
        rows = []
        with np.errstate(divide="ignore"):
            xmax = np.min(np.where(np.abs(d1) > tiny, self.v_max**2 / d1**2, np.inf), axis=1)
        fin = np.isfinite(xmax)
        rows.append(ConstraintRows(self.p_cols[fin], self.p_x[fin] / xmax[fin, None], np.zeros(fin.sum()),
                                   np.ones(fin.sum())))
        one = np.ones(len(s_pts))
        for j in np.flatnonzero((np.abs(d1).max(0) + np.abs(d2).max(0)) > tiny).tolist():
            vals = (d2[:, j, None] * self.p_x + 0.5 * d1[:, j, None] * self.p_y) / self.a_max[j]
            rows.append(ConstraintRows(self.p_cols, vals, -one, one))
        if self.tau_max is not None:
            a, b, c = tau_pts
            for j in range(a.shape[1]):
                vals = (b[:, j, None] * self.p_x + 0.5 * a[:, j, None] * self.p_y) / self.tau_max[j]
                rows.append(ConstraintRows(self.p_cols, vals, (-self.tau_max[j] - c[:, j]) / self.tau_max[j],
                                  (self.tau_max[j] - c[:, j]) / self.tau_max[j]))
        if limits.task is not None:
            from planner.timing.jerk_task import joint_box, task_rows

            rows += task_rows(robot, path, s_pts, limits.task, k, self.p_cols, self.p_x, self.p_y,
                               joint_box(d1, d2, self.v_max, self.a_max))
        lin = ConstraintRows.stack(rows)
        self.lin = lin.take(np.abs(lin.vals).max(axis=1) > 0)
        self.j_cols, self.j_x, self.j_y, self.j_z = self._point(ivj, fj)
        self.j1, self.j2, self.j3 = (u[1] for u in d)
        self.jerk_joints = np.flatnonzero(
            (np.abs(self.j1).max(0) + np.abs(self.j2).max(0) + np.abs(self.j3).max(0)) > tiny)
        # equalities: the end jerk phases and the trapezoid rule of each interior quadratic
        cols = np.vstack([self._cols(np.array([0])), self._cols(inner), self._cols(np.array([N - 1]))])
        vals = np.vstack([[0.0, -4 / (3 * h[0]), 0.0, 1.0],
                          np.column_stack([-1 / h[inner], 1 / h[inner], -0.5 * np.ones(N - 2), -0.5 * np.ones(N - 2)]),
                          [4 / (3 * h[-1]), 0.0, 1.0, 0.0]])
        self.eq = ConstraintRows(cols, vals, np.zeros(N), np.zeros(N))
        # bounds: rest at both ends; x >= 0; the end intervals' jerk phases bound x_1 and x_{N-1}
        self.lb = np.concatenate([np.zeros(N + 1), np.full(N + 1, -np.inf)])
        self.ub = np.full(self.nv, np.inf)
        self.lb[[0, N, N + 1, 2 * N + 1]] = self.ub[[0, N, N + 1, 2 * N + 1]] = 0.0
        for e, start in ((2, True), (3, False)):
            torque = None if self.tau_max is None else (tau_end0 if start else tau_end1)
            self.ub[1 if start else N - 1] = self._end_bound(path, robot, start, s_end[e - 2],
                                                              tuple(u[e] for u in d), torque)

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

    def _end_bound(self, path, robot, start: bool, s: np.ndarray, d123: tuple[np.ndarray, ...],
                   torque: tuple[np.ndarray, ...] | None) -> float:
        """Largest x at the inner end of the jerk phase s = J t^3 / 6 from (or to) rest that keeps
        every limit on it. With tau = t / t_1: s_dot = sqrt(x) tau^2, s_ddot = +-(2/3) (x / h) tau,
        s_dddot = (2/9) x^1.5 / h^2, so v^2 and a scale with x, the jerk with x^1.5.

        ``s``: the phase's samples at ``END_TAU``; ``d123``: q', q'', q''' there, each shape (33, n);
        ``torque``: a, b, c of ``torque_coefficients`` there (None without torque bounds)."""
        h = self.h[0] if start else self.h[-1]
        sign = 1.0 if start else -1.0
        tau = END_TAU[:, None]
        d1, d2, d3 = d123
        bounds = []
        with np.errstate(divide="ignore", invalid="ignore"):
            bounds.append(self.v_max**2 / (d1**2 * tau**4))
            bounds.append(self.a_max / np.abs(d2 * tau**4 + sign * d1 * (2 / 3) * tau / h))
            jerk = np.abs(d1 * (2 / 9) / h**2 + sign * 2 * d2 * tau**3 / h + d3 * tau**6)
            bounds.append((self.j_max / jerk) ** (2 / 3))
            if self.tau_max is not None and torque is not None:
                a, b, c = torque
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

    def time_model(self, x: np.ndarray, floor: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
    def jerk_rows(self, xbar: np.ndarray) -> ConstraintRows:
        """|L| <= j (1.5 / sqrt(xb) - 0.5 x / xb^1.5) at every jerk point, two rows per joint, times
        sqrt(xb) / j: (w / j) L + 0.5 x / xb <= 1.5 and (w / j) L - 0.5 x / xb >= -1.5."""
        w, P = np.sqrt(xbar)[:, None], len(xbar)
        tang = 0.5 / xbar[:, None] * self.j_x
        jj = self.jerk_joints
        d1, d2, d3 = (d[:, jj].T[:, :, None] for d in (self.j1, self.j2, self.j3))  # (joints, P, 1)
        L = (d3 * self.j_x + 1.5 * d2 * self.j_y + 0.5 * d1 * self.j_z) * (w / self.j_max[jj][:, None, None])
        vals = np.stack([L + tang, L - tang], axis=1).reshape(-1, 4)  # per joint: the upper rows, the lower rows
        n = 2 * len(jj)
        lo = np.tile(np.concatenate([np.full(P, -np.inf), np.full(P, -1.5)]), len(jj))
        up = np.tile(np.concatenate([np.full(P, 1.5), np.full(P, np.inf)]), len(jj))
        return ConstraintRows(np.tile(self.j_cols, (n, 1)), vals, lo, up)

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
        """The nearest profile satisfying the equalities exactly (QP solutions hold them to ~1e-9):
        v - A' (A A')^-1 A v, with A A' tridiagonal (neighbouring intervals share two unknowns, x and y at
        their common grid point), factored once as L D L'."""
        eq = self.eq
        if self._ldl is None:
            if not np.array_equal(eq.cols[:-1, [1, 3]], eq.cols[1:, [0, 2]]):
                raise ValueError("project: equality rows that do not chain interval by interval")
            diag = np.einsum("rk,rk->r", eq.vals, eq.vals)
            off = eq.vals[:-1, 1] * eq.vals[1:, 0] + eq.vals[:-1, 3] * eq.vals[1:, 2]
            self._ldl = _ldl_tridiagonal(diag, off)
        lo, d, of = self._ldl
        w = _solve_ldl(lo, d, of, eq @ v)
        return v - np.bincount(eq.cols.ravel(), (eq.vals * w[:, None]).ravel(), self.nv)

    def worst(self, v: np.ndarray) -> float:
        """Largest constraint ratio of the discretised (not linearised) problem; <= 1 is feasible."""
        r = self.lin @ v
        lin = np.max(np.maximum(r - self.lin.up, self.lin.lo - r)) + 1.0
        jer = float(self.jerk_ratio(v).max()) if len(self.jerk_joints) else 0.0
        N = self.N
        bnd = max(v[1] / self.ub[1], v[N - 1] / self.ub[N - 1])
        neg = -min(0.0, float(v[: N + 1].min())) / max(1e-300, float(v[: N + 1].max()))
        return float(max(lin, jer, bnd, 1.0 + neg))


def _ldl_tridiagonal(diag: np.ndarray, off: np.ndarray) -> tuple[list[float], list[float], list[float]]:
    """L D L' of the symmetric positive definite tridiagonal matrix with ``diag`` and ``off`` beside it:
    the sub-diagonal of the unit lower L, the pivots D, and ``off``. Shapes (n,), (n - 1,)."""
    dg, of = diag.tolist(), off.tolist()  # plain floats: a sweep over ~100 rows, cheaper than numpy
    d, lo = [dg[0]] * len(dg), [0.0] * len(dg)
    for i in range(1, len(dg)):
        lo[i] = of[i - 1] / d[i - 1]
        d[i] = dg[i] - lo[i] * of[i - 1]
    return lo, d, of


def _solve_ldl(lo: list[float], d: list[float], of: list[float], b: np.ndarray) -> np.ndarray:
    """x with (L D L') x = b, from ``_ldl_tridiagonal``."""
    y = b.tolist()
    n = len(y)
    for i in range(1, n):
        y[i] -= lo[i] * y[i - 1]
    y[n - 1] /= d[n - 1]
    for i in range(n - 2, -1, -1):
        y[i] = y[i] / d[i] - lo[i + 1] * y[i + 1]
    return np.array(y)

