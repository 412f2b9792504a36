"""Quadratic-program back ends for the profile optimisation of ``topp_jerk``: PIQP and OSQP.

PIQP (Schwan et al., "PIQP: A Proximal Interior-Point Quadratic Programming Solver", CDC 2023)
through CasADi's ``conic`` interface, which releases the GIL while it solves (PIQP's own Python
module does not: in a dask worker's threads it stalls the other problems); OSQP (Stellato et al.,
Math. Prog. Comp. 2020) through qpsolvers.
One adapter, as qpsolvers keeps one per solver. Matrices come as scipy sparse or as ``Csc`` arrays built
in numpy (``topp_jerk``'s, which skip scipy's sparse arithmetic); ``scipy.sparse`` is imported on first use.
"""

from __future__ import annotations

import threading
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
        return Csc._sorted(shape, rows, cols, np.asarray(vals, float), np.lexsort((rows, cols)))

    @staticmethod
    def from_rows(cols: np.ndarray, vals: np.ndarray, n_cols: int) -> Csc:
        """The (m, ``n_cols``) matrix whose row r holds ``vals[r, k]`` in column ``cols[r, k]`` (distinct in a row).
        Shapes (m, k)."""
        m, k = cols.shape
        c = cols.ravel().astype(np.int64)
        # row-major entries: a stable sort keeps rows increasing within each column; on 16-bit keys numpy's
        # stable sort is a radix sort (5x faster than on int64, the same permutation)
        key = c.astype(np.int16) if n_cols <= np.iinfo(np.int16).max else c
        order = np.argsort(key, kind="stable")
        return Csc._sorted((m, n_cols), np.repeat(np.arange(m), k), c, vals.ravel(), order)

    @staticmethod
    def _sorted(shape, rows, cols, vals, order) -> Csc:
        indptr = np.zeros(shape[1] + 1, np.int64)
        np.cumsum(np.bincount(cols, minlength=shape[1]), out=indptr[1:])
        return Csc(shape, indptr, rows[order], vals[order])

    def vstack(self, below: Csc) -> Csc:
        """This matrix with ``below``'s rows under it (the same number of columns)."""
        n_top, n = self.shape
        na, nb = np.diff(self.indptr), np.diff(below.indptr)
        indptr = np.zeros(n + 1, np.int64)
        np.cumsum(na + nb, out=indptr[1:])
        ca, cb = np.repeat(np.arange(n), na), np.repeat(np.arange(n), nb)
        pa = indptr[ca] + np.arange(len(ca)) - self.indptr[ca]
        pb = indptr[cb] + na[cb] + np.arange(len(cb)) - below.indptr[cb]
        indices, data = np.empty(indptr[-1], np.int64), np.empty(indptr[-1])
        indices[pa], indices[pb] = self.indices, below.indices + n_top
        data[pa], data[pb] = self.data, below.data
        return Csc((n_top + below.shape[0], n), indptr, indices, data)

    def coo(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows, columns and values of the stored entries."""
        return self.indices, np.repeat(np.arange(self.shape[1]), np.diff(self.indptr)), self.data

    def scipy(self) -> Any:
        import scipy.sparse as sp

        return sp.csc_matrix((self.data, self.indices, self.indptr), shape=self.shape)


def _csc(M: Any) -> Csc:
    """A ``Csc`` or scipy sparse matrix as a ``Csc`` (explicit zeros kept)."""
    if isinstance(M, Csc):
        return M
    C = M.tocsc()
    C.sort_indices()
    return Csc(C.shape, C.indptr.astype(np.int64), C.indices.astype(np.int64), C.data.astype(float))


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
    """PIQP through CasADi's ``conic``, the values handed over as numpy buffers (``casadi.FunctionBuffer``:
    no element-by-element conversion to ``DM``; the solve releases the GIL either way)."""
    import casadi as ca

    (n, _), r, c, v = _coo(P)
    off = r != c  # the lower triangle mirrors the upper one
    H = Csc.from_coo((n, n), np.concatenate([r, c[off]]), np.concatenate([c, r[off]]), np.concatenate([v, v[off]]))
    M = _csc(A).vstack(_csc(G))
    args = [H.data, q, M.data, np.concatenate([b, h_lo]), np.concatenate([b, h_up]), lb, ub]
    x = np.empty(n)
    try:
        S = ca.conic("topp_jerk_qp", "piqp", {"h": _sparsity(H), "a": _sparsity(M)},
                     {"error_on_fail": False, "verbose": False})
        buffer, evaluate = S.buffer()  # one per call: a buffer holds work vectors, not to be shared by threads
        flat = [np.ascontiguousarray(a, float) for a in args]  # kept alive until the call returns
        for i, a in enumerate(flat):
            buffer.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]  # SWIG takes (buffer, size) as one
        buffer.set_res(0, memoryview(x))  # type: ignore[call-arg, arg-type]
        evaluate()
        stats = buffer.stats()
    except RuntimeError as e:
        raise SolverError(f"QP solver PIQP failed: {e}") from e
    if not stats.get("success", False) or not np.all(np.isfinite(x)):
        raise SolverError(f"QP solver PIQP returned {stats.get('return_status')}")
    return x


_SPARSITY: dict[tuple, Any] = {}  # the last few CasADi sparsity patterns (a profile's cost matrix recurs)
_SPARSITY_LOCK = threading.Lock()


def _sparsity(M: Csc):
    """The CasADi Sparsity of a ``Csc`` matrix, explicit zeros kept; the last 16 are reused."""
    import casadi as ca

    key = (M.shape, M.indptr.tobytes(), M.indices.tobytes())
    with _SPARSITY_LOCK:
        if key in _SPARSITY:
            return _SPARSITY[key]
    sp = ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist())
    with _SPARSITY_LOCK:
        _SPARSITY[key] = sp
        while len(_SPARSITY) > 16:
            _SPARSITY.pop(next(iter(_SPARSITY)))
    return sp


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
