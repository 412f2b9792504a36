"""Grids of ``topp_jerk``'s profile problem (:mod:`planner.timing.jerk_profile`): the first grid of a
segment, its refinement where s_dot changes fast, its repair where the dense check found a limit
exceeded, and a profile carried over to a finer grid.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from planner.limits import Limits

if TYPE_CHECKING:
    from planner.paths.base import GeometricPath
    from planner.timing.jerk_profile import JerkProfile

N_GRID = 100         # uniform grid intervals per segment (denser spline knots are added)
REFINE_RATIO = 1.1   # a second pass splits intervals across which s_dot changes by more than 10%


def jerk_grid(path: GeometricPath, limits: Limits, n: int = N_GRID) -> np.ndarray:
    """Grid on [0, L]: the two end intervals as long as the 1-DoF jerk phases from and to rest at
    the local path-parameter limits (J = min j / |q'| for t = min(A / J, sqrt(V / J), (L / 2J)^(1/3)), the
    last for a move too short to reach A or V), ``n`` uniform
    intervals between them, and a spline path's knots where they are denser than usual (blends,
    where the path's third derivative is large and changes fast)."""
    L = path.length
    j_max = cast(np.ndarray, limits.j_max)  # set: topp_jerk plans only with a jerk limit

    def phase(s0: float) -> float:
        d1 = np.abs(path.eval(np.array([s0]), 1)[0])
        act = d1 > 1e-9
        V, A, J = (float(np.min(lim[act] / d1[act])) for lim in (limits.v_max, limits.a_max, j_max))
        t = min(A / J, np.sqrt(V / J), np.cbrt(L / (2 * J)))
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


def refine_grid(prof: JerkProfile, v: np.ndarray, ratio: float = REFINE_RATIO) -> np.ndarray:
    """The grid with every inner interval across which s_dot changes by more than ``ratio`` split
    into pieces that change it by about ``ratio`` each."""
    N, s, h, x = prof.N, prof.s, prof.h, np.maximum(v[: prof.N + 1], 1e-300)
    r = np.abs(np.log(x[1:] / x[:-1])) / 2
    parts = np.ones(N, int)
    parts[1:-1] = np.clip(np.ceil(r[1:-1] / np.log(ratio)), 1, 16).astype(int)
    i = np.repeat(np.arange(N), parts)
    f = (np.arange(len(i)) - np.repeat(np.cumsum(parts) - parts, parts)) / parts[i]
    return np.append(s[i] + f * h[i], s[-1])


def repair_grid(prof: JerkProfile, path: GeometricPath, bad_s: np.ndarray) -> np.ndarray:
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
