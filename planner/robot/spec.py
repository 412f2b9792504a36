"""Schema of robot model files (``models/NAME.yaml``), validated with pydantic."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator


def _finite(x: float) -> float:
    if not math.isfinite(x):
        raise ValueError(f"must be finite, got {x}")
    return x


Finite = Annotated[float, AfterValidator(_finite)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]


def _positive(x: float) -> float:
    if not x > 0:
        raise ValueError(f"must be positive, got {x}")
    return x


Positive = Annotated[Finite, AfterValidator(_positive)]


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class LinkSpec(_Frozen):
    """Inertial and collision parameters of one link, in the link's own frame."""

    mass: Annotated[Finite, Field(ge=0)]
    com: Vec3
    inertia: Annotated[Finite, Field(ge=0)] | Annotated[list[Finite], Field(min_length=6, max_length=6)] = 0.0
    """Isotropic scalar I (diag(I, I, I)) or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the COM."""
    radius: Annotated[Finite, Field(ge=0)] = 0.03
    """Capsule radius in [m] for clearance checks."""


class SerialLimits(_Frozen):
    position_lower: list[Finite]
    position_upper: list[Finite]
    velocity: Positive | list[Positive]
    acceleration: Positive | list[Positive]
    jerk: Positive | list[Positive] | None = None
    torque: Positive | list[Positive] | None = None


class Ranges(_Frozen):
    lower: list[Finite]
    upper: list[Finite]


class SerialSpec(_Frozen):
    """A serial arm: modified (Craig) DH rows, links, limits, payload and gravity."""

    name: str
    kind: Literal["serial"]
    dh: list[Annotated[list[Finite], Field(min_length=3, max_length=4)]] = Field(min_length=1)
    tool: Vec3 = [0.0, 0.0, 0.0]
    limits: SerialLimits
    links: list[LinkSpec]
    payload: Annotated[Finite, Field(ge=0)] = 0.0
    gravity: Vec3 = [0.0, 0.0, -9.81]
    ik: Literal["lynxmotion", "numeric"] = "numeric"
    seed_ranges: Ranges | None = None

    @field_validator("links")
    @classmethod
    def _one_link_per_row(cls, links: list[LinkSpec], info: ValidationInfo) -> list[LinkSpec]:
        dh = info.data.get("dh")  # absent when dh itself failed; that error is reported instead
        if dh is not None and len(links) != len(dh):
            raise ValueError(f"expected {len(dh)} entries (one per dh row), got {len(links)}")
        return links

    @model_validator(mode="after")
    def _lengths(self) -> SerialSpec:
        n = len(self.dh)
        for name in ("position_lower", "position_upper"):
            if len(getattr(self.limits, name)) != n:
                raise ValueError(f"limits.{name}: expected {n} entries, got {len(getattr(self.limits, name))}")
        for name in ("velocity", "acceleration", "jerk", "torque"):
            v = getattr(self.limits, name)
            if isinstance(v, list) and len(v) != n:
                raise ValueError(f"limits.{name}: expected {n} entries, got {len(v)}")
        if any(lo >= hi for lo, hi in zip(self.limits.position_lower, self.limits.position_upper)):
            raise ValueError("limits: position_lower must be below position_upper on every joint")
        if self.seed_ranges is not None:
            for name in ("lower", "upper"):
                got = len(getattr(self.seed_ranges, name))
                if got != n:
                    raise ValueError(f"seed_ranges.{name}: expected {n} entries, got {got}")
            if any(lo > hi for lo, hi in zip(self.seed_ranges.lower, self.seed_ranges.upper)):
                raise ValueError("seed_ranges: lower must not exceed upper on any joint")
        return self


class Parallel3RRRSpec(_Frozen):
    """A planar 3-RRR parallel robot (seed §5). Lengths in [mm]."""

    name: str
    kind: Literal["planar_3rrr"]
    proximal: Positive
    """S: proximal link length in [mm]."""
    distal: Positive
    """L: distal link length in [mm]."""
    r_base: Positive
    """Circumradius of the base triangle in [mm]."""
    r_platform: Positive
    """Circumradius of the platform triangle in [mm]."""
