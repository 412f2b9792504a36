"""The verifier's own orientation reference for waypoints that each give the tool's orientation.

Rows of six numbers give a rotation per waypoint, slerped along each line between them. The
verifier rebuilds that reference from the waypoints alone: a tool point is matched with the
nearest waypoint segment and the fraction of it reached, and the reference there is
R_i exp(u log(R_i^T R_i+1)), written out here (Rodrigues' formula on all samples at once) rather
than taken from the path builder's :func:`planner.robot.so3.slerp`.
"""

from __future__ import annotations

import numpy as np


def segment_fraction(points: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each point (N, 3) the nearest segment i of the polyline ``P`` (k, 3) and the fraction u in [0, 1] of
    it where the point's foot lies: shapes (N,), (N,). The first segment wins a tie (at a shared waypoint
    both give the same orientation)."""
    A, AB = P[:-1], P[1:] - P[:-1]
    L2 = np.maximum(np.einsum("ij,ij->i", AB, AB), 1e-300)
    rel = points[:, None, :] - A[None]  # (N, k - 1, 3)
    u = np.clip(np.einsum("nij,ij->ni", rel, AB) / L2, 0.0, 1.0)
    d2 = np.einsum("nij,nij->ni", rel - u[..., None] * AB, rel - u[..., None] * AB)
    i = np.argmin(d2, axis=1)
    return i, u[np.arange(len(points)), i]


def slerped_reference(rotations: np.ndarray, i: np.ndarray, u: np.ndarray) -> np.ndarray:
    """R_i exp(u log(R_i^T R_i+1)) per sample: waypoint rotations (k, 3, 3), segments and fractions (N,).
    Returns (N, 3, 3)."""
    rel = np.einsum("kji,kjl->kil", rotations[:-1], rotations[1:])  # R_i^T R_i+1, (k - 1, 3, 3)
    angle = np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0))
    w = np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0], rel[:, 1, 0] - rel[:, 0, 1]], axis=1)
    norm = np.linalg.norm(w, axis=1)
    axis = np.where(norm[:, None] > 1e-12, w / np.maximum(norm, 1e-300)[:, None], 0.0)
    big = angle > np.pi - 1e-6  # a half turn: w vanishes; the axis from the symmetric part instead
    for k in np.flatnonzero(big):
        S = (rel[k] + np.eye(3)) / 2  # = a a^T for a rotation by pi about a
        axis[k] = S[:, int(np.argmax(np.diag(S)))] / np.sqrt(max(np.max(np.diag(S)), 1e-300))
    a, th = axis[i], angle[i] * u  # (N, 3), (N,)
    K = np.zeros((len(i), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -a[:, 2], a[:, 1], -a[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = a[:, 2], -a[:, 1], a[:, 0]
    E = np.eye(3) + np.sin(th)[:, None, None] * K + (1 - np.cos(th))[:, None, None] * (K @ K)
    return np.einsum("nij,njk->nik", rotations[:-1][i], E)


def angle_between(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Geodesic angle [rad] between rotations (N, 3, 3), as atan2 of the sine and cosine parts of Ra^T Rb."""
    M = np.einsum("nji,njk->nik", Ra, Rb)
    w = np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], axis=1)
    return np.arctan2(0.5 * np.linalg.norm(w, axis=1), 0.5 * (np.trace(M, axis1=1, axis2=2) - 1.0))


__all__ = ["angle_between", "segment_fraction", "slerped_reference"]
