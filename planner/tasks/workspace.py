"""``workspace``: sample a serial arm's workspace (:mod:`planner.robot.workspace`), then write its
figure and a JSON summary. It sits above ``robot/`` and ``plot/``, so that the robot package never
imports the plotting one; ``planner workspace`` runs it too."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field

from planner.errors import PlannerError
from planner.robot import available_models, load_robot
from planner.robot.workspace import hull_size, sample_workspace
from planner.tasks.base import Setup, TaskKind
from planner.tasks.fields import Count, Frozen


def run_workspace(robot_name: str | Any, seed_ranges: bool = False, out_dir: Path | None = None,
                  samples_per_joint: int = 15) -> dict:
    """Sample a serial robot's workspace and optionally write a figure and a JSON summary.

    Args:
        robot_name: Model name or model file path, or the loaded robot.
        seed_ranges: Sample the model file's ``seed_ranges`` (seed §2) instead of the joint limits.
        out_dir: Folder for ``workspace_<robot>_<ranges>.png`` and ``.json``; None writes nothing.
        samples_per_joint: Grid points per sampled joint.

    Returns:
        A JSON-serialisable summary: robot, ranges, the sampled ranges in [rad], fixed joints
        (1-based), sample count, the extent in [m] and the written files' names (in ``out_dir``) under ``files``.

    Raises:
        UnknownNameError: no such model.
        PlannerError: the model is not a serial arm.
        ModelFileError: a malformed model file, or ``seed_ranges`` missing from it.
    """
    named = isinstance(robot_name, (str, Path))
    robot: Any = load_robot(robot_name) if named else robot_name
    if getattr(robot, "kind", None) != "serial":
        serial = [m for m in available_models() if getattr(load_robot(m), "kind", None) == "serial"]
        label, what = robot_name if named else robot.name, getattr(robot, "kind", "non-serial")
        raise PlannerError(f"robot {label!r} is a {what} robot: the workspace "
                           f"command samples serial arms ({', '.join(serial)}); for a 3-RRR robot use a problem of "
                           "kind parallel_workspace")
    ws = sample_workspace(robot, samples_per_joint, seed_ranges)
    summary = {
        "robot": ws.robot,
        "ranges": ws.ranges,
        "lower": ws.lower.tolist(),
        "upper": ws.upper.tolist(),
        "fixed_joints": [j + 1 for j in ws.fixed],
        "samples_per_joint": samples_per_joint,
        "n_points": len(ws.points),
        # a grid of samples_per_joint per moving joint, or seeded uniform samples where it would be larger
        "sampling": "grid" if samples_per_joint ** (len(ws.lower) - len(ws.fixed)) <= len(ws.points) else "random",
        **dict(zip(("hull_size", "hull_kind"), hull_size(ws.points))),
        "extent": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(ws.extent).items()},
        "files": [],
    }
    if out_dir is not None:
        from planner.plot.workspace import plot_workspace

        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        stem = f"workspace_{ws.robot}_{ws.ranges}"
        png = plot_workspace(ws, out_dir / f"{stem}.png")
        js = out_dir / f"{stem}.json"
        summary["files"] = [png.name, js.name]  # names in out_dir: the folder may be renamed
        js.write_text(json.dumps(summary, indent=2) + "\n")
    return summary


class WorkspaceTask(Frozen):
    """The tool points the arm reaches over a grid of joint values."""

    kind: Literal["workspace"]
    seed_ranges: bool = False                      # the seed's +-90 deg plot ranges instead of the joint limits
    samples_per_joint: Annotated[Count, Field(ge=2, le=60)] = 15


class Workspace(TaskKind):
    name = "workspace"
    schema = WorkspaceTask
    trajectory = False
    rank = 3

    def run(self, setup: Setup, out_dir: Path | None) -> tuple[str, str, dict]:
        task = setup.task
        summary = run_workspace(setup.robot, task.seed_ranges, out_dir, task.samples_per_joint)
        ext = summary["extent"]
        msg = f"max reach {ext['max_reach']:.4f} m from the shoulder over {summary['n_points']} samples"
        return "computed", msg, {"workspace": summary}


KIND = Workspace()

__all__ = ["run_workspace", "WorkspaceTask", "KIND"]
