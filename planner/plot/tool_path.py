"""The tool-path figure: end-effector paths in 3-D and in their widest 2-D view, with waypoints,
a reference path and the pillars. Paths that coincide (joint-space baselines sharing one
geometry) are drawn once, labelled with every name."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Patch
from matplotlib.ticker import AutoLocator, MaxNLocator
from matplotlib.transforms import Bbox
from mpl_toolkits.mplot3d.axes3d import Axes3D

from planner.plot.style import new_figure, planner_colour, save
from planner.plot.textcache import caching_canvas

_AXES = "xyz"
# What tight_layout(rect=(0, 0.06, 1, 1)) gives for every path shape (the 3-D view fills its box), fixed:
# it costs a second draw.
# The 2-D view's title height in [axes fraction], fixed: where matplotlib places it (nothing of those axes
# reaches above their top), without its search of the axes' extents for a place. The 3-D view's title
# is placed by matplotlib: above its axes' extent.
_TITLE_Y = 1.0
MARGINS = {"left": 0.012, "right": 0.988, "bottom": 0.154, "top": 0.891, "wspace": 0.16}


def plot_tool_path(paths: Mapping[str, np.ndarray], path: Path | str, waypoints: np.ndarray | None = None,
                   obstacles: Sequence = (), reference: np.ndarray | None = None, title: str = "") -> Path:
    """Write the end-effector paths to a PNG: a 3-D view and the widest 2-D view.

    The 2-D view is the top view (x-y) when there are pillars, else the plane of the two axes
    with the largest spread (y-z for a path in the x = 0 plane).

    Args:
        paths: Tool positions per planner in [m]. Shape (N, 3) each.
        path: Output file (``.png``).
        waypoints: Task waypoints in [m], drawn numbered. Shape (k, 3).
        obstacles: Vertical pillars as (centre, radius): centre (2,) in [m], radius in [m].
        reference: The geometric path the planners should follow, in [m], dashed. Shape (M, 3).
        title: Figure title.

    Returns:
        The written path.
    """
    pts = _finite_rows(list(paths.values()) + [waypoints, reference])
    obstacles = [(np.asarray(c, float)[:2], float(r)) for c, r in obstacles]
    lo, hi = (pts.min(0), pts.max(0)) if len(pts) else (np.zeros(3), np.ones(3))
    for c, r in obstacles:
        lo[:2], hi[:2] = np.minimum(lo[:2], c - r), np.maximum(hi[:2], c + r)
    thin = int(np.argmin(hi - lo))
    view = (0, 1) if obstacles else tuple(i for i in range(3) if i != thin)
    lines = _merge_coincident(paths, tol=min(2e-3, 5e-3 * float(np.max(hi - lo))))

    fig, ax, side = _figure()
    for label, colour, p in lines:
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=colour, lw=1.8, label=label)
    if reference is not None:
        r = np.asarray(reference, float)
        ax.plot(r[:, 0], r[:, 1], r[:, 2], "k--", lw=1.0, label="reference")
    box = _equal_box(ax, lo, hi)
    for c, rad in obstacles:
        _cylinder(ax, c, rad, box[2])
    if waypoints is not None:
        w = np.asarray(waypoints, float)
        ax.scatter(w[:, 0], w[:, 1], w[:, 2], color="k", s=25, depthshade=False, label="waypoints")
        for i, p in enumerate(w):
            ax.text(p[0], p[1], p[2], f" {i + 1}", fontsize=9, fontweight="bold")
    ax.view_init(elev=35 if thin == 2 else 15, azim={0: -20, 1: -70, 2: -60}[thin])
    ax.set_xlabel("x [m]", labelpad=12)
    ax.set_ylabel("y [m]", labelpad=12)
    ax.set_zlabel("z [m]", labelpad=12)
    handles, labels = ax.get_legend_handles_labels()
    if obstacles:
        handles.append(Patch(color="tab:gray", alpha=0.35))
        labels.append("pillars")
    ax.set_title("tool path")

    i, k = view
    for _, colour, p in lines:
        side.plot(p[:, i], p[:, k], color=colour, lw=1.8)
    if reference is not None:
        r = np.asarray(reference, float)
        side.plot(r[:, i], r[:, k], "k--", lw=1.0)
    for c, rad in obstacles:
        side.add_patch(Circle(tuple(c), rad, fc="tab:gray", ec="0.3", alpha=0.35))
    if waypoints is not None:
        w = np.asarray(waypoints, float)
        side.plot(w[:, i], w[:, k], "ko", ms=5)
        for j, p in enumerate(w):
            side.annotate(str(j + 1), (p[i], p[k]), xytext=(4, 4), textcoords="offset points", fontweight="bold")
    side.margins(0.06)
    side.set_aspect("equal", adjustable="datalim")
    side.grid(True, lw=0.4, alpha=0.5)
    side.set_xlabel(f"{_AXES[i]} [m]")
    side.set_ylabel(f"{_AXES[k]} [m]")
    side.set_title({(0, 1): "top view (x-y)", (1, 2): "side view (y-z)", (0, 2): "side view (x-z)"}[(i, k)],
                   y=_TITLE_Y)
    fig.suptitle(title)  # "" draws nothing
    if labels:
        fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 8), fontsize=9, frameon=False)
    return save(fig, path, margins=MARGINS)


_REUSED: list[tuple[Figure, Axes3D, Axes]] = []  # the figure, its 3-D view and its 2-D view, once built


def _figure() -> tuple[Figure, Axes3D, Axes]:
    """The figure and its two axes, emptied of the previous drawing (built once per process: a new 3-D
    axes and its ticks cost about a fifth of the figure)."""
    if not _REUSED:
        fig = new_figure((13, 6.2))
        _REUSED.append((fig, cast(Axes3D, fig.add_subplot(1, 2, 1, projection="3d")), fig.add_subplot(1, 2, 2)))
        return _REUSED[0]
    fig, ax, side = _REUSED[0]
    for legend in list(fig.legends):
        legend.remove()
    for axes in (ax, side):
        for artist in [*axes.lines, *axes.collections, *axes.texts, *axes.patches]:
            artist.remove()
        axes.dataLim = Bbox.null()
        axes.ignore_existing_data_limits = True
        axes.set_autoscale_on(True)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(AutoLocator())
    return fig, ax, side


def _fresh_canvas() -> None:
    """In a forked child: the reused figure on a new canvas (a renderer's fonts do not cross a fork; see
    :func:`planner.plot.joints._fresh_canvases`)."""
    for fig, _, _ in _REUSED:
        caching_canvas(fig)


os.register_at_fork(after_in_child=_fresh_canvas)


def _merge_coincident(paths: Mapping[str, np.ndarray], tol: float) -> list[tuple[str, str, np.ndarray]]:
    """One line per distinct geometry: paths within ``tol`` [m] of each other both ways (the
    joint-space baselines share one; planners following the reference share another) become one
    line labelled with every name, in the first one's colour."""
    groups: list[tuple[list[str], np.ndarray, np.ndarray]] = []
    for name, p in paths.items():
        p = np.asarray(p, float)
        p = p[np.isfinite(p).all(1)]
        if not len(p):
            continue
        dense = _resample(p, tol / 2)
        for names, _, q in groups:
            if _within(dense, q, tol) and _within(q, dense, tol):
                names.append(name)
                break
        else:
            groups.append(([name], p, dense))
    return [(" = ".join(names), planner_colour(names[0]), p) for names, p, _ in groups]


def _within(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """Whether every point of ``a`` lies within ``tol`` [m] of some point of ``b`` (shapes (N, 3), (M, 3)).

    A cell list: ``b``'s points sorted by cubes of side 2 ``tol`` (x, then y, then z). The points within
    ``tol`` of a point lie in the 2 x 2 x 2 cubes its own cube of side 2 ``tol`` overlaps, which are
    four runs of the sorted points (the two cubes along z are neighbours in the order): only those
    are measured.
    """
    side = 2.0 * tol
    origin = np.minimum(a.min(axis=0), b.min(axis=0)) - side
    cells_b = np.floor((b - origin) / side).astype(np.int64)
    low = np.floor((a - tol - origin) / side).astype(np.int64)  # the lower of the two cubes per axis
    dims = np.maximum(cells_b.max(axis=0), low.max(axis=0)) + 3

    def key(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        return (x * dims[1] + y) * dims[2] + z

    keys_b = key(*cells_b.T)
    order = np.argsort(keys_b)
    keys_b, b = keys_b[order], b[order]
    x, y, z = low.T
    lo = np.stack([np.searchsorted(keys_b, key(x + i, y + j, z), "left") for i in (0, 1) for j in (0, 1)], 1)
    hi = np.stack([np.searchsorted(keys_b, key(x + i, y + j, z + 1), "right") for i in (0, 1) for j in (0, 1)], 1)
    run = (hi - lo).ravel()  # the four runs of each point of a, in order
    n = run.reshape(len(a), 4).sum(axis=1)
    if not n.all():  # a point with no point of b in reach
        return False
    idx = np.arange(run.sum()) + np.repeat(lo.ravel() - (np.cumsum(run) - run), run)
    d2 = ((b[idx] - np.repeat(a, n, axis=0)) ** 2).sum(axis=1)
    return bool(np.minimum.reduceat(d2, np.cumsum(n) - n).max() <= tol * tol)


def _resample(p: np.ndarray, step: float, max_points: int = 20000) -> np.ndarray:
    """Points every ``step`` [m] of arc length along the polyline p (at most ``max_points``)."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    if s[-1] <= 0:
        return p[:1]
    u = np.linspace(0.0, s[-1], int(min(max(s[-1] / step, 2), max_points)) + 1)
    return np.column_stack([np.interp(u, s, p[:, k]) for k in range(p.shape[1])])


def _finite_rows(arrays: list) -> np.ndarray:
    rows = [np.asarray(a, float).reshape(-1, 3) for a in arrays if a is not None and len(a)]
    p = np.concatenate(rows) if rows else np.zeros((0, 3))
    return p[np.isfinite(p).all(1)]


def _cylinder(ax, centre: np.ndarray, radius: float, z_range: tuple[float, float]) -> None:
    th = np.linspace(0.0, 2 * np.pi, 48)
    x, y = centre[0] + radius * np.cos(th), centre[1] + radius * np.sin(th)
    z = np.array(z_range)
    ax.plot_surface(np.tile(x, (2, 1)), np.tile(y, (2, 1)), np.repeat(z[:, None], len(th), 1),
                    color="tab:gray", alpha=0.3, linewidth=0, shade=False)
    for zz in z:
        ax.plot(x, y, np.full_like(x, zz), color="0.35", lw=0.6)


def _equal_box(ax, lo: np.ndarray, hi: np.ndarray) -> list[tuple[float, float]]:
    """Axis limits and box aspect from the data ranges: one metre is one length on every axis,
    with each side at least 25 % of the longest so flat paths keep a visible box (a short side
    gets two ticks). Returns the (low, high) limits per axis in [m]."""
    span = hi - lo
    longest = max(float(span.max()), 1e-3)
    side = np.maximum(span, 0.25 * longest) * 1.1
    mid = (lo + hi) / 2
    box = [(float(m - s / 2), float(m + s / 2)) for m, s in zip(mid, side)]
    for axis, s in zip((ax.xaxis, ax.yaxis, ax.zaxis), side):
        if s < 0.45 * longest:
            axis.set_major_locator(MaxNLocator(nbins=2))
    ax.set_xlim(*box[0])
    ax.set_ylim(*box[1])
    ax.set_zlim(*box[2])
    ax.set_box_aspect(tuple(side), zoom=0.88)
    return box


__all__ = ["plot_tool_path"]
