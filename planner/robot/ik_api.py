"""The inverse-kinematics face of a serial arm: one point, a whole path, reach, the task Jacobian.

:class:`ArmIK` is mixed into :class:`~planner.robot.serial.SerialRobot`. The solver behind it is
the Lynxmotion's analytic IK (:mod:`planner.robot.ik_lynxmotion`: every branch, a tool pitch and
roll) where the model file names it, else the numeric IK of :mod:`planner.robot.ik_numeric`, which
also serves every arm for a full pose or a tool axis. Nothing outside ``planner.robot`` needs to
know which.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import UnreachableError
from planner.robot.so3 import rpy_to_matrix

if TYPE_CHECKING:  # loaded on first use: the numeric IK builds CasADi Functions
    from planner.robot.ik_lynxmotion import LynxmotionIK
    from planner.robot.ik_numeric import NumericIK, TaskSpace


def as_rotation(orientation: ArrayLike | None) -> np.ndarray | None:
    """A rotation matrix (3, 3) from a matrix or [roll, pitch, yaw] in [rad]; None stays None."""
    if orientation is None:
        return None
    R = np.asarray(orientation, float)
    if R.shape == (3,):
        return rpy_to_matrix(R)
    if R.shape != (3, 3):
        raise ValueError(f"orientation: expected a (3, 3) rotation matrix or [roll, pitch, yaw], got shape {R.shape}")
    return R


class ArmIK:
    """IK methods of a serial arm (needs ``n_joints``, ``q_min``, ``q_max``, ``home``, ``fk``, ``_ik_kind``)."""

    name: str
    n_joints: int
    home: np.ndarray
    _ik_kind: str

    @property
    def ik_orients(self) -> bool:
        """Whether the arm's own IK takes a tool pitch and roll (the analytic Lynxmotion IK)."""
        return self._ik_kind == "lynxmotion"

    def _new_numeric_ik(self) -> NumericIK:  # pragma: no cover - interface
        """A numeric IK of this arm (the arm class builds it: it needs the whole arm)."""
        raise NotImplementedError

    def _new_analytic_ik(self) -> LynxmotionIK:  # pragma: no cover - interface
        """The analytic Lynxmotion IK of this arm (the arm class builds it)."""
        raise NotImplementedError

    @cached_property
    def numeric_ik(self) -> NumericIK:
        """The numeric IK (:class:`~planner.robot.ik_numeric.NumericIK`), available on every arm."""
        return self._new_numeric_ik()

    @cached_property
    def _analytic_ik(self) -> LynxmotionIK:
        return self._new_analytic_ik()

    @property
    def ik_solver(self) -> LynxmotionIK | NumericIK:
        """The arm's own IK: analytic (Lynxmotion) or :attr:`numeric_ik`."""
        return self._analytic_ik if self.ik_orients else self.numeric_ik

    def _seed(self, seed, near) -> np.ndarray | None:
        chosen = seed if seed is not None else near
        return None if chosen is None else np.asarray(chosen, float).reshape(self.n_joints)

    def ik(self, position: ArrayLike, orientation: ArrayLike | None = None, *, seed: ArrayLike | None = None,
           axis: ArrayLike | None = None, pitch: float | None = None,
           roll: float = 0.0, near: ArrayLike | None = None) -> list[np.ndarray]:
        """Inverse kinematics of a tool position, pose or axis.

        Args:
            position: Tool point in the base frame in [m]. Shape (3,).
            orientation: Tool orientation in the base frame: a rotation matrix (3, 3) or
                [roll, pitch, yaw] in [rad]; None for position only (or the Lynxmotion's pitch and roll).
            seed: Configuration in [rad], shape (n,): where a numeric solve starts (default ``home``);
                the analytic IK takes theta1 from it on the base axis.
            axis: Base-frame direction the tool z-axis must point along, shape (3,) (rotation about it
                free); exclusive with ``orientation``.
            pitch: Tool pitch psi = q2 + q3 + q4 in [rad], analytic Lynxmotion IK only; None lets it choose.
            roll: Tool roll q5 in [rad], analytic Lynxmotion IK only.
            near: Former name of ``seed``.

        Returns:
            Configurations in [rad], each shape (n,): every branch within the limits for the analytic
            IK (in its documented order), the solution reached from ``seed`` for the numeric one.

        Raises:
            UnreachableError: the target is out of reach or blocked by a joint limit.
            ValueError: a pitch or roll for an arm without the analytic IK; orientation and axis together.
        """
        position = np.asarray(position, float).reshape(3)
        R = as_rotation(orientation)
        seed = self._seed(seed, near)
        if R is not None or axis is not None:
            if pitch is not None or roll != 0.0:
                raise ValueError("give a tool orientation or axis, or the Lynxmotion's pitch and roll, not both")
            if self.ik_orients and R is not None:
                return self._analytic_ik.solve_rotation(position, R, seed)
            return self.numeric_ik.solve(position, R, axis, self.home if seed is None else seed)
        if self.ik_orients:
            return self._analytic_ik.solve(position, pitch, roll, seed)
        if pitch is not None or roll != 0.0:
            raise ValueError(f"robot {self.name!r} has numeric IK: a tool pitch or roll does not apply; give an "
                             "orientation ([roll, pitch, yaw] or a rotation matrix) or an axis")
        return self.numeric_ik.solve(position, None, None, self.home if seed is None else seed)

    def ik_nearest(self, position: ArrayLike, q_ref: ArrayLike, pitch: float | None = None,
                   roll: float = 0.0) -> np.ndarray:
        """The IK branch nearest ``q_ref`` (continuity along a path). Shapes (3,), (n,) -> (n,)."""
        sols = self.ik(position, pitch=pitch, roll=roll, seed=q_ref)
        q_ref = np.asarray(q_ref, float)
        return min(sols, key=lambda s: float(np.sum((s - q_ref) ** 2)))

    def ik_path(self, points: ArrayLike, s: ArrayLike, q_start: ArrayLike, rotations: ArrayLike | None = None,
                axis: ArrayLike | None = None, q_rest: ArrayLike | None = None) -> np.ndarray:
        """Numeric IK along a sampled path, each sample continuing from the previous one.

        Args:
            points: Tool points in [m]. Shape (N, 3).
            s: Arc length of each point in [m]. Shape (N,).
            q_start: Configuration at points[0] in [rad]. Shape (n,).
            rotations: Tool orientation per point, shape (N, 3, 3) or one (3, 3); None: not held.
            axis: Base-frame direction the tool z-axis is held along, shape (3,); None: not held.
            q_rest: Posture a redundant arm is drawn towards in [rad]; default ``q_start``.

        Returns:
            Configurations in [rad]. Shape (N, n).

        Raises:
            UnreachableError: a sample leaves the workspace, hits a joint limit or passes a singularity
                (``index`` 1-based; the message names the sample, its point and why).
        """
        from planner.robot.ik_numeric import NumericIK, TaskSpace

        points = np.atleast_2d(np.asarray(points, float))
        mode = NumericIK.mode_of(rotations, axis)
        if mode == "pose":
            Rs = np.asarray(rotations, float)
            Rs = np.broadcast_to(Rs, (len(points), 3, 3)) if Rs.ndim == 2 else Rs
            targets = np.hstack([points, Rs.transpose(0, 2, 1).reshape(len(points), 9)])  # R column by column
        else:
            tail = TaskSpace.target(mode, np.zeros(3), None, axis)[3:]
            targets = np.hstack([points, np.broadcast_to(tail, (len(points), len(tail)))])
        return self._path_ik(mode).track(targets, q_start, np.asarray(s, float), points, q_rest)

    def _path_ik(self, mode: str):
        cache = self.__dict__.setdefault("_path_ik_cache", {})
        if mode not in cache:
            from planner.robot.ik_path import PathIK

            cache[mode] = PathIK(self.numeric_ik, mode)
        return cache[mode]

    def ik_task(self, mode: str) -> TaskSpace:
        """The task error and its Jacobian J_task for ``mode`` ("position", "axis", "pose"):
        a :class:`~planner.robot.ik_numeric.TaskSpace` (``jacobian(q, target)``, shape (m, n))."""
        return self.numeric_ik.task(mode)

    def check_reach(self, points: ArrayLike) -> None:
        """Raise for the first point (k, 3) beyond the arm's reach, before any IK, whatever the orientation.

        Raises:
            UnreachableError: naming the 1-based point, its distance and the reach.
        """
        solver = self.ik_solver
        for i, p in enumerate(np.atleast_2d(np.asarray(points, float))):
            why = solver.out_of_reach(p)
            if why is not None:
                raise UnreachableError(f"point {i + 1} {why}", point=p, index=i + 1,
                                       distance=float(np.linalg.norm(p - solver.base)), reach=solver.reach)

    def ik_branch_name(self, position: ArrayLike, pitch: float) -> str | None:
        """Name of the first analytic IK branch at ``position`` and ``pitch``, or None for numeric IK."""
        names = getattr(self.ik_solver, "branch_names", None)
        return None if names is None else names(position, pitch)[0]

    def choose_pitch(self, position: ArrayLike) -> float:
        """Tool pitch that keeps IK farthest from joint limits and the reach boundary [rad]; nan for numeric IK."""
        return self.ik_solver.choose_pitch(np.asarray(position, float))

    def choose_common_pitch(self, points: ArrayLike) -> tuple[float, np.ndarray] | None:
        """One tool pitch and IK branch for every point (k, 3): the pair that keeps the worst of them farthest
        from the joint limits and the reach boundary. Returns the pitch [rad] and the branch's configuration
        at the first point, or None if no pair reaches them all (or the IK has no pitch)."""
        if not self.ik_orients:
            return None
        return self._analytic_ik.choose_common_pitch(np.asarray(points, float))


__all__ = ["ArmIK", "as_rotation"]
