"""Figures of planned trajectories and of planner comparisons.

* :func:`plot_joints`: q, q_dot, q_ddot, q_dddot and tau against time, with the limits.
* :func:`plot_tool_path`: the end-effector paths in 3-D and in their widest 2-D view, with
  waypoints, a reference path and the pillars.
* :func:`plot_comparison`: one problem's durations per planner against the baseline.
* :func:`plot_overview`: speed-up over the baseline per problem and planner.

Every function draws on a :class:`~matplotlib.figure.Figure` with the Agg canvas (no pyplot, no
global state), writes a PNG and returns its path. A planner keeps its colour in every figure.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.ticker import MaxNLocator
from scipy.spatial import cKDTree

from planner.limits import Limits
from planner.plot.png import save_png

DPI = 110
JOINT_MARGINS = {"left": 0.08, "right": 0.90, "top": 0.95, "bottom": 0.05, "hspace": 0.12}  # fixed: no tight_layout
ENVELOPE_BUCKETS = 2000  # curves longer than twice this are drawn as their min/max envelope
BASELINE_GREY = "#9a9a9a"
_PLANNER_COLOURS = {
    "toppra": "tab:blue", "ruckig": "tab:orange", "topp_jerk": "tab:green", "ruckig_online": "tab:red",
    "lspb": "tab:purple", "cubic": "tab:brown", "spline": "tab:pink",
}
_SPARE_COLOURS = ("tab:olive", "tab:cyan", "tab:gray", "#1b9e77", "#d95f02", "#7570b3")


def _speedup_text(x: float) -> str:
    """A speed-up for a label: one decimal, two significant digits below 0.1 (0.03, not 0.0)."""
    return f"{x:.1f}" if x >= 0.095 else f"{x:.2g}"


def planner_colour(name: str) -> str:
    """The colour a planner has in every figure (known planners fixed, others by a stable hash)."""
    return _PLANNER_COLOURS.get(name, _SPARE_COLOURS[zlib.crc32(name.encode()) % len(_SPARE_COLOURS)])


def _new_figure(figsize: tuple[float, float]) -> Figure:
    fig = Figure(figsize=figsize, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: Path | str, rect: tuple | None = None, margins: dict | None = None) -> Path:
    """Lay out (fixed ``margins`` for ``subplots_adjust``, else ``tight_layout``, which costs a draw) and write."""
    if margins is not None:
        fig.subplots_adjust(**margins)
    else:
        fig.tight_layout(rect=rect)
    return save_png(fig, path, DPI)


def _envelope(t: np.ndarray, y: np.ndarray, buckets: int = ENVELOPE_BUCKETS) -> tuple[np.ndarray, np.ndarray]:
    """A long curve thinned for drawing: the minimum and maximum of each of ``buckets`` runs of samples.

    At a figure's width (about 1000 pixels) this draws the same picture, peaks included, from a
    few thousand points instead of one per millisecond (a 300 s trajectory has 300 001).
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    if len(t) <= 2 * buckets:
        return t, y
    start = np.linspace(0, len(t), buckets + 1).astype(int)[:-1]
    end = np.append(start[1:], len(t)) - 1
    lo, hi = np.minimum.reduceat(y, start), np.maximum.reduceat(y, start)
    return np.column_stack([t[start], t[end]]).ravel(), np.column_stack([lo, hi]).ravel()


def _finite(*arrays) -> np.ndarray:
    """All finite values of the arrays (None skipped), flattened."""
    vals = [np.asarray(a, float).ravel() for a in arrays if a is not None]
    v = np.concatenate(vals) if vals else np.zeros(0)
    return v[np.isfinite(v)]


# --------------------------------------------------------------------------------------------
# Joint trajectories


def _joint_limit_lines(ax, lower, upper, colours: list) -> None:
    """Dashed lines at each joint's lower and upper limit (grey when all joints share them)."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    if np.allclose(lower, lower[0]) and np.allclose(upper, upper[0]):
        for v in {float(lower[0]), float(upper[0])}:
            ax.axhline(v, color="0.45", ls="--", lw=0.9)
        return
    for j, c in enumerate(colours):
        for v in (lower[j], upper[j]):
            ax.axhline(v, color=c, ls="--", lw=0.9, alpha=0.8)


def _jerk_bound(qddd: np.ndarray, limits: Limits) -> float:
    """A robust half-range for the jerk axis in [rad/s^3]: 3 j_max, else 1.5x the 99.5th
    percentile of |q_dddot| but at least 10 a_max (a_max reached in 0.1 s), so that jerk
    only at acceleration jumps (zero, or round-off, elsewhere) still gives a readable scale."""
    if limits.j_max is not None:
        return 3.0 * float(np.max(limits.j_max))
    v = np.abs(_finite(qddd))
    p = float(np.percentile(v, 99.5)) if len(v) else 0.0
    return max(1.5 * p, 10.0 * float(np.max(limits.a_max)))


def plot_joints(t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, qddd: np.ndarray,
                tau: np.ndarray | None, limits: Limits, path: Path | str, title: str = "") -> Path:
    """Write the joint trajectories and their limits to a PNG: five stacked panels sharing t.

    Position limits are drawn only where they keep the axis within 1.5x the data range. The jerk
    axis is clipped to a robust range (3 j_max, or the 99.5th percentile without a jerk limit,
    where acceleration jumps give spikes) and marked "clipped" when the data exceed it; jumps of
    the acceleration that the jerk samples do not show (piecewise-constant acceleration) are
    marked with triangles on the jerk panel's top edge.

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
    t = np.asarray(t, float)
    n = np.asarray(q).shape[1]
    colours = [f"C{j % 10}" for j in range(n)]
    fig = _new_figure((10, 11))
    axes = fig.subplots(5, 1, sharex=True)
    panels = (
        (q, r"$q$ [rad]", None),
        (qd, r"$\dot{q}$ [rad/s]", limits.v_max),
        (qdd, r"$\ddot{q}$ [rad/s$^2$]", limits.a_max),
        (qddd, r"$\dddot{q}$ [rad/s$^3$]", limits.j_max),
        (tau, r"$\tau$ [N m]", limits.tau_max),
    )
    for ax, (data, label, lim) in zip(axes, panels):
        ax.set_ylabel(label)
        ax.grid(True, lw=0.4, alpha=0.5)
        if data is None:
            ax.text(0.5, 0.5, "not computed", transform=ax.transAxes, ha="center", va="center", color="0.4")
            ax.set_yticks([])
            continue
        data = np.asarray(data, float)
        for j in range(n):
            ax.plot(*_envelope(t, data[:, j]), color=colours[j], lw=1.2, label=f"q{j + 1}")
        if lim is not None:
            _joint_limit_lines(ax, -np.asarray(lim, float), lim, colours)
    _position_limits(axes[0], q, limits, colours)
    _jerk_axis(axes[3], t, qdd, qddd, limits, colours)

    handles = [Line2D([], [], color=c, lw=1.5) for c in colours]
    handles.append(Line2D([], [], color="0.45", ls="--", lw=0.9))
    axes[0].legend(handles, [f"q{j + 1}" for j in range(n)] + ["limit"], loc="upper left",
                   bbox_to_anchor=(1.01, 1.0), fontsize=9, frameon=False)
    axes[-1].set_xlabel("t [s]")
    if len(t):
        axes[-1].set_xlim(t[0], t[-1])
    if title:
        fig.suptitle(title)
    return _save(fig, path, margins=JOINT_MARGINS)


def _position_limits(ax, q, limits: Limits, colours: list) -> None:
    """Position limits, each only if the axis stays within 1.5x the data range."""
    v = _finite(q)
    if not len(v):
        return
    lo, hi = float(v.min()), float(v.max())
    span = max(hi - lo, 1e-3)
    keep = lambda x: max(hi, x) - min(lo, x) <= 1.5 * span  # noqa: E731
    drawn = []
    same = np.allclose(limits.q_min, limits.q_min[0]) and np.allclose(limits.q_max, limits.q_max[0])
    for j, c in enumerate(colours):
        for x in (limits.q_min[j], limits.q_max[j]):
            if keep(float(x)) and not (same and j > 0):
                ax.axhline(x, color="0.45" if same else c, ls="--", lw=0.9, alpha=0.8)
                drawn.append(float(x))
    lo, hi = min([lo, *drawn]), max([hi, *drawn])
    pad = 0.05 * max(hi - lo, 1e-3)
    ax.set_ylim(lo - pad, hi + pad)


def _jerk_axis(ax, t, qdd, qddd, limits: Limits, colours: list) -> None:
    """Clip the jerk axis to :func:`_jerk_bound` and mark acceleration jumps the jerk samples
    do not show (piecewise-constant acceleration: the jerk there is unbounded)."""
    v = np.abs(_finite(qddd))
    bound = _jerk_bound(qddd, limits)
    note = dict(transform=ax.transAxes, fontsize=8, color="0.25",
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.7", alpha=0.9))
    if len(v) and v.max() > bound * 1.05:
        ax.set_ylim(-bound * 1.05, bound * 1.05)
        ax.text(0.995, 0.95, f"clipped at ±{bound:.3g} (peak {v.max():.3g} rad/s³)", ha="right", va="top", **note)
    elif limits.j_max is None and (not len(v) or v.max() < 1e-9 * bound):
        ax.set_ylim(-bound, bound)
    t, qdd, qddd = np.asarray(t, float), np.asarray(qdd, float), np.asarray(qddd, float)
    if len(t) < 2:
        return
    with np.errstate(invalid="ignore"):
        rate = np.abs(np.diff(qdd, axis=0)) / np.diff(t)[:, None]
        shown = np.maximum(np.abs(qddd[:-1]), np.abs(qddd[1:]))
        jumps = (rate > bound) & (rate > 2.0 * shown)
    if not jumps.any():
        return
    edge = ax.get_xaxis_transform()
    for j, c in enumerate(colours):
        tj = t[1:][jumps[:, j]]
        if len(tj):  # an empty unclipped line still claims a bounding box at the origin
            ax.plot(tj, np.full(len(tj), 0.97), "v", color=c, ms=4, transform=edge, clip_on=False)
    ax.text(0.005, 0.05, "▼ acceleration jump (jerk unbounded)", ha="left", va="bottom", **note)


# --------------------------------------------------------------------------------------------
# Tool paths

_AXES = "xyz"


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
    wide = [j for j in range(3) if j != thin]
    view = (0, 1) if obstacles else (wide[0], wide[1])
    lines = _merge_coincident(paths, tol=min(2e-3, 5e-3 * float(np.max(hi - lo))))

    fig = _new_figure((13, 6.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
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

    side = fig.add_subplot(1, 2, 2)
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
    side.set_title({(0, 1): "top view (x-y)", (1, 2): "side view (y-z)", (0, 2): "side view (x-z)"}[view])
    if title:
        fig.suptitle(title)
    if labels:
        fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 8), fontsize=9, frameon=False)
    return _save(fig, path, rect=(0, 0.06, 1, 1))


def _merge_coincident(paths: Mapping[str, np.ndarray], tol: float) -> list[tuple[str, str, np.ndarray]]:
    """One line per distinct geometry: paths within ``tol`` [m] of each other both ways (the
    joint-space baselines share one; planners following the reference share another) become one
    line labelled with every name, in the first one's colour."""
    groups: list[tuple[list[str], np.ndarray, np.ndarray, cKDTree]] = []
    for name, p in paths.items():
        p = np.asarray(p, float)
        p = p[np.isfinite(p).all(1)]
        if not len(p):
            continue
        dense = _resample(p, tol / 2)
        tree = cKDTree(dense)
        for names, _, q, qtree in groups:
            if tree.query(q, distance_upper_bound=2 * tol)[0].max() <= tol and \
                    qtree.query(dense, distance_upper_bound=2 * tol)[0].max() <= tol:
                names.append(name)
                break
        else:
            groups.append(([name], p, dense, tree))
    return [(" = ".join(names), planner_colour(names[0]), p) for names, p, _, _ in groups]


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


# --------------------------------------------------------------------------------------------
# Comparisons


def _baseline_duration(rows: Sequence[Mapping]) -> float | None:
    """The first baseline's duration (feasible ones preferred)."""
    base = [r for r in rows if r.get("baseline") and r.get("duration_s") is not None
            and np.isfinite(r["duration_s"]) and r["duration_s"] > 0]
    base.sort(key=lambda r: not r.get("feasible"))
    return float(base[0]["duration_s"]) if base else None


def _short(text: str, n: int = 42) -> str:
    text = str(text)
    return text if len(text) <= n else text[: n - 1] + "…"


def plot_comparison(rows: Sequence[Mapping], path: Path | str, title: str = "") -> Path:
    """Write one problem's planner durations to a PNG as horizontal bars.

    Baselines come first, in grey; infeasible trajectories are hatched with their status; planners
    without a trajectory show their status only. A dashed line marks the baseline duration and
    each feasible bar ends with its speed-up over it.

    Args:
        rows: Per planner: ``planner`` (str), ``duration_s`` (float in [s] or None),
            ``feasible`` (bool), ``baseline`` (bool), ``status`` (str).
        path: Output file (``.png``).
        title: Figure title.

    Returns:
        The written path.
    """
    rows = sorted(rows, key=lambda r: not r.get("baseline"))  # stable: baselines first
    base_s = _baseline_duration(rows)
    durations = _finite([r["duration_s"] for r in rows if r.get("duration_s") is not None])
    x_max = float(durations.max()) if len(durations) and durations.max() > 0 else 1.0
    fig = _new_figure((8.5, 1.2 + 0.45 * max(len(rows), 2)))
    ax = fig.add_subplot()
    for y, r in enumerate(rows):
        d, feasible = r.get("duration_s"), bool(r.get("feasible"))
        d = None if d is None or not np.isfinite(d) else float(d)
        colour = BASELINE_GREY if r.get("baseline") else planner_colour(r["planner"])
        if d is None:
            ax.text(0.01 * x_max, y, _short(r.get("status", "")), va="center", fontsize=8, color="0.35",
                    style="italic")
            continue
        if feasible:
            ax.barh(y, d, color=colour, height=0.65)
        else:
            ax.barh(y, d, color="white", edgecolor=colour, hatch="///", height=0.65, lw=1.2)
        label = f"{d:.3g} s"
        if feasible and base_s is not None and not r.get("baseline") and d > 0:
            label += f"   ×{_speedup_text(base_s / d)}"
        if not feasible:
            status = str(r.get("status") or "ok")
            label += "   " + _short("failed verification" if status == "ok" else status)
        ax.text(d + 0.01 * x_max, y, label, va="center", fontsize=8)
    if base_s is not None:
        ax.axvline(base_s, color="0.3", ls="--", lw=1.0)
    ax.set_yticks(range(len(rows)), [r["planner"] for r in rows])
    ax.set_ylim(len(rows) - 0.4, -0.6)
    ax.set_xlim(0, x_max * 1.45)
    ax.set_xlabel("duration [s]")
    ax.grid(True, axis="x", lw=0.4, alpha=0.5)
    handles = [Patch(color=BASELINE_GREY), Patch(fc="white", ec="0.3", hatch="///"),
               Line2D([], [], color="0.3", ls="--", lw=1.0)]
    labels = ["baseline", "infeasible", "baseline duration" if base_s is None else f"baseline {base_s:.3g} s"]
    ax.legend(handles, labels, loc="lower right", fontsize=8)
    ax.set_title(title or "duration per planner")
    return _save(fig, path)


def plot_overview(table: Sequence[Mapping], path: Path | str) -> Path:
    """Write the speed-up over the baseline per problem and planner to a PNG as grouped bars.

    Args:
        table: Rows with ``problem`` (str), ``planner`` (str), ``speedup`` (baseline duration over
            the planner's duration, or None) and ``feasible`` (bool); infeasible bars are hatched,
            missing ones marked "n/a".
        path: Output file (``.png``).

    Returns:
        The written path.
    """
    problems = list(dict.fromkeys(r["problem"] for r in table))
    planners = list(dict.fromkeys(r["planner"] for r in table))
    cell = {(r["problem"], r["planner"]): r for r in table}
    n_p, n_k = max(len(problems), 1), max(len(planners), 1)
    width = 0.8 / n_k
    fig = _new_figure((min(max(6.0, 1.2 + 0.3 * n_p * n_k + 0.4 * n_p), 18.0), 4.8))
    ax = fig.add_subplot()
    values = _finite([r.get("speedup") for r in table if r.get("speedup") is not None])
    top = max(float(values.max()) if len(values) else 1.0, 1.0)
    for k, name in enumerate(planners):
        colour = planner_colour(name)
        for i, prob in enumerate(problems):
            r = cell.get((prob, name))
            if r is None:
                continue
            x = i - 0.4 + width * (k + 0.5)
            s = r.get("speedup")
            if s is None or not np.isfinite(s):
                ax.text(x, 0.02 * top, "n/a", ha="center", va="bottom", fontsize=7, color="0.4", rotation=90)
                continue
            if r.get("feasible"):
                ax.bar(x, s, width * 0.92, color=colour)
            else:
                ax.bar(x, s, width * 0.92, color="white", edgecolor=colour, hatch="///", lw=1.0)
            if n_p * n_k <= 60:
                ax.text(x, s + 0.01 * top, _speedup_text(s), ha="center", va="bottom", fontsize=7)
    ax.axhline(1.0, color="0.3", ls="--", lw=1.0)
    ax.set_xticks(range(len(problems)), problems, rotation=25 if len(problems) > 4 else 0,
                  ha="right" if len(problems) > 4 else "center")
    ax.set_xlim(-0.6, len(problems) - 0.4)
    ax.set_ylim(0, top * 1.12)
    ax.set_ylabel("speed-up over the baseline [×]")
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    handles: list[Artist] = [Patch(color=planner_colour(p)) for p in planners]
    handles += [Patch(fc="white", ec="0.3", hatch="///"), Line2D([], [], color="0.3", ls="--")]
    ax.legend(handles, planners + ["infeasible", "baseline (×1)"], fontsize=8, loc="upper left",
              bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_title("speed-up over the baseline per problem")
    return _save(fig, path)


__all__ = ["plot_comparison", "plot_joints", "plot_overview", "plot_tool_path", "planner_colour"]
