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


Inertia = Annotated[Finite, Field(ge=0)] | Annotated[list[Finite], Field(min_length=6, max_length=6)]
"""Isotropic scalar I (diag(I, I, I)) or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] in [kg m^2] about the COM."""


class LinkSpec(_Frozen):
    """Inertial and collision parameters of one link, in the link's own frame of the DH convention."""

    mass: Annotated[Finite, Field(ge=0)]
    com: Vec3
    inertia: Inertia = 0.0
    """Isotropic scalar I (diag(I, I, I)) or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the COM."""
    radius: Annotated[Finite, Field(ge=0)] = 0.03
    """Capsule radius in [m] for clearance checks."""


class ToolPose(_Frozen):
    """A fixed tool frame: translation [m] and URDF-style roll, pitch, yaw [rad] (R = Rz Ry Rx)."""

    xyz: Vec3 = [0.0, 0.0, 0.0]
    rpy: Vec3 = [0.0, 0.0, 0.0]


class PayloadSpec(_Frozen):
    """A payload body: mass [kg], centre of mass in the tool frame [m], inertia about it (tool axes)."""

    mass: Annotated[Finite, Field(ge=0)]
    com: Vec3 = [0.0, 0.0, 0.0]
    inertia: Inertia = 0.0


PayloadValue = Annotated[Finite, Field(ge=0)] | PayloadSpec
"""A mass in [kg] at the tool point, or ``{mass, com, inertia}``."""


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
    """A serial arm: DH rows (modified or standard), links, limits, payload and gravity."""

    name: str
    kind: Literal["serial"]
    convention: Literal["modified", "standard"] = "modified"
    """modified (Craig): [alpha_{i-1}, a_{i-1}, d_i, theta_offset_i]; standard: [d_i, theta_offset_i, a_i, alpha_i]."""
    dh: list[Annotated[list[Finite], Field(min_length=3, max_length=4)]] = Field(min_length=1)
    joint_types: list[Literal["revolute", "prismatic"]] | None = None
    """Per row: revolute (q adds to theta) or prismatic (q adds to d); default all revolute."""
    tool: Vec3 | ToolPose = [0.0, 0.0, 0.0]
    """The tool point in the last link's frame [m], or a pose {xyz, rpy}."""
    limits: SerialLimits
    links: list[LinkSpec]
    payload: PayloadValue = 0.0
    home: list[Finite] | None = None
    """Rest posture and default IK seed [rad]; default mid-range."""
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
        if self.convention == "standard" and any(len(row) != 4 for row in self.dh):
            raise ValueError("dh: standard rows need four numbers [d_i, theta_offset_i, a_i, alpha_i]")
        for name in ("joint_types", "home"):
            v = getattr(self, name)
            if v is not None and len(v) != n:
                raise ValueError(f"{name}: expected {n} entries (one per dh row), got {len(v)}")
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


class UrdfLimits(_Frozen):
    """Overrides of the URDF's <limit> per joint (scalar or list); acceleration and jerk have no URDF field."""

    position_lower: list[Finite] | None = None
    position_upper: list[Finite] | None = None
    velocity: Positive | list[Positive] | None = None
    acceleration: Positive | list[Positive] | None = None
    jerk: Positive | list[Positive] | None = None
    torque: Positive | list[Positive] | None = None


class UrdfModelSpec(_Frozen):
    """A serial arm read from a URDF: the chain from ``base_link`` to ``tool_link`` (planner/robot/urdf.py)."""

    name: str
    kind: Literal["serial"] = "serial"
    urdf: str
    """The URDF file, relative to this model file or absolute."""
    base_link: str | None = None
    """Default: the URDF's root link."""
    tool_link: str | None = None
    """Required when the tree has more than one leaf."""
    tool: Vec3 | ToolPose = [0.0, 0.0, 0.0]
    """Fixed offset from tool_link: a point [m] or a pose {xyz, rpy}."""
    locked_joints: dict[str, Finite] = {}
    """Joint values [rad or m]; joints off the chain default to 0, clamped into their limits."""
    home: list[Finite] | None = None
    """Rest posture and default IK seed [rad]; default mid-range."""
    limits: UrdfLimits = UrdfLimits()
    payload: PayloadValue = 0.0
    gravity: Vec3 = [0.0, 0.0, -9.81]
    radius: Annotated[Finite, Field(ge=0)] | list[Annotated[Finite, Field(ge=0)]] = 0.05
    """Capsule radius per link in [m] for clearance checks (our default 0.05 m)."""
    seed_ranges: Ranges | None = None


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
