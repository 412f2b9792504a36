"""Comparison figures: one problem's durations per planner, and the speed-up over the baseline per
problem and planner (the batch's overview)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from planner.plot.style import BASELINE_GREY, finite, new_figure, planner_colour, save
from planner.rows import SummaryRow

# [in] the comparison figure's margins as tight_layout sets them; "left" before the widest planner name
COMPARISON_EDGES = {"left": 0.247, "right": 0.15, "bottom": 0.581, "top": 0.361}


def _speedup_text(x: float) -> str:
    """A speed-up for a label: one decimal, two significant digits below 0.1 (0.03, not 0.0)."""
    return f"{x:.1f}" if x >= 0.095 else f"{x:.2g}"



def _baseline_duration(rows: Sequence[SummaryRow]) -> float | None:
    """The first baseline's duration in [s] (feasible ones preferred)."""
    base = [(not r.feasible, r.duration_s) for r in rows
            if r.baseline and r.duration_s is not None and np.isfinite(r.duration_s) and r.duration_s > 0]
    base.sort(key=lambda fd: fd[0])  # stable: the first feasible baseline, else the first
    return float(base[0][1]) if base else None


def _short(text: str, n: int = 42) -> str:
    text = str(text)
    return text if len(text) <= n else text[: n - 1] + "…"


def plot_comparison(rows: Sequence[SummaryRow], path: Path | str, title: str = "") -> Path:
    """Write one problem's planner durations to a PNG as horizontal bars.

    Baselines come first, in grey; infeasible trajectories are hatched with their status; planners
    without a trajectory show their status only. A dashed line marks the baseline duration and
    each feasible bar ends with its speed-up over it.

    Args:
        rows: The problem's summary rows, one per planner (its ``planner``, ``duration_s`` in [s] or None,
            ``feasible``, ``baseline`` and ``status`` are drawn).
        path: Output file (``.png``).
        title: Figure title.

    Returns:
        The written path.
    """
    rows = sorted(rows, key=lambda r: not r.baseline)  # stable: baselines first
    base_s = _baseline_duration(rows)
    durations = finite([r.duration_s for r in rows if r.duration_s is not None])
    x_max = float(durations.max()) if len(durations) and durations.max() > 0 else 1.0
    fig = new_figure((8.5, 1.2 + 0.45 * max(len(rows), 2)))
    ax = fig.add_subplot()
    for y, r in enumerate(rows):
        d = None if r.duration_s is None or not np.isfinite(r.duration_s) else float(r.duration_s)
        feasible = r.feasible
        colour = BASELINE_GREY if r.baseline else planner_colour(r.planner)
        if d is None:
            ax.text(0.01 * x_max, y, _short(r.status), va="center", fontsize=8, color="0.35",
                    style="italic")
            continue
        if feasible:
            ax.barh(y, d, color=colour, height=0.65)
        else:
            ax.barh(y, d, color="white", edgecolor=colour, hatch="///", height=0.65, lw=1.2)
        label = f"{d:.3g} s"
        if feasible and base_s is not None and not r.baseline and d > 0:
            label += f"   ×{_speedup_text(base_s / d)}"
        if not feasible:
            status = str(r.status)
            label += "   " + _short("failed verification" if status == "ok" else status)
        ax.text(d + 0.01 * x_max, y, label, va="center", fontsize=8)
    if base_s is not None:
        ax.axvline(base_s, color="0.3", ls="--", lw=1.0)
    ax.set_yticks(range(len(rows)), [r.planner for r in rows])
    ax.set_ylim(len(rows) - 0.4, -0.6)
    ax.set_xlim(0, x_max * 1.45)
    ax.set_xlabel("duration [s]")
    ax.grid(True, axis="x", lw=0.4, alpha=0.5)
    handles = [Patch(color=BASELINE_GREY), Patch(fc="white", ec="0.3", hatch="///"),
               Line2D([], [], color="0.3", ls="--", lw=1.0)]
    labels = ["baseline", "infeasible", "baseline duration" if base_s is None else f"baseline {base_s:.3g} s"]
    ax.legend(handles, labels, loc="lower right", fontsize=8)
    ax.set_title(title or "duration per planner")
    return save(fig, path, margins=_comparison_margins(fig, ax))


def _comparison_margins(fig, ax) -> dict:
    """What ``tight_layout`` gives the comparison figure, without its extra draw: fixed edges in
    [in] but on the left, where the planner names need their width."""
    width, height = fig.get_size_inches()
    renderer = fig.canvas.get_renderer()
    names = max((t.get_window_extent(renderer).width for t in ax.get_yticklabels()), default=0.0) / fig.dpi
    return {"left": (COMPARISON_EDGES["left"] + names) / width, "right": 1 - COMPARISON_EDGES["right"] / width,
            "bottom": COMPARISON_EDGES["bottom"] / height, "top": 1 - COMPARISON_EDGES["top"] / height}


def plot_overview(table: Sequence[SummaryRow], path: Path | str) -> Path:
    """Write the speed-up over the baseline per problem and planner to a PNG as grouped bars.

    Args:
        table: Summary rows (their ``problem``, ``planner``, ``speedup``: the baseline duration over
            the planner's duration, or None, and ``feasible``); infeasible bars are hatched, missing
            ones marked "n/a".
        path: Output file (``.png``).

    Returns:
        The written path.
    """
    problems = list(dict.fromkeys(r.problem for r in table))
    planners = list(dict.fromkeys(r.planner for r in table))
    cell = {(r.problem, r.planner): r for r in table}
    n_p, n_k = max(len(problems), 1), max(len(planners), 1)
    width = 0.8 / n_k
    fig = new_figure((min(max(6.0, 1.2 + 0.3 * n_p * n_k + 0.4 * n_p), 18.0), 4.8))
    ax = fig.add_subplot()
    values = finite([r.speedup for r in table if r.speedup is not None])
    top = max(float(values.max()) if len(values) else 1.0, 1.0)
    for k, name in enumerate(planners):
        colour = planner_colour(name)
        for i, prob in enumerate(problems):
            r = cell.get((prob, name))
            if r is None:
                continue
            x = i - 0.4 + width * (k + 0.5)
            s = r.speedup
            if s is None or not np.isfinite(s):
                ax.text(x, 0.02 * top, "n/a", ha="center", va="bottom", fontsize=7, color="0.4", rotation=90)
                continue
            if r.feasible:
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
    return save(fig, path)


__all__ = ["plot_comparison", "plot_overview"]
