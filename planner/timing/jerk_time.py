"""s(t) from a jerk-limited TOPP profile x(s) = s_dot^2 (see :mod:`planner.timing.jerk_profile`).

s(t) is rebuilt as a piecewise quintic (C2 in time, so the jerk is bounded and the 1 kHz finite
differences see no step): on each interval the Hermite quintic matching (s, s_dot, s_ddot) at
both ends over the interval's time (the integral of ds / sqrt(x) of the quadratic x(s), in
closed form); on the end intervals that quintic is the cubic J t^3 / 6 itself.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.errors import SolverError
from planner.ppoly import PPoly

if TYPE_CHECKING:
    from planner.timing.jerk_profile import JerkProfile

_GAUSS = np.polynomial.legendre.leggauss(6)


def s_of_t_quintic(prof: JerkProfile, v: np.ndarray) -> PPoly:
    """Piecewise-quintic s(t) through (s, sqrt(x), y / 2) at every grid point; exact cubic end phases."""
    N, s, h = prof.N, prof.s, prof.h
    x, y = np.maximum(v[: N + 1], 0.0), v[N + 1:].copy()
    x[0] = x[-1] = y[0] = y[-1] = 0.0
    sd, sdd = np.sqrt(x), y / 2
    dt = interval_times(x, y, h)
    dt[0], dt[-1] = 3 * h[0] / sd[1], 3 * h[-1] / sd[-2]
    if not np.all(np.isfinite(dt)) or np.any(dt <= 0):
        raise SolverError("topp_jerk: the profile stops inside the path (x = 0 at an interior point)")
    dp = s[1:] - s[:-1] - sd[:-1] * dt - sdd[:-1] * dt**2 / 2
    dv = sd[1:] - sd[:-1] - sdd[:-1] * dt
    da = sdd[1:] - sdd[:-1]
    c3 = (10 * dp - 4 * dv * dt + 0.5 * da * dt**2) / dt**3
    c4 = (-15 * dp + 7 * dv * dt - da * dt**2) / dt**4
    c5 = (6 * dp - 3 * dv * dt + 0.5 * da * dt**2) / dt**5
    c = np.vstack([c5, c4, c3, sdd[:-1] / 2, sd[:-1], s[:-1]])
    return PPoly(c, np.concatenate([[0.0], np.cumsum(dt)]))


def interval_times(x: np.ndarray, y: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Time over each interval of the quadratic x(s) = x_i + y_i s + c s^2 (c = z / 2), in [s].

    The integral of ds / sqrt(x) in closed form: ln|2 sqrt(c x) + 2 c s + y_i| / sqrt(c) for c > 0
    (in its cancellation-free form left of the vertex), -arcsin((2 c s + y_i) / sqrt(y_i^2 - 4 c x_i))
    / sqrt(-c) for c < 0. Where the curvature is negligible (|c| h^2 < 4e-4 max x) the closed forms
    cancel: there x = l(s) (1 + c s (s - h) / l) with l the chord, 1 / sqrt(l) exactly through
    u = sqrt(l) and the factor, within 1e-3 of 1, by Gauss-Legendre.
    """
    x0, x1 = np.maximum(x[:-1], 0.0), np.maximum(x[1:], 0.0)
    b, c = y[:-1], 0.5 * np.diff(y) / h
    out = _chord_times(x0, x1, c, h)
    with np.errstate(divide="ignore", invalid="ignore"):
        bent = np.abs(c) * h**2 > 4e-4 * np.maximum(x0, x1)
        pos, neg = bent & (c > 0), bent & (c < 0)
        if pos.any():
            cp, bp, ap, hp = c[pos], b[pos], x0[pos], h[pos]
            D = np.abs(4 * ap * cp - bp**2)

            def F(s, xs):
                w, r = 2 * cp * s + bp, 2 * np.sqrt(cp * xs)
                return np.where(w >= 0, np.log(r + w), np.log(D) - np.log(r - w)) / np.sqrt(cp)

            out[pos] = F(hp, x1[pos]) - F(0.0, ap)
        if neg.any():
            cn, bn, an, hn = c[neg], b[neg], x0[neg], h[neg]
            root = np.sqrt(bn**2 - 4 * an * cn)
            arg = lambda s: np.clip((2 * cn * s + bn) / root, -1.0, 1.0)  # noqa: E731
            out[neg] = (np.arcsin(arg(0.0)) - np.arcsin(arg(hn))) / np.sqrt(-cn)
    return out


def _chord_times(x0: np.ndarray, x1: np.ndarray, c: np.ndarray, h: np.ndarray) -> np.ndarray:
    w, wq = (_GAUSS[0] + 1) / 2, _GAUSS[1] / 2
    slope = (x1 - x0) / h
    steep = np.abs(x1 - x0) > 1e-3 * (x0 + x1)
    u0, u1 = np.sqrt(x0), np.sqrt(x1)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = u0[:, None] + (u1 - u0)[:, None] * w[None, :]
        sig = np.where(steep[:, None], (u**2 - x0[:, None]) / slope[:, None], h[:, None] * w[None, :])
        chord = x0[:, None] + slope[:, None] * sig
        g = 1.0 / np.sqrt(np.maximum(1.0 + c[:, None] * sig * (sig - h[:, None]) / chord, 1e-12))
        sub = 2 * (u1 - u0) / slope * (g * wq[None, :]).sum(axis=1)
        direct = h * (g / np.sqrt(chord) * wq[None, :]).sum(axis=1)
    return np.where(steep, sub, direct)


def time_scaled(s_t: PPoly, k: float) -> PPoly:
    """s(t / k): the same path k times slower (v / k, a / k^2, j / k^3)."""
    deg = s_t.c.shape[0] - 1
    return PPoly(s_t.c / k ** (deg - np.arange(deg + 1))[:, None], s_t.x * k)
