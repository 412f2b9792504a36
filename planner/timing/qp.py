"""Quadratic-program back ends for the profile optimisation of ``topp_jerk``: PIQP and OSQP.

PIQP (Schwan et al., "PIQP: A Proximal Interior-Point Quadratic Programming Solver", CDC 2023)
through CasADi's ``conic`` interface, which releases the GIL while it solves (PIQP's own Python
module does not: in a dask worker's threads it stalls the other problems); OSQP (Stellato et al.,
Math. Prog. Comp. 2020) through qpsolvers.
One adapter, as qpsolvers keeps one per solver. Matrices come as scipy sparse or as ``Csc`` arrays built
in numpy (``topp_jerk``'s, which skip scipy's sparse arithmetic); ``scipy.sparse`` is imported on first use.
"""

from __future__ import annotations

import warnings
from typing import Any, NamedTuple

import numpy as np

from planner.errors import SolverError

SOLVERS = ("piqp", "osqp")


class Csc(NamedTuple):
    """A sparse matrix in compressed-column form (scipy's CSC layout, rows increasing in each column).

    Built in numpy from triplets, so that a QP reaches CasADi without scipy's sparse arithmetic
    (most of a small QP's cost when it goes through scipy, as ``topp_jerk``'s do).
    """

    shape: tuple[int, int]
    indptr: np.ndarray
    indices: np.ndarray
    data: np.ndarray

    @staticmethod
    def from_coo(shape: tuple[int, int], rows: np.ndarray, cols: np.ndarray, vals: np.ndarray) -> Csc:
        """The matrix with ``vals[k]`` at (``rows[k]``, ``cols[k]``); no (row, column) twice, explicit zeros kept."""
        rows, cols = np.asarray(rows, np.int64), np.asarray(cols, np.int64)
        order = np.lexsort((rows, cols))
        indptr = np.zeros(shape[1] + 1, np.int64)
        np.cumsum(np.bincount(cols, minlength=shape[1]), out=indptr[1:])
        return Csc(shape, indptr, rows[order], np.asarray(vals, float)[order])

    def coo(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows, columns and values of the stored entries."""
        return self.indices, np.repeat(np.arange(self.shape[1]), np.diff(self.indptr)), self.data

    def scipy(self) -> Any:
        import scipy.sparse as sp

        return sp.csc_matrix((self.data, self.indices, self.indptr), shape=self.shape)


def _coo(M: Any) -> tuple[tuple[int, int], np.ndarray, np.ndarray, np.ndarray]:
    """Shape, rows, columns and values of a ``Csc`` or scipy sparse matrix (explicit zeros kept)."""
    if isinstance(M, Csc):
        return (M.shape, *M.coo())
    C = M.tocoo()
    return C.shape, C.row, C.col, C.data


def solve_qp(solver: str, P: Any, q: np.ndarray, A: Any, b: np.ndarray, G: Any, h_lo: np.ndarray,
             h_up: np.ndarray, lb: np.ndarray, ub: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """min 1/2 v'Pv + q'v s.t. A v = b, h_lo <= G v <= h_up, lb <= v <= ub (PIQP's own form).

    Args:
        solver: "piqp" (interior point) or "osqp" (ADMM, through qpsolvers).
        P: The upper triangle of the symmetric cost matrix, a ``Csc`` or scipy sparse matrix. Shape (n, n).
        q: Linear cost. Shape (n,).
        A, b: Equality rows (``Csc`` or scipy sparse) and their values. Shapes (me, n), (me,).
        G, h_lo, h_up: Inequality rows (``Csc`` or scipy sparse) and their bounds (+-inf where absent).
            Shapes (mi, n), (mi,), (mi,).
        lb, ub: Variable bounds (+-inf where absent). Shape (n,).
        x0: Initial guess (OSQP only; an interior-point method starts its own way). Shape (n,).

    Raises:
        SolverError: the back end failed, or the name is not one of ``SOLVERS``.
    """
    if solver == "piqp":
        return _piqp(P, q, A, b, G, h_lo, h_up, lb, ub)
    if solver == "osqp":
        P, A, G = (M.scipy() if isinstance(M, Csc) else M for M in (P, A, G))
        return _osqp(P, q, A, b, G, h_lo, h_up, lb, ub, x0)
    raise SolverError(f"QP solver '{solver}' does not exist. Available: {', '.join(SOLVERS)}")


def _piqp(P, q, A, b, G, h_lo, h_up, lb, ub) -> np.ndarray:
    import casadi as ca

    (n, _), r, c, v = _coo(P)
    off = r != c  # the lower triangle mirrors the upper one
    H = Csc.from_coo((n, n), np.concatenate([r, c[off]]), np.concatenate([c, r[off]]), np.concatenate([v, v[off]]))
    (me, _), ra, ca_, va = _coo(A)
    (mi, _), rg, cg, vg = _coo(G)
    M = Csc.from_coo((me + mi, n), np.concatenate([ra, rg + me]), np.concatenate([ca_, cg]), np.concatenate([va, vg]))
    Hd, Md = _dm(H), _dm(M)
    try:
        S = ca.conic("topp_jerk_qp", "piqp", {"h": Hd.sparsity(), "a": Md.sparsity()},
                     {"error_on_fail": False, "verbose": False})
        r = S(h=Hd, g=q, a=Md, lba=np.concatenate([b, h_lo]), uba=np.concatenate([b, h_up]), lbx=lb, ubx=ub)
    except RuntimeError as e:
        raise SolverError(f"QP solver PIQP failed: {e}") from e
    x = np.array(r["x"]).ravel()
    if not S.stats().get("success", False) or not np.all(np.isfinite(x)):
        raise SolverError(f"QP solver PIQP returned {S.stats().get('return_status')}")
    return x


def _dm(M: Csc):
    """A ``Csc`` matrix as a CasADi DM with the same sparsity (explicit zeros kept)."""
    import casadi as ca

    sp = ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist())
    return ca.DM(sp, M.data.tolist())


def _osqp(P, q, A, b, G, h_lo, h_up, lb, ub, x0) -> np.ndarray:
    import qpsolvers  # OSQP through qpsolvers loads jinja2 and every solver adapter: only when asked for
    import scipy.sparse as sp

    P = (P + P.T - sp.diags(P.diagonal())).tocsc()
    G = sp.csr_matrix(G)
    has_up, has_lo = np.isfinite(h_up), np.isfinite(h_lo)
    Gi = sp.vstack([G[has_up], -G[has_lo]]).tocsc()
    problem = qpsolvers.Problem(P, q, Gi, np.concatenate([h_up[has_up], -h_lo[has_lo]]), A, b, lb, ub)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sol = qpsolvers.solve_problem(problem, solver="osqp", initvals=x0, eps_abs=1e-5, eps_rel=1e-5,
                                          polish=True, max_iter=8000, verbose=False)
    except Exception as e:  # OSQP raises ValueError / RuntimeError on bad data
        raise SolverError(f"QP solver OSQP failed: {e}") from e
    if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
        raise SolverError(f"QP solver OSQP returned {sol.extras['info'].status if sol.extras else 'no solution'}")
    return sol.x
