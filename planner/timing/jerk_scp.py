"""Sequential convex programming on ``topp_jerk``'s profile problem (:mod:`planner.timing.jerk_profile`).

The scheme of Debrouwere et al., "Time-Optimal Path Following for Robots With Convex-Concave
Constraints Using Sequential Convex Programming", IEEE T-RO 29(6), 2013, §IV: each convex subproblem
takes the travel time to second order about the current profile, keeps the jerk rows' tangents
(an inner approximation) and a trust region x in [x_k / rho, rho x_k]; a backtracking line search
keeps every iterate feasible and the duration decreasing. The start is TOPPRA's profile (Pham &
Pham, T-RO 2018) under the constant-speed jerk bound.

Each QP is solved on a working set: the rows within ``WORKING_SLACK`` of their bounds at the
current profile, then every row the solution comes near is added and the QP solved again. When
no row outside the set is violated the solution is the full QP's (a relaxation's optimum that is
feasible for the full problem is its optimum); after ``WORKING_ROUNDS`` the full QP is solved.
Most rows (jerk at three points per interval, acceleration and torque at two, per joint) are far
from their bounds, and the interior-point cost grows with the rows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from planner import deadline
from planner.errors import SolverError
from planner.limits import Limits
from planner.timing.jerk_profile import MARGIN, ConstraintRows, JerkProfile
from planner.timing.qp import Csc, solve_qp

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath

MAX_ITER = 40
REL_TOL = 2e-3       # stop when an iteration improves the duration by less than this share (the next gains
                     # < 1e-5 on the M problems: the iteration converges superlinearly near the optimum)
START_RATIO = 10.0   # trust region of the first QP: x within [x0 / 10, 10 x0] of the guess
WORKING_SLACK = (0.3, 0.05)  # rows in the working set: scaled slack below this (first QP, later QPs)
NEAR_SLACK = 0.02    # rows added to the working set: scaled slack below this at the QP's solution
VIOLATED = 1e-8      # a row left out counts as violated beyond this (scaled; PIQP's own tolerance)
WORKING_ROUNDS = 4


def start_profile(prof: JerkProfile, path: GeometricPath, limits: Limits, x_toppra: np.ndarray) -> np.ndarray:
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
                     max_iter: int = MAX_ITER, rel_tol: float = REL_TOL) -> tuple[np.ndarray, dict]:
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
            first = _solve_qp(prof, v_k, v_k, floor, 0.1, rho, slack=WORKING_SLACK[0])
            v = _restore(prof, prof.project(first), tol)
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


def _solve_qp(prof: JerkProfile, v_lin: np.ndarray, v_k: np.ndarray, floor: float, mu: float, rho: float,
              beta: float = 1.0, slack: float = WORKING_SLACK[1]) -> np.ndarray:
    """One convex subproblem about v_k, the jerk bound linearised about v_lin.

    Variables are scaled by the current profile (x ~ X, x' ~ max(|x'_k|, X / distance to the
    nearer end)) and rows by their largest coefficient. Objective: the second-order model of
    T / T_k, its curvature weighted by beta <= 1, plus (mu / N) |x / X - x_k / X|^2, which keeps
    the QP strongly convex; x stays within [x_k / rho, rho x_k] at the interior grid points.
    The rows start from those within ``slack`` (scaled) of a bound at v_k (see the module).
    """
    N = prof.N
    x_k = v_k[: N + 1]
    g, hd, ho = prof.time_model(x_k, floor)
    X = np.maximum(x_k, max(floor, 1e-6 * x_k.max()))
    dist = np.maximum(np.minimum(prof.s, prof.s[-1] - prof.s), np.concatenate([prof.h[:1], prof.h]))
    dv = np.concatenate([X, np.maximum(np.abs(v_k[N + 1:]), X / dist)])
    T_k = prof.duration(np.maximum(x_k, floor))
    diag = np.concatenate([beta * X**2 * hd / T_k + mu / N, np.full(N + 1, 1e-6 / N)])
    off = beta * X[:-1] * X[1:] * ho / T_k  # (x_i, x_i+1); the y block is diagonal
    vs = v_k / dv
    Pv = diag * vs
    Pv[:N] += off * vs[1 : N + 1]
    Pv[1 : N + 1] += off * vs[:N]
    q = np.concatenate([g * X / T_k, np.zeros(N + 1)]) - Pv
    rows = ConstraintRows.stack([prof.lin, prof.jerk_rows(np.maximum(prof.jerk_x(v_lin), floor))])
    rows, eq = (_scaled(r, dv) for r in (rows, prof.eq))
    lb, ub = prof.lb / dv, prof.ub / dv
    if np.isfinite(rho):
        inner = np.arange(1, N)
        lb[inner] = np.minimum(1.0 / rho, ub[inner])
        ub[inner] = np.minimum(ub[inner], rho)
    qp = (_upper_band(diag, off), q, _csc(eq, prof.nv), eq.lo)
    try:
        return _working_set(prof.qp_solver, qp, rows, lb, ub, vs, slack) * dv
    except SolverError as e:
        if prof.qp_solver == "osqp" or "INFEASIBLE" in str(e).upper():  # OSQP would not do better
            raise
        # OSQP stands in for a numerical failure
        return solve_qp("osqp", *qp, _csc(rows, prof.nv), rows.lo, rows.up, lb, ub, vs) * dv


def _csc(rows: ConstraintRows, nv: int) -> Csc:
    """The rows as a (rows, nv) sparse matrix, explicit zeros kept (each row's four columns are distinct)."""
    return Csc.from_rows(rows.cols, rows.vals, nv)


def _scaled(rows: ConstraintRows, dv: np.ndarray) -> ConstraintRows:
    """The rows in the variables v / dv, each divided by its largest coefficient."""
    vals = rows.vals * dv[rows.cols]
    rn = np.abs(vals).max(axis=1)
    return ConstraintRows(rows.cols, vals / rn[:, None], rows.lo / rn, rows.up / rn)


def _upper_band(diag: np.ndarray, off: np.ndarray) -> Csc:
    """The upper triangle of the symmetric matrix with ``diag`` and, from (0, 1) on, ``off`` beside it.
    Shapes (n,), (m,) with m < n."""
    n, m = len(diag), len(off)
    i, j = np.arange(n), np.arange(m)
    return Csc.from_coo((n, n), np.concatenate([i, j]), np.concatenate([i, j + 1]), np.concatenate([diag, off]))


def _working_set(solver: str, qp: tuple[Any, np.ndarray, Any, np.ndarray], rows: ConstraintRows, lb: np.ndarray,
                 ub: np.ndarray, v: np.ndarray, slack: float) -> np.ndarray:
    """The QP's solution over every inequality row, solved on the rows within ``slack`` of a bound at v;
    while a row left out is violated, the rows a solution comes within ``NEAR_SLACK`` of join. The full
    QP after ``WORKING_ROUNDS``. ``qp``: the upper triangle of P, q, the equality rows and values."""
    nv = len(v)
    live = rows.slack(v) < slack
    for _ in range(WORKING_ROUNDS):
        part = rows.take(live)
        x = solve_qp(solver, *qp, _csc(part, nv), part.lo, part.up, lb, ub, v)
        gap = rows.slack(x)
        if not np.any(~live & (gap < -VIOLATED)):
            return x
        live |= gap < NEAR_SLACK
    return solve_qp(solver, *qp, _csc(rows, nv), rows.lo, rows.up, lb, ub, v)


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
