"""The verifier's clearance geometry (checks/geometry.py) agrees with the planners' (bug2/clearance.py),
written apart, on random arm configurations, and both with distances worked out by hand."""

import numpy as np
import pytest

import planner
from planner.bug2 import clearance as bug2_clearance
from planner.checks import geometry


def test_hand_computed_segment_distances():
    """Segment (0,0)-(2,0) and an axis at (1, 3): 3 (foot inside); at (3, 4): |(1, 4)| = sqrt 17 (end
    point); a vertical segment (the base column) at (0.3, 0.4): 0.5; z never counts."""
    A = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    B = np.array([[2.0, 0.0, 5.0], [2.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    for center, expect in (((1.0, 3.0), [3.0, 3.0]), ((3.0, 4.0), [17**0.5, 17**0.5])):
        d = geometry.axis_distance(A[:2], B[:2], np.array(center))
        np.testing.assert_allclose(d, expect, rtol=1e-15)
    assert geometry.axis_distance(A[2], B[2], np.array([0.3, 0.4])) == pytest.approx(0.5, rel=1e-15)
    # A capsule of radius 0.05 beside a pillar of radius 0.2 whose axis is 0.3 from the segment: gap 0.05.
    gap = geometry.capsule_clearance(A[None, :1], B[None, :1], np.array([0.05]), np.array([1.0, 0.3]), 0.2)
    assert gap[0, 0] == pytest.approx(0.05, abs=1e-15)


def test_agrees_with_the_planners_geometry_on_random_configurations():
    """2000 seeded random Lynxmotion configurations, three pillars: the two implementations agree to 1e-12 m."""
    arm = planner.load_robot("lynxmotion")
    rng = np.random.default_rng(7)
    Q = rng.uniform(arm.q_min, arm.q_max, (2000, arm.n_joints))
    pts = arm.chain_points(Q)
    radii = geometry.capsule_radii(arm)
    assert geometry.capsule_names(arm) == bug2_clearance.link_names(arm)
    for center, r in (((0.0, 0.6), 0.1), ((0.3, -0.2), 0.05), ((0.05, 0.0), 0.2)):
        c = np.array(center)
        mine = geometry.capsule_clearance(pts[:, :-1], pts[:, 1:], radii, c, r)
        theirs = bug2_clearance.segment_circle_clearance(pts[:, :-1], pts[:, 1:], c, r) - radii
        np.testing.assert_allclose(mine, theirs, atol=1e-12)
        assert (mine < 0).any() and (mine > 0).any()  # both sides of the surface are exercised
    # random segments in the plane, including degenerate (zero-length) ones
    A, B = rng.normal(size=(500, 3)), rng.normal(size=(500, 3))
    B[:50, :2] = A[:50, :2]
    c = rng.normal(size=2)
    np.testing.assert_allclose(geometry.axis_distance(A, B, c), bug2_clearance.segment_circle_clearance(A, B, c, 0.0),
                               atol=1e-12)
