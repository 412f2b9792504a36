"""Forward kinematics of the planar 3-RRR robot: every assembly mode of the actuated angles.

The classic reduction of Gosselin & Sefrioui, "Polynomial solutions for the direct kinematic
problem of planar three-degree-of-freedom parallel manipulators" (ICAR 1991): with the elbows
M_i fixed by the actuated angles, the two differences of the three circle constraints
|C + R(a) u_i - M_i| = L are linear in the platform centre C, which leaves one trigonometric
polynomial in the platform angle a whose real roots are the (at most 6) assembly modes. They are
found as the unit-circle roots of a polynomial in z = exp(i a) and polished by Newton's method on
the full system. The geometry (M_i, u_i, L) is :class:`~planner.robot.parallel.Parallel3RRR`'s.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from planner.robot.planar import cross2, wrap_angle

if TYPE_CHECKING:
    from planner.robot.parallel import Parallel3RRR


def assembly_modes(robot: Parallel3RRR, theta: ArrayLike, tol: float = 1e-8) -> list[tuple[float, float, float]]:
    """Every assembly mode (up to 6) of the actuated angles.

    Args:
        robot: The 3-RRR robot.
        theta: Actuated joint angles in [rad]. Shape (3,).
        tol: Largest accepted |M_i PP_i| - L in [mm] after polishing.

    Returns:
        Poses (x [mm], y [mm], a [rad]) with a in [-pi, pi), sorted by a, distinct by more than
        1e-6 mm or 1e-6 rad (the two modes merging at a type II singularity come out once);
        empty when the elbows admit no assembly. A design whose assembly modes form a
        continuum (identically vanishing polynomial) is outside this method and also gives [].
    """
    theta = np.asarray(theta, float)
    M = robot.elbows(theta.reshape(3))
    scale = robot.reach_max
    m, u, l = M / scale, robot.platform_offsets / scale, robot.L / scale
    n_samp = 32
    g = _reduced(2.0 * np.pi * np.arange(n_samp) / n_samp, m, u, l)[0]
    coef = np.fft.fft(g) / n_samp                           # coef[k] of exp(i k a); k < 0 at n_samp + k
    big = np.max(np.abs(coef))
    ks = [k for k in range(1, n_samp // 2) if abs(coef[k]) > 1e-11 * big]
    n = max(ks, default=0)
    if n == 0:
        return []
    poly = [coef[k % n_samp] for k in range(n, -n - 1, -1)]   # highest power of z first
    roots = np.roots(poly)
    cand = np.angle(roots[np.abs(np.abs(roots) - 1.0) < 1e-3])
    found: list[np.ndarray] = []
    for a0 in cand:
        for start in _centres(np.array([a0]), m, u, l):
            pose = _newton(robot, np.array([start[0] * scale, start[1] * scale, a0]), M)
            if not np.all(np.isfinite(pose)):
                continue
            if np.max(np.abs(robot.constraint_residuals(pose[0], pose[1], pose[2], theta))) > tol:
                continue
            pose[2] = float(wrap_angle(pose[2]))
            if not any(np.max(np.abs(pose[:2] - f[:2])) < 1e-6 and abs(wrap_angle(pose[2] - f[2])) < 1e-6
                       for f in found):
                found.append(pose)
    found.sort(key=lambda p: p[2])
    return [(float(p[0]), float(p[1]), float(p[2])) for p in found]


def _reduced(a: np.ndarray, m: np.ndarray, u: np.ndarray, l: float):
    """C(a) = N / D and g(a) = |N - D P_1|^2 - l^2 D^2 of the one-angle reduction, vectorised in a."""
    c, s = np.cos(a)[:, None], np.sin(a)[:, None]
    P = np.stack([m[:, 0] - (c * u[:, 0] - s * u[:, 1]), m[:, 1] - (s * u[:, 0] + c * u[:, 1])], axis=-1)
    K = 2.0 * (P[:, 1:] - P[:, :1])                        # (n, 2, 2): rows 2 (P_j - P_1)
    q = np.sum(P ** 2, axis=-1)
    h = q[:, 1:] - q[:, :1]                                # (n, 2)
    D = K[:, 0, 0] * K[:, 1, 1] - K[:, 0, 1] * K[:, 1, 0]
    N = np.stack([K[:, 1, 1] * h[:, 0] - K[:, 0, 1] * h[:, 1],
                  K[:, 0, 0] * h[:, 1] - K[:, 1, 0] * h[:, 0]], axis=-1)
    r = N - D[:, None] * P[:, 0]
    g = np.sum(r ** 2, axis=-1) - (l * D) ** 2
    return g, N, D, P


def _newton(robot: Parallel3RRR, pose: np.ndarray, M: np.ndarray, iters: int = 30) -> np.ndarray:
    """Polish (x, y, a) on |C + R(a) u_i - M_i|^2 = L^2 (least-squares steps, safe at type II)."""
    for _ in range(iters):
        w = robot.platform_vertices(pose[0], pose[1], pose[2]) - pose[:2]
        e = pose[:2] + w - M
        F = np.sum(e ** 2, axis=-1) - robot.L ** 2
        J = 2.0 * np.column_stack([e, cross2(w, e)])
        step = np.linalg.lstsq(J, -F, rcond=None)[0]
        pose = pose + step
        if np.max(np.abs(step)) < 1e-13 * robot.reach_max:
            break
    return pose


def _centres(a: np.ndarray, m: np.ndarray, u: np.ndarray, l: float) -> list[np.ndarray]:
    """Candidate centres (scaled) at a root a: C = N / D, or the circle 1-2 intersections if D ~ 0."""
    g, N, D, P = _reduced(a, m, u, l)
    if abs(D[0]) > 1e-9 * max(1.0, float(np.max(np.abs(N)))):
        return [N[0] / D[0]]
    p1, p2 = P[0, 0], P[0, 1]
    mid, half = (p1 + p2) / 2.0, np.linalg.norm(p2 - p1) / 2.0
    if half == 0.0 or half > l:
        return [mid]
    nrm = np.array([-(p2 - p1)[1], (p2 - p1)[0]]) / (2.0 * half)
    off = math.sqrt(max(l * l - half * half, 0.0))
    return [mid + off * nrm, mid - off * nrm]


__all__ = ["assembly_modes"]
