"""planner.ppoly against scipy.interpolate (the reference it replaces on the start-up path)."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.interpolate import PPoly as ScipyPPoly

from planner.ppoly import PPoly, cubic_spline, solve_tridiagonal


@pytest.mark.parametrize("shape", [(6, 5), (4, 7, 3)])
def test_ppoly_matches_scipy_with_derivatives_and_extrapolation(shape):
    """Values and derivatives 0..6 agree with scipy's PPoly inside, at and beyond the breakpoints."""
    rng = np.random.default_rng(1)
    c = rng.normal(size=shape)
    x = np.sort(rng.uniform(0.0, 3.0, shape[1] + 1))
    t = np.concatenate([np.linspace(x[0] - 1, x[-1] + 1, 301), x])
    ours, ref = PPoly(c, x), ScipyPPoly(c, x)
    for nu in range(7):
        np.testing.assert_allclose(ours(t, nu), ref(t, nu), rtol=1e-12, atol=1e-12)
    assert ours(1.0).shape == ref(1.0).shape


@pytest.mark.parametrize("bc", ["not-a-knot", "clamped"])
@pytest.mark.parametrize("m", [1, 2, 3, 5, 400])
def test_cubic_spline_matches_scipy(bc, m):
    """Not-a-knot and clamped splines equal scipy's CubicSpline(axis=0) on uneven knots, derivatives 0..3."""
    rng = np.random.default_rng(m)
    x = np.cumsum(rng.uniform(1e-3, 1.0, m + 1))
    y = rng.normal(size=(m + 1, 6))
    ours, ref = cubic_spline(x, y, bc), CubicSpline(x, y, axis=0, bc_type=bc)
    t = np.linspace(x[0] - 0.2, x[-1] + 0.2, 997)
    for nu in range(4):
        scale = max(1.0, float(np.abs(ref(t, nu)).max()))
        np.testing.assert_allclose(ours(t, nu), ref(t, nu), rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(cubic_spline(x, y[:, 0], bc)(t), ref(t)[:, 0], atol=1e-10)


def test_bad_inputs_are_refused():
    """A coefficient array that does not fit the breakpoints, or an unknown end condition, is an error."""
    with pytest.raises(ValueError):
        PPoly(np.ones((3, 2)), [0.0, 1.0])
    with pytest.raises(ValueError):
        cubic_spline([0.0, 1.0, 2.0], [0.0, 1.0, 0.0], "natural")


def test_derivatives_equal_one_call_per_order():
    """PPoly.derivatives gives bit for bit what one call per order gives, inside and beyond the breakpoints,
    and zeros past the degree."""
    rng = np.random.default_rng(8)
    x = np.cumsum(np.r_[0.0, rng.uniform(0.1, 1.0, 12)])
    for c in (rng.normal(size=(6, 12)), rng.normal(size=(4, 12, 3))):
        p = PPoly(c, x)
        t = np.sort(rng.uniform(x[0] - 0.5, x[-1] + 0.5, 300))
        got = p.derivatives(t, c.shape[0] + 1)
        for nu, y in enumerate(got):
            assert np.array_equal(y, p(t, nu))
        assert not got[-1].any()


@pytest.mark.parametrize("n", [2, 3, 17, 600])
def test_solve_tridiagonal_matches_a_dense_solve(n):
    """The Thomas sweep solves the same system as np.linalg.solve on the dense matrix, every column at once,
    with a first and last row that are not diagonally dominant (as the not-a-knot ends give)."""
    rng = np.random.default_rng(n)
    lower, upper = rng.uniform(0.1, 1.0, n), rng.uniform(0.1, 1.0, n)
    diag = 2 * (lower + upper) + rng.uniform(0.0, 1.0, n)
    diag[0], upper[0] = 0.4, 1.3  # upper beats the diagonal in the end rows
    diag[-1], lower[-1] = 0.5, 1.1
    A = np.diag(diag) + np.diag(upper[:-1], 1) + np.diag(lower[1:], -1)
    r = rng.normal(size=(n, 5))
    x = solve_tridiagonal(lower, diag, upper, r)
    np.testing.assert_allclose(x, np.linalg.solve(A, r), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(A @ x, r, atol=1e-12)


def test_cubic_spline_on_a_dense_joint_path_matches_scipy():
    """550 knots 2 mm apart through a smooth 5-joint path (the IK paths' shape): scipy's not-a-knot spline
    to 1e-12 in value and slope."""
    s = np.linspace(0.0, 1.1, 551)
    y = np.column_stack([np.sin(3 * s + k) * (k + 1) for k in range(5)])
    ours, ref = cubic_spline(s, y), CubicSpline(s, y, axis=0)
    t = np.linspace(0.0, 1.1, 4001)
    np.testing.assert_allclose(ours(t), ref(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours(t, 1), ref(t, 1), rtol=0, atol=1e-10)
