"""A solved problem's figures as jobs: worked out where the samples are, drawn anywhere.

:func:`problem_figures` reduces the 1 kHz samples to what each figure shows (the joint panels'
envelopes, the tool paths at 10 ms) while they are at hand; each :class:`FigureJob` then pickles in
a few hundred kB and draws its one PNG in whichever process runs :meth:`FigureJob.draw`: the batch
spreads a problem's figures over its worker pool. This module imports matplotlib only to draw.

Jobs come largest first (the tool path, then the joint figures), so that on a pool the last to start
is a small one.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from planner.plot.joint_panels import joint_panels
from planner.rows import SummaryRow

if TYPE_CHECKING:
    from planner.limits import Limits
    from planner.paths.motion import Motion
    from planner.robot.serial import SerialRobot

TOOL_PATH_STRIDE = 10  # the tool path figure's samples: every 10th 1 ms sample


@dataclass(frozen=True)
class FigureJob:
    """One figure to draw: its kind (``joints``, ``tool_path``, ``comparison``, ``task_space``,
    ``overview``), output file and the drawing function's other arguments."""

    kind: str
    path: Path
    args: tuple = ()
    kwargs: dict[str, Any] = field(default_factory=dict)

    def draw(self) -> Path:
        """Draw and write the PNG; returns its path."""
        return _drawer(self.kind)(*self.args, self.path, **self.kwargs)


def draw_figure(job: FigureJob) -> str | None:
    """Draw one figure (in a worker); None, or what went wrong, as text (never raises)."""
    try:
        job.draw()
    except Exception as e:  # a figure's bug fails its problem's folder, not the batch
        return f"figure {Path(job.path).name}: {type(e).__name__}: {e}"
    return None


def warm_up() -> None:
    """Import the drawing modules and draw a joint figure once (in a worker with nothing else to do)."""
    import planner.plot.comparison  # noqa: F401
    import planner.plot.tool_path  # noqa: F401
    from planner.plot.joints import warm_up as joints

    joints()


def _drawer(kind: str) -> Callable[..., Path]:
    """The function that draws figures of ``kind`` (imported when first needed: matplotlib)."""
    if kind == "joints":
        from planner.plot.joints import draw_joints

        return draw_joints
    if kind == "tool_path":
        from planner.plot.tool_path import plot_tool_path

        return plot_tool_path
    if kind == "comparison":
        from planner.plot.comparison import plot_comparison

        return plot_comparison
    if kind == "task_space":
        from planner.plot.task_space import plot_task_space

        return plot_task_space
    if kind == "overview":
        from planner.plot.comparison import plot_overview

        return plot_overview
    raise ValueError(f"unknown figure kind {kind!r}; known: joints, tool_path, comparison, task_space, overview")


class Named(Protocol):
    """What the figures read of a problem (a :class:`planner.problem.Problem`): its name."""

    @property
    def name(self) -> str: ...


class Solved(Protocol):
    """What the figures read of a solve result (a :class:`planner.solve.SolveResult`)."""

    @property
    def outcomes(self) -> Mapping[str, Any]: ...

    @property
    def motion(self) -> Motion | None: ...


def problem_figures(problem: Named, result: Solved, rows: list[SummaryRow], robot: SerialRobot,
                    limits: Limits | None, samples: dict, d: Path) -> list[FigureJob]:
    """The figures of one solved problem, to be written into folder ``d``.

    ``<planner>.png`` per sampled planner, ``tool_path.png``, ``comparison.png`` and, with task-space
    limits, ``task_space.png``.

    Args:
        problem: The problem.
        result: Its solve result (outcomes per planner, the motion).
        rows: Its summary rows.
        robot: The robot model (tool positions, task-space motion).
        limits: The limits it was planned for (None for an analysis, which has no sampled trajectory).
        samples: Per planner, ``(t, q, qd, qdd, qddd, tau)`` at 1 ms: shapes (N,) and (N, n).
        d: The output folder.
    """
    d = Path(d)
    joints, paths = [], {}
    for name, (t, q, qd, qdd, qddd, tau) in samples.items():
        if limits is None:
            raise ValueError("sampled trajectories need the limits they were planned for")
        o = result.outcomes[name]
        verdict = "feasible" if o.feasible else "NOT feasible"
        title = f"{problem.name} — {name} ({o.trajectory.duration:.3f} s, {verdict})"
        joints.append(FigureJob("joints", d / f"{name}.png", (joint_panels(t, q, qd, qdd, qddd, tau, limits),),
                                {"title": title}))
        paths[name] = robot.tool_positions(q[::TOOL_PATH_STRIDE])
    m = result.motion
    jobs = [FigureJob("tool_path", d / "tool_path.png", (paths,), {
        "waypoints": None if m is None else m.cart_waypoints, "obstacles": tuple(m.obstacles) if m is not None else (),
        "reference": None if m is None else m.reference, "title": problem.name})]
    if limits is not None and limits.task is not None:
        jobs.append(FigureJob("task_space", d / "task_space.png", (_task_curves(robot, limits, samples), limits.task),
                              {"title": f"{problem.name}: task space"}))
    return [*jobs, *joints, FigureJob("comparison", d / "comparison.png", (rows,), {"title": problem.name})]


def _task_curves(robot, limits, samples: dict) -> dict:
    """Per planner (t [s], tool speed [m/s], tool acceleration [m/s^2], liquid tilt [deg])."""
    from planner.verify_task import tool_motion

    curves = {}
    for name, (t, q, qd, qdd, *_) in samples.items():
        v, a, c = tool_motion(robot, q, qd, qdd, limits.task.container_axis)
        e = a - np.asarray(robot.gravity, float)
        tilt = np.degrees(np.arctan2(np.linalg.norm(np.cross(e, c), axis=1), np.einsum("ij,ij->i", e, c)))
        curves[name] = (t, np.linalg.norm(v, axis=1), np.linalg.norm(a, axis=1), tilt)
    return curves


__all__ = ["FigureJob", "draw_figure", "problem_figures", "warm_up"]
