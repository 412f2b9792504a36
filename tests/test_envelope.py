"""The envelope a long curve is drawn by keeps, of every pixel column, the samples' first, last,
lowest and highest value, as a subsequence of the samples; short curves stay whole."""

from __future__ import annotations

import numpy as np

from planner.plot.envelope import envelope


def _columns(x: np.ndarray, x0: float, x1: float, columns: int) -> np.ndarray:
    """Each abscissa's pixel column, the last column closed on the right (the reference binning)."""
    return np.minimum(((x - x0) / (x1 - x0) * columns).astype(int), columns - 1)


def test_envelope_keeps_each_columns_extremes():
    """A 100 000-sample random walk with spikes at 900 columns: each column's min, max, first and last
    survive, at most four samples per column, all of them samples of the curve in time order."""
    rng = np.random.default_rng(7)
    x = np.linspace(0.0, 37.3, 100_000)
    y = np.cumsum(rng.normal(size=len(x)))
    y[rng.integers(0, len(x), 40)] += rng.normal(0.0, 500.0, 40)  # isolated one-sample spikes
    ex, ey = envelope(x, y, 900)
    assert len(ex) <= 4 * 900 and np.all(np.diff(ex) >= 0)
    idx = np.searchsorted(x, ex)
    np.testing.assert_array_equal(x[idx], ex)
    np.testing.assert_array_equal(y[idx], ey)
    col, ecol = _columns(x, x[0], x[-1], 900), _columns(ex, x[0], x[-1], 900)
    for c in range(900):
        ys, es = y[col == c], ey[ecol == c]
        assert es.min() == ys.min() and es.max() == ys.max()
        assert es[0] == ys[0] and es[-1] == ys[-1]


def test_envelope_of_a_given_range_and_gaps():
    """Columns over a wider x range than the samples still hold each column's extremes; a NaN gap
    stays a gap (its neighbours are kept), and a curve of few samples is returned as it is."""
    x = np.arange(0.0, 10.0, 1e-3)
    y = np.sin(7 * x) + 0.1 * np.cos(313 * x)
    y[4000:4100] = np.nan
    ex, ey = envelope(x, y, 300, x_range=(0.0, 20.0))
    assert len(ex) < len(x) // 4
    col, ecol = _columns(x, 0.0, 20.0, 300), _columns(ex, 0.0, 20.0, 300)
    for c in np.unique(col):
        ys, es = y[col == c], ey[ecol == c]
        if np.isnan(ys).all():  # inside the gap: drawn as nothing, as the samples are
            assert len(es) and np.isnan(es).all()
            continue
        assert np.nanmin(es) == np.nanmin(ys) and np.nanmax(es) == np.nanmax(ys)
    assert np.isnan(ey).any() and not np.isnan(ey[[0, -1]]).any()
    short = np.linspace(0.0, 1.0, 50)
    sx, sy = envelope(short, short**2, 300)
    np.testing.assert_array_equal(sx, short)
    np.testing.assert_array_equal(sy, short**2)
