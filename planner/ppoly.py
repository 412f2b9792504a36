"""Piecewise polynomials and cubic splines in plain numpy.

The subset of ``scipy.interpolate`` the planners use — ``PPoly(c, x)`` evaluated with
derivatives, and ``CubicSpline`` with not-a-knot or clamped ends — with the same coefficient
layout and the same results, so that a solve does not load ``scipy.interpolate`` (it alone costs
about half a second of start-up, most of it in ``scipy.special``).

The spline's end conditions follow de Boor, "A Practical Guide to Splines" (2001), ch. IV:
the slopes at the knots solve a tridiagonal system, here by the Thomas algorithm (SciPy uses
LAPACK's banded solver; importing scipy.linalg alone costs a fifth of a second).
"""

from __future__ import annotations

from math import factorial

import numpy as np
from numpy.typing import ArrayLike


class PPoly:
    """A piecewise polynomial in the power basis, as ``scipy.interpolate.PPoly``.

    On interval i, ``x[i] <= t < x[i+1]`` (the last one closed), the value is
    ``sum_j c[j, i] * (t - x[i]) ** (k - 1 - j)``; outside ``[x[0], x[-1]]`` the end pieces extend.

    Attributes:
        c: Coefficients, highest power first. Shape (k, m, ...) for m intervals.
        x: Breakpoints, increasing. Shape (m + 1,).
    """

    def __init__(self, c, x):
        self.c = np.asarray(c, float)
        self.x = np.ascontiguousarray(x, float)
        if self.c.ndim < 2 or self.c.shape[1] != len(self.x) - 1:
            raise ValueError(f"expected coefficients of shape (k, {len(self.x) - 1}, ...), got {self.c.shape}")

    def __call__(self, t, nu: int = 0) -> np.ndarray:
        """The ``nu``-th derivative at ``t``; shape ``t.shape + c.shape[2:]``."""
        t = np.asarray(t, float)
        shape = t.shape + self.c.shape[2:]
        k = self.c.shape[0]
        if nu >= k:
            return np.zeros(shape)
        flat = t.ravel()
        i = np.clip(np.searchsorted(self.x, flat, side="right") - 1, 0, len(self.x) - 2)
        dt = (flat - self.x[i]).reshape((-1,) + (1,) * (self.c.ndim - 2))
        ci = self._table(nu)[i]  # (N, k - nu, ...): each sample's coefficients side by side
        y = ci[:, 0].copy()
        for j in range(1, k - nu):
            y *= dt
            y += ci[:, j]
        return y.reshape(shape)

    def derivatives(self, t: ArrayLike, n: int) -> list[np.ndarray]:
        """``[self(t, nu) for nu in range(n)]`` with one interval search and one gather of the coefficients
        (the same products in the same order, so the same values)."""
        t = np.asarray(t, float)
        shape = t.shape + self.c.shape[2:]
        k = self.c.shape[0]
        flat = t.ravel()
        i = np.searchsorted(self.x, flat, side="right") - 1
        np.maximum(i, 0, out=i)  # np.clip's bound checks on integer arrays cost more than the search
        np.minimum(i, len(self.x) - 2, out=i)
        dt = (flat - self.x[i]).reshape((-1,) + (1,) * (self.c.ndim - 2))
        ci = [cj[i] for cj in self.c]  # each power's coefficients, gathered contiguous: (N, ...) each
        out = []
        for nu in range(n):
            if nu >= k:
                out.append(np.zeros(shape))
                continue
            scale = [float(factorial(p) // factorial(p - nu)) for p in range(k - 1, nu - 1, -1)]
            y = ci[0] * scale[0]
            for j in range(1, k - nu):
                y *= dt
                y += ci[j] * scale[j] if scale[j] != 1.0 else ci[j]  # c * 1.0 == c: the same sums
            out.append(y.reshape(shape))
        return out

    def _table(self, nu: int) -> np.ndarray:
        """The ``nu``-th derivative's coefficients, interval-major (m, k - nu, ...), built once."""
        tables = self.__dict__.setdefault("_tables", {})
        if nu not in tables:
            k = self.c.shape[0]
            powers = np.arange(k - 1, nu - 1, -1)
            scale = np.array([factorial(p) // factorial(p - nu) for p in powers], float)
            d = self.c[: k - nu] * scale.reshape((-1,) + (1,) * (self.c.ndim - 1))
            tables[nu] = np.ascontiguousarray(np.moveaxis(d, 0, 1))
        return tables[nu]


def cubic_spline(x: ArrayLike, y: ArrayLike, bc_type: str = "not-a-knot") -> PPoly:
    """The C2 cubic spline through ``y[i]`` at ``x[i]``, as ``scipy.interpolate.CubicSpline(x, y, axis=0)``.

    Args:
        x: Knots, strictly increasing. Shape (m + 1,), m >= 1.
        y: Values at the knots. Shape (m + 1,) or (m + 1, n).
        bc_type: ``"not-a-knot"`` (third derivative continuous at the second and second-last knot)
            or ``"clamped"`` (zero first derivative at both ends).
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    vector = y.ndim > 1
    Y = y.reshape(len(x), -1)
    dx = np.diff(x)
    slope = np.diff(Y, axis=0) / dx[:, None]
    m = len(dx)
    if bc_type == "clamped":
        d = _slopes(dx, slope, x, clamped=True)
    elif bc_type != "not-a-knot":
        raise ValueError(f"bc_type must be 'not-a-knot' or 'clamped', got {bc_type!r}")
    elif m == 1:
        d = np.vstack([slope, slope])
    elif m == 2:  # not-a-knot on three points: the one parabola through them
        A = np.array([[1.0, 1.0, 0.0], [dx[1], 2 * (dx[0] + dx[1]), dx[0]], [0.0, 1.0, 1.0]])
        b = np.vstack([2 * slope[0], 3 * (dx[0] * slope[1] + dx[1] * slope[0]), 2 * slope[1]])
        d = np.linalg.solve(A, b)
    else:
        d = _slopes(dx, slope, x, clamped=False)
    t = (d[:-1] + d[1:] - 2 * slope) / dx[:, None]
    c = np.stack([t / dx[:, None], (slope - d[:-1]) / dx[:, None] - t, d[:-1], Y[:-1]])
    return PPoly(c if vector else c[:, :, 0], x)


def _slopes(dx: np.ndarray, slope: np.ndarray, x: np.ndarray, clamped: bool) -> np.ndarray:
    """The first derivatives at the knots: a tridiagonal system, solved for every column at once."""
    n = len(dx) + 1
    lower, diag, upper = np.zeros(n), np.zeros(n), np.zeros(n)  # row i: lower d[i-1] + diag d[i] + upper d[i+1]
    r = np.zeros((n, slope.shape[1]))
    diag[1:-1] = 2 * (dx[:-1] + dx[1:])
    upper[1:-1] = dx[:-1]
    lower[1:-1] = dx[1:]
    r[1:-1] = 3 * (dx[1:, None] * slope[:-1] + dx[:-1, None] * slope[1:])
    if clamped:
        diag[0] = diag[-1] = 1.0
    else:
        d0, d1 = x[2] - x[0], x[-1] - x[-3]
        diag[0], upper[0] = dx[1], d0
        r[0] = ((dx[0] + 2 * d0) * dx[1] * slope[0] + dx[0] ** 2 * slope[1]) / d0
        diag[-1], lower[-1] = dx[-2], d1
        r[-1] = (dx[-1] ** 2 * slope[-2] + (2 * d1 + dx[-1]) * dx[-2] * slope[-1]) / d1
    return solve_tridiagonal(lower, diag, upper, r)


def solve_tridiagonal(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, r: np.ndarray) -> np.ndarray:
    """x with lower[i] x[i-1] + diag[i] x[i] + upper[i] x[i+1] = r[i] (Thomas algorithm, no pivoting).

    Args:
        lower, diag, upper: The three diagonals, each shape (n,); ``lower[0]`` and ``upper[-1]`` unused.
        r: Right-hand sides. Shape (n, k): every column solved in the same sweep.
    """
    lo, di, up = lower.tolist(), diag.tolist(), upper.tolist()
    n = len(di)
    c = [0.0] * n  # the eliminated upper diagonal, and each row's pivot
    piv = [di[0]] * n
    c[0] = up[0] / di[0]
    for i in range(1, n):
        piv[i] = di[i] - lo[i] * c[i - 1]
        c[i] = up[i] / piv[i]
    cols = []
    for col in np.asarray(r, float).T.tolist():  # plain floats: far cheaper than numpy rows of a few elements
        col[0] /= piv[0]
        for i in range(1, n):
            col[i] = (col[i] - lo[i] * col[i - 1]) / piv[i]
        for i in range(n - 2, -1, -1):
            col[i] -= c[i] * col[i + 1]
        cols.append(col)
    return np.array(cols).T.reshape(np.shape(r))
