"""The serial-arm interface: what every consumer may rely on, whatever file the arm came from.

A DH model file, a URDF model file or a bare URDF all load into an object satisfying
:class:`SerialArm`; where a model came from is the loader's business only (``planner.robot``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from planner.robot.chain import Payload

JointType = Literal["revolute", "continuous", "prismatic"]


@runtime_checkable
class SerialArm(Protocol):
    """A serial arm: kinematics, dynamics, inverse kinematics and limits.

    Attributes:
        name: Model name.
        n_joints: Number of actuated joints n.
        joint_types: One of "revolute", "continuous", "prismatic" per joint. Length n.
        q_min, q_max: Joint position limits in [rad] (prismatic: [m]). Shape (n,).
        v_max, a_max: Velocity and acceleration limits in [rad/s], [rad/s^2]. Shape (n,); ``a_max`` is
            None for a bare URDF, whose acceleration limits the problem must give.
        j_max: Jerk limits in [rad/s^3], shape (n,), or None.
        tau_max: Torque (prismatic: force) limits in [N m] ([N]), shape (n,), or None.
        home: Rest posture and default IK seed in [rad]. Shape (n,).
        tool_pose: Tool frame in the last link's frame (the file's ``tool``). Shape (4, 4).
        payload: Default payload: a mass in [kg] at the tool point, or a
            :class:`~planner.robot.chain.Payload`.
        gravity: Gravity in the base frame in [m/s^2]. Shape (3,).
    """

    name: str
    n_joints: int
    joint_types: tuple[JointType, ...]
    q_min: np.ndarray
    q_max: np.ndarray
    v_max: np.ndarray
    a_max: np.ndarray | None
    j_max: np.ndarray | None
    tau_max: np.ndarray | None
    home: np.ndarray
    tool_pose: np.ndarray
    payload: float | Payload
    gravity: np.ndarray

    def fk(self, q: ArrayLike) -> np.ndarray:
        """Tool frame in the base frame. q: shape (n,) -> homogeneous transform, shape (4, 4)."""
        ...

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobian of the tool frame in the base frame, linear rows first. Shape (6, n)."""
        ...

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                         payload: float | Payload | None = None) -> np.ndarray:
        """Joint torques in [N m] for q, qd, qdd of shape (n,) or (N, n); same shape out."""
        ...

    def ik(self, position: ArrayLike, orientation: ArrayLike | None = None, *,
           seed: ArrayLike | None = None) -> list[np.ndarray]:
        """Inverse kinematics of a tool pose.

        Args:
            position: Tool point in the base frame in [m]. Shape (3,).
            orientation: Tool orientation in the base frame, a rotation matrix of shape (3, 3),
                or None for position only.
            seed: Configuration in [rad], shape (n,), the numeric solution starts from
                (default ``home``).

        Returns:
            Configurations in [rad], each shape (n,): every branch for an analytic IK, the
            solution reached from ``seed`` for a numeric one.

        Raises:
            UnreachableError: the pose is out of reach or blocked by a joint limit.
        """
        ...
