"""Geometric joint paths q(s): the input of every path-following planner.

Paths are parameterised by a length (joint-space chord length for joint lines, Cartesian arc
length for Cartesian curves), so that tiny motions keep derivatives of order one — toppra fails
on motions of ~1e-3 rad over s in [0, 1]. ``eval(s, k)`` returns the k-th derivative (k = 0..3)
at every s, shape (N, n).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from planner.ppoly import PPoly, cubic_spline


class GeometricPath:
    """Interface: ``length`` [path units], ``dof``, ``eval(s, order)``, ``waypoints`` (joint, (k, n))."""

    @property
    def length(self) -> float:  # pragma: no cover - interface
        """Path length in [path units]."""
        raise NotImplementedError

    @property
    def dof(self) -> int:  # pragma: no cover - interface
        """Number of joints."""
        raise NotImplementedError

    def eval(self, s: ArrayLike, order: int = 0) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def eval_upto(self, s: ArrayLike, n: int) -> list[np.ndarray]:
        """``[eval(s, k) for k in range(n)]``: q(s) and its first ``n - 1`` derivatives, each shape (N, dof)."""
        return [self.eval(s, k) for k in range(n)]

    @property
    def start(self) -> np.ndarray:
        return self.eval(np.array([0.0]))[0]

    @property
    def end(self) -> np.ndarray:
        return self.eval(np.array([self.length]))[0]


@dataclass(frozen=True, eq=False)
class JointLine(GeometricPath):
    """Straight line in joint space from ``q0`` to ``q1``, s = joint-space distance in [rad].

    A zero-length line (repeated waypoint) has length 0 and is skipped by the planners.
    """

    q0: np.ndarray
    q1: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.q1 - self.q0))

    @property
    def dof(self) -> int:
        return len(self.q0)

    @property
    def direction(self) -> np.ndarray:
        L = self.length
        return (self.q1 - self.q0) / L if L > 0 else np.zeros_like(self.q0)

    def eval(self, s: ArrayLike, order: int = 0) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, float))
        if order == 0:
            return self.q0 + s[:, None] * self.direction
        if order == 1:
            return np.broadcast_to(self.direction, (len(s), self.dof)).copy()
        return np.zeros((len(s), self.dof))


class KnotPath(GeometricPath):
    """A path through joint samples ``q_knots`` (N, n) at path positions ``s_knots`` (N,), evaluated by a
    piecewise polynomial (:attr:`curve`); the path runs from 0 to the last knot."""

    s_knots: np.ndarray
    q_knots: np.ndarray

    @property
    def curve(self) -> PPoly:  # pragma: no cover - interface
        raise NotImplementedError

    @property
    def length(self) -> float:
        return float(self.s_knots[-1])

    @property
    def dof(self) -> int:
        return self.q_knots.shape[1]

    def eval(self, s: ArrayLike, order: int = 0) -> np.ndarray:
        s = np.clip(np.atleast_1d(np.asarray(s, float)), 0.0, self.length)
        return self.curve(s, order)

    def eval_upto(self, s: ArrayLike, n: int) -> list[np.ndarray]:
        s = np.clip(np.atleast_1d(np.asarray(s, float)), 0.0, self.length)
        return self.curve.derivatives(s, n)  # one interval search for every order


@dataclass(frozen=True, eq=False)
class SplinePath(KnotPath):
    """A C2 cubic spline through joint samples ``q[k]`` at path positions ``s[k]``.

    Used for Cartesian curves turned into joint paths by IK at dense points: q' and q'' are
    continuous, q''' piecewise constant.
    """

    s_knots: np.ndarray
    q_knots: np.ndarray
    exact: GeometricPath | None = field(default=None, repr=False, compare=False)
    """The same path with exact derivatives (:mod:`planner.paths.exact`), where the builder made one."""
    _spline: PPoly = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_spline", cubic_spline(self.s_knots, self.q_knots, "not-a-knot"))

    @property
    def curve(self) -> PPoly:
        return self._spline

    def __getstate__(self):
        return {"s_knots": self.s_knots, "q_knots": self.q_knots, "exact": self.exact}

    def __setstate__(self, state):
        object.__setattr__(self, "s_knots", state["s_knots"])
        object.__setattr__(self, "q_knots", state["q_knots"])
        object.__setattr__(self, "exact", state.get("exact"))
        self.__post_init__()
