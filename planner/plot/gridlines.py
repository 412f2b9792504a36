"""An axes' grid lines and tick marks as two artists per axis instead of two per tick.

Matplotlib draws every tick as its own artists (the mark, the grid line, the labels), which costs a
joint figure's five panels about a third of their drawing. :class:`TickLayer` turns an axes' marks and
grid lines off and draws them itself, each kind of each axis as one line collection, in the same
style and at the axis' own tick positions. With ``labels``, it draws the tick labels too
(:class:`~planner.plot.ticklabels.TickLabels`) and the axes' own axes are not drawn at all. Call
:meth:`TickLayer.update` once the axes' limits are final.
"""

from __future__ import annotations

import numpy as np
from matplotlib import rcParams
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.transforms import Affine2D

from planner.plot.ticklabels import TickLabels


class TickLayer:
    """The grid lines and tick marks of ``ax``'s x axis (at the ticks of ``x_from``, default ``ax``
    itself: the bottom panel of a shared x) and y axis, as four line collections.

    Args:
        ax: The axes to draw on.
        grid: Grid line style (``linewidth``, ``alpha``, as :meth:`Axes.grid` takes them).
        x_from: The axes whose x ticks mark ``ax``'s x axis; ``ax``'s own x axis is then not drawn at all.
        labels: Draw the tick labels as kept pixels (the axes' axis labels are then not drawn: the
            owner draws or stamps them).
    """

    def __init__(self, ax: Axes, grid: dict, x_from: Axes | None = None, labels: bool = False):
        self.ax, self.x_from = ax, x_from or ax
        ax.grid(False)
        ax.tick_params(bottom=False, left=False)  # the labels stay
        if x_from is not None:
            ax.xaxis.set_visible(False)
        style = {"colors": rcParams["grid.color"], "linestyles": rcParams["grid.linestyle"],
                 "linewidths": grid.get("linewidth", rcParams["grid.linewidth"]), "alpha": grid.get("alpha")}
        self.x_grid = LineCollection([], transform=ax.get_xaxis_transform(), zorder=1.5, **style)
        self.y_grid = LineCollection([], transform=ax.get_yaxis_transform(), zorder=1.5, **style)
        # A mark is a segment in [pt] from the spine outwards, placed at each tick (as a scatter places markers).
        points = Affine2D().scale(1 / 72) + ax.figure.dpi_scale_trans
        size = rcParams["xtick.major.size"]
        mark = {"colors": rcParams["xtick.color"], "linewidths": rcParams["xtick.major.width"], "zorder": 2.01,
                "transform": points, "clip_on": False}
        self.x_marks = LineCollection([[(0.0, 0.0), (0.0, -size)]], offset_transform=ax.get_xaxis_transform(),
                                      **mark)
        self.y_marks = LineCollection([[(0.0, 0.0), (-size, 0.0)]], offset_transform=ax.get_yaxis_transform(),
                                      **mark)
        self.artists = (self.x_grid, self.y_grid, self.x_marks, self.y_marks)
        for artist in self.artists:
            ax.add_collection(artist, autolim=False)
        self.labels: dict[str, TickLabels] = {}
        if labels:
            shown = {"y": ax.yaxis} if x_from is not None else {"x": ax.xaxis, "y": ax.yaxis}
            for key, axis in shown.items():
                axis.set_visible(False)
                self.labels[key] = TickLabels(axis)
                ax.add_artist(self.labels[key])

    def update(self) -> None:
        """Place the lines at the current ticks (after the limits are set)."""
        x = _ticks(self.x_from.xaxis)
        y = _ticks(self.ax.yaxis)
        self.x_grid.set_segments([[(v, 0.0), (v, 1.0)] for v in x])
        self.y_grid.set_segments([[(0.0, v), (1.0, v)] for v in y])
        self.x_marks.set_offsets(np.column_stack([x, np.zeros(len(x))]))
        self.y_marks.set_offsets(np.column_stack([np.zeros(len(y)), y]))
        for key, at in (("x", x), ("y", y)):
            if key in self.labels:  # an offset text ("1e3") is the axis' own to draw: it draws the labels then
                own = self.labels[key].set_ticks(at)
                (self.ax.xaxis if key == "x" else self.ax.yaxis).set_visible(not own)


def _ticks(axis) -> np.ndarray:
    """The axis' major tick positions within its view interval, to 1e-10 of its span (as a linear axis
    picks the ticks it draws)."""
    lo, hi = sorted(axis.get_view_interval())
    at = np.asarray(axis.get_majorticklocs(), float)
    slack = 1e-10 * (hi - lo)
    return at[(at >= lo - slack) & (at <= hi + slack)]


__all__ = ["TickLayer"]
