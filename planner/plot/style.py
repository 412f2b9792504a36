"""What every figure shares: resolution, planner colours, an Agg figure without pyplot, saving."""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from planner.plot import DPI
from planner.plot.png import save_png
from planner.plot.textcache import caching_canvas

BASELINE_GREY = "#9a9a9a"
_PLANNER_COLOURS = {
    "toppra": "tab:blue", "ruckig": "tab:orange", "topp_jerk": "tab:green", "ruckig_online": "tab:red",
    "lspb": "tab:purple", "cubic": "tab:brown", "spline": "tab:pink",
}
_SPARE_COLOURS = ("tab:olive", "tab:cyan", "tab:gray", "#1b9e77", "#d95f02", "#7570b3")


def planner_colour(name: str) -> str:
    """The colour a planner has in every figure (known planners fixed, others by a stable hash)."""
    return _PLANNER_COLOURS.get(name, _SPARE_COLOURS[zlib.crc32(name.encode()) % len(_SPARE_COLOURS)])


def new_figure(figsize: tuple[float, float]) -> Figure:
    """A figure of ``figsize`` [in] at :data:`DPI` on its own Agg canvas (no pyplot, no global state), one that
    keeps the pixels of the texts it draws (:mod:`planner.plot.textcache`)."""
    fig = Figure(figsize=figsize, dpi=DPI)
    caching_canvas(fig)
    return fig


def save(fig: Figure, path: Path | str, rect: tuple | None = None, margins: dict | None = None) -> Path:
    """Lay out (fixed ``margins`` for ``subplots_adjust``, else ``tight_layout``, which costs a draw) and write."""
    if margins is not None:
        fig.subplots_adjust(**margins)
    else:
        fig.tight_layout(rect=rect)
    return save_png(fig, path, DPI)


def finite(*arrays: ArrayLike | None) -> np.ndarray:
    """All finite values of the arrays (None skipped), flattened."""
    vals = [np.asarray(a, float).ravel() for a in arrays if a is not None]
    v = np.concatenate(vals) if vals else np.zeros(0)
    return v[np.isfinite(v)]


__all__ = ["BASELINE_GREY", "DPI", "finite", "new_figure", "planner_colour", "save"]
