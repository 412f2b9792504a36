"""Section 6, task-space limits (issue 12): ours against what a user of today's tools would do.

Today's time-parameterisation tools have no liquid-tilt constraint (and toppra no tool-speed or
tool-acceleration one), so a user takes the unconstrained time-optimal trajectory and slows it
down uniformly until the limits hold: one time factor k for the whole trajectory (v / k,
a / k^2), the smallest that passes the exact check of every segment. Per problem and planner:
our duration, the unconstrained one, the slowed one with its k, solve times (ours against the
unconstrained solve plus the search for k), the verifier's task-space ratios, and the measured
conservatism of the 32-gons: the duration against a 256-gon (0.0075% from the exact cones).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from planner.bench.table import Row, fmt, md_table, one, pick, ratio

PROBLEMS = {"m_pint": ("toppra",), "m_pint_jerk": ("topp_jerk",),
            "line_tool_limits": ("toppra", "topp_jerk"), "panda_glass": ("toppra", "topp_jerk")}
FINE_POLYGON = 256


def _timed(plan, repeats: int):
    """The result of ``plan()`` and its median wall time over ``repeats`` runs in [ms]."""
    times, res = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = plan()
        times.append((time.perf_counter() - t0) * 1e3)
    return res, float(np.median(times))


def task_space_rows(repeats: int = 3, problems_dir: Path | None = None) -> list[Row]:
    """The section's rows for every problem of ``PROBLEMS`` that exists in ``problems_dir``."""
    import planner
    from planner.bench.cases import PROBLEMS_DIR
    from planner.setup import build_setup
    from planner.timing import PlanContext, get_planner
    from planner.timing.task_space import segment_time_scale
    from planner.verify import verify

    folder = problems_dir or PROBLEMS_DIR
    rows: list[Row] = []
    for case, planners in PROBLEMS.items():
        f = folder / f"{case}.yaml"
        if not f.exists():
            continue
        problem = planner.load_problem(f)
        ctx = build_setup(problem).context()
        robot, motion, lim, payload = ctx.robot, ctx.motion, ctx.limits, ctx.payload
        task = lim.task
        if task is None:  # every problem of PROBLEMS sets task-space limits
            continue
        free_lim = dataclasses.replace(lim, task=None)
        for name in planners:
            p = get_planner(name)
            ours, ours_ms = _timed(lambda: p.plan(PlanContext(robot, motion, lim, payload)), repeats)  # noqa: B023
            free, free_ms = _timed(lambda: p.plan(PlanContext(robot, motion, free_lim, payload)), repeats)  # noqa: B023
            if ours.trajectory is None or free.trajectory is None:
                continue
            t0 = time.perf_counter()
            k = max(segment_time_scale(s, robot, task) for s in free.trajectory.segments)
            scale_ms = (time.perf_counter() - t0) * 1e3
            slowed = k * free.trajectory.duration
            rep = verify(ours.trajectory, robot, lim, payload, motion, judge_jerk=ours.claims_jerk, judge_path=True)
            free_rep = verify(free.trajectory, robot, lim, payload, motion)
            d = ours.trajectory.duration
            rows += [
                Row("task_space", case, name, "duration_s", d, ratio(d, slowed), "uniformly slowed"),
                Row("task_space", case, name, "unconstrained_s", free.trajectory.duration),
                Row("task_space", case, name, "slowed_s", slowed, k, "time factor k"),
                Row("task_space", case, name, "solve_ms", ours_ms, ratio(ours_ms, free_ms + scale_ms),
                    "unconstrained solve + finding k"),
                Row("task_space", case, name, "unconstrained_solve_ms", free_ms),
                Row("task_space", case, name, "feasible", float(rep.feasible)),
            ]
            if free_rep.max_tilt_deg is not None:
                rows.append(Row("task_space", case, name, "unconstrained_tilt_deg", free_rep.max_tilt_deg))
            for metric in ("max_tool_speed_ratio", "max_tool_acc_ratio", "max_tilt_ratio", "max_tilt_deg"):
                if getattr(rep, metric) is not None:
                    rows.append(Row("task_space", case, name, metric, getattr(rep, metric)))
            if name == "toppra" and task.liquid_tilt is not None:
                rows += _drake_rows(case, robot, motion, lim, payload, d, ours_ms)
            if name == "toppra":
                fine = p.plan(PlanContext(robot, motion, lim, payload, options={"toppra": {"polygon": FINE_POLYGON}}))
                if fine.trajectory is not None:
                    gap = (d / fine.trajectory.duration - 1) * 100
                    rows.append(Row("task_space", case, name, "polygon_gap_pct", gap, None, f"{FINE_POLYGON}-gon"))
    return rows


def _upright(robot, motion, lim) -> bool:
    """Whether the container stays upright (within 1e-6 rad) along the whole motion: the boxes assume it."""
    from planner.timing.task_space import path_coefficients

    up = -np.asarray(robot.gravity, float) / np.linalg.norm(robot.gravity)
    for path in motion.segments:
        c = path_coefficients(robot, path, np.linspace(0, path.length, 101), lim.task.container_axis).c
        if np.min(c @ up) < np.cos(1e-6):
            return False
    return True


def _drake_rows(case, robot, motion, lim, payload, ours_s: float, ours_ms: float) -> list[Row]:
    """Drake's Toppra under the acceleration box inside the tilt cone, the box's a_z floor -c swept over
    c in {0.02, 0.05, 0.1, 0.2} g and the shortest verified trajectory kept; [] without Drake."""
    try:
        from planner.bench.drake_ import drake_plant, drake_segment, tilt_box
    except ImportError:
        return []
    try:
        cache = drake_plant(robot)
    except (ImportError, ValueError, AttributeError):
        return []
    if not _upright(robot, motion, lim):
        return []
    from planner.trajectory import Trajectory
    from planner.verify import verify

    best = None
    g = float(np.linalg.norm(robot.gravity))
    for share in (0.02, 0.05, 0.1, 0.2):
        t0 = time.perf_counter()
        try:
            segs = [drake_segment(robot, p, lim, np.linspace(0.0, p.length, 401), tilt_box(lim.task.liquid_tilt, g,
                                                                                           share), cache)
                    for p in motion.segments if p.length > 1e-12]
        except RuntimeError:
            continue
        ms = (time.perf_counter() - t0) * 1e3
        if any(seg is None for seg in segs):
            continue
        traj = Trajectory(tuple(segs), jerk_defined=False)
        rep = verify(traj, robot, lim, payload, motion, judge_path=True)
        if rep.feasible and (best is None or traj.duration < best[0]):
            best = (traj.duration, ms, share, rep.max_tilt_ratio)
    if best is None:
        return []
    d, ms, share, tilt = best
    method = f"Drake Toppra, box (a_z >= -{share:g} g)"
    rows = [Row("task_space", case, method, "duration_s", d, ratio(d, ours_s), "toppra (ours)"),
            Row("task_space", case, method, "solve_ms", ms, ratio(ms, ours_ms), "toppra (ours)")]
    if tilt is not None:
        rows.append(Row("task_space", case, method, "max_tilt_ratio", tilt))
    return rows


def task_space_section(rows: list[Row]) -> str:
    """The Markdown table of :func:`task_space_rows`."""
    body = []
    cases = list(dict.fromkeys(r.case for r in pick(rows, section="task_space")))
    for case in cases:
        for name in dict.fromkeys(r.method for r in pick(rows, section="task_space", case=case)):
            def get(metric, case=case, name=name):
                return one(rows, section="task_space", case=case, method=name, metric=metric)

            d, slowed, solve = get("duration_s"), get("slowed_s"), get("solve_ms")
            ratios = [get(m) for m in ("max_tool_speed_ratio", "max_tool_acc_ratio", "max_tilt_ratio")]
            gap = get("polygon_gap_pct")
            if slowed is None:  # a peer (Drake): its duration and solve time against ours
                body.append([case, name, fmt(d.value), "", "", f"x{fmt(d.ratio, '.3f')} ours", fmt(solve.value, ".0f"),
                             "", f"x{fmt(solve.ratio, '.2f')} ours",
                             " / ".join("–" if r is None else fmt(r.value, ".4f") for r in ratios), "", ""])
                continue
            body.append([case, name, fmt(d.value), fmt(get("unconstrained_s").value),
                         f"{fmt(slowed.value)} (k = {fmt(slowed.ratio, '.3f')})", fmt(d.ratio, ".3f"),
                         fmt(solve.value, ".0f"), fmt(get("unconstrained_solve_ms").value, ".0f"),
                         fmt(solve.ratio, ".2f"),
                         " / ".join("–" if r is None else fmt(r.value, ".4f") for r in ratios),
                         fmt(get("unconstrained_tilt_deg").value, ".1f"),
                         "" if gap is None else fmt(gap.value, ".3f")])
    return md_table(["case", "planner", "ours s", "unconstrained s", "slowed uniformly s", "ours / slowed",
                     "solve ms", "unconstrained solve ms", "solve ratio", "v / a / tilt ratio",
                     "unconstrained tilt deg", "32-gon vs 256-gon %"], body)


__all__ = ["task_space_rows", "task_space_section"]
