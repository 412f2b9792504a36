"""Tables: one row per problem x planner (``summary.csv``) and the readable ``summary.md``."""

from __future__ import annotations

import csv
import io
import re
from dataclasses import replace
from typing import TYPE_CHECKING

from planner.rows import COLUMNS, EXTRA_COLUMNS, SummaryRow
from planner.status import Status

if TYPE_CHECKING:
    from planner.problem import Expected
    from planner.solve import PlannerOutcome, SolveResult


def rows_for(result: SolveResult, expected: Expected | None = None) -> list[SummaryRow]:
    """Summary rows of one :class:`~planner.solve.SolveResult`: one per planner, or the problem's only row
    when no planner ran."""
    met, why = result.met_expected(expected)
    exp = "" if expected is None else expected.status
    if not result.outcomes:
        return [SummaryRow(problem=result.problem, planner=result.kind, status=result.status,
                           feasible=result.status == Status.FEASIBLE, solve_ms=result.solve_ms, expected=exp,
                           met_expected=met, message=why or result.message)]
    return [_planner_row(result, o, exp, met) for o in result.outcomes.values()]


def _planner_row(result: SolveResult, o: PlannerOutcome, exp: str, met: bool) -> SummaryRow:
    """One planner's row; the verifier's fields where its trajectory was verified."""
    r, d, base = o.report, o.duration_s, result.baseline_s
    row = SummaryRow(
        problem=result.problem, planner=o.planner,
        status=Status.FEASIBLE if o.feasible else (o.status if o.status != Status.OK else Status.VIOLATES),
        feasible=o.feasible, duration_s=d, baseline_s=base, speedup=(base / d) if (d and base) else None,
        solve_ms=o.solve_ms, expected=exp, met_expected=met, baseline=o.baseline, task=result.kind,
        problem_message=result.message,
        message="; ".join(r.messages[:3]) if (r is not None and r.violations) else o.message,
    )
    if r is None:
        return row
    return replace(
        row, max_vel_ratio=r.max_vel_ratio, max_acc_ratio=r.max_acc_ratio, max_jerk_ratio=r.max_jerk_ratio,
        max_torque_ratio=r.max_torque_ratio, path_error_m=r.path_error_m, min_clearance_m=r.min_clearance_tool_m,
        min_clearance_arm_m=r.min_clearance_arm_m, clearance_link=r.clearance_link,
        waypoint_error_m=r.waypoint_error_m, orientation_error_rad=r.orientation_error_rad,
        joint_margin_rad=r.joint_margin_rad, peak_torque_Nm=float(max(r.sizing.peak_torque)),
        path_judged=r.path_judged, max_tool_speed_ratio=r.max_tool_speed_ratio,
        max_tool_acc_ratio=r.max_tool_acc_ratio, max_tilt_ratio=r.max_tilt_ratio, max_tilt_deg=r.max_tilt_deg,
    )


def common_message(messages: list[str]) -> str | None:
    """The one message every planner gave, up to the time it names (``at t = 1.436 s``), or None.

    A joint waypoint outside the limits fails every planner, each at its own time: said once, as the
    problem's, it reads as what it is.
    """
    if len(messages) < 2:
        return None
    shared = {re.sub(r" at t = [-\d.]+ s", "", m) for m in messages}
    return shared.pop() if len(shared) == 1 else None


def off_path_mm(row: SummaryRow) -> float | None:
    """How far [mm] a feasible trajectory that interpolates in joint space (a baseline) leaves a Cartesian
    task's straight lines, or None when it follows them (or the task has none)."""
    if row.task != "line" or row.path_judged or row.path_error_m is None:
        return None
    mm = row.path_error_m * 1e3
    return mm if mm > 1.0 else None  # the verifier's 1 mm path tolerance


def feasible_label(row: SummaryRow) -> str:
    """``feasible``, or ``feasible in joint space, 62 mm off the lines`` for a baseline on a Cartesian task."""
    mm = off_path_mm(row)
    return "feasible" if mm is None else f"feasible in joint space, {mm:.0f} mm off the lines"


def task_space_lines(group: list[SummaryRow]) -> list[str]:
    """Lines under a problem's table: the largest liquid tilt in [deg] and the task-space ratios per planner."""
    tilted = [r for r in group if r.max_tilt_deg is not None]
    if not tilted:
        return []
    out = ["Task space: the largest liquid tilt, and peak / limit of the task-space limits set:", ""]
    for r in tilted:
        ratios = ", ".join(f"{words} {value:.4f}" for value, words in (
            (r.max_tool_speed_ratio, "tool speed"), (r.max_tool_acc_ratio, "tool acceleration"),
            (r.max_tilt_ratio, "tilt")) if value is not None)
        out.append(f"- {r.planner}: largest tilt {r.max_tilt_deg:.2f}°" + (f"; {ratios}" if ratios else ""))
    return out + [""]


def to_csv(rows: list[SummaryRow]) -> str:
    """summary.csv's text: the header (:data:`COLUMNS`, then :data:`EXTRA_COLUMNS`) and a line per row."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS + EXTRA_COLUMNS)
    for r in rows:
        w.writerow(r.csv_cells())
    return buf.getvalue()


def _fmt(v: float | None, spec: str) -> str:
    return "" if v is None else format(v, spec)


def _mm(v: float | None) -> float | None:
    return None if v is None else v * 1e3


_INTRO = ["# Summary", "",
          "Every trajectory is checked by the independent verifier at 1 kHz. Ratios are peak / limit "
          "(≤ 1 is within the limit); the jerk ratio counts only for planners that claim a jerk limit, "
          "the path error only for planners that follow the path. `speedup` = 2 s-per-segment baseline "
          "duration / duration.", ""]


def to_markdown(rows: list[SummaryRow]) -> str:
    """The summary as a readable table, grouped by problem, baselines first, with the verdict."""
    out = list(_INTRO)
    problems: dict[str, list[SummaryRow]] = {}
    for r in rows:
        problems.setdefault(r.problem, []).append(r)
    for name, group in problems.items():
        met = all(r.met_expected for r in group)
        out += [f"## {name}  (expected: {group[0].expected or '-'}; {'met' if met else '**NOT MET**'})", ""]
        if len(group) == 1 and group[0].duration_s is None:
            out += [f"- {group[0].planner}: **{group[0].status}** — {group[0].message}", ""]
            continue
        if group[0].problem_message and any(r.feasible for r in group):  # else: the bullets below say it
            out += [f"{group[0].problem_message}", ""]
        out += ["| planner | verdict | duration [s] | speed-up | v | a | j | τ | path err [mm] | "
                "clearance tool / arm [mm] | solve [ms] |", "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        out += [_table_line(r) for r in group]
        failed = [r for r in group if r.message and not r.feasible]
        shared = common_message([r.message for r in failed]) if len(failed) == len(group) else None
        notes = [f"- every planner: {shared}"] if shared else [f"- {r.planner}: {r.message}" for r in failed]
        out += [""] + notes + ([""] if notes else []) + task_space_lines(group)
    return "\n".join(out) + "\n"


def _table_line(r: SummaryRow) -> str:
    """One planner's line of a problem's table in summary.md."""
    clear = ""
    if r.min_clearance_m is not None:
        clear = f"{r.min_clearance_m * 1e3:.1f} / {_fmt(_mm(r.min_clearance_arm_m), '.1f')}"
    verdict = f"✅ {feasible_label(r)}" if r.feasible else f"❌ {r.status}"
    return (f"| {r.planner} | {verdict} | {_fmt(r.duration_s, '.3f')} | {_fmt(r.speedup, '.2f')} | "
            f"{_fmt(r.max_vel_ratio, '.3f')} | {_fmt(r.max_acc_ratio, '.3f')} | "
            f"{_fmt(r.max_jerk_ratio, '.3f' if 0.1 <= (r.max_jerk_ratio or 0) < 10 else '.3g')} | "
            f"{_fmt(r.max_torque_ratio, '.3f')} | "
            f"{_fmt(_mm(r.path_error_m), '.3g')} | {clear} | {_fmt(r.solve_ms, '.0f')} |")


def read_csv(text: str) -> list[dict[str, str]]:
    """Rows of a summary.csv as dicts of strings (its cells as written, for tests and other tools)."""
    return list(csv.DictReader(io.StringIO(text)))
