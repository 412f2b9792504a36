"""Long curves thinned for drawing without changing the picture (numpy only, no matplotlib).

A 1 kHz trajectory has a thousand samples per second; a figure's axes are about a thousand pixel
columns wide. :func:`envelope` keeps, of each pixel column, the first, the lowest, the highest and
the last sample, in time order: the M4 aggregation of Jugel et al., "M4: A Visualization-Oriented
Time Series Data Aggregation" (PVLDB 7(10), 2014), which rasterises to the same line as all the
samples. What remains is a subsequence of the samples, at most four per column.
"""

from __future__ import annotations

import math

import numpy as np


def axes_columns(fig_width: float, left: float, right: float, dpi: float) -> int:
    """The pixel columns of axes spanning figure fractions ``left`` to ``right`` of a figure
    ``fig_width`` [in] wide at ``dpi`` [dots per inch]."""
    return max(1, math.ceil((right - left) * fig_width * dpi))


def envelope(x: np.ndarray, y: np.ndarray, columns: int, x_range: tuple[float, float] | None = None,
             ) -> tuple[np.ndarray, np.ndarray]:
    """The samples of a curve that keep its picture at ``columns`` pixel columns (M4).

    Args:
        x: Sample abscissae (times in [s]), non-decreasing. Shape (N,).
        y: Sample values. Shape (N,).
        columns: Pixel columns the axes' x range spans.
        x_range: The axes' x limits; default (x[0], x[-1]).

    Returns:
        ``(x, y)`` of the kept samples, in order: every column's first, last, minimum and maximum
        sample (NaN samples kept where they are first or last of a column, so gaps stay gaps).
        A curve of at most four samples per column is returned whole.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    if n <= 4 * columns:
        return x, y
    x0, x1 = (float(x[0]), float(x[-1])) if x_range is None else x_range
    if not x1 > x0:
        return x, y
    col = np.clip(np.floor((x - x0) / (x1 - x0) * columns), -1, columns).astype(np.int64)
    starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    ends = np.r_[starts[1:], n] - 1
    run = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, n]))
    keep = [starts, ends]
    for extreme in (np.fmin.reduceat(y, starts), np.fmax.reduceat(y, starts)):
        hit = np.flatnonzero(y == extreme[run])  # all-NaN columns have no hit: their first and last stand
        if len(hit):
            keep.append(hit[np.r_[True, run[hit][1:] != run[hit][:-1]]])
    idx = np.unique(np.concatenate(keep))
    return x[idx], y[idx]


__all__ = ["axes_columns", "envelope"]
