"""Plane geometry shared by the 3-RRR modules: the 2-D cross product and angle wrapping."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """2-D cross product u_x v_y - u_y v_x over the last axis (of shape 2)."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def wrap_angle(angle: ArrayLike) -> np.ndarray:
    """Angle(s) in [rad] wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


__all__ = ["cross2", "wrap_angle"]
