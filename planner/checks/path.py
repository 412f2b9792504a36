"""The verifier's own path geometry: how far the tool strays from the intended path.

The intended path is a dense polyline (:attr:`~planner.paths.motion.Motion.reference`); the
distance of a point from it is the least distance to its edges, after densifying it to 1 mm
edges. The least distance is exact, found without a spatial index: the edges are grouped in
blocks of consecutive edges, each with a bounding box and a chord within a known distance of all
its edges. Blocks of consecutive points are first matched with the blocks whose boxes are near;
each point then bounds its distance to those blocks through their chords, and takes the exact
distance to the edges of only the blocks that may hold the nearest one. Both curves run along the
path, so a point meets only the few blocks beside it; memory stays bounded by working through
the points in chunks.
"""

from __future__ import annotations

import numpy as np

_BLOCK = 16  # edges per block
_CHUNK = 2048  # points per chunk
_SLACK = 1e-12  # [m] added to the bound, so that rounding never skips the nearest edge


def distance_to_polyline(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each point (N, 3) to the polyline (M, 3), in [m].

    The polyline is first densified so that no edge is longer than 1 mm; the distance is the
    exact minimum over all its edges of the point-to-segment distance.
    """
    points = np.asarray(points, float).reshape(-1, 3)
    edges = _Edges(densify(np.asarray(poly, float), 1e-3))
    return np.concatenate([edges.distance(points[i:i + _CHUNK]) for i in range(0, len(points), _CHUNK)]
                          or [np.zeros(0)])


class _Edges:
    """A polyline's edges a + u (b - a), 0 <= u <= 1, padded to whole blocks, with each block's bounding box,
    its chord (first vertex to last) and how far its vertices stray from the chord."""

    def __init__(self, poly: np.ndarray):
        n = len(poly) - 1
        pad = -n % _BLOCK
        a, b = poly[:-1], poly[1:]
        a = np.vstack([a, np.repeat(a[-1:], pad, axis=0)])  # padding repeats the last edge
        b = np.vstack([b, np.repeat(b[-1:], pad, axis=0)])
        ab = b - a
        self.a = a.T.reshape(3, -1, _BLOCK).copy()  # (3, blocks, edges of a block): coordinates apart
        self.ab = ab.T.reshape(3, -1, _BLOCK).copy()
        self.L2 = np.maximum(np.einsum("kj,kj->k", ab, ab), 1e-300).reshape(-1, _BLOCK)
        self.lo = np.minimum(a, b).reshape(-1, _BLOCK, 3).min(axis=1)
        self.hi = np.maximum(a, b).reshape(-1, _BLOCK, 3).max(axis=1)
        self.c0, c1 = a[::_BLOCK], b[_BLOCK - 1::_BLOCK]
        self.cd = c1 - self.c0
        # Every point of a block's edges lies within ``dev`` of its chord (the distance to a segment is
        # convex, so largest at a vertex): the chord's distance +- dev bounds the block's.
        verts = np.concatenate([a.reshape(-1, _BLOCK, 3), b[_BLOCK - 1::_BLOCK, None]], axis=1)
        blocks = np.repeat(np.arange(len(self.c0)), _BLOCK + 1)
        self.dev = np.sqrt(_chord2(self, verts.reshape(-1, 3), blocks)).reshape(-1, _BLOCK + 1).max(axis=1) * (1 + 1e-9)

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """Exact least distance of each point (P, 3) to the edges: shape (P,)."""
        n = len(pts)
        pts = np.vstack([pts, np.repeat(pts[-1:], -n % _BLOCK, axis=0)])  # whole blocks of points too
        p_all = np.arange(len(pts))
        gap = _gap(pts.reshape(-1, _BLOCK, 3).min(axis=1)[:, None], pts.reshape(-1, _BLOCK, 3).max(axis=1)[:, None],
                   self.lo, self.hi)  # (point blocks, edge blocks)
        first = np.argmin(gap, axis=1)[p_all // _BLOCK]
        bound = np.sqrt(_chord2(self, pts, first)) + self.dev[first]  # above the distance to that block
        pb, eb = np.nonzero(gap <= _loose(bound.reshape(-1, _BLOCK).max(axis=1))[:, None])
        p = (pb[:, None] * _BLOCK + np.arange(_BLOCK)).ravel()
        e = np.repeat(eb, _BLOCK)
        dc = np.sqrt(_chord2(self, pts[p], e))
        np.minimum.at(bound, p, dc + self.dev[e])
        keep = dc - self.dev[e] <= _loose(bound[p])  # the blocks that may hold the nearest edge
        p, e = p[keep], e[keep]
        best2 = np.full(len(pts), np.inf)
        for i in range(0, len(p), _CHUNK):
            np.minimum.at(best2, p[i:i + _CHUNK], self._d2(pts, p[i:i + _CHUNK], e[i:i + _CHUNK]))
        return np.sqrt(best2[:n])

    def _d2(self, pts: np.ndarray, p: np.ndarray, blk: np.ndarray) -> np.ndarray:
        """Least squared distance of point ``pts[p[i]]`` to the edges of block ``blk[i]``: shape (len(p),)."""
        ap = [pts[p, j, None] - self.a[j][blk] for j in range(3)]  # whole rows: a block's edges side by side
        abj = [self.ab[j][blk] for j in range(3)]
        u = np.clip((ap[0] * abj[0] + ap[1] * abj[1] + ap[2] * abj[2]) / self.L2[blk], 0.0, 1.0)
        r = [ap[j] - u * abj[j] for j in range(3)]
        return (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).min(axis=1)


def _chord2(edges: _Edges, pts: np.ndarray, blk: np.ndarray) -> np.ndarray:
    """Squared distance of each point (K, 3) to the chord of its block ``blk`` (K,)."""
    ap = pts - edges.c0[blk]
    cd = edges.cd[blk]
    u = np.clip(np.einsum("kj,kj->k", ap, cd) / np.maximum(np.einsum("kj,kj->k", cd, cd), 1e-300), 0.0, 1.0)
    r = ap - u[:, None] * cd
    return np.einsum("kj,kj->k", r, r)


def _loose(bound: np.ndarray) -> np.ndarray:
    """A bound widened past rounding, so that no block that may hold the nearest edge is skipped."""
    return bound * (1 + 1e-9) + _SLACK


def _gap(lo: np.ndarray, hi: np.ndarray, lo2: np.ndarray, hi2: np.ndarray) -> np.ndarray:
    """Distance between the boxes [lo, hi] and [lo2, hi2] (corners (..., 3), broadcast) in [m]."""
    total = 0.0
    for j in range(3):
        g = np.maximum(np.maximum(lo2[..., j] - hi[..., j], lo[..., j] - hi2[..., j]), 0.0)
        total = total + g * g
    return np.sqrt(total)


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
