"""Cartesian curves (straight lines, circular arcs) and their joint paths by dense IK.

A curve is sampled by arc length; each sample is solved by the robot's IK continuing from the
previous sample: the analytic Lynxmotion IK on the branch nearest it, or the numeric IK along the
whole path at once (:meth:`~planner.robot.ik_api.ArmIK.ik_path`, a position, a tool axis or a full
pose). The joint samples are joined by a C2 cubic spline in s, so that q'(s) and q''(s) are
continuous as TOPPRA needs. A branch jump or a singularity crossing is an error naming the segment
and the point.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from planner import deadline
from planner.errors import PathError, PlannerError, UnreachableError
from planner.paths.base import SplinePath
from planner.paths.exact import exact_path

if TYPE_CHECKING:
    from planner.paths.tool import ToolTask
    from planner.robot.serial import SerialRobot

_SINGULAR = 1e-3  # smallest singular value of the task Jacobian treated as singular [m/rad]


@dataclass(frozen=True)
class Line3:
    """Straight line from ``p0`` to ``p1`` in [m]."""

    p0: np.ndarray
    p1: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.p1 - self.p0))

    def point(self, u: np.ndarray) -> np.ndarray:
        """Points at arc lengths ``u`` in [m] from ``p0``. Shape (N, 3)."""
        L = self.length
        d = (self.p1 - self.p0) / L if L > 0 else np.zeros(3)
        return self.p0 + np.asarray(u)[:, None] * d

    def derivatives(self, u: np.ndarray) -> np.ndarray:
        """p, dp/du, d2p/du2, d3p/du3 at arc lengths ``u`` in [m]. Shape (4, N, 3)."""
        u = np.asarray(u, float)
        L = self.length
        d = (self.p1 - self.p0) / L if L > 0 else np.zeros(3)
        out = np.zeros((4, len(u), 3))
        out[0], out[1] = self.point(u), d
        return out


@dataclass(frozen=True)
class Arc3:
    """Circular arc c + r (cos(th) e1 + sin(th) e2), th from ``theta0`` to ``theta0 + sweep``."""

    center: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    radius: float
    theta0: float
    sweep: float

    @property
    def length(self) -> float:
        return abs(self.sweep) * self.radius

    @property
    def min_samples(self) -> int:
        """At least one sample per 3 degrees of turn."""
        return int(np.ceil(abs(self.sweep) / np.radians(3))) + 1

    def point(self, u: np.ndarray) -> np.ndarray:
        th = self.theta0 + np.sign(self.sweep) * np.asarray(u) / self.radius
        return self.center + self.radius * (np.cos(th)[:, None] * self.e1 + np.sin(th)[:, None] * self.e2)

    def derivatives(self, u: np.ndarray) -> np.ndarray:
        """p, dp/du, d2p/du2, d3p/du3 at arc lengths ``u`` in [m]. Shape (4, N, 3)."""
        sg, r = np.sign(self.sweep), self.radius
        th = self.theta0 + sg * np.asarray(u, float) / r
        c, s = np.cos(th)[:, None], np.sin(th)[:, None]
        radial, tangent = c * self.e1 + s * self.e2, -s * self.e1 + c * self.e2
        return np.stack([self.center + r * radial, sg * tangent, -radial / r, -sg * tangent / r**2])


@dataclass(frozen=True)
class Curve:
    """Primitives joined end to end; ``sample(ds)`` gives points and arc lengths."""

    primitives: tuple

    @property
    def length(self) -> float:
        return float(sum(p.length for p in self.primitives))

    def derivatives(self, s: np.ndarray) -> np.ndarray | None:
        """The point and its first three derivatives in arc length at ``s`` in [m]. Shape (4, N, 3).

        None if a primitive has no derivatives.
        """
        prims = [p for p in self.primitives if p.length > 0]
        if not prims or not all(hasattr(p, "derivatives") for p in prims):
            return None
        s = np.asarray(s, float)
        lengths = np.array([p.length for p in prims])
        ends = np.cumsum(lengths)
        k = np.minimum(np.searchsorted(ends, s, side="right"), len(prims) - 1)
        out = np.empty((4, len(s), 3))
        for j in np.unique(k):
            rows = k == j
            out[:, rows] = prims[j].derivatives(np.clip(s[rows] - (ends[j] - lengths[j]), 0.0, lengths[j]))
        return out

    def kinks(self) -> np.ndarray:
        """Arc lengths in [m] where the curvature has a kink: primitive ends and their own kinks."""
        out, s0 = [], 0.0
        for p in self.primitives:
            if p.length <= 0:
                continue
            out += [s0] + [s0 + k for k in getattr(p, "kinks", ())]
            s0 += p.length
        return np.array(out + [s0])

    def sample(self, ds: float) -> tuple[np.ndarray, np.ndarray]:
        """Points (N, 3) in [m] and their arc lengths s (N,), every primitive's ends included."""
        pts: list[np.ndarray] = []
        ss: list[np.ndarray] = []
        s0 = 0.0
        for prim in self.primitives:
            L = prim.length
            if L <= 0:
                continue
            m = max(2, int(np.ceil(L / ds)) + 1)
            m = max(m, getattr(prim, "min_samples", 0))
            u = np.linspace(0.0, L, m)
            if pts:
                u = u[1:]
            pts.append(prim.point(u))
            ss.append(s0 + u)
            s0 += L
        if not pts:
            p = self.primitives[0].p0 if self.primitives else np.zeros(3)
            return p[None, :], np.zeros(1)
        return np.vstack(pts), np.concatenate(ss)


def joint_path(robot: SerialRobot, curve: Curve, pitch0: float | None, pitch1: float | None, q_start: np.ndarray,
               segment: int, ds: float = 0.002, roll: float = 0.0, tool: ToolTask | None = None,
               q_rest: ArrayLike | None = None) -> SplinePath:
    """Joint path following ``curve`` by IK with branch continuity.

    Args:
        robot: A serial robot.
        curve: The Cartesian curve in [m].
        pitch0, pitch1: Tool pitch at the curve's ends in [rad], interpolated linearly in s
            (analytic Lynxmotion IK without a ``tool``; None: IK chooses at each sample).
        q_start: Configuration at the curve's start, the branch to continue. Shape (n,).
        segment: 1-based segment index, for error messages.
        ds: Sampling step in [m].
        roll: Tool roll in [rad] (analytic IK).
        tool: The :class:`~planner.paths.tool.ToolTask` of the curve's waypoints: numeric IK along the
            path, every sample continuing from the previous one. Arms without the analytic IK always
            take this way (position only when None).
        q_rest: Posture a redundant arm is drawn towards in [rad]; default ``q_start``.

    Raises:
        PathError: a branch jump, a singularity crossing or an unreachable point (analytic IK).
        UnreachableError: a sample that leaves the workspace, hits a joint limit or passes a
            singularity (numeric IK), named with the segment.
    """
    pts, s = curve.sample(ds)
    if tool is not None or not robot.ik_orients:
        Q = _numeric_path(robot, curve, pts, s, q_start, segment, tool, q_rest)
    else:
        Q = _analytic_path(robot, pts, s, pitch0, pitch1, q_start, segment, ds, roll)
    if len(s) < 2:
        return SplinePath(np.array([0.0, 1e-9]), np.vstack([Q, Q]))
    spline = SplinePath(s, Q)
    pitches = (None, None) if tool is not None else (pitch0, pitch1)
    exact = exact_path(robot, curve, spline, *pitches, roll=roll, tool=tool)
    return SplinePath(s, Q, None if exact is None else exact.hermite())


def _numeric_path(robot, curve: Curve, pts, s, q_start, segment: int, tool, q_rest) -> np.ndarray:
    deadline.check()
    rotations = None if tool is None else tool.along(curve, s)
    axis = None if tool is None else tool.axis
    try:
        return robot.ik_path(pts, s, q_start, rotations, axis, q_rest)
    except UnreachableError as e:
        raise UnreachableError(f"segment {segment}: {e}", point=e.point, index=e.index, distance=e.distance,
                               reach=e.reach) from e


def _analytic_path(robot, pts, s, pitch0, pitch1, q_start, segment: int, ds: float, roll: float) -> np.ndarray:
    L = max(float(s[-1]), 1e-12)
    Q = None
    if pitch0 is not None:
        Q = _analytic_path_at_once(robot.ik_solver, pts, pitch0 + (pitch1 - pitch0) * s / L, roll, q_start)
    if Q is None:  # a chosen pitch, a point on the base axis or a failing one: point by point
        Q = _analytic_path_by_point(robot, pts, s, pitch0, pitch1, q_start, segment, L, ds, roll)
    else:
        step = np.max(np.abs(np.diff(Q, axis=0)), axis=1)
        jumps = np.flatnonzero(step > _max_step(ds))
        if len(jumps):
            k = int(jumps[0]) + 1
            raise _jump(segment, float(step[k - 1]), pts[k], s[k])
    _within_limits(robot, Q, pts, s, segment)
    measure = getattr(robot.ik_solver, "singularity_measure", None)
    if measure is not None:
        sig = measure(Q)
        k = int(np.argmin(sig))
        if sig[k] < _SINGULAR:
            raise PathError(
                f"segment {segment}: the path crosses a singularity at point {_fmt(pts[k])} (s = {s[k]:.4f} m, "
                f"smallest singular value {sig[k]:.2e})", segment, pts[k],
            )
    return Q


def _within_limits(robot, Q: np.ndarray, pts: np.ndarray, s: np.ndarray, segment: int) -> None:
    """Raise UnreachableError at the first sample whose joint angle, kept continuous along the path, leaves the
    joint's limits: the branch would have to wrap around (the same angle +-2 pi lies within them)."""
    tol = 1e-9
    out = (Q < robot.q_min - tol) | (Q > robot.q_max + tol)
    if not out.any():
        return
    k, j = (int(v[0]) for v in np.nonzero(out))
    lo, hi = float(robot.q_min[j]), float(robot.q_max[j])
    raise UnreachableError(
        f"segment {segment}: the path hits a joint limit at point {_fmt(pts[k])} (s = {s[k]:.4f} m): joint {j + 1} "
        f"would move on to {Q[k, j]:.4f} rad, outside [{lo:.4f}, {hi:.4f}]", point=pts[k], joint=j + 1)


def _analytic_path_at_once(solver, pts, pitches, roll: float, q_start) -> np.ndarray | None:
    """The branch-continuous IK of every point from the closed form evaluated on all points at once, or None
    if a point is not regular (see ``branches_along``) or has no branch: the point-by-point loop then
    reports it. Each sample takes the branch nearest the previous one, as :func:`_analytic_path_by_point`."""
    deadline.check()
    sols, ok, regular = solver.branches_along(pts, pitches, roll)
    if not (regular.all() and ok.any(axis=1).all()):
        return None
    filled = np.nan_to_num(sols)
    d0 = np.where(ok[0], np.sum(_wrapdiff(filled[0], q_start) ** 2, axis=-1), np.inf)
    # from branch bp at sample k - 1 to branch b at k: (N - 1, bp, b)
    d = np.sum(_wrapdiff(filled[1:, None, :, :], filled[:-1, :, None, :]) ** 2, axis=-1)
    nearest = np.argmin(np.where(ok[1:, None, :], d, np.inf), axis=2).tolist()
    chosen = [int(np.argmin(d0))]
    for row in nearest:
        chosen.append(row[chosen[-1]])
    Q = sols[np.arange(len(sols)), chosen]
    q_prev = np.asarray(q_start, float)
    for k in range(len(Q)):  # keep joint angles continuous across +-pi
        Q[k] = q_prev = q_prev + _wrapdiff(Q[k], q_prev)
    return Q


def _analytic_path_by_point(robot, pts, s, pitch0, pitch1, q_start, segment: int, L: float, ds: float,
                            roll: float) -> np.ndarray:
    Q = np.empty((len(pts), robot.n_joints))
    q_prev = np.asarray(q_start, float)
    for k, p in enumerate(pts):
        if k % 64 == 0:
            deadline.check()
        pitch = None if pitch0 is None else pitch0 + (pitch1 - pitch0) * s[k] / L
        try:
            sols = robot.ik(p, pitch=pitch, roll=roll, seed=q_prev)
        except PlannerError as e:
            raise PathError(f"segment {segment}: point {_fmt(p)} at s = {s[k]:.4f} m: {e}", segment, p) from e
        q = min(sols, key=lambda c: float(np.sum(_wrapdiff(c, q_prev) ** 2)))
        q = q_prev + _wrapdiff(q, q_prev)  # keep joint angles continuous across +-pi
        if k > 0:
            step = float(np.max(np.abs(q - q_prev)))
            if step > _max_step(ds):
                raise _jump(segment, step, p, s[k])
        Q[k] = q
        q_prev = q
    return Q


def _max_step(ds: float) -> float:
    """The largest joint step between samples ``ds`` [m] apart in [rad] before it counts as a branch jump."""
    return max(0.15, 25 * max(ds, 1e-3))  # rad per sample of a well-conditioned arm


def _jump(segment: int, step: float, p, s: float) -> PathError:
    return PathError(
        f"segment {segment}: IK branch jump of {step:.3f} rad at point {_fmt(p)} (s = {s:.4f} m); "
        "the line crosses a singularity or leaves the branch's joint limits",
        segment, p,
    )


def _wrapdiff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a - b + np.pi) % (2 * np.pi) - np.pi


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in p) + ")"
