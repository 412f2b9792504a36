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
