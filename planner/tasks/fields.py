"""The field types problem files are written in: numbers that must be finite, positive, per joint, ...

Shared by the problem schema (:mod:`planner.problem`) and the task kinds' schemas (:mod:`planner.tasks`).
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field


class Frozen(BaseModel):
    """A section of a problem file: unknown fields are errors, values cannot change after validation."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def _not_bool(x: Any) -> Any:
    """YAML's true/false would pass as 1/0: a number field must be given a number."""
    if isinstance(x, bool):
        raise ValueError(f"expected a number, got {str(x).lower()}")
    return x


def _finite(x: float) -> float:
    if not math.isfinite(x):
        raise ValueError(f"must be finite, got {x}")
    return x


def _positive(x: float) -> float:
    if not x > 0:
        raise ValueError(f"must be positive, got {x:g}")
    return x


def _nonneg(x: float) -> float:
    if x < 0:
        raise ValueError(f"must be >= 0, got {x:g}")
    return x


def _length(n: int, what: str) -> BeforeValidator:
    """A before-validator: a list must hold ``n`` items (``what`` says which)."""
    def check(x: Any) -> Any:
        if isinstance(x, (list, tuple)) and len(x) != n:
            raise ValueError(f"expected {n} values {what}, got {len(x)}")
        return x
    return BeforeValidator(check)


def _radians(x: float) -> float:
    """An angle in rad: beyond a full turn either way it is most likely in degrees."""
    if abs(x) > 2 * math.pi + 1e-9:
        raise ValueError(f"must be an angle in rad within +-2 pi (6.2832), got {x:g} (in degrees? {x:g} deg is "
                         f"{math.radians(x):.4f} rad)")
    return x


Finite = Annotated[float, BeforeValidator(_not_bool), AfterValidator(_finite)]
Angle = Annotated[Finite, AfterValidator(_radians)]
Count = Annotated[int, BeforeValidator(_not_bool)]
Positive = Annotated[Finite, AfterValidator(_positive)]
NonNeg = Annotated[Finite, AfterValidator(_nonneg)]
Vec2 = Annotated[list[Finite], _length(2, "[x, y]")]
Vec3 = Annotated[list[Finite], _length(3, "[x, y, z] in m")]


def _waypoint_row(x: Any) -> Any:
    """A Cartesian waypoint: [x, y, z] in m, or [x, y, z, roll, pitch, yaw] with the tool orientation in rad."""
    if isinstance(x, (list, tuple)) and len(x) not in (3, 6):
        raise ValueError(f"expected 3 values [x, y, z] in m or 6 values [x, y, z, roll, pitch, yaw] (m, rad), "
                         f"got {len(x)}")
    return x


def _row_angles(row: list[float]) -> list[float]:
    """The roll, pitch and yaw of a six-number row are angles in rad."""
    for v in row[3:]:
        _radians(v)
    return row


Waypoint = Annotated[list[Finite], BeforeValidator(_waypoint_row), AfterValidator(_row_angles)]
Rpy = Annotated[list[Angle], _length(3, "[roll, pitch, yaw] in rad")]
PerJoint = Positive | Annotated[list[Positive], Field(min_length=1)]


def _nonzero(v: list[float]) -> list[float]:
    if math.sqrt(sum(x * x for x in v)) <= 1e-12:
        raise ValueError(f"must be a non-zero direction, got {v}")
    return v


def _tilt(x: float) -> float:
    if not 0 < x < math.pi / 2:
        raise ValueError(f"must lie strictly between 0 and pi/2 rad, got {x:g}")
    return x


Direction = Annotated[list[Finite], _length(3, "[x, y, z]"), AfterValidator(_nonzero)]
Tilt = Annotated[Finite, AfterValidator(_tilt)]


__all__ = ["Frozen", "Finite", "Count", "Positive", "NonNeg", "Vec2", "Vec3", "Waypoint", "Rpy", "PerJoint",
           "Direction", "Tilt"]
