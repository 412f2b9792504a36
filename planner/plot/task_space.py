"""The task-space figure: tool speed, tool acceleration and liquid tilt against time, per planner, with limits."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D

from planner.limits import TaskLimits
from planner.plot.envelope import axes_columns, envelope
from planner.plot.style import DPI, new_figure, planner_colour, save

FIGSIZE = (10.0, 7.5)  # [in]
COLUMNS = axes_columns(FIGSIZE[0], 0.0, 1.0, DPI)  # the whole width: finer than the axes (tight_layout), never coarser


def plot_task_space(curves: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
                    limits: TaskLimits, path: Path | str, title: str = "") -> Path:
    """Write three stacked panels sharing t: |v| of the tool point, |a| of it, and the liquid's tilt.

    Args:
        curves: Per planner, (t [s], |v| [m/s], |a| [m/s^2], tilt [deg]), each of shape (N,).
        limits: The task-space limits, drawn dashed where set.
        path: Output file (``.png``).
        title: Figure title.

    Returns:
        The written path.
    """
    fig = new_figure(FIGSIZE)
    axes = fig.subplots(3, 1, sharex=True)
    tilt = None if limits.liquid_tilt is None else float(np.degrees(limits.liquid_tilt))
    panels = ((r"tool speed $|v|$ [m/s]", limits.tool_speed), (r"tool acceleration $|a|$ [m/s$^2$]",
              limits.tool_acceleration), (r"liquid tilt [deg]", tilt))
    t_end = 0.0
    for k, (ax, (label, lim)) in enumerate(zip(axes, panels)):
        ax.set_ylabel(label)
        ax.grid(True, lw=0.4, alpha=0.5)
        for name, data in curves.items():
            t = np.asarray(data[0], float)
            t_end = max(t_end, float(t[-1]) if len(t) else 0.0)
            ax.plot(*envelope(t, np.asarray(data[k + 1], float), COLUMNS), color=planner_colour(name), lw=1.2,
                    label=name)
        if lim is not None:
            ax.axhline(lim, color="0.3", ls="--", lw=0.9, label="limit")
        ax.set_ylim(bottom=0.0)
    handles, labels = axes[0].get_legend_handles_labels()
    if "limit" not in labels and any(lim is not None for _, lim in panels):  # a limit on a lower panel only
        handles.append(Line2D([], [], color="0.3", ls="--", lw=0.9))
        labels.append("limit")
    axes[0].legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, frameon=False)
    axes[-1].set_xlabel("t [s]")
    if t_end > 0:
        axes[-1].set_xlim(0.0, t_end)
    if title:
        fig.suptitle(title)
    return save(fig, path)


__all__ = ["plot_task_space"]
