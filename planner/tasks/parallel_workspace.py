"""``parallel_workspace``: the parallel-robot task of the seed (§5): workspace of one orientation, its
area under grid refinement, the working modes at one configuration, and their figures."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field

from planner.errors import UnreachableError
from planner.robot.parallel import Parallel3RRR
from planner.robot.parallel_workspace import area_convergence, workspace
from planner.tasks.base import Setup, TaskKind
from planner.tasks.fields import Count, Finite, Frozen, Vec2

REFINEMENTS = 5
"""Lattices of the refinement table: grid, 2 grid, 4 grid, ... (this many)."""


def _mode_record(robot: Parallel3RRR, x: float, y: float, a: float, signs, theta) -> dict:
    sing = robot.singularity(x, y, a, theta)
    return {"signs": [int(s) for s in signs], "theta_rad": [float(t) for t in theta],
            "theta_deg": [float(t) for t in np.degrees(theta)],
            "singularity_type1": sing.type1, "singularity_type2": sing.type2}


def run_parallel_workspace(robot: Parallel3RRR, orientation: float, grid: int, out_dir: Path | None,
                           center: ArrayLike | None = None) -> dict:
    """Workspace, area convergence and the working modes at one pose, as a JSON-ready dict.

    Args:
        robot: The parallel robot.
        orientation: Platform orientation a in [rad].
        grid: Lattice points per axis of the workspace (seed: 25).
        out_dir: Folder for the figures, or None for no figures.
        center: Platform centre C of the configuration, (x, y) in [mm]; default the base centroid B.

    Returns:
        ``area_mm2``, ``n_feasible``, ``n_points``, ``refinement`` (list of ``{grid, area_mm2}``),
        ``singularity_distance`` (min / median / max over feasible points), ``configuration``
        (pose, ``reachable``, ``modes`` with elbow signs, theta and singularity measures, or
        ``error``) and ``files`` (figure names in ``out_dir``; empty without it).
    """
    ws = workspace(robot, orientation, grid, singularity=True)
    grids = [grid * 2 ** k for k in range(REFINEMENTS)]
    sd = ws.singularity[ws.feasible] if ws.singularity is not None else np.array([])
    x, y = (robot.centroid if center is None else np.asarray(center, float)).tolist()
    config: dict = {"center_mm": [x, y], "orientation_rad": float(orientation), "reachable": True,
                    "modes": [], "error": None}
    try:
        config["modes"] = [_mode_record(robot, x, y, orientation, s, t) for s, t in robot.ik_modes(x, y, orientation)]
    except UnreachableError as e:
        config.update(reachable=False, error=str(e))
    result: dict[str, Any] = {
        "robot": robot.name,
        "orientation_rad": float(orientation),
        "orientation_deg": float(np.degrees(orientation)),
        "grid": int(grid),
        "n_points": ws.n_points,
        "n_feasible": ws.n_feasible,
        "area_mm2": ws.area_mm2,
        "refinement": [{"grid": g, "area_mm2": a} for g, a in area_convergence(robot, orientation, grids)],
        "singularity_distance": ({"min": float(sd.min()), "median": float(np.median(sd)), "max": float(sd.max())}
                                 if sd.size else None),
        "configuration": config,
        "files": {},
    }
    if out_dir is not None:
        from planner.plot.parallel import plot_configuration, plot_workspace

        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        tag = f"{robot.name}_a{orientation:.4f}".replace("-", "m")
        result["files"]["workspace"] = plot_workspace(robot, ws, out_dir / f"{tag}_workspace.png").name
        if config["reachable"]:
            name = f"{tag}_config_x{x:.1f}_y{y:.1f}.png"
            result["files"]["configuration"] = plot_configuration(robot, x, y, orientation, out_dir / name).name
    return result


class ParallelWorkspaceTask(Frozen):
    """The 3-RRR platform's workspace at one orientation, and its working modes at one pose."""

    kind: Literal["parallel_workspace"]
    orientation: Finite = 0.0                      # [rad] platform angle a
    grid: Annotated[Count, Field(ge=2, le=2000)] = 25  # points per side
    center: Vec2 | None = None                     # [mm] configuration pose; default the base centroid B


class ParallelWorkspace(TaskKind):
    name = "parallel_workspace"
    schema = ParallelWorkspaceTask
    trajectory = False
    rank = 4
    parallel_robot = True
    expects = ("min_area_mm2",)

    def run(self, setup: Setup, out_dir: Path | None) -> tuple[str, str, dict]:
        t = setup.task
        summary = run_parallel_workspace(setup.robot, t.orientation, t.grid, out_dir, center=t.center)
        return "computed", f"area {summary['area_mm2']:.0f} mm^2 at a = {t.orientation:.4f} rad", {"parallel": summary}


KIND = ParallelWorkspace()

__all__ = ["run_parallel_workspace", "ParallelWorkspaceTask", "KIND", "REFINEMENTS"]
