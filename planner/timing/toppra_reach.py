"""TOPP-RA's two passes with every stage's linear program solved in closed form.

Pham & Pham (IEEE T-RO 2018, §III) compute the controllable sets K_i backwards, each the largest
x = s_dot^2 at stage i from which some u = s_ddot reaches K_{i+1} through x + 2 h_i u, then go forwards
with the greatest admissible u. toppra solves these two-variable programs one stage at a time in
Python around a Cython Seidel solver, which costs about 0.1 ms a grid point. Here the constraint rows
A u + B x + C <= 0 of every stage (toppra's canonical form F (a u + b x + c) <= g, its Interpolation
rows included) are reduced by Fourier-Motzkin elimination of u (Dantzig & Eaves, J. Comb. Theory A
1973), vectorised over the whole grid. What is left per stage is a bound independent of K_{i+1} and
a few lines x <= c0 + c1 x_{i+1}^max: the backward pass is a scalar recursion, the forward pass a
minimum over the rows that bound u from above. The programs and their solutions are the same as
toppra's, without its solver's tolerances.

Rest-to-rest only, and only where (x, u) = (0, 0) satisfies every row (the arm can stand still on
the path: the callers check gravity and the liquid's tilt at rest first); :func:`solve` returns None
otherwise, for the caller to fall back on toppra itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

_TINY = 1e-12  # |A| below this (relative to the row's size) makes a row a bound on x alone


def stage_rows(constraints: Sequence[Any], path: Any,
               grid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every constraint's rows A u + B x + C <= 0 per grid point, and the upper bound on x.

    Args:
        constraints: toppra ``LinearConstraint`` objects (canonical, any discretisation).
        path: The toppra geometric path they are evaluated on.
        grid: Path positions of the stages. Shape (N + 1,).

    Returns:
        A, B, C, each (N + 1, R), and x_max (N + 1,) (``inf`` where unbounded).
    """
    n = len(grid)
    As, Bs, Cs = [], [], []
    x_hi = np.full(n, np.inf)
    for con in constraints:
        a, b, c, F, g, ubound, xbound = con.compute_constraint_params(path, grid)
        if a is not None:
            if F.ndim == 2:
                As.append(a @ F.T)
                Bs.append(b @ F.T)
                Cs.append(c @ F.T - g)
            else:
                As.append(np.einsum("nkm,nm->nk", F, a))
                Bs.append(np.einsum("nkm,nm->nk", F, b))
                Cs.append(np.einsum("nkm,nm->nk", F, c) - g)
        if ubound is not None:
            ub = np.asarray(ubound, float)
            As.append(np.column_stack([-np.ones(n), np.ones(n)]))
            Bs.append(np.zeros((n, 2)))
            Cs.append(np.column_stack([ub[:, 0], -ub[:, 1]]))
        if xbound is not None:
            xb = np.asarray(xbound, float)
            x_hi = np.minimum(x_hi, xb[:, 1])
            As.append(np.zeros((n, 1)))  # a lower bound on x as the row -x + x_lo <= 0
            Bs.append(-np.ones((n, 1)))
            Cs.append(xb[:, :1])
    if not As:
        z = np.zeros((n, 0))
        return z, z, z, x_hi
    return np.hstack(As), np.hstack(Bs), np.hstack(Cs), x_hi


MAX_SD = 1e8  # toppra's cap on s_dot where no joint moves (its JVEL_MAXSD)


def velocity_x_max(dq: np.ndarray, v_max: np.ndarray) -> np.ndarray:
    """Upper bound on x = s_dot^2 from |q'_j| s_dot <= v_max_j per grid point. Shape (N + 1,).

    toppra's ``JointVelocityConstraint`` bound, computed in double precision (toppra's Cython
    rounds s_dot_max to single precision, up to 6e-8 relative, in either direction).
    """
    with np.errstate(divide="ignore"):
        sd = np.min(np.where(dq != 0.0, v_max / np.abs(dq), MAX_SD), axis=1, initial=MAX_SD)
    return sd**2


def box_rows(a: np.ndarray, b: np.ndarray, c: np.ndarray,
             limit: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows A u + B x + C <= 0 of |a u + b x + c| <= limit at every grid point (each array (N + 1, n))."""
    return np.hstack([a, -a]), np.hstack([b, -b]), np.hstack([c - limit, -c - limit])


def interpolated(A: np.ndarray, B: np.ndarray, C: np.ndarray,
                 grid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pointwise rows in toppra's Interpolation discretisation: each stage's rows, and the next grid
    point's rows with x_{i+1} = x_i + 2 h_i u_i (the last stage repeats its own), as toppra's
    ``canlinear_colloc_to_interpolate`` does.

    Args:
        A, B, C: Rows A u + B x + C <= 0 at every grid point, each (N + 1, R).
        grid: Path positions. Shape (N + 1,).

    Returns:
        A, B, C of shape (N + 1, 2 R).
    """
    h = np.diff(grid)[:, None]
    An, Bn, Cn = A.copy(), B.copy(), C.copy()
    An[:-1] = A[1:] + 2 * h * B[1:]
    Bn[:-1], Cn[:-1] = B[1:], C[1:]
    return np.hstack([A, An]), np.hstack([B, Bn]), np.hstack([C, Cn])


def solve(A: np.ndarray, B: np.ndarray, C: np.ndarray, x_hi: np.ndarray, grid: np.ndarray) -> np.ndarray | None:
    """The time-optimal s_dot at every grid point, at rest at both ends; None outside this module's scope.

    Args:
        A, B, C: Rows A u + B x + C <= 0 of every stage, shape (N + 1, R) (:func:`stage_rows`).
        x_hi: Upper bound on x = s_dot^2 per stage. Shape (N + 1,).
        grid: Path positions, increasing. Shape (N + 1,).

    Returns:
        s_dot at the grid points, shape (N + 1,), or None where (x, u) = (0, 0) violates a row
        (toppra's general solver is needed) or a number is not finite.
    """
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(C))):
        return None
    if np.any(C > 0.0) or np.any(x_hi < 0.0):
        return None
    N = len(grid) - 1
    h = np.diff(grid)
    scale = np.maximum(np.abs(B), np.abs(C)) + 1.0
    up = A > _TINY * scale    # rows that bound u from above: u <= P x + Q
    lo = A < -_TINY * scale   # ... from below: u >= P x + Q
    flat = ~(up | lo)         # bounds on x alone: B x + C <= 0
    with np.errstate(divide="ignore", invalid="ignore"):
        x0 = np.minimum(np.minimum(x_hi, BIG), np.min(np.where(flat & (B > 0), -C / B, BIG), axis=1, initial=BIG))
        P = np.where(up | lo, -B / A, 0.0)
        Q = np.where(up | lo, -C / A, 0.0)
        # the lower row u >= -x / (2 h) (x_{i+1} >= 0); none at the last stage
        PL = np.column_stack([np.where(lo, P, 0.0), np.append(-0.5 / h, 0.0)])
        QL = np.column_stack([np.where(lo, Q, -BIG), np.zeros(N + 1)])
        PU, QU = np.where(up, P, 0.0), np.where(up, Q, BIG)
        S = _static_max(PL, QL, PU, QU, x0)
        if S is None:
            return None
        # each lower row against x + 2h u <= X_{i+1}: x <= c0 + c1 X_{i+1}, from (2h B - A) x + 2h C - A X <= 0
        beta = 2 * h[:, None] * B[:-1] - A[:-1]
        ok = lo[:-1] & (beta > 0)
        c1 = np.where(ok, -A[:-1] / beta, 0.0)
        c0 = np.where(ok, -2 * h[:, None] * C[:-1] / beta, BIG)
    X = _backward(S, c0, c1)
    x = _forward(X, PU[:-1], QU[:-1], h)
    if x is None or not np.all(np.isfinite(x)):
        return None
    return np.sqrt(x)


BIG = 1e30  # stands for an unbounded x or u


def _static_max(PL, QL, PU, QU, x0: np.ndarray, iterations: int = 60) -> np.ndarray | None:
    """Largest x <= x0 per stage with max_r (PL x + QL) <= min_s (PU x + QU), by Newton steps on the gap.

    The gap g(x) = min_s U_s(x) - max_r L_r(x) is concave and piecewise linear with g(0) >= 0; the line
    of the pair active at x lies above g, so its root is an upper bound, and these roots fall to the
    right end of {g >= 0} in a few steps. None if they have not settled after ``iterations``.
    """
    x = x0.copy()
    rows = np.arange(len(x))
    for _ in range(iterations):
        L = PL * x[:, None] + QL
        U = PU * x[:, None] + QU
        r, s = np.argmax(L, axis=1), np.argmin(U, axis=1)
        gap = U[rows, s] - L[rows, r]
        bad = gap < -1e-12 * np.maximum(np.abs(U[rows, s]), 1.0)
        if not bad.any():
            return np.maximum(x, 0.0)
        slope = PU[rows, s] - PL[rows, r]
        with np.errstate(divide="ignore", invalid="ignore"):
            root = (QL[rows, r] - QU[rows, s]) / slope
        x = np.where(bad, np.clip(root, 0.0, x), x)
    return None


def _envelope_rows(V0: np.ndarray, V1: np.ndarray, w0: np.ndarray, w1: np.ndarray,
                   *values: np.ndarray) -> tuple[list[int], list[list[float]]]:
    """The lines that can be the lowest on an interval, per stage, as flat lists of their ``values``.

    Line k of stage i takes the values V0[i, k] and V1[i, k] at the interval's ends, the competitor
    line w0[i], w1[i]. A line at or above another one at both ends is at or above it everywhere
    between: those dominated by the competitor or by the line lowest at either end are dropped.

    Returns:
        ``starts`` (N + 1,): stage i's lines are entries starts[i]:starts[i + 1] of each list.
    """
    rows = np.arange(len(V0))
    j0, j1 = np.argmin(V0, axis=1), np.argmin(V1, axis=1)
    keep = (V0 < w0[:, None]) | (V1 < w1[:, None])
    for j in (j0, j1):
        d0, d1 = V0[rows, j][:, None], V1[rows, j][:, None]
        beaten = (d0 <= V0) & (d1 <= V1)
        beaten[rows, j] = False
        keep &= ~beaten
    i, r = np.nonzero(keep)
    starts = np.searchsorted(i, np.arange(len(V0) + 1)).tolist()
    return starts, [v[i, r].tolist() for v in values]


def _backward(S: np.ndarray, c0: np.ndarray, c1: np.ndarray) -> np.ndarray:
    """X_N = 0, X_i = min(S_i, min_r c0_ir + c1_ir X_{i+1}): the controllable sets' upper ends.

    Only the lines that can be lowest on X_{i+1} in [0, S_{i+1}] enter the loop (plain Python: few).
    """
    N = len(S) - 1
    top = S[1:]
    with np.errstate(invalid="ignore"):
        starts, (a0, a1) = _envelope_rows(c0, c0 + c1 * top[:, None], S[:-1], S[:-1], c0, c1)
    Sl = S.tolist()
    X = [0.0] * (N + 1)
    Xn = 0.0
    for i in range(N - 1, -1, -1):
        xi = Sl[i]
        for k in range(starts[i], starts[i + 1]):
            v = a0[k] + a1[k] * Xn
            if v < xi:
                xi = v
        X[i] = Xn = xi
    return np.array(X)


def _forward(X: np.ndarray, P: np.ndarray, Q: np.ndarray, h: np.ndarray) -> np.ndarray:
    """x_0 = 0, then the greatest u of every stage that stays in the controllable set.

    Only the rows u <= P x + Q that can be lowest on x in [0, X_i], the line (X_{i+1} - x) / (2 h_i)
    included, enter the loop.
    """
    N = len(h)
    Xi, X1, hh = X[:-1], X[1:], 2 * h
    with np.errstate(invalid="ignore"):
        starts, (pl, ql) = _envelope_rows(Q, P * Xi[:, None] + Q, X1 / hh, (X1 - Xi) / hh, P, Q)
    Xl, hl = X.tolist(), hh.tolist()
    x = [0.0] * (N + 1)
    xi = 0.0
    for i in range(N):
        Xn = Xl[i + 1]
        u = (Xn - xi) / hl[i]
        for k in range(starts[i], starts[i + 1]):
            v = pl[k] * xi + ql[k]
            if v < u:
                u = v
        xi = xi + hl[i] * u
        xi = 0.0 if xi < 0.0 else Xn if xi > Xn else xi
        x[i + 1] = xi
    return np.array(x)


__all__ = ["box_rows", "interpolated", "solve", "stage_rows", "velocity_x_max"]
