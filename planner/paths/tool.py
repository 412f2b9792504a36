"""What the tool holds along a Cartesian task besides its position: a pose, an axis, or nothing.

A :class:`ToolTask` is worked out once from the task fields (:func:`tool_task_for`):
``tool_orientation: [roll, pitch, yaw]`` holds one rotation (R = Rz(yaw) Ry(pitch) Rx(roll)),
waypoint rows of six numbers give one per waypoint (slerped along each line and across a blended
corner), ``tool_axis`` holds the tool z-axis only, ``tool_orientation: free`` holds nothing.
Without any of them, arms with six or more joints hold FK(start configuration)'s orientation and
arms with fewer are position-only; the Lynxmotion keeps its tool pitch (no ToolTask: None).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

from planner.robot.so3 import rotation_angle, rpy_to_matrix, slerp

if TYPE_CHECKING:
    from planner.paths.cartesian import Curve
    from planner.robot.serial import SerialRobot


@dataclass(frozen=True, eq=False)
class ToolTask:
    """The tool's orientation task at the waypoints of a Cartesian task.

    Attributes:
        points: Waypoints in [m]. Shape (k, 3).
        rotations: Tool orientation at each waypoint, shape (k, 3, 3), or None.
        axis: Unit base-frame direction of the tool z-axis, shape (3,), or None.
        why: How it was chosen, in words (for the motion's notes).
    """

    points: np.ndarray
    rotations: np.ndarray | None = None
    axis: np.ndarray | None = None
    why: str = ""

    @property
    def mode(self) -> str:
        return "pose" if self.rotations is not None else "axis" if self.axis is not None else "position"

    @property
    def held_rotation(self) -> np.ndarray | None:
        """The one rotation (3, 3) held along the whole task, or None (free, an axis, or slerped rows)."""
        if self.rotations is None:
            return None
        if np.all(rotation_angle(self.rotations, self.rotations[0]) < 1e-12):
            return self.rotations[0]
        return None

    @property
    def slerped_rotations(self) -> np.ndarray | None:
        """The orientation at each waypoint (k, 3, 3) when they differ (slerped between them), else None."""
        return self.rotations if self.held_rotation is None else None

    def rotation(self, i: int) -> np.ndarray | None:
        """The orientation at waypoint i (3, 3), or None."""
        return None if self.rotations is None else self.rotations[i]

    def subset(self, keep: Iterable[int]) -> ToolTask:
        """The task at the waypoints ``keep`` (indices)."""
        keep = list(keep)
        R = None if self.rotations is None else self.rotations[keep]
        return ToolTask(self.points[keep], R, self.axis, self.why)

    def along(self, curve: Curve, s: np.ndarray) -> np.ndarray | None:
        """Orientations at arc lengths ``s`` [m] of ``curve`` (lines through ``points``, perhaps blended).

        Along each line the waypoint orientations are slerped by the fraction of the waypoint segment
        reached; across a blend, from the orientation where the line before it ends to the one where
        the line after it starts, linearly in arc length. Returns (N, 3, 3), or None without rotations.
        """
        if self.rotations is None:
            return None
        s = np.asarray(s, float)
        held = self.held_rotation
        if held is not None:
            return np.broadcast_to(held, (len(s), 3, 3))
        key_list: list[float] = []
        key_R: list[np.ndarray] = []
        s0 = 0.0
        for prim in curve.primitives:
            if hasattr(prim, "p0") and hasattr(prim, "p1"):  # a line: orientation from its waypoint segment
                for x, sx in ((prim.p0, s0), (prim.p1, s0 + prim.length)):
                    key_list.append(sx)
                    key_R.append(self._on_polyline(x, prim))
            s0 += prim.length
        key_s = np.array(key_list)
        out = np.empty((len(s), 3, 3))
        idx = np.clip(np.searchsorted(key_s, s, side="right") - 1, 0, len(key_s) - 2)
        for i in np.unique(idx):
            rows = idx == i
            span = key_s[i + 1] - key_s[i]
            u = np.clip((s[rows] - key_s[i]) / span, 0.0, 1.0) if span > 0 else np.zeros(int(rows.sum()))
            out[rows] = slerp(key_R[i], key_R[i + 1], u)
        return out

    def _on_polyline(self, x: np.ndarray, line) -> np.ndarray:
        """Slerped waypoint orientation at a point x of the waypoint segment that contains ``line``."""
        P, Rw = self.points, cast(np.ndarray, self.rotations)  # along() returns early without rotations
        d = (line.p1 - line.p0) / max(line.length, 1e-300)
        best, R = np.inf, Rw[0]
        for i in range(len(P) - 1):
            seg = P[i + 1] - P[i]
            L = float(np.linalg.norm(seg))
            if L <= 0 or abs(abs(seg @ d) / L - 1) > 1e-9:
                continue
            u = float(np.clip((x - P[i]) @ seg / L**2, 0.0, 1.0))
            off = float(np.linalg.norm(P[i] + u * seg - x))
            if off < best:
                best, R = off, slerp(Rw[i], Rw[i + 1], [u])[0]
        return R


def tool_task_for(task: object, robot: SerialRobot, points: np.ndarray, q_start: np.ndarray) -> ToolTask | None:
    """The tool task of a ``line`` or Cartesian ``free`` task (see the module docstring).

    Args:
        task: The problem's task (``line`` or ``free``); its ``tool_orientation`` and ``tool_axis`` are read
            where it has them.
        robot: The serial arm.
        points: The task's waypoints, rows of 3 or 6 numbers ([x, y, z] in [m], then roll, pitch, yaw in [rad]).
        q_start: The start configuration in [rad] (``task.start_configuration`` or the model's home).

    Returns:
        The ToolTask, or None where the arm's own pitch and roll apply (the Lynxmotion without any of
        the fields).
    """
    P = np.asarray(points, float)
    if P.shape[1] == 6:
        R = np.array([rpy_to_matrix(row[3:]) for row in P])
        between = "slerped along the lines" if getattr(task, "kind", "") == "line" else "held at the waypoints"
        return ToolTask(P[:, :3], R, None, f"tool orientation given per waypoint, {between}")
    orientation, axis = getattr(task, "tool_orientation", None), getattr(task, "tool_axis", None)
    if orientation == "free":
        return ToolTask(P, why="tool orientation free (position only)")
    if orientation is not None:
        R = rpy_to_matrix(orientation)
        return ToolTask(P, np.repeat(R[None], len(P), axis=0), None, "tool orientation held at task.tool_orientation")
    if axis is not None:
        a = np.asarray(axis, float) / np.linalg.norm(axis)
        return ToolTask(P, None, a, f"tool z-axis held along ({', '.join(f'{v:.4g}' for v in a)})")
    if robot.ik_orients:
        return None
    if robot.n_joints >= 6:
        R = robot.fk(q_start)[:3, :3]
        return ToolTask(P, np.repeat(R[None], len(P), axis=0), None,
                        "tool orientation held at that of the start configuration")
    return ToolTask(P, why=f"position only ({robot.n_joints} joints)")


__all__ = ["ToolTask", "tool_task_for"]
