"""Tables: one row per problem x planner (``summary.csv``) and the readable ``summary.md``."""

from __future__ import annotations

import csv
import io
import math
import re

from planner.status import Status

COLUMNS = [
    "problem", "planner", "status", "feasible", "duration_s", "baseline_s", "speedup", "max_vel_ratio",
    "max_acc_ratio", "max_jerk_ratio", "max_torque_ratio", "path_error_m", "min_clearance_m", "solve_ms",
]
"""The contract's leading columns of summary.csv, in order."""

EXTRA_COLUMNS = ["max_tool_speed_ratio", "max_tool_acc_ratio", "max_tilt_ratio",
                 "min_clearance_arm_m", "clearance_link", "waypoint_error_m", "orientation_error_rad",
                 "joint_margin_rad", "peak_torque_Nm", "expected", "met_expected", "message"]


def rows_for(result, expected=None) -> list[dict]:
    """Summary rows of one :class:`~planner.solve.SolveResult`."""
    met, why = result.met_expected(expected)
    exp = "" if expected is None else expected.status
    if not result.outcomes:
        return [{
            "problem": result.problem, "planner": result.kind, "status": result.status,
            "feasible": result.status == "feasible", "solve_ms": result.solve_ms, "expected": exp,
            "met_expected": met, "message": why or result.message,
        }]
    rows = []
    for o in result.outcomes.values():
        r = o.report
        d = o.duration_s
        row = {
            "problem": result.problem, "planner": o.planner,
            "status": Status.FEASIBLE if o.feasible else (o.status if o.status != Status.OK else Status.VIOLATES),
            "feasible": o.feasible, "duration_s": d, "baseline_s": result.baseline_s,
            "speedup": (result.baseline_s / d) if (d and result.baseline_s) else None,
            "solve_ms": o.solve_ms, "expected": exp, "met_expected": met, "baseline": o.baseline, "task": result.kind,
            "problem_message": result.message,
            "message": "; ".join(r.messages[:3]) if (r is not None and r.violations) else o.message,
        }
        if r is not None:
            row.update(
                max_vel_ratio=r.max_vel_ratio, max_acc_ratio=r.max_acc_ratio, max_jerk_ratio=r.max_jerk_ratio,
                max_torque_ratio=r.max_torque_ratio, path_error_m=r.path_error_m,
                min_clearance_m=r.min_clearance_tool_m,
                min_clearance_arm_m=r.min_clearance_arm_m, clearance_link=r.clearance_link,
                waypoint_error_m=r.waypoint_error_m, orientation_error_rad=r.orientation_error_rad,
                joint_margin_rad=r.joint_margin_rad,
                peak_torque_Nm=max(r.sizing.peak_torque), path_judged=r.path_judged,
            )
            row.update(task_space_cells(r))
        rows.append(row)
    return rows


def common_message(messages: list[str]) -> str | None:
    """The one message every planner gave, up to the time it names (``at t = 1.436 s``), or None.

    A joint waypoint outside the limits fails every planner, each at its own time: said once, as the
    problem's, it reads as what it is.
    """
    if len(messages) < 2:
        return None
    shared = {re.sub(r" at t = [-\d.]+ s", "", m) for m in messages}
    return shared.pop() if len(shared) == 1 else None


def off_path_mm(row: dict) -> float | None:
    """How far [mm] a feasible trajectory that interpolates in joint space (a baseline) leaves a Cartesian
    task's straight lines, or None when it follows them (or the task has none)."""
    if row.get("task") != "line" or row.get("path_judged") or row.get("path_error_m") is None:
        return None
    mm = row["path_error_m"] * 1e3
    return mm if mm > 1.0 else None  # the verifier's 1 mm path tolerance


def feasible_label(row: dict) -> str:
    """``feasible``, or ``feasible in joint space, 62 mm off the lines`` for a baseline on a Cartesian task."""
    mm = off_path_mm(row)
    return "feasible" if mm is None else f"feasible in joint space, {mm:.0f} mm off the lines"


def task_space_cells(report) -> dict:
    """The task-space columns of a row: the three ratios and the largest tilt in [deg] (None where unset)."""
    return {key: getattr(report, key, None)
            for key in ("max_tool_speed_ratio", "max_tool_acc_ratio", "max_tilt_ratio", "max_tilt_deg")}


def task_space_lines(group: list[dict]) -> list[str]:
    """Lines under a problem's table: the largest liquid tilt in [deg] and the task-space ratios per planner."""
    rows = [r for r in group if r.get("max_tilt_deg") is not None]
    if not rows:
        return []
    names = (("max_tool_speed_ratio", "tool speed"), ("max_tool_acc_ratio", "tool acceleration"),
             ("max_tilt_ratio", "tilt"))
    out = ["Task space: the largest liquid tilt, and peak / limit of the task-space limits set:", ""]
    for r in rows:
        ratios = ", ".join(f"{words} {r[key]:.4f}" for key, words in names if r.get(key) is not None)
        out.append(f"- {r['planner']}: largest tilt {r['max_tilt_deg']:.2f}°" + (f"; {ratios}" if ratios else ""))
    return out + [""]


def _cell(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def to_csv(rows: list[dict]) -> str:
    """CSV text with the contract columns first, then the extras."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS + EXTRA_COLUMNS)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in COLUMNS + EXTRA_COLUMNS])
    return buf.getvalue()


def _fmt(v, spec: str) -> str:
    return "" if v is None else format(v, spec)


def to_markdown(rows: list[dict]) -> str:
    """The summary as a readable table, grouped by problem, baselines first, with the verdict."""
    out = ["# Summary", "",
           "Every trajectory is checked by the independent verifier at 1 kHz. Ratios are peak / limit "
           "(≤ 1 is within the limit); the jerk ratio counts only for planners that claim a jerk limit, "
           "the path error only for planners that follow the path. `speedup` = 2 s-per-segment baseline "
           "duration / duration.", ""]
    problems: dict[str, list[dict]] = {}
    for r in rows:
        problems.setdefault(r["problem"], []).append(r)
    for name, group in problems.items():
        met = all(r.get("met_expected", True) for r in group)
        exp = group[0].get("expected") or "-"
        out.append(f"## {name}  (expected: {exp}; {'met' if met else '**NOT MET**'})")
        out.append("")
        if len(group) == 1 and group[0].get("duration_s") is None:
            r = group[0]
            out += [f"- {r['planner']}: **{r['status']}** — {r.get('message', '')}", ""]
            continue
        if group[0].get("problem_message") and any(r["feasible"] for r in group):  # else: the bullets below say it
            out += [f"{group[0]['problem_message']}", ""]
        out.append("| planner | verdict | duration [s] | speed-up | v | a | j | τ | path err [mm] | "
                   "clearance tool / arm [mm] | solve [ms] |")
        out.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for r in group:
            clear = ""
            if r.get("min_clearance_m") is not None:
                clear = f"{r['min_clearance_m'] * 1e3:.1f} / {r['min_clearance_arm_m'] * 1e3:.1f}"
            verdict = f"✅ {feasible_label(r)}" if r["feasible"] else f"❌ {r['status']}"
            out.append(
                f"| {r['planner']} | {verdict} | {_fmt(r.get('duration_s'), '.3f')} | "
                f"{_fmt(r.get('speedup'), '.2f')} | "
                f"{_fmt(r.get('max_vel_ratio'), '.3f')} | {_fmt(r.get('max_acc_ratio'), '.3f')} | "
                f"{_fmt(r.get('max_jerk_ratio'), '.3g')} | {_fmt(r.get('max_torque_ratio'), '.3f')} | "
                f"{_fmt(None if r.get('path_error_m') is None else r['path_error_m'] * 1e3, '.3g')} | {clear} | "
                f"{_fmt(r.get('solve_ms'), '.0f')} |")
        failed = [r for r in group if r.get("message") and not r["feasible"]]
        shared = common_message([r["message"] for r in failed]) if len(failed) == len(group) else None
        notes = [f"- every planner: {shared}"] if shared else [f"- {r['planner']}: {r['message']}" for r in failed]
        out += [""] + notes + ([""] if notes else []) + task_space_lines(group)
    return "\n".join(out) + "\n"


def read_csv(text: str) -> list[dict]:
    """Rows of a summary.csv as dicts of strings."""
    return list(csv.DictReader(io.StringIO(text)))
