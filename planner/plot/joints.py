"""The joint-trajectory figure: q, q_dot, q_ddot, q_dddot and tau against time, with the limits.

What it shows is worked out by :func:`~planner.plot.joint_panels.joint_panels` (numpy only); this
module draws it. One figure per joint count is built once per process and reused: each drawing
removes the previous trajectory's artists and keeps the axes, their labels, grid, ticks and
legend, and the text layouts matplotlib caches for them (a fresh five-panel figure costs about
twice a redraw).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import AutoLocator
from matplotlib.transforms import Bbox

from planner.limits import Limits
from planner.plot import DPI
from planner.plot.gridlines import TickLayer
from planner.plot.joint_panels import (
    FIGSIZE,
    LABELS,
    LIMIT_GREY,
    MARGINS,
    JointPanels,
    LimitLine,
    joint_colours,
    joint_panels,
)
from planner.plot.png import Stamp, save_png
from planner.plot.style import new_figure
from planner.plot.textcache import caching_canvas

YLABEL_X = -0.065  # [axes fraction] left of the widest tick labels ("−1000")
XLABEL_Y = -0.161  # [axes fraction] below the bottom panel's tick labels (where matplotlib would put it)
GRID = {"linewidth": 0.4, "alpha": 0.5}
_NOTE: dict[str, Any] = dict(fontsize=8, color="0.25",
                             bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.7", alpha=0.9))


def plot_joints(t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, qddd: np.ndarray,
                tau: np.ndarray | None, limits: Limits, path: Path | str, title: str = "") -> Path:
    """Write the joint trajectories and their limits to a PNG: five stacked panels sharing t.

    Position limits are drawn only where they keep the axis within 1.5x the data range. The jerk
    axis is clipped to a robust range (3 j_max, or the 99.5th percentile without a jerk limit,
    where acceleration jumps give spikes) and marked "clipped" when the data exceed it; jumps of
    the acceleration that the jerk samples do not show (piecewise-constant acceleration) are
    marked with triangles on the jerk panel's top edge. Long curves are drawn as their envelope
    per pixel column (:func:`~planner.plot.envelope.envelope`): the same picture.

    Args:
        t: Sample times in [s]. Shape (N,).
        q: Joint positions in [rad]. Shape (N, n).
        qd: Joint velocities in [rad/s]. Shape (N, n).
        qdd: Joint accelerations in [rad/s^2]. Shape (N, n).
        qddd: Joint jerks in [rad/s^3]. Shape (N, n).
        tau: Joint torques in [N m]. Shape (N, n); None leaves the panel empty.
        limits: The limits the trajectory was planned for.
        path: Output file (``.png``).
        title: Figure title.

    Returns:
        The written path.
    """
    return draw_joints(joint_panels(t, q, qd, qdd, qddd, tau, limits), path, title)


def draw_joints(panels: JointPanels, path: Path | str, title: str = "") -> Path:
    """Write the figure of :func:`~planner.plot.joint_panels.joint_panels`' result to a PNG.

    Args:
        panels: What the five panels show.
        path: Output file (``.png``).
        title: Figure title.

    Returns:
        The written path.
    """
    reused = _figure(panels.n_joints)
    axes = reused.fig.axes
    colours = joint_colours(panels.n_joints)
    for ax, panel, lines, limits, ticks in zip(axes, panels.panels, reused.curves, reused.limits, reused.ticks):
        _clear(ax, keep=[*lines, *limits, *ticks.artists])
        if panel.curves is None:
            for line in [*lines, *limits]:
                if line.axes is not None:
                    line.remove()
            ax.text(0.5, 0.5, "not computed", transform=ax.transAxes, ha="center", va="center", color="0.4")
            ax.set_yticks([])
            continue
        _show(ax, lines, panel.curves)
        _limit_lines(ax, limits, panel.limits)
        if panel.ylim is not None:
            ax.set_ylim(*panel.ylim)
        if panel.note:
            ax.text(0.995, 0.95, panel.note, ha="right", va="top", transform=ax.transAxes, **_NOTE)
        _marks(ax, panel.marks, colours)
    if panels.t_span is not None:
        axes[-1].set_xlim(*panels.t_span)
    for ticks in reused.ticks:  # the limits are final
        ticks.update()
    reused.fig.suptitle(title)
    return save_png(reused.fig, path, DPI, reused.stamps)


@dataclass(frozen=True)
class _Reused:
    """A joint figure kept for reuse: its curves per panel (one line per joint), its limit lines per panel
    (as many as a drawing has needed), its tick layers and the pixels of its labels and legend."""

    fig: Figure
    curves: list[list[Line2D]]
    limits: list[list[Line2D]]
    ticks: list[TickLayer]
    stamps: list[Stamp]


_FIGURES: dict[int, _Reused] = {}  # joint count -> the figure reused for it


def _figure(n: int) -> _Reused:
    """The five-panel figure for ``n`` joints: axes, labels, grid and legend, without data (built once)."""
    reused = _FIGURES.get(n)
    if reused is None:
        reused = _FIGURES[n] = _new_figure(n)
    return reused


def _new_figure(n: int) -> _Reused:
    fig = new_figure(FIGSIZE)
    axes = fig.subplots(5, 1, sharex=True)
    colours = joint_colours(n)
    for ax, label in zip(axes, LABELS):
        ax.set_ylabel(label)
        ax.yaxis.set_label_coords(YLABEL_X, 0.5)  # fixed: placing it by the tick labels' widths costs a layout
    ticks = [TickLayer(ax, GRID, x_from=None if ax is axes[-1] else axes[-1], labels=True) for ax in axes]
    curves = [[Line2D([], [], color=c, lw=1.2, label=f"q{j + 1}") for j, c in enumerate(colours)] for _ in axes]
    handles = [Line2D([], [], color=c, lw=1.5) for c in colours]
    handles.append(Line2D([], [], color=LIMIT_GREY, ls="--", lw=0.9))
    axes[0].legend(handles, [f"q{j + 1}" for j in range(n)] + ["limit"], loc="upper left",
                   bbox_to_anchor=(1.01, 1.0), fontsize=9, frameon=False)
    axes[-1].set_xlabel("t [s]")
    axes[-1].xaxis.set_label_coords(0.5, XLABEL_Y)  # fixed, as the y labels
    fig.subplots_adjust(**MARGINS)
    stamps = _stamps(fig, [*(ax.yaxis.label for ax in axes), axes[-1].xaxis.label, axes[0].get_legend()])
    return _Reused(fig, curves, [[] for _ in axes], ticks, stamps)


def _stamps(fig: Figure, artists: list) -> list[Stamp]:
    """Draw ``artists`` (the text that is the same in every drawing) once, alone, keep their pixels and
    hide them: each drawing lays the pixels back on (:class:`~planner.plot.png.Stamp`) instead of
    drawing that text again, a quarter of the figure's cost. The axes' axes (whose tick labels the tick
    layers draw) are shown for this drawing only, without their tick labels: they draw the axis labels."""
    axes = [axis for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)]
    shown = [axis.get_visible() for axis in axes]
    for ax in fig.axes:
        ax.tick_params(labelleft=False, labelbottom=False)
    for axis in axes:
        axis.set_visible(True)
    fig.canvas.draw()
    stamps = [Stamp.of(fig, a) for a in artists]
    for a in artists:
        a.set_visible(False)
    for axis, visible in zip(axes, shown):
        axis.set_visible(visible)
    for ax in fig.axes:
        ax.tick_params(labelleft=True)
    fig.axes[-1].tick_params(labelbottom=True)  # the shared t axis is labelled at the bottom only
    return stamps


def _fresh_canvases() -> None:
    """In a forked child: every reused figure on a new canvas. The old canvas's renderer holds fonts (in its
    mathtext parses) that cannot cross a fork (matplotlib empties its font cache in the child for that
    reason); drawing with them fails ("invalid outline"). The axes, ticks and legend stay: rebuilding
    them would cost more than the drawing."""
    for reused in _FIGURES.values():
        caching_canvas(reused.fig)


os.register_at_fork(after_in_child=_fresh_canvases)


def warm_up(n_joints: int = 5) -> None:
    """Build and draw the empty figure for ``n_joints`` once: what a process's first joint figure
    costs beyond the others (fonts, text layouts, ticks), paid ahead by an idle worker."""
    _figure(n_joints).fig.canvas.draw()


def _clear(ax, keep: list) -> None:
    """Remove the previous drawing's data from ``ax`` but the artists ``keep`` (reused), and give it a fresh
    axes' limits and ticks."""
    for artist in [*ax.lines, *ax.texts, *ax.collections, *ax.patches]:
        if artist not in keep:
            artist.remove()
    ax.dataLim = Bbox.null()
    ax.ignore_existing_data_limits = True
    ax.set_autoscale_on(True)
    ax.yaxis.set_major_locator(AutoLocator())


def _show(ax, lines: list[Line2D], curves: list[tuple[np.ndarray, np.ndarray]]) -> None:
    """Each joint's curve on its reused line, and the data limits of them all (as ``plot`` would set them)."""
    for line, (x, y) in zip(lines, curves):
        line.set_data(x, y)
        if line.axes is None or line not in ax.lines:  # taken off by a panel without data
            ax.add_line(line)
    x, y = (np.concatenate([c[k] for c in curves]) for k in (0, 1))
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.any():
        ax.update_datalim([(x[ok].min(), y[ok].min()), (x[ok].max(), y[ok].max())])
    ax.autoscale()  # from the data limits, when the limits are next read


def _limit_lines(ax, pool: list[Line2D], limits: list[LimitLine]) -> None:
    """The dashed limit lines across ``ax`` on the reused lines of ``pool`` (grown as needed, the rest taken
    off), and their values in the axes' y data limits (as ``axhline`` would set them, without its costly
    ``add_line`` per line)."""
    while len(pool) < len(limits):
        pool.append(Line2D([0, 1], [0, 0], transform=ax.get_yaxis_transform(which="grid"), ls="--", lw=0.9))
    for line, limit in zip(pool, limits):
        line.set_ydata([limit.y, limit.y])
        line.set_color(limit.colour)
        line.set_alpha(limit.alpha)
        if line.axes is None:
            ax.add_artist(line)
    for line in pool[len(limits):]:
        if line.axes is not None:
            line.remove()
    if limits:
        ax.update_datalim([(0.0, limit.y) for limit in limits], updatex=False)


def _marks(ax, marks: list[np.ndarray], colours: list[str]) -> None:
    """Triangles on the top edge at each joint's acceleration jumps, and their note."""
    if not any(len(m) for m in marks):
        return
    edge = ax.get_xaxis_transform()
    for m, c in zip(marks, colours):
        if len(m):  # an empty unclipped line still claims a bounding box at the origin
            ax.plot(m, np.full(len(m), 0.97), "v", color=c, ms=4, transform=edge, clip_on=False)
    ax.text(0.005, 0.05, "▼ acceleration jump (jerk unbounded)", ha="left", va="bottom", transform=ax.transAxes,
            **_NOTE)


__all__ = ["draw_joints", "plot_joints", "warm_up"]
