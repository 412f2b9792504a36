"""Constant-orientation workspace of the planar 3-RRR inside its base triangle (seed §5.2).

The seed's Algorithm 3 (Listing 5, lines 348-386): a ``grid`` x ``grid`` lattice over the base
triangle's bounding box grown by 1 mm, kept where it lies inside (or on) the triangle; a point C
is feasible for orientation a when every leg has a real IK solution, i.e. each platform vertex
PP_i lies in the annulus |S - L| <= |PB_i PP_i| <= S + L. The seed iterates 625 points one by
one; here the whole lattice is one numpy evaluation. The area is the number of feasible points
times the lattice cell dx dy [mm^2]; it converges at first order in the spacing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from planner.robot.parallel import Parallel3RRR

MARGIN_MM = 1.0
"""The seed's bounding-box margin (Listing 5, lines 351-354) in [mm]."""


@dataclass(frozen=True)
class ParallelWorkspace:
    """Feasible platform centres of one orientation on a lattice over the base triangle.

    Attributes:
        orientation: Platform orientation a in [rad].
        grid: Lattice points per axis over the bounding box.
        points: Lattice points inside (or on) the base triangle in [mm]. Shape (n, 2).
        feasible: True where every leg reaches its platform vertex. Shape (n,).
        dx, dy: Lattice spacing in [mm].
        area_mm2: Feasible area estimate n_feasible dx dy in [mm^2].
        singularity: Distance to singularity of the best working mode
            (:meth:`Parallel3RRR.singularity_distance`), NaN where infeasible; shape (n,), or None.
    """

    orientation: float
    grid: int
    points: np.ndarray
    feasible: np.ndarray
    dx: float
    dy: float
    area_mm2: float
    singularity: np.ndarray | None = None

    @property
    def n_points(self) -> int:
        """Lattice points inside the base triangle."""
        return int(self.points.shape[0])

    @property
    def n_feasible(self) -> int:
        """Feasible lattice points."""
        return int(np.count_nonzero(self.feasible))

    @property
    def feasible_points(self) -> np.ndarray:
        """Feasible platform centres in [mm]. Shape (n_feasible, 2)."""
        return self.points[self.feasible]


def in_base_triangle(robot: Parallel3RRR, x: ArrayLike, y: ArrayLike, tol: float = 1e-9) -> np.ndarray:
    """True where (x, y) [mm] lies inside or on the base triangle PB1 PB2 PB3 (``inpolygon`` in|on).

    Args:
        robot: The parallel robot.
        x, y: Points in [mm]; broadcast shape (...).
        tol: Slack in [mm] for points on an edge.

    Returns:
        Boolean array of shape (...).
    """
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    inside = np.ones(x.shape, bool)
    P = robot.base_vertices
    for i in range(3):                                   # counter-clockwise edges: left of each
        p, q = P[i], P[(i + 1) % 3]
        t = q - p
        side = (t[0] * (y - p[1]) - t[1] * (x - p[0])) / np.hypot(*t)
        inside &= side >= -tol
    return inside


def base_grid(robot: Parallel3RRR, grid: int) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The seed's lattice: ``grid`` x ``grid`` points over the triangle's bounding box +- 1 mm.

    Args:
        robot: The parallel robot.
        grid: Points per axis (the seed uses 25: 625 points).

    Returns:
        (X, Y, dx, dy): lattice coordinates in [mm], each of shape (grid, grid) (rows along y),
        and the spacing in [mm].
    """
    lo = robot.base_vertices.min(axis=0) - MARGIN_MM
    hi = robot.base_vertices.max(axis=0) + MARGIN_MM
    xs, ys = np.linspace(lo[0], hi[0], grid), np.linspace(lo[1], hi[1], grid)
    X, Y = np.meshgrid(xs, ys)
    return X, Y, float(xs[1] - xs[0]), float(ys[1] - ys[0])


def workspace(robot: Parallel3RRR, orientation: float, grid: int = 25, singularity: bool = False,
              chunk: int = 200_000) -> ParallelWorkspace:
    """Constant-orientation workspace inside the base triangle.

    Args:
        robot: The parallel robot.
        orientation: Platform orientation a in [rad] (seed: 0 and pi/14).
        grid: Lattice points per axis (>= 2).
        singularity: Also compute the distance to singularity at every feasible point.
        chunk: Points evaluated per numpy call, to bound memory on fine lattices.

    Returns:
        The :class:`ParallelWorkspace`.
    """
    X, Y, dx, dy = base_grid(robot, grid)
    inside = in_base_triangle(robot, X, Y)
    pts = np.column_stack([X[inside], Y[inside]])
    feasible = np.zeros(len(pts), bool)
    for k in range(0, len(pts), chunk):
        p = pts[k:k + chunk]
        feasible[k:k + chunk] = robot.reachable(p[:, 0], p[:, 1], orientation)
    sing = None
    if singularity:
        sing = np.full(len(pts), np.nan)
        idx = np.flatnonzero(feasible)
        for k in range(0, len(idx), chunk):
            j = idx[k:k + chunk]
            sing[j] = robot.singularity_distance(pts[j, 0], pts[j, 1], orientation)
    return ParallelWorkspace(orientation=float(orientation), grid=int(grid), points=pts, feasible=feasible,
                             dx=dx, dy=dy, area_mm2=float(np.count_nonzero(feasible) * dx * dy),
                             singularity=sing)


def area_convergence(robot: Parallel3RRR, orientation: float,
                     grids: Sequence[int] = (25, 50, 100, 200, 400, 800)) -> list[tuple[int, float]]:
    """Workspace area on successively finer lattices.

    Args:
        robot: The parallel robot.
        orientation: Platform orientation a in [rad].
        grids: Lattice sizes per axis.

    Returns:
        (grid, area in [mm^2]) pairs in the order of ``grids``.
    """
    return [(int(g), workspace(robot, orientation, int(g)).area_mm2) for g in grids]


def base_triangle_area(robot: Parallel3RRR) -> float:
    """Area of the base triangle, 3 sqrt(3) r_base^2 / 4, in [mm^2]."""
    return 3.0 * np.sqrt(3.0) * robot.r_base ** 2 / 4.0
