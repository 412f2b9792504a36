"""The arm's clearance from the pillars, as Bug2 judges it when it chooses a side.

The arm is a chain of capsules, one per pair of consecutive chain points (the base column, then
link 1..n), radii from the model file; a pillar is a vertical cylinder. :func:`arm_clearance`
finds the capsule that comes closest to any pillar along candidate joint paths, and how close
the tool point comes; :class:`ArmClearance` holds the answer and says whether it clears.

The verifier judges clearance with its own implementation (:mod:`planner.checks.geometry`), so
that a fault in one is not repeated by the other.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.paths.base import SplinePath

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot

ARM_TOL = 1e-9      # [m] a link this close to a pillar still counts as clear
TOOL_TOL = 1e-6     # [m] the tool may come this much inside its margin (IK and spline error)

_LYNXMOTION_LINKS = {"base": "base column", "link 1": "turret", "link 2": "upper arm", "link 3": "forearm",
                     "link 4": "wrist link", "link 5": "tool"}


def segment_circle_clearance(A: np.ndarray, B: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    """Distance in the xy plane from segments A->B (..., 3) to a vertical cylinder's surface, in [m]."""
    a, b = A[..., :2], B[..., :2]
    ab = b - a
    L2 = np.einsum("...j,...j->...", ab, ab)
    u = np.where(L2 > 0, np.einsum("...j,...j->...", center - a, ab) / np.maximum(L2, 1e-300), 0.0)
    u = np.clip(u, 0.0, 1.0)
    closest = a + u[..., None] * ab
    return np.linalg.norm(closest - center, axis=-1) - radius


def link_names(robot: SerialRobot) -> list[str]:
    """Names of the capsules between chain points: the base column, then link 1..n."""
    return ["base"] + [f"link {i + 1}" for i in range(robot.n_joints)]


@dataclass(frozen=True)
class ArmClearance:
    """Whole-arm clearance of one candidate path, at the IK samples of its joint paths.

    Attributes:
        arm_m: Smallest distance of any link capsule from any pillar surface in [m] (< 0: inside).
        link: Name of that capsule ("base", "link 1", ...), as :func:`link_names`.
        pillar: 0-based pillar index.
        tool_at: Tool position at that moment in [m]. Shape (3,).
        s: Arc length along the Bug2 path at that moment in [m].
        tool_m: Smallest distance of the tool point from any pillar surface in [m].
        margin: The tool's required margin (the clearance) in [m].
    """

    arm_m: float
    link: str
    pillar: int
    tool_at: np.ndarray
    s: float
    tool_m: float
    margin: float

    @property
    def holds(self) -> bool:
        return self.arm_m >= -ARM_TOL and self.tool_m >= self.margin - TOOL_TOL

    def to_dict(self) -> dict:
        return {"arm_m": self.arm_m, "link": self.link, "pillar": self.pillar, "tool_at": self.tool_at.tolist(),
                "s": self.s, "tool_m": self.tool_m, "holds": self.holds}


def arm_clearance(robot: SerialRobot, segments: Sequence[SplinePath], piece_s: np.ndarray,
                  pillars: Sequence[tuple[np.ndarray, float]], margin: float) -> ArmClearance:
    """Whole-arm and tool clearance at every IK sample of ``segments`` (spline knots).

    Args:
        robot: A serial robot with ``chain_points`` and capsule ``radii``.
        segments: Joint paths, one per piece.
        piece_s: Path arc length at each piece's start in [m]. Shape (P + 1,).
        pillars: ((cx, cy), r) in [m].
        margin: The tool's required margin in [m].
    """
    Q = np.vstack([seg.q_knots for seg in segments]) if segments else np.zeros((1, robot.n_joints))
    s = np.concatenate([piece_s[i] + seg.s_knots for i, seg in enumerate(segments)]) if segments else np.zeros(1)
    pts = robot.chain_points(Q)
    radii = np.concatenate([[robot.radii[0]], robot.radii])  # the base column takes link 1's radius
    names = link_names(robot)
    best: tuple[float, str, int, int] = (np.inf, "", -1, 0)
    tool_min = np.inf
    for o, (c, r) in enumerate(pillars):
        d = segment_circle_clearance(pts[:, :-1], pts[:, 1:], c, r) - radii
        k, link = np.unravel_index(int(np.argmin(d)), d.shape)
        if d[k, link] < best[0]:
            best = (float(d[k, link]), names[link], o, int(k))
        tool_min = min(tool_min, float(np.min(np.linalg.norm(pts[:, -1, :2] - c, axis=1) - r)))
    arm, name, o_min, k_min = best
    return ArmClearance(arm, name, o_min, pts[k_min, -1].copy(), float(s[k_min]), tool_min, margin)


def _link_label(robot: SerialRobot, link: str) -> str:
    desc = _LYNXMOTION_LINKS.get(link) if robot.name == "lynxmotion" else None
    return f"{desc} ({link})" if desc else link


def describe(robot: SerialRobot, c: ArmClearance) -> str:
    """One clause for messages: which link comes how close to which pillar, and where the tool is."""
    if not np.isfinite(c.arm_m):
        return "no pillars"
    p = ", ".join(f"{v:.3f}" for v in c.tool_at)
    where = f"pillar {c.pillar}, tool at ({p}) m, s = {c.s:.3f} m"
    if c.arm_m < -ARM_TOL:
        text = f"{_link_label(robot, c.link)} would pass {-c.arm_m * 1e3:.1f} mm inside {where}"
    else:
        text = f"closest link {_link_label(robot, c.link)} {c.arm_m * 1e3:.1f} mm from {where}"
    if c.tool_m < c.margin - TOOL_TOL:
        text += f"; tool only {c.tool_m * 1e3:.1f} mm from a pillar (margin {c.margin * 1e3:.1f} mm)"
    return text


def thick_tool_hint(robot: SerialRobot, margin: float) -> str:
    """Why no detour can do, when so: the capsules at the tool are thicker than the tool's margin ("" if not)."""
    pts = robot.chain_points(np.zeros((1, robot.n_joints)))[0]
    radii = np.concatenate([[robot.radii[0]], robot.radii])  # base column, then link 1..n (link_names)
    at_tool = np.linalg.norm(pts[1:] - pts[-1], axis=1) < 1e-9  # capsules ending at the tool point
    r_tool = float(np.max(radii[at_tool], initial=0.0))
    if r_tool > margin:
        return (f" (the capsules at the tool are {r_tool * 1e3:.0f} mm in radius, more than the clearance "
                f"{margin * 1e3:.0f} mm, so they touch every pillar the tool walks round: use clearance >= "
                f"{r_tool:.3g} m)")
    return ""


__all__ = ["ARM_TOL", "TOOL_TOL", "ArmClearance", "arm_clearance", "describe", "link_names",
           "segment_circle_clearance", "thick_tool_hint"]
