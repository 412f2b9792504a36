"""Figure of a sampled serial-arm workspace (seed report §2, Figure 2): a 3-D scatter of the
reachable tool points and a side view (radial distance from the base axis against height)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner.plot.png import save_png
from planner.plot.style import new_figure

if TYPE_CHECKING:
    from planner.robot.workspace import Workspace


def plot_workspace(ws: Workspace, path: Path, max_points: int = 20000, seed: int = 0) -> Path:
    """Write the reachable points of a :class:`~planner.robot.workspace.Workspace` to a PNG.

    Args:
        ws: The sampled workspace.
        path: Output file (``.png``).
        max_points: Points drawn at most (a seeded random subset of the samples).
        seed: Seed of that subset.

    Returns:
        The written path.
    """
    pts = ws.points
    if len(pts) > max_points:
        pts = pts[np.random.default_rng(seed).choice(len(pts), max_points, replace=False)]
    ext = ws.extent
    sh = np.array(ext.shoulder)

    fig = new_figure((11, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], c=pts[:, 2], cmap="viridis", s=2, alpha=0.5, linewidths=0)
    ax.scatter(*sh, color="red", s=20, label="shoulder")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_box_aspect((np.ptp(pts[:, 0]) or 1, np.ptp(pts[:, 1]) or 1, np.ptp(pts[:, 2]) or 1))
    ax.legend(loc="upper left")
    ax.set_title(f"{ws.robot}: reachable tool points ({ws.ranges} ranges)")

    side = fig.add_subplot(1, 2, 2)
    rho = np.hypot(pts[:, 0], pts[:, 1])
    side.scatter(rho, pts[:, 2], c=pts[:, 2], cmap="viridis", s=1, alpha=0.4, linewidths=0)
    t = np.linspace(0, 2 * np.pi, 361)
    side.plot(np.hypot(sh[0], sh[1]) + ext.max_reach * np.cos(t), sh[2] + ext.max_reach * np.sin(t), "r--",
              lw=0.8, label=f"max reach {ext.max_reach:.3f} m")
    side.set_xlim(left=0)
    side.set_aspect("equal")
    side.set_xlabel("distance from the base axis [m]")
    side.set_ylabel("z [m]")
    side.legend(loc="lower left")
    side.set_title(f"side view, {len(ws.points)} samples")
    fig.tight_layout()
    path = save_png(fig, path)
    return path
