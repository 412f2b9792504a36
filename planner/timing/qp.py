"""Quadratic-program back ends for the profile optimisation of ``topp_jerk``: PIQP and OSQP.

PIQP (Schwan et al., "PIQP: A Proximal Interior-Point Quadratic Programming Solver", CDC 2023)
comes with CasADi's ``conic`` interface; OSQP (Stellato et al., Math. Prog. Comp. 2020) through
qpsolvers. One adapter, as qpsolvers keeps one per solver.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse as sp

from planner.errors import SolverError


def solve_qp(solver: str, P: sp.csc_matrix, q: np.ndarray, A: sp.csc_matrix, lo: np.ndarray, up: np.ndarray,
             lb: np.ndarray, ub: np.ndarray, x0: np.ndarray, cache=None) -> np.ndarray:
    """min 1/2 v'Pv + q'v s.t. lo <= A v <= up, lb <= v <= ub.

    With PIQP (interior point, through CasADi's ``conic``; its solver object kept on ``cache``,
    reused while the sparsity is the same) or OSQP (ADMM, through qpsolvers). Back-end failures
    become :class:`~planner.errors.SolverError`.
    """
    A = sp.csc_matrix(A)
    if solver == "piqp":
        import casadi as ca

        Hd, Ad = _dm(P), _dm(A)
        key = (Hd.nnz(), Ad.nnz(), A.shape)
        try:
            if cache is None or getattr(cache, "_conic", None) is None or cache._conic[0] != key:
                S = ca.conic("topp_jerk_qp", "piqp", {"h": Hd.sparsity(), "a": Ad.sparsity()},
                             {"error_on_fail": False, "verbose": False})
                if cache is not None:
                    cache._conic = (key, S)
            else:
                S = cache._conic[1]
            r = S(h=Hd, g=q, a=Ad, lba=lo, uba=up, lbx=lb, ubx=ub, x0=x0)
        except RuntimeError as e:
            raise SolverError(f"QP solver PIQP failed: {e}") from e
        x = np.array(r["x"]).ravel()
        if not S.stats().get("success", False) or not np.all(np.isfinite(x)):
            raise SolverError(f"QP solver PIQP returned {S.stats().get('return_status')}")
        return x
    if solver != "osqp":
        raise SolverError(f"QP solver '{solver}' does not exist. Available: piqp, osqp")
    import qpsolvers  # OSQP through qpsolvers loads jinja2 and every solver adapter: only when asked for

    eq = lo == up
    has_up, has_lo = ~eq & np.isfinite(up), ~eq & np.isfinite(lo)
    A = A.tocsr()
    G = sp.vstack([A[has_up], -A[has_lo]]).tocsc()
    problem = qpsolvers.Problem(P, q, G, np.concatenate([up[has_up], -lo[has_lo]]), A[eq].tocsc(), lo[eq], lb, ub)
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


def _dm(M):
    """A scipy sparse matrix as a CasADi DM with the same sparsity (explicit zeros kept)."""
    import casadi as ca

    M = sp.csc_matrix(M)
    M.sort_indices()
    return ca.DM(ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist()), M.data.tolist())
