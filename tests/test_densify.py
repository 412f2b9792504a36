"""The verifier's polyline densification (vectorised): the same points as splitting each edge evenly."""

import numpy as np

from planner.checks.path import densify, distance_to_polyline


def test_densify_splits_every_edge_evenly_and_keeps_the_vertices():
    """Every vertex is kept in order, each edge is split into ceil(len / step) equal parts, none longer than step."""
    rng = np.random.default_rng(11)
    P = np.cumsum(rng.normal(scale=0.004, size=(200, 3)), axis=0)
    P[50] = P[49]  # a repeated vertex: one zero-length piece
    D = densify(P, 1e-3)
    pieces = np.maximum(1, np.ceil(np.linalg.norm(np.diff(P, axis=0), axis=1) / 1e-3)).astype(int)
    ends = np.concatenate([[0], np.cumsum(pieces)])
    np.testing.assert_array_equal(D[ends], P)
    assert np.all(np.linalg.norm(np.diff(D, axis=0), axis=1) <= 1e-3 + 1e-15)
    for i in (0, 7, 120):  # interior points evenly along their edge
        seg = D[ends[i]:ends[i + 1] + 1]
        np.testing.assert_allclose(np.diff(seg, axis=0), np.broadcast_to((P[i + 1] - P[i]) / pieces[i], (pieces[i], 3)),
                                   atol=1e-15)


def test_distance_to_a_straight_polyline_is_the_perpendicular_distance():
    """Points beside a straight reference are exactly their perpendicular distance from it."""
    ref = np.column_stack([np.linspace(0.0, 1.0, 7), np.zeros(7), np.zeros(7)])
    pts = np.array([[0.33, 0.002, 0.0], [0.5, 0.0, -0.004], [0.9, 0.003, 0.004]])
    np.testing.assert_allclose(distance_to_polyline(pts, ref), [0.002, 0.004, 0.005], atol=1e-15)


def _brute_force(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Least point-to-segment distance over every edge of ``poly``, all pairs at once."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    ap = points[:, None, :] - a[None]
    u = np.clip((ap * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
    return np.sqrt(((ap - u[..., None] * ab) ** 2).sum(-1)).min(axis=1)


def test_distance_to_polyline_is_the_exact_minimum_over_all_edges():
    """On random walks, folded curves and far-off points the blocked search equals the brute-force minimum."""
    rng = np.random.default_rng(5)
    for trial in range(12):
        m = int(rng.integers(2, 400))
        poly = np.cumsum(rng.normal(scale=10.0 ** rng.uniform(-4, -1), size=(m, 3)), axis=0)
        if trial % 3 == 0:  # a curve that folds back over itself
            poly = np.vstack([poly, poly[::-1] + 1e-4])
        n = int(rng.integers(1, 3000))
        near = poly[rng.integers(0, len(poly), n)] + rng.normal(scale=10.0 ** rng.uniform(-9, -1), size=(n, 3))
        for pts in (near, rng.uniform(-1, 1, size=(n, 3))):
            np.testing.assert_allclose(distance_to_polyline(pts, poly), _brute_force(pts, densify(poly, 1e-3)),
                                       rtol=1e-12, atol=1e-15)


def test_distance_to_polyline_along_a_sampled_arc_matches_brute_force():
    """A tool path sampled along a helix, 0.1 mm off its 400-point reference: the brute-force distances."""
    s = np.linspace(0.0, 3.0, 400)
    ref = np.column_stack([0.5 * np.cos(s), 0.5 * np.sin(s), 0.1 * s])
    t = np.linspace(0.0, 3.0, 3001)
    tool = np.column_stack([0.5001 * np.cos(t), 0.5001 * np.sin(t), 0.1 * t])
    d = distance_to_polyline(tool, ref)
    np.testing.assert_allclose(d, _brute_force(tool, densify(ref, 1e-3)), rtol=1e-12, atol=1e-15)
    assert abs(d.max() - 1e-4) < 1e-5


def test_distance_to_polyline_of_no_points_is_empty():
    """No points give no distances."""
    assert distance_to_polyline(np.zeros((0, 3)), np.eye(3)).shape == (0,)
