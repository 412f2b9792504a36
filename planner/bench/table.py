"""Measurements as rows (one per figure, with its ratio to the peer measured in the same run), CSV and Markdown."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import astuple, dataclass

COLUMNS = ["section", "case", "method", "metric", "value", "ratio", "ratio_to"]


@dataclass(frozen=True)
class Row:
    """One measurement.

    Attributes:
        section: ``quality``, ``solve_time``, ``micro``, ``batch`` or ``convergence``.
        case: The case (problem or random path) or configuration measured.
        method: The method or piece measured.
        metric: What, its unit in the name (``duration_s``, ``solve_ms``, ``max_vel_ratio``).
        value: The figure (a median where repeated).
        ratio: ``value`` over the peer's value, or None.
        ratio_to: The peer (a method, ``limit``, ``optimum``, ``1 worker`` ...).
    """

    section: str
    case: str
    method: str
    metric: str
    value: float
    ratio: float | None = None
    ratio_to: str = ""


def to_csv(rows: list[Row]) -> str:
    """The rows as CSV with a header of ``COLUMNS``."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow([_num(x) if isinstance(x, float) else ("" if x is None else x) for x in astuple(r)])
    return buf.getvalue()


def _num(x: float) -> str:
    return "" if math.isnan(x) else repr(round(x, 10))


def pick(rows: list[Row], **match: object) -> list[Row]:
    """The rows whose fields equal every keyword given (a callable value is used as a predicate)."""
    out = []
    for r in rows:
        if all((v(getattr(r, k)) if callable(v) else getattr(r, k) == v) for k, v in match.items()):
            out.append(r)
    return out


def one(rows: list[Row], **match: object) -> Row | None:
    """The first row matching, or None."""
    found = pick(rows, **match)
    return found[0] if found else None


def value_of(row: Row | None) -> float | None:
    """The row's value, or None for no row."""
    return None if row is None else row.value


def ratio_of(row: Row | None) -> float | None:
    """The row's ratio, or None for no row (or a row without one)."""
    return None if row is None else row.ratio


def with_ratio(rows: list[Row]) -> list[tuple[float, Row]]:
    """``(ratio, row)`` for each of ``rows`` that has a ratio, in order."""
    return [(r.ratio, r) for r in rows if r.ratio is not None]


def md_table(header: list[str], body: list[list]) -> str:
    """A Markdown table; floats are formatted by the caller (str cells), None as an empty cell."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in body:
        lines.append("| " + " | ".join("" if c is None else str(c) for c in row) + " |")
    return "\n".join(lines)


def fmt(x: float | None, spec: str = ".3f") -> str:
    """A number for a table cell; '' for None or NaN."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    return format(x, spec)


def ratio(a: float | None, b: float | None) -> float | None:
    """a / b, or None where either is missing or b is zero."""
    if a is None or b is None or b == 0 or math.isnan(a) or math.isnan(b):
        return None
    return a / b
