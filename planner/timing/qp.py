"""Quadratic-program back ends for the profile optimisation of ``topp_jerk``: PIQP and OSQP.

PIQP (Schwan et al., "PIQP: A Proximal Interior-Point Quadratic Programming Solver", CDC 2023)
through CasADi's ``conic`` interface, which releases the GIL while it solves (PIQP's own Python
module does not: in a dask worker's threads it stalls the other problems); OSQP (Stellato et al.,
Math. Prog. Comp. 2020) through qpsolvers.
One adapter, as qpsolvers keeps one per solver. ``scipy.sparse`` (PIQP's matrix type) is imported on
first use, here and in the other ``topp_jerk`` modules.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from planner.errors import SolverError

SOLVERS = ("piqp", "osqp")


def solve_qp(solver: str, P: Any, q: np.ndarray, A: Any, b: np.ndarray, G: Any, h_lo: np.ndarray,
             h_up: np.ndarray, lb: np.ndarray, ub: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """min 1/2 v'Pv + q'v s.t. A v = b, h_lo <= G v <= h_up, lb <= v <= ub (PIQP's own form).

    Args:
        solver: "piqp" (interior point) or "osqp" (ADMM, through qpsolvers).
        P: The upper triangle of the symmetric cost matrix, scipy sparse CSC. Shape (n, n).
        q: Linear cost. Shape (n,).
        A, b: Equality rows (scipy sparse CSC) and their values. Shapes (me, n), (me,).
        G, h_lo, h_up: Inequality rows (scipy sparse CSC) and their bounds (+-inf where absent).
            Shapes (mi, n), (mi,), (mi,).
        lb, ub: Variable bounds (+-inf where absent). Shape (n,).
        x0: Initial guess (OSQP only; an interior-point method starts its own way). Shape (n,).

    Raises:
        SolverError: the back end failed, or the name is not one of ``SOLVERS``.
    """
    if solver == "piqp":
        return _piqp(P, q, A, b, G, h_lo, h_up, lb, ub)
    if solver == "osqp":
        return _osqp(P, q, A, b, G, h_lo, h_up, lb, ub, x0)
    raise SolverError(f"QP solver '{solver}' does not exist. Available: {', '.join(SOLVERS)}")


def _piqp(P, q, A, b, G, h_lo, h_up, lb, ub) -> np.ndarray:
    import casadi as ca
    import scipy.sparse as sp

    H = _dm((P + P.T - sp.diags(P.diagonal())).tocsc())
    M = _dm(sp.vstack([A, G], format="csc"))
    try:
        S = ca.conic("topp_jerk_qp", "piqp", {"h": H.sparsity(), "a": M.sparsity()},
                     {"error_on_fail": False, "verbose": False})
        r = S(h=H, g=q, a=M, lba=np.concatenate([b, h_lo]), uba=np.concatenate([b, h_up]), lbx=lb, ubx=ub)
    except RuntimeError as e:
        raise SolverError(f"QP solver PIQP failed: {e}") from e
    x = np.array(r["x"]).ravel()
    if not S.stats().get("success", False) or not np.all(np.isfinite(x)):
        raise SolverError(f"QP solver PIQP returned {S.stats().get('return_status')}")
    return x


def _dm(M):
    """A scipy CSC matrix as a CasADi DM with the same sparsity (explicit zeros kept)."""
    import casadi as ca

    M.sort_indices()
    return ca.DM(ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist()), M.data.tolist())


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
