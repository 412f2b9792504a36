"""The arm following a solved trajectory, in real time: an animated GIF (or MP4) and one frame as PNG.

Read from a problem folder written by ``planner solve``: ``problem.json`` (the robot, waypoints,
pillars), ``result.json`` (which planner was fastest) and ``<planner>.csv`` (or ``.csv.gz``; the
1 ms samples). The arm is drawn as its chain of frame origins (forward kinematics of every
intermediate frame, :meth:`SerialRobot.chain_points`), each link a stroke as wide as its capsule
radius in the model file, with the pillars and the tool's trace so far. Any serial robot works.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter, writers
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from planner.errors import PlannerError
from planner.plot.png import save_png
from planner.plot.trajectory import planner_colour

FPS = 20          # [1/s] frames per second of trajectory time: the animation runs in real time
FIGSIZE = (4.8, 4.2)
DPI = 100         # a 480 x 420 px GIF: its labels legible, still small
ARM = "#3a3a3a"
PILLAR = "#c0504d"


def animation_format(out: Path | str | None, fmt: str | None = None) -> str:
    """The format an animation is written in: ``fmt``, else the one ``out``'s suffix names (``.mp4``: mp4,
    else gif).

    Raises:
        PlannerError: ``fmt`` is unknown, or ``out``'s suffix is not one the format can write (checked before
            any frame is drawn).
    """
    suffix = "" if out is None else Path(out).suffix.lower()
    if fmt is None:
        fmt = "mp4" if suffix == ".mp4" else "gif"
    if fmt not in ("gif", "mp4"):
        raise PlannerError(f"unknown animation format {fmt!r}; available: gif, mp4")
    if out is not None:
        from PIL import Image

        pillow = {ext for ext, name in Image.registered_extensions().items() if name in Image.SAVE_ALL}
        if fmt == "mp4" and suffix != ".mp4" or fmt == "gif" and suffix not in pillow:
            raise PlannerError(f"cannot write a {fmt} animation as {Path(out).name!r}: name it "
                               f"'.{fmt}'{', or give --format mp4' if suffix == '.mp4' else ''}")
    return fmt


def animate_folder(folder: Path, planner: str | None = None, out: Path | None = None, fps: int = FPS,
                   fmt: str | None = None) -> tuple[Path, Path]:
    """Animate the arm of a solved problem folder.

    Args:
        folder: A problem folder under ``planner solve``'s output (``problem.json``, ``result.json``, CSVs).
        planner: Which trajectory; default the fastest feasible one.
        out: The animation's path; default ``folder/animation_<planner>.<fmt>``. The frame is written
            beside it as ``.png``.
        fps: Frames per second of trajectory time (real time).
        fmt: ``gif`` (Pillow, always available with matplotlib) or ``mp4`` (needs ffmpeg); default the one
            ``out``'s suffix names (:func:`animation_format`), else gif.

    Returns:
        The animation's path and the PNG frame's.

    Raises:
        PlannerError: the folder holds no trajectory, the planner is not in it, the robot is not a
            serial arm, or ffmpeg is missing for ``mp4``.
    """
    from planner.robot import load_robot

    folder = Path(folder)
    problem, result = (_read_json(folder / name) for name in ("problem.json", "result.json"))
    name = planner or _fastest(result, folder)
    t, Q = _samples(folder, name, result)
    robot = load_robot(_robot_source(problem, folder))
    if not hasattr(robot, "chain_points"):
        raise PlannerError(f"robot {robot.name!r} is not a serial arm: animate draws serial arms")
    fmt = animation_format(out, fmt)
    if fmt == "mp4" and not writers.is_available("ffmpeg"):
        raise PlannerError("mp4 needs ffmpeg on the PATH; use --format gif (Pillow) instead")
    out = Path(out) if out is not None else folder / f"animation_{name}.{fmt}"
    times = np.append(np.arange(0.0, t[-1], 1.0 / fps), t[-1])
    frames = Q[np.minimum(np.searchsorted(t, times), len(t) - 1)]
    chain = robot.chain_points(frames)                       # (F, n + 2, 3)
    trace = robot.tool_positions(Q[:: max(1, len(Q) // 2000)])
    trace_t = t[:: max(1, len(Q) // 2000)]

    fig = Figure(figsize=FIGSIZE, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    span = _set_limits(ax, chain, problem)
    _pillars(ax, problem, ax.get_zlim())
    waypoints = (problem.get("task") or {}).get("waypoints")
    if waypoints:
        W = np.asarray([w[:3] for w in waypoints], float)  # rows may add roll, pitch, yaw
        ax.plot(W[:, 0], W[:, 1], W[:, 2], "o", ms=3, color="black", label="waypoints")
    colour = planner_colour(name)
    (done,) = ax.plot([], [], [], color=colour, lw=1.5, label=f"tool ({name})")
    radii = np.concatenate([[robot.radii[0]], robot.radii]) if len(robot.radii) else np.full(chain.shape[1] - 1, .02)
    points_per_m = 0.55 * FIGSIZE[0] * 72 / span  # a stroke as wide as the capsule, roughly, at this zoom
    links = [ax.plot([], [], [], color=ARM, lw=max(1.0, 2 * r * points_per_m), solid_capstyle="round",
                     alpha=0.85)[0] for r in radii]
    (joints,) = ax.plot([], [], [], "o", ms=3, color="white", markeredgecolor=ARM)
    title = ax.set_title("", fontsize=9)
    feasible = ((result.get("planners") or {}).get(name, {}).get("report") or {}).get("feasible")
    verdict = " (NOT feasible)" if feasible is False else ""  # an animation of a violating trajectory says so
    ax.legend(loc="upper left", fontsize=7, frameon=False)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.92)

    def draw(k: int):
        P = chain[k]
        for i, line in enumerate(links):
            line.set_data_3d(P[i:i + 2, 0], P[i:i + 2, 1], P[i:i + 2, 2])
        joints.set_data_3d(P[1:-1, 0], P[1:-1, 1], P[1:-1, 2])
        upto = trace[trace_t <= times[k] + 1e-9]
        done.set_data_3d(upto[:, 0], upto[:, 1], upto[:, 2])
        title.set_text(f"{folder.name} — {name}{verdict}: t = {times[k]:.2f} s of {t[-1]:.2f} s")
        return [*links, joints, done, title]

    anim = FuncAnimation(fig, draw, frames=len(times), interval=1000.0 / fps, blit=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = PillowWriter(fps=fps) if fmt == "gif" else FFMpegWriter(fps=fps)
    anim.save(str(out), writer=writer, dpi=DPI)
    draw(len(times) - 1)  # the last frame: the whole trace
    png = out.with_suffix(".png")
    save_png(fig, png, DPI)
    return out, png


def _read_json(path: Path) -> dict:
    if not path.exists():
        raise PlannerError(f"{path} does not exist: animate reads a problem folder written by planner solve")
    return json.loads(path.read_text())


def _fastest(result: dict, folder: Path) -> str:
    timed = [(p["duration_s"], name) for name, p in (result.get("planners") or {}).items()
             if p.get("duration_s") is not None and (p.get("report") or {}).get("feasible")]
    if not timed:
        raise PlannerError(f"{folder}: no feasible trajectory to animate (status {result.get('status')!r})")
    return min(timed)[1]


def _samples(folder: Path, name: str, result: dict) -> tuple[np.ndarray, np.ndarray]:
    """Times (N,) in [s] and joint positions (N, n) in [rad] from ``<name>.csv`` or ``.csv.gz``."""
    path = next((p for p in (folder / f"{name}.csv", folder / f"{name}.csv.gz") if p.exists()), None)
    if path is None:
        have = sorted(result.get("planners") or {})
        raise PlannerError(f"{folder}: no trajectory of planner {name!r}; available: {', '.join(have) or '(none)'}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)  # loadtxt reads .gz itself
    n = (data.shape[1] - 1) // 4  # t, q1..qn, qd1..qdn, qdd1..qddn, tau1..taun
    return data[:, 0], data[:, 1:1 + n]


def _robot_source(problem: dict, folder: Path) -> str:
    """The model file the problem was solved with (relative to the working directory), else its name."""
    source = problem.get("robot_file") or ""
    if source and Path(source).exists():
        return source
    return problem.get("robot") or "lynxmotion"


def _set_limits(ax, chain: np.ndarray, problem: dict) -> float:
    """Equal-scale limits around every frame of the arm and the pillars; returns the largest span [m]."""
    pts = chain.reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    for o in problem.get("obstacles") or []:
        c, r = np.asarray(o["cylinder"]["center"], float), float(o["cylinder"]["radius"])
        lo[:2], hi[:2] = np.minimum(lo[:2], c - r), np.maximum(hi[:2], c + r)
    lo[2] = min(lo[2], 0.0)
    span = float(max(hi - lo)) * 1.05 or 1.0
    mid = (lo + hi) / 2
    for axis, m in zip("xyz", mid):
        getattr(ax, f"set_{axis}lim")(m - span / 2, m + span / 2)
        getattr(ax, f"set_{axis}label")(f"{axis} [m]", fontsize=7, labelpad=-8)
    ax.set_box_aspect((1, 1, 1))
    ax.tick_params(labelsize=6, pad=-2)
    ax.view_init(*_view((problem.get("task") or {}).get("waypoints")))
    return span


def _view(waypoints) -> tuple[float, float]:
    """(elevation, azimuth) in [deg] that faces the plane of the waypoints (the M), a little from the side."""
    if not waypoints or len(waypoints) < 3:  # a Bug2 m-line, or one line: from high up, the detour in plan
        return 55.0, -70.0
    W = np.asarray([w[:3] for w in waypoints], float)
    _, sv, vt = np.linalg.svd(W - W.mean(axis=0))
    normal = vt[-1]
    if sv[1] < 1e-9 or abs(normal[2]) > 0.9:  # collinear, or a horizontal task
        return 55.0, -70.0
    return 12.0, float(np.degrees(np.arctan2(normal[1], normal[0]))) - 30.0


def _pillars(ax, problem: dict, zlim: tuple[float, float]) -> None:
    a = np.linspace(0, 2 * np.pi, 40)
    z = np.array(zlim)
    for o in problem.get("obstacles") or []:
        (cx, cy), r = o["cylinder"]["center"], o["cylinder"]["radius"]
        X = cx + r * np.cos(a)[None, :].repeat(2, 0)
        Y = cy + r * np.sin(a)[None, :].repeat(2, 0)
        ax.plot_surface(X, Y, z[:, None].repeat(len(a), 1), color=PILLAR, alpha=0.35, linewidth=0)


__all__ = ["animate_folder", "animation_format"]
