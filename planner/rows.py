"""A summary row: one problem x planner, as summary.csv, summary.md and result.json carry it.

:class:`SummaryRow` is the row the package passes around (the batch's workers send it back,
``--resume`` and ``planner report`` read it from ``result.json``). Its fields are summary.csv's
columns in the file's order (:data:`COLUMNS`, then :data:`EXTRA_COLUMNS`), followed by the
fields only ``result.json`` and summary.md carry. Dicts and CSV text exist at the edges only:
:meth:`SummaryRow.to_dict` / :meth:`SummaryRow.from_dict` for ``result.json``,
:meth:`SummaryRow.csv_cells` for summary.csv.

A row has one of three shapes, and ``result.json`` keeps each one's keys:

- a planner's row (``baseline`` is a bool), with the verifier's fields when its trajectory was
  verified (``path_judged`` is a bool);
- a problem's only row when no planner ran (an analysis task, an unreachable problem): the
  leading fields, ``solve_ms`` and the verdict;
- the batch's row of a problem that failed outside ``solve`` (timeout, dead worker): no
  ``solve_ms`` either.
"""

from __future__ import annotations

import math
import typing
from dataclasses import dataclass
from typing import Any

from planner.status import Status

COLUMNS = [
    "problem", "planner", "status", "feasible", "duration_s", "baseline_s", "speedup", "max_vel_ratio",
    "max_acc_ratio", "max_jerk_ratio", "max_torque_ratio", "path_error_m", "min_clearance_m", "solve_ms",
]
"""The contract's leading columns of summary.csv, in order."""

EXTRA_COLUMNS = ["max_tool_speed_ratio", "max_tool_acc_ratio", "max_tilt_ratio",
                 "min_clearance_arm_m", "clearance_link", "waypoint_error_m", "orientation_error_rad",
                 "joint_margin_rad", "peak_torque_Nm", "expected", "met_expected", "message"]
"""summary.csv's columns after :data:`COLUMNS`, in order."""


@dataclass(frozen=True, slots=True, kw_only=True)
class SummaryRow:
    """One planner on one problem (or a problem's only row when no planner ran).

    Ratios are peak / limit (≤ 1 within the limit); None where the quantity was not measured.

    Attributes:
        problem: The problem's name.
        planner: The planner's name ("" on a problem's only row).
        status: ``feasible``, ``violates`` (the verifier rejected the trajectory), or the planner's or
            problem's failure.
        feasible: The trajectory exists and passed the verifier.
        duration_s: Trajectory duration in [s].
        baseline_s: The 2 s-per-segment baselines' duration in [s].
        speedup: ``baseline_s / duration_s``.
        max_vel_ratio: Largest joint velocity ratio.
        max_acc_ratio: Largest joint acceleration ratio.
        max_jerk_ratio: Largest joint jerk ratio.
        max_torque_ratio: Largest joint torque ratio (None without torque limits).
        path_error_m: Largest distance of the tool from the task's path in [m].
        min_clearance_m: Smallest clearance of the tool from the obstacles in [m].
        solve_ms: Planning time in [ms] (the problem's, on its only row).
        max_tool_speed_ratio: Largest tool speed ratio.
        max_tool_acc_ratio: Largest tool acceleration ratio.
        max_tilt_ratio: Largest liquid tilt ratio.
        min_clearance_arm_m: Smallest clearance of the arm's links from the obstacles in [m].
        clearance_link: The link of ``min_clearance_arm_m`` (``link 3``).
        waypoint_error_m: Largest miss of a waypoint in [m].
        orientation_error_rad: Largest tool orientation error in [rad].
        joint_margin_rad: Smallest distance from a joint's position limits in [rad].
        peak_torque_Nm: Largest joint torque in [N m].
        expected: The problem's ``expected: status`` ("" when none was given).
        met_expected: The problem met its ``expected:`` block.
        message: Why not feasible, or the planner's note.
        baseline: The planner is a 2 s-per-segment baseline (None on a row without a planner).
        task: The problem's task kind (``line``, ``bug2``, ...).
        problem_message: The problem's own message (an IK branch, a note shared by every planner).
        path_judged: The verifier judged the path error (the planner claims to follow the path).
        max_tilt_deg: Largest liquid tilt in [deg].
    """

    problem: str
    planner: str
    status: Status
    feasible: bool = False
    duration_s: float | None = None
    baseline_s: float | None = None
    speedup: float | None = None
    max_vel_ratio: float | None = None
    max_acc_ratio: float | None = None
    max_jerk_ratio: float | None = None
    max_torque_ratio: float | None = None
    path_error_m: float | None = None
    min_clearance_m: float | None = None
    solve_ms: float | None = None
    max_tool_speed_ratio: float | None = None
    max_tool_acc_ratio: float | None = None
    max_tilt_ratio: float | None = None
    min_clearance_arm_m: float | None = None
    clearance_link: str | None = None
    waypoint_error_m: float | None = None
    orientation_error_rad: float | None = None
    joint_margin_rad: float | None = None
    peak_torque_Nm: float | None = None
    expected: str = ""
    met_expected: bool = True
    message: str = ""
    # result.json and summary.md only:
    baseline: bool | None = None
    task: str | None = None
    problem_message: str | None = None
    path_judged: bool | None = None
    max_tilt_deg: float | None = None

    def csv_cells(self) -> list[str]:
        """The row's summary.csv cells, in :data:`COLUMNS` + :data:`EXTRA_COLUMNS` order.

        Floats at 6 significant digits (``%.6g``), booleans ``true``/``false``, None and NaN empty.
        """
        return [_cell(getattr(self, c)) for c in COLUMNS + EXTRA_COLUMNS]

    def to_dict(self) -> dict[str, Any]:
        """The row as ``result.json`` stores it: its shape's keys in :data:`JSON_KEYS` order.

        A key outside the row's shape is left out when its value is None (never a set value), so that
        :meth:`from_dict` gives the row back whatever it holds.
        """
        groups = {"always"} | ({"planned"} if self.baseline is not None else set()) | \
            ({"verified"} if self.path_judged is not None else set())
        out: dict[str, Any] = {}
        for key, group in JSON_KEYS.items():
            value = getattr(self, key)
            if group in groups or value is not None:
                out[key] = value.value if isinstance(value, Status) else value
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SummaryRow:
        """A row from ``result.json``'s form (:meth:`to_dict`); absent keys take their defaults.

        Raises:
            TypeError: ``data`` is not a dict.
            ValueError: A key that is not a field, a missing ``problem``/``planner``/``status``, an
                unknown status, or a value of the wrong type.
        """
        if not isinstance(data, dict):
            raise TypeError(f"summary row: expected a JSON object, got {type(data).__name__}")
        unknown = sorted(set(data) - set(_HINTS))
        if unknown:
            raise ValueError(f"summary row: unknown keys {unknown}; the fields are {list(_HINTS)}")
        missing = [k for k in ("problem", "planner", "status") if k not in data]
        if missing:
            raise ValueError(f"summary row: missing {missing}")
        return cls(**{k: _typed(k, v) for k, v in data.items()})


JSON_KEYS: dict[str, str] = {
    "problem": "always", "planner": "always", "status": "always", "feasible": "always",
    "duration_s": "planned", "baseline_s": "planned", "speedup": "planned", "solve_ms": "planned",
    "expected": "always", "met_expected": "always", "baseline": "planned", "task": "planned",
    "problem_message": "planned", "message": "always",
    **dict.fromkeys(["max_vel_ratio", "max_acc_ratio", "max_jerk_ratio", "max_torque_ratio", "path_error_m",
                     "min_clearance_m", "min_clearance_arm_m", "clearance_link", "waypoint_error_m",
                     "orientation_error_rad", "joint_margin_rad", "peak_torque_Nm", "path_judged",
                     "max_tool_speed_ratio", "max_tool_acc_ratio", "max_tilt_ratio", "max_tilt_deg"], "verified"),
}
"""``result.json``'s row keys in the file's order, each with the shape it belongs to: ``always``,
``planned`` (a planner's row) or ``verified`` (a verified trajectory's row). A problem's only row
keeps ``solve_ms`` by its value (the batch's failure rows have none)."""

_HINTS: dict[str, Any] = typing.get_type_hints(SummaryRow)


def _typed(key: str, value: Any) -> Any:
    """``value`` as field ``key``'s type (a status from its string, a float from a JSON integer)."""
    hint = _HINTS[key]
    if hint is Status:
        return Status(value)
    allowed = typing.get_args(hint) or (hint,)
    if value is None and type(None) in allowed:
        return None
    if float in allowed and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, tuple(t for t in allowed if t is not type(None))) and \
            (bool in allowed or not isinstance(value, bool)):
        return value
    raise ValueError(f"summary row: {key} = {value!r} is not {hint}")


def _cell(v: object) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


__all__ = ["COLUMNS", "EXTRA_COLUMNS", "JSON_KEYS", "SummaryRow"]
