"""Quadratic-program back ends for the profile optimisation of ``topp_jerk``: PIQP and OSQP.

PIQP (Schwan et al., "PIQP: A Proximal Interior-Point Quadratic Programming Solver", CDC 2023)
through its own Python module, with the KKT system condensed onto the variables (the rows outnumber
the variables ten to one here); OSQP (Stellato et al., Math. Prog. Comp. 2020) through qpsolvers.
One adapter, as qpsolvers keeps one per solver. ``scipy.sparse`` is imported on first use: it costs
about a second of start-up.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from planner.errors import SolverError

SOLVERS = ("piqp", "osqp")


def solve_qp(solver: str, P: Any, q: np.ndarray, A: Any, lo: np.ndarray, up: np.ndarray, lb: np.ndarray,
             ub: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """min 1/2 v'Pv + q'v s.t. lo <= A v <= up, lb <= v <= ub (rows with lo == up are equalities).

    Args:
        solver: "piqp" (interior point) or "osqp" (ADMM, through qpsolvers).
        P: Symmetric cost matrix, scipy sparse. Shape (n, n).
        q: Linear cost. Shape (n,).
        A: Constraint rows, scipy sparse. Shape (m, n).
        lo, up: Row bounds (+-inf where absent). Shape (m,).
        lb, ub: Variable bounds (+-inf where absent). Shape (n,).
        x0: Initial guess (OSQP only; an interior-point method starts its own way). Shape (n,).

    Raises:
        SolverError: the back end failed, or the name is not one of ``SOLVERS``.
    """
    import scipy.sparse as sp

    if solver not in SOLVERS:
        raise SolverError(f"QP solver '{solver}' does not exist. Available: {', '.join(SOLVERS)}")
    A = sp.csr_matrix(A)
    eq = lo == up
    if solver == "piqp":
        return _piqp(sp.triu(P, format="csc"), q, A[eq].tocsc(), lo[eq], A[~eq].tocsc(), lo[~eq], up[~eq], lb, ub)
    return _osqp(sp, sp.csc_matrix(P), q, A, eq, lo, up, lb, ub, x0)


def _piqp(P, q, Ae, be, G, hl, hu, lb, ub) -> np.ndarray:
    import piqp

    S = piqp.SparseSolver()
    S.settings.verbose = False
    S.settings.kkt_solver = piqp.KKTSolver.sparse_ldlt_cond
    try:
        S.setup(P, q, Ae, be, G, hl, hu, lb, ub)
        status = S.solve()
    except (RuntimeError, ValueError) as e:
        raise SolverError(f"QP solver PIQP failed: {e}") from e
    x = np.array(S.result.x)
    if status != piqp.PIQP_SOLVED or not np.all(np.isfinite(x)):
        raise SolverError(f"QP solver PIQP returned {status.name}")
    return x


def _osqp(sp, P, q, A, eq, lo, up, lb, ub, x0) -> np.ndarray:
    import qpsolvers  # OSQP through qpsolvers loads jinja2 and every solver adapter: only when asked for

    has_up, has_lo = ~eq & np.isfinite(up), ~eq & np.isfinite(lo)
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
