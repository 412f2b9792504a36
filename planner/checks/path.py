"""The verifier's own path geometry: how far the tool strays from the intended path.

The intended path is a dense polyline (:attr:`~planner.paths.motion.Motion.reference`); the
distance of a point from it is the least distance to its edges, found near the nearest vertices
of the polyline densified to 1 mm edges.
"""

from __future__ import annotations

import numpy as np


def distance_to_polyline(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each point (N, 3) to the polyline (M, 3), in [m].

    The polyline is first densified so that no edge is longer than 1 mm; the nearest vertex is
    found with a KD-tree and the exact distance taken to the edges within reach of it.
    """
    from scipy.spatial import cKDTree

    poly = densify(np.asarray(poly, float), 1e-3)
    tree = cKDTree(poly)
    k = min(8, len(poly))
    _, idx = tree.query(points, k=k)
    idx = np.atleast_2d(idx.T).T if k > 1 else idx[:, None]
    best = np.full(len(points), np.inf)
    for shift in (-1, 0):  # the edges before and after each candidate vertex
        i0 = np.clip(idx + shift, 0, len(poly) - 2)
        a, b = poly[i0], poly[i0 + 1]
        ab = b - a
        L2 = np.maximum(np.einsum("nkj,nkj->nk", ab, ab), 1e-300)
        ap = points[:, None, :] - a
        u = np.clip(np.einsum("nkj,nkj->nk", ap, ab) / L2, 0.0, 1.0)
        d = np.linalg.norm(ap - u[..., None] * ab, axis=-1).min(axis=1)
        best = np.minimum(best, d)
    return best


def densify(poly: np.ndarray, step: float) -> np.ndarray:
    """The polyline (M, 3) with every edge split evenly into pieces no longer than ``step`` [m], vertices kept."""
    if len(poly) < 2:
        return np.vstack([poly, poly])
    ab = poly[1:] - poly[:-1]
    m = np.maximum(1, np.ceil(np.linalg.norm(ab, axis=1) / step).astype(int))  # pieces per edge
    edge = np.repeat(np.arange(len(ab)), m)
    k = np.arange(len(edge)) - np.repeat(np.cumsum(m) - m, m) + 1  # 1 .. m within each edge
    return np.vstack([poly[:1], poly[:-1][edge] + ab[edge] * (k / m[edge])[:, None]])


__all__ = ["densify", "distance_to_polyline"]
