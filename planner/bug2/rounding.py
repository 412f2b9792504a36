"""Rounding a Bug2 detour for a follower that does not stop: fillets and Gaussian smoothing.

The hit, switch and leave corners of a Bug2 path are joined by fillets of radius rho, each
tangent to both neighbours and outside the pillars; the rounded curve is then convolved with a
Gaussian in s so that its curvature changes gradually (used by :mod:`planner.bug2.online`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from planner.bug2.geometry import Arc, Bug2Path, Line


def _ang(v) -> float:
    return math.atan2(float(v[1]), float(v[0]))


def _arc(center, radius: float, a0: float, a1: float, sign: float) -> Arc:
    """Arc from angle a0 to a1 turning with ``sign`` (+1 counter-clockwise)."""
    return Arc(center, radius, a0, sign * ((sign * (a1 - a0)) % (2 * math.pi)))


def _fillet_line_circle(p, u, n_free, c, R: float, rho: float, first: bool):
    """Fillet of radius rho tangent to the line p + t u (its centre on side n_free) and outside circle (c, R).

    Returns (centre, t of the line tangency, circle tangency point), the smaller t if ``first``, or None.
    """
    w = p + rho * n_free - c
    b = float(w @ u)
    disc = b * b - (float(w @ w) - (R + rho) ** 2)
    if disc < 0:
        return None
    t = -b - math.sqrt(disc) if first else -b + math.sqrt(disc)
    F = p + t * u + rho * n_free
    return F, t, c + R * (F - c) / (R + rho)


def _fillet_circles(ci, ri: float, cj, rj: float, rho: float, corner):
    """Fillet of radius rho outside both circles, the one nearer ``corner``: (centre, tangency on i, on j)."""
    a, b = ri + rho, rj + rho
    d = float(np.hypot(*(cj - ci)))
    if d <= 0 or d > a + b or d < abs(a - b):
        return None
    x = (d * d + a * a - b * b) / (2 * d)
    h = math.sqrt(max(a * a - x * x, 0.0))
    e = (cj - ci) / d
    nrm = np.array([-e[1], e[0]])
    F = min((ci + x * e + h * nrm, ci + x * e - h * nrm), key=lambda f: float(np.hypot(*(f - corner))))
    return F, ci + ri * (F - ci) / a, cj + rj * (F - cj) / b


def rounded_detour(path: Bug2Path, k: int, p_from: np.ndarray, rho: float, extra: float, tail: float
                   ) -> tuple[list, float, float] | None:
    """Detour ``k`` of a Bug2 path from the tool at ``p_from`` (on the m-line), its corners filleted.

    Args:
        path: The Bug2 path (its arcs have radius r + clearance).
        k: 0-based detour index.
        p_from: Tool position on the m-line before the hit point in [m]. Shape (2,).
        rho: Fillet radius in [m].
        extra: Added to every arc radius in [m].
        tail: Length of m-line kept after the last fillet in [m] (at most up to the goal).

    Returns:
        (primitives, s where the first fillet starts, s where the last one ends), or None when rho
        does not fit (the lead-in, an arc or the leave line too short).
    """
    d = path.detours[k]
    arcs = [p for p, s0 in zip(path.primitives, path.breaks[:-1])
            if isinstance(p, Arc) and d.s_hit - 1e-9 <= s0 < d.s_leave - 1e-9]
    sigma = 1.0 if arcs[0].sweep > 0 else -1.0          # the pillar arcs' turn
    free = lambda u: -sigma * np.array([-u[1], u[0]])   # noqa: E731 - the fillets' side of a line
    m = path.goal - path.start
    m = m / np.hypot(*m)
    u_in = m if float((d.hit - p_from) @ m) >= 0 else -m
    to_goal = path.goal - d.leave
    if np.hypot(*to_goal) <= 1e-9:
        return None  # a leave point at the goal: nothing to fillet onto
    u_out = m if float(to_goal @ m) >= 0 else -m
    circles = [(a.center, a.radius + extra) for a in arcs]
    first = _fillet_line_circle(p_from, u_in, free(u_in), *circles[0], rho, True)
    last = _fillet_line_circle(d.leave, u_out, free(u_out), *circles[-1], rho, False)
    if first is None or last is None or first[1] <= 0:
        return None
    room = float(to_goal @ u_out)
    if last[1] <= 0 or last[1] >= room:
        return None
    prims: list = [Line(p_from, p_from + first[1] * u_in)]
    fillets = [(first[0], prims[0].end, first[2])]  # (centre, entry, exit)
    for i in range(len(arcs) - 1):
        f = _fillet_circles(*circles[i], *circles[i + 1], rho, arcs[i].end)
        if f is None:
            return None
        fillets.append(f)
    fillets.append((last[0], last[2], d.leave + last[1] * u_out))
    for i, (F, a_in, a_out) in enumerate(fillets):
        prims.append(_arc(F, rho, _ang(a_in - F), _ang(a_out - F), -sigma))
        if i < len(arcs):
            c, R = circles[i]
            nxt = fillets[i + 1][1]
            arc = _arc(c, R, _ang(a_out - c), _ang(nxt - c), sigma)
            if abs(arc.sweep) > abs(arcs[i].sweep) + 1e-6:
                return None  # the fillets at both ends of this arc overlap
            prims.append(arc)
    end = fillets[-1][2]
    prims.append(Line(end, end + min(tail, room - last[1]) * u_out))
    s_first = prims[0].length
    s_last = sum(p.length for p in prims[:-1])
    return prims, s_first, s_last


class SmoothedCurve:
    """A rounded detour with its curvature jumps spread out: the planar curve p(s) convolved with a
    Gaussian of standard deviation ``sigma`` [m] in s, at height ``z``.

    A jerk-limited follower cannot pass a curvature jump at speed (the centripetal acceleration
    would jump); the convolution makes the curve C-infinity, leaves the straight ends exact (the
    end lines are extended beyond them), pulls arcs towards their centres by about
    sigma^2 / (2 r) and is evaluated by quadrature at every sample, so that IK sees a smooth
    curve. s stays the parameter of the unsmoothed curve (close to arc length).
    """

    def __init__(self, prims, sigma: float, z: float):
        self.path = Bug2Path(prims[0].start, prims[-1].end, tuple(prims))
        self.length, self.sigma, self.z = self.path.length, float(sigma), float(z)
        tau = np.linspace(-4.0, 4.0, 321) * self.sigma
        w = np.exp(-0.5 * (tau / self.sigma) ** 2)
        self._tau, self._w = tau, w / w.sum()
        self._t0 = prims[0].eval(np.array([0.0]), 1)[0]
        self._t1 = prims[-1].eval(np.array([prims[-1].length]), 1)[0]

    def _raw(self, s: np.ndarray) -> np.ndarray:
        out = self.path.eval(np.clip(s, 0.0, self.length))
        before, after = s < 0, s > self.length
        out[before] = self.path.start + s[before, None] * self._t0
        out[after] = self.path.goal + (s[after, None] - self.length) * self._t1
        return out

    def point(self, s: ArrayLike) -> np.ndarray:
        """Smoothed planar points at parameters ``s`` [m]. Shape (N, 2).

        Where the quadrature window lies inside one primitive, the quadrature has a closed form (the
        weights are symmetric): a line's own point, an arc's point pulled to radius r sum_k w_k cos(tau_k / r).
        Only windows that straddle a junction or an end are summed point by point.
        """
        x = np.atleast_1d(np.asarray(s, float))
        out = np.empty((len(x), 2))
        breaks, reach = self.path.breaks, self._tau[-1]
        j = np.clip(np.searchsorted(breaks, x, "right") - 1, 0, len(breaks) - 2)
        inside = (x - reach >= breaks[j]) & (x + reach <= breaks[j + 1])
        for k in np.unique(j[inside]):
            m = inside & (j == k)
            prim = self.path.primitives[k]
            u = x[m] - breaks[k]
            if isinstance(prim, Arc):
                shrink = float(self._w @ np.cos(self._tau / prim.radius))
                out[m] = prim.center + (prim.eval(u) - prim.center) * shrink
            else:
                out[m] = prim.eval(u)
        rest = ~inside
        if rest.any():
            sr = x[rest]
            grid = (sr[:, None] + self._tau[None]).ravel()
            out[rest] = np.einsum("k,nkj->nj", self._w, self._raw(grid).reshape(len(sr), len(self._tau), 2))
        return out

    def sample(self, ds: float) -> tuple[np.ndarray, np.ndarray]:
        """Points (N, 3) in [m] and their parameters s (N,), spaced at most ``ds``."""
        s = np.linspace(0.0, self.length, max(2, int(np.ceil(self.length / ds)) + 1))
        p = self.point(s)
        return np.column_stack([p, np.full(len(s), self.z)]), s


