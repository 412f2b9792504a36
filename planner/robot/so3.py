"""Rotations for tool orientations: roll-pitch-yaw, geodesic angles and slerp.

Roll-pitch-yaw as URDF writes it: R = Rz(yaw) Ry(pitch) Rx(roll), angles in [rad] about the
fixed base axes x, y, z (Craig, *Introduction to Robotics*, §2.8, "X-Y-Z fixed angles").
Slerp is the constant-angular-velocity interpolation R(u) = R0 exp(u log(R0^T R1))
(Shoemake, SIGGRAPH 1985), here through the axis-angle form.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike


def rpy_to_matrix(rpy: Iterable[float]) -> np.ndarray:
    """Rotation matrix of [roll, pitch, yaw] in [rad]. Shape (3,) -> (3, 3)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_rpy(R: ArrayLike) -> np.ndarray:
    """[roll, pitch, yaw] in [rad] of a rotation matrix (pitch in [-pi/2, pi/2]). (3, 3) -> (3,)."""
    R = np.asarray(R, float)
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:  # gimbal lock: roll and yaw share one axis; yaw = 0
        return np.array([np.arctan2(-R[1, 2], R[1, 1]) * np.sign(-R[2, 0]), pitch, 0.0])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def rotation_angle(Ra: ArrayLike, Rb: ArrayLike) -> np.ndarray:
    """Geodesic angle between rotations in [rad], in [0, pi]. Shapes (..., 3, 3) -> (...)."""
    Ra, Rb = np.asarray(Ra, float), np.asarray(Rb, float)
    M = np.einsum("...ji,...jk->...ik", Ra, Rb)  # Ra^T Rb
    # atan2 of |vee(M - M^T)| / 2 and (tr M - 1) / 2: accurate near 0 and near pi alike
    w = np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]], axis=-1)
    return np.arctan2(0.5 * np.linalg.norm(w, axis=-1), 0.5 * (np.trace(M, axis1=-2, axis2=-1) - 1.0))


def log_so3(R: ArrayLike) -> np.ndarray:
    """Rotation vector (axis times angle, [rad]) of a rotation matrix. (3, 3) -> (3,)."""
    R = np.asarray(R, float)
    angle = float(rotation_angle(np.eye(3), R))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-8:
        return 0.5 * w
    if np.pi - angle < 1e-6:  # axis from the symmetric part: R = 2 a a^T - I
        B = 0.5 * (R + np.eye(3))
        a = B[:, int(np.argmax(np.diag(B)))]
        a = a / np.linalg.norm(a)
        if a @ w < 0:
            a = -a
        return angle * a
    return angle / (2 * np.sin(angle)) * w


def exp_so3(v: ArrayLike) -> np.ndarray:
    """Rotation matrix of a rotation vector in [rad] (Rodrigues' formula). (3,) -> (3, 3)."""
    v = np.asarray(v, float)
    th = float(np.linalg.norm(v))
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    if th < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * (K @ K)


def slerp(R0: ArrayLike, R1: ArrayLike, u: ArrayLike) -> np.ndarray:
    """Rotations R0 exp(u log(R0^T R1)) at fractions ``u`` in [0, 1]. Shape (N,) -> (N, 3, 3)."""
    R0 = np.asarray(R0, float)
    v = log_so3(R0.T @ np.asarray(R1, float))
    return np.array([R0 @ exp_so3(ui * v) for ui in np.atleast_1d(np.asarray(u, float))])


__all__ = ["rpy_to_matrix", "matrix_to_rpy", "rotation_angle", "log_so3", "exp_so3", "slerp"]
