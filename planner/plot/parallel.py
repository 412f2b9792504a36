"""Figures of the planar 3-RRR (seed §5): configurations (Figures 9-11) and workspaces (12-13).

Drawn on a bare Agg ``Figure`` (no pyplot state), like the rest of :mod:`planner.plot`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from planner.plot.png import save_png
from planner.plot.style import new_figure
from planner.robot.parallel import Parallel3RRR
from planner.robot.parallel_workspace import ParallelWorkspace

_LINK = (0.0, 0.5, 1.0)          # the seed's link colour
_SIGN = {1: "+", -1: "-"}


def _base(ax, robot: Parallel3RRR) -> None:
    tri = robot.base_vertices
    ax.fill(tri[:, 0], tri[:, 1], color="yellow", alpha=0.1, zorder=0)
    ax.plot(*np.vstack([tri, tri[:1]]).T, color="goldenrod", lw=0.8, zorder=1)
    ax.plot(tri[:, 0], tri[:, 1], "ko", ms=7, zorder=4)
    for i, p in enumerate(tri):
        ax.annotate(f"PB{i + 1}", p, textcoords="offset points", xytext=(-10, -14), fontsize=8)


def plot_configuration(robot: Parallel3RRR, x: float, y: float, a: float, path: Path,
                       modes: Sequence[tuple[int, int, int]] = ((1, 1, 1), (-1, -1, -1)),
                       title: str | None = None) -> Path:
    """Draw one pose in several working modes side by side (seed Figures 9-11: both elbow choices).

    Args:
        robot: The parallel robot.
        x, y: Platform centre C in [mm].
        a: Platform orientation in [rad].
        path: Output file (``.png``).
        modes: Elbow signs of the panels; the seed's two panels are all "+" and all "-".
        title: Figure title; default states the pose.

    Returns:
        The written path.

    Raises:
        UnreachableError: the pose is outside the workspace (from :meth:`Parallel3RRR.ik_modes`).
    """
    available: dict[tuple[int, ...], np.ndarray] = dict(robot.ik_modes(x, y, a))
    fig = new_figure((5.2 * len(modes), 5.4))
    for k, signs in enumerate(modes):
        ax = fig.add_subplot(1, len(modes), k + 1)
        _base(ax, robot)
        leg = None
        theta = available.get(tuple(signs))
        if theta is not None:
            leg = robot.legs(x, y, a, theta)
            plat = leg.platform
            ax.fill(plat[:, 0], plat[:, 1], color="red", alpha=0.3, zorder=2)
            for i in range(3):
                ax.plot(*np.array([leg.base[i], leg.elbows[i]]).T, "-o", lw=2, color=_LINK, ms=4, zorder=3)
                ax.plot(*np.array([leg.elbows[i], plat[i]]).T, "-o", lw=2, color=_LINK, ms=4, alpha=0.6, zorder=3)
        ax.plot(x, y, "r+", ms=10, mew=2, zorder=5)
        label = "(" + ",".join(_SIGN[int(s)] for s in signs) + ")"
        if theta is not None:
            sing = robot.singularity(x, y, a, theta)
            deg = ", ".join(f"{v:.1f}" for v in np.degrees(theta))
            ax.set_title(f"elbows {label}: theta = ({deg}) deg\nsingularity distance I {sing.type1:.2f}, "
                         f"II {sing.type2:.2f}", fontsize=9)
        else:
            ax.set_title(f"elbows {label}: no such working mode", fontsize=9)
        ax.set_xlim(-50, 550)
        ax.set_ylim(-100, 500)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
    fig.suptitle(title or f"{robot.name}: C = ({x:.1f}, {y:.1f}) mm, a = {a:.4f} rad ({np.degrees(a):.2f} deg)")
    fig.tight_layout()
    path = save_png(fig, path)
    return path


def plot_workspace(robot: Parallel3RRR, ws: ParallelWorkspace, path: Path, color_by_singularity: bool = True,
                   title: str | None = None) -> Path:
    """Draw the feasible platform centres of one orientation (seed Figures 12-13).

    Args:
        robot: The parallel robot.
        ws: The workspace from :func:`planner.robot.parallel_workspace.workspace`.
        path: Output file (``.png``).
        color_by_singularity: Colour feasible points by distance to singularity when ``ws`` has it;
            otherwise plain green as in the seed.
        title: Figure title; default states the orientation and area.

    Returns:
        The written path.
    """
    fig = new_figure((6.8, 5.8))
    ax = fig.add_subplot(1, 1, 1)
    _base(ax, robot)
    size = float(np.clip(40.0 * (25.0 / ws.grid) ** 2, 0.2, 40.0))
    out = ws.points[~ws.feasible]
    ax.scatter(out[:, 0], out[:, 1], s=size, color="0.8", marker=".", linewidths=0, label="infeasible")
    pts = ws.feasible_points
    if color_by_singularity and ws.singularity is not None:
        sc = ax.scatter(pts[:, 0], pts[:, 1], s=size, c=ws.singularity[ws.feasible], cmap="viridis",
                        vmin=0.0, vmax=1.0, linewidths=0, label="feasible")
        fig.colorbar(sc, ax=ax, shrink=0.8, label="distance to singularity (best working mode)")
    else:
        ax.scatter(pts[:, 0], pts[:, 1], s=size, color=(0.0, 0.5, 0.0), linewidths=0, label="feasible")
    ax.set_xlim(-20, 525)
    ax.set_ylim(-30, 460)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title or f"{robot.name}: workspace for a = {ws.orientation:.4f} rad, {ws.grid}x{ws.grid} grid\n"
                 f"{ws.n_feasible}/{ws.n_points} points, area {ws.area_mm2:.0f} mm^2", fontsize=10)
    fig.tight_layout()
    path = save_png(fig, path)
    return path
