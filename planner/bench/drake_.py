"""Drake's Toppra with a frame acceleration limit, the nearest a peer comes to a liquid-tilt limit (optional).

Drake (``pydrake.multibody.optimization.Toppra``, Tedrake et al., drake.mit.edu) bounds the
tool frame's spatial acceleration by a box [alpha; a] in the world frame. A box keeps the tilt
within theta for an upright container when |a_x|, |a_y| <= b and a_z >= -c with
sqrt(2) b = tan(theta) (g - c): the box the user must pick. The arm is rebuilt as a Drake
MultibodyPlant from our :class:`~planner.robot.chain.Chain` (joint origins and axes, the tool
frame), the joint path handed over as the same piecewise cubic (Hermite data at its knots), and
s(t) rebuilt from Drake's s_dot at the grid with constant s_ddot between grid points, as ours.
Imported only where Drake is installed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import Frame

    from planner.limits import Limits
    from planner.paths.base import SplinePath
    from planner.robot.serial import SerialRobot
    from planner.trajectory import PathSegment


def drake_plant(robot: SerialRobot) -> tuple[MultibodyPlant, Frame]:
    """A finalised MultibodyPlant of the arm's kinematics and its tool frame (revolute joints only)."""
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import FixedOffsetFrame, RevoluteJoint, SpatialInertia, UnitInertia

    chain = robot.chain
    plant = MultibodyPlant(0.0)
    parent = plant.world_frame()
    for i, joint in enumerate(chain.joints):
        if joint.prismatic:
            raise ValueError("the Drake comparison handles revolute joints only")
        body = plant.AddRigidBody(f"body{i + 1}", SpatialInertia(1.0, _eigen(np.zeros(3)), UnitInertia(1.0, 1.0, 1.0)))
        X = RigidTransform(RotationMatrix(joint.origin[:3, :3]), _eigen(joint.origin[:3, 3]))
        frame = plant.AddFrame(FixedOffsetFrame(f"origin{i + 1}", parent, X))
        plant.AddJoint(RevoluteJoint(f"joint{i + 1}", frame, body.body_frame(), _eigen(joint.axis)))
        parent = body.body_frame()
    T = chain.tool
    tool = plant.AddFrame(FixedOffsetFrame("tool", parent, RigidTransform(RotationMatrix(T[:3, :3]), _eigen(T[:3, 3]))))
    plant.Finalize()
    return plant, tool


def _eigen(x: ArrayLike) -> Any:
    """``x`` as a float vector for a pydrake call. Typed Any: pydrake's generated stubs spell an Eigen vector
    ``ndarray[float64, dtype[Any]]`` (the dtype in the shape's place), which no numpy array type matches."""
    return np.asarray(x, float)


def drake_segment(robot: SerialRobot, path: SplinePath, limits: Limits, gridpoints: np.ndarray,
                  box: tuple[np.ndarray, np.ndarray],
                  cache: tuple[MultibodyPlant, Frame] | None = None) -> PathSegment | None:
    """Drake's Toppra along one spline path under joint velocity and acceleration limits and the tool
    frame's acceleration box ``(lower, upper)`` (each (6,), [alpha; a] in the world frame), on the path
    positions ``gridpoints`` (N,); ``cache`` is :func:`drake_plant`'s answer for the robot, where known.

    Returns:
        A :class:`~planner.trajectory.PathSegment`, or None when Drake finds no solution.
    """
    from pydrake.multibody.optimization import Toppra, ToppraDiscretization
    from pydrake.trajectories import PiecewisePolynomial

    from planner.timing.toppra_ import s_of_t_const_accel
    from planner.trajectory import PathSegment

    plant, tool = cache if cache is not None else drake_plant(robot)
    knots = np.asarray(path.s_knots, float)
    q_path = PiecewisePolynomial.CubicHermite(knots, path.eval(knots, 0).T, path.eval(knots, 1).T)
    interp = ToppraDiscretization.kInterpolation
    toppra = Toppra(q_path, plant, _eigen(gridpoints))
    toppra.AddJointVelocityLimit(_eigen(-limits.v_max), _eigen(limits.v_max))
    toppra.AddJointAccelerationLimit(_eigen(-limits.a_max), _eigen(limits.a_max), interp)
    toppra.AddFrameAccelerationLimit(tool, _eigen(box[0]), _eigen(box[1]), interp)
    s_t = toppra.SolvePathParameterization()
    if s_t is None:
        return None
    times = np.asarray(s_t.get_segment_times(), float)
    s = np.array([s_t.value(t)[0, 0] for t in times])
    sd = np.array([s_t.EvalDerivative(t, 1)[0, 0] for t in times])
    s[0], s[-1], sd[0], sd[-1] = 0.0, path.length, 0.0, 0.0
    return PathSegment(path, s_of_t_const_accel(s, np.maximum(sd, 0.0)))


def tilt_box(theta: float, g: float, c_share: float) -> tuple[np.ndarray, np.ndarray]:
    """The acceleration box inside the tilt cone of an upright container: a_z >= -c with c = c_share g,
    |a_x|, |a_y| <= b = tan(theta) (g - c) / sqrt(2); angular acceleration free (1e3 rad/s^2)."""
    c = c_share * g
    b = np.tan(theta) * (g - c) / np.sqrt(2)
    return np.array([-1e3, -1e3, -1e3, -b, -b, -c]), np.array([1e3, 1e3, 1e3, b, b, 1e3])


__all__ = ["drake_plant", "drake_segment", "tilt_box"]
