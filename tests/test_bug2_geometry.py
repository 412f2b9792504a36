"""Bug2 geometry against closed forms: lengths, key points, clearance, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.bug2.geometry import Arc, Line, line_circle_intersection, min_distance_to_circles
from planner.bug2.plan import plan_both, plan_bug2
from planner.errors import ObstacleError, UnreachableGoalError

TURNS = ("left", "right")


def _frame(rng):
    """A random m-line: start (2,), unit direction (2,), left normal (2,), length D."""
    m1 = rng.uniform(-2, 2, 2)
    ang = rng.uniform(-math.pi, math.pi)
    u = np.array([math.cos(ang), math.sin(ang)])
    return m1, u, np.array([-u[1], u[0]]), rng.uniform(3, 8)


def _rotate(p, k90=None, angle=None, shift=(0.0, 0.0)):
    """Rotate points by k90 quarter turns (exactly) or by angle [rad], then shift."""
    p = np.asarray(p, float)
    if k90 is not None:
        rot = np.array([[[1, 0], [0, 1]], [[0, -1], [1, 0]], [[-1, 0], [0, -1]], [[0, 1], [-1, 0]]][k90 % 4], float)
    else:
        rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return p @ rot.T + np.asarray(shift)


def _clear(path, circles, clearance, ds=1e-3):
    """Smallest distance from the densely sampled path to the raw pillar surfaces, minus clearance."""
    pts, _ = path.sample(ds)
    return float(min_distance_to_circles(pts, circles).min()) - clearance


@pytest.mark.parametrize("turn", TURNS)
def test_centred_pillar_closed_form(turn):
    """A pillar centred on the m-line gives D - 2R + pi R, hit/bypass/leave at R before, beside, after the centre."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        m1, u, n, D = _frame(rng)
        r, c = rng.uniform(0.1, 0.5), rng.choice([0.0, rng.uniform(0, 0.2)])
        R = r + c
        a = rng.uniform(R + 0.1, D - R - 0.1)
        centre = m1 + a * u
        path = plan_bug2(m1, m1 + D * u, [(centre, r)], clearance=c, turn=turn)
        side = 1.0 if turn == "left" else -1.0
        assert path.length == pytest.approx(D - 2 * R + math.pi * R, rel=1e-12)
        assert path.pillars == ((0,),)
        np.testing.assert_allclose(path.hit_points[0], centre - R * u, atol=1e-12)
        np.testing.assert_allclose(path.bypass_points[0], centre + side * R * n, atol=1e-12)
        np.testing.assert_allclose(path.leave_points[0], centre + R * u, atol=1e-12)
        assert path.detours[0].s_bypass == pytest.approx(a - R + math.pi * R / 2, rel=1e-12)
        assert [type(p) for p in path.primitives] == [Line, Arc, Line]
        assert path.primitives[1].sweep == pytest.approx(-side * math.pi, rel=1e-12)
        assert [k.kind for k in path.corners] == ["hit", "leave"]
        np.testing.assert_allclose([k.angle for k in path.corners], [side * math.pi / 2] * 2, atol=1e-9)
        np.testing.assert_allclose([k.s for k in path.corners], [a - R, a - R + math.pi * R], atol=1e-12)
        assert _clear(path, [(centre, r)], c) >= -1e-9


def test_rotation_invariance():
    """Vertical, horizontal and diagonal m-lines give the same path up to the rotation of the scene."""
    start, goal = np.array([0.0, 0.0]), np.array([10.0, 0.0])
    circles = [((2.5, 0.2), 0.6), ((5.2, -0.3), 0.5), ((5.9, 0.1), 0.6), ((8.0, 1.5), 0.4)]
    rng = np.random.default_rng(2)
    rotations = [dict(k90=k) for k in range(4)] + [dict(angle=a) for a in (math.pi / 4, -3 * math.pi / 4)]
    rotations += [dict(angle=a) for a in rng.uniform(-math.pi, math.pi, 4)]
    for turn in TURNS:
        base = plan_bug2(start, goal, circles, 0.05, turn)
        assert base.pillars == ((0,), (1, 2))
        for rot in rotations:
            shift = rng.uniform(-3, 3, 2)
            f = lambda p: _rotate(p, shift=shift, **rot)  # noqa: E731
            path = plan_bug2(f(start), f(goal), [(f(c), r) for c, r in circles], 0.05, turn)
            assert path.length == pytest.approx(base.length, rel=1e-12)
            assert path.pillars == base.pillars
            for kp, kb in zip(path.key_points, base.key_points, strict=True):
                assert kp.name == kb.name and kp.s == pytest.approx(kb.s, abs=1e-9)
                np.testing.assert_allclose(kp.point, f(kb.point), atol=1e-9)
            assert [k.kind for k in path.corners] == [k.kind for k in base.corners]
            np.testing.assert_allclose([k.angle for k in path.corners], [k.angle for k in base.corners], atol=1e-9)


def test_vertical_line_intersection_exact():
    """The parametric intersection is exact on a vertical m-line, where the slope form divides by zero."""
    t = line_circle_intersection((1.0, -4.0), (1.0, 6.0), (1.6, 2.0), 1.0)
    y = 2.0 + np.array([-0.8, 0.8])  # x - h = -0.6, so y - k = +-0.8
    np.testing.assert_allclose(-4.0 + 10.0 * np.array(t), y, rtol=0, atol=1e-15)
    assert line_circle_intersection((3.0, 0.0), (3.0, 1.0), (0.0, 0.0), 1.0) is None


@pytest.mark.parametrize("turn", TURNS)
def test_two_separate_pillars(turn):
    """Two disjoint pillars centred on the m-line give D - 2 r1 - 2 r2 + pi (r1 + r2)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        m1, u, _, D = _frame(rng)
        r1, r2 = rng.uniform(0.1, 0.6, 2)
        a1 = rng.uniform(r1 + 0.05, D / 2 - r1 - 0.05)
        a2 = rng.uniform(D / 2 + r2 + 0.05, D - r2 - 0.05)
        circles = [(m1 + a2 * u, r2), (m1 + a1 * u, r1)]
        path = plan_bug2(m1, m1 + D * u, circles, turn=turn)
        assert path.length == pytest.approx(D - 2 * (r1 + r2) + math.pi * (r1 + r2), rel=1e-12)
        assert path.pillars == ((1,), (0,))
        assert len(path.corners) == 4


@pytest.mark.parametrize("turn", TURNS)
def test_two_overlapping_pillars_one_boundary(turn):
    """Two overlapping equal pillars on the m-line are one boundary: length 2 r (pi - acos(d / 2r)) + D - 2r - d."""
    rng = np.random.default_rng(4)
    for _ in range(20):
        m1, u, _, D = _frame(rng)
        r = rng.uniform(0.2, 0.6)
        d = rng.uniform(0.1, 1.9) * r
        a = rng.uniform(r + 0.05, D - d - r - 0.05)
        circles = [(m1 + a * u, r), (m1 + (a + d) * u, r)]
        path = plan_bug2(m1, m1 + D * u, circles, turn=turn)
        beta = math.acos(d / (2 * r))
        assert path.length == pytest.approx(D - 2 * r - d + 2 * r * (math.pi - beta), rel=1e-12)
        assert path.pillars == ((0, 1),)
        assert [k.kind for k in path.corners] == ["hit", "switch", "leave"]
        assert _clear(path, circles, 0.0) >= -1e-9


def test_overlapping_pillars_never_entered():
    """Random overlapping clusters with clearance: the densely sampled path keeps the clearance from every pillar."""
    rng = np.random.default_rng(5)
    for _ in range(30):
        m1, u, n, D = _frame(rng)
        centre = m1 + rng.uniform(0.4, 0.6) * D * u + rng.uniform(-0.3, 0.3) * n
        circles = [(centre + rng.uniform(-0.4, 0.4, 2), rng.uniform(0.15, 0.4)) for _ in range(rng.integers(2, 5))]
        c = rng.uniform(0, 0.05)
        for path in plan_both(m1, m1 + D * u, circles, c).values():
            if isinstance(path, Exception):
                raise path
            assert _clear(path, circles, c) >= -1e-9
            np.testing.assert_array_equal(path.point_at(path.length), m1 + D * u)


def test_pillar_off_line_gives_straight_line():
    """A pillar that does not meet the m-line leaves the straight line of length D, without corners."""
    rng = np.random.default_rng(6)
    for _ in range(20):
        m1, u, n, D = _frame(rng)
        r = rng.uniform(0.1, 0.5)
        circles = [(m1 + rng.uniform(0, D) * u + rng.choice([-1, 1]) * rng.uniform(r + 0.01, 2) * n, r)]
        for path in plan_both(m1, m1 + D * u, circles).values():
            assert path.length == pytest.approx(D, rel=1e-12)
            assert len(path.primitives) == 1 and not path.detours and not path.corners


def _ring(n=8, radius=1.0, r=0.45, skip=()):
    """Pillars of radius r on a ring around the origin (neighbours overlap for n = 8, r = 0.45)."""
    return [((radius * math.cos(2 * math.pi * k / n), radius * math.sin(2 * math.pi * k / n)), r)
            for k in range(n) if k not in skip]


def test_trapped_goal_unreachable():
    """A goal (or start) encircled by overlapping pillars raises UnreachableGoalError naming the ring and hit point."""
    ring = _ring()
    for start, goal, hit in [((3.0, 0.0), (0.0, 0.0), (1.45, 0.0)), ((0.0, 0.0), (0.0, -3.0), (0.0, -0.55))]:
        results = plan_both(start, goal, ring)
        for turn, err in results.items():
            assert isinstance(err, UnreachableGoalError), turn
            assert set(err.pillars) == set(range(8)) and err.turn == turn
            np.testing.assert_allclose(err.hit_point, hit, atol=1e-12)
            assert "hit point (" in str(err) and "pillars [" in str(err)


def test_ring_with_opening_enters_through_it():
    """With the far pillar of the ring removed, Bug2 walks round to the opening and leaves on the inner side."""
    ring = _ring(skip=(4,))
    for turn, path in plan_both((3.0, 0.0), (0.0, 0.0), ring).items():
        np.testing.assert_allclose(path.hit_points, [[1.45, 0.0]], atol=1e-12)
        np.testing.assert_allclose(path.leave_points, [[0.55, 0.0]], atol=1e-12)  # pillar 0's inner side
        assert path.pillars == (((0, 6, 5, 4) if turn == "left" else (0, 1, 2, 3)),)  # ring index 4 is gone
        assert _clear(path, ring, 0.0) >= -1e-9
        assert path.length > 1.45 + 2 * math.pi * 0.55  # round the ring at least half, twice


def test_goal_or_start_inside_pillar():
    """A goal inside a pillar, or a start inside only its clearance, raises ObstacleError naming the pillar."""
    circles = [((5.0, 5.0), 0.5), ((2.0, 0.0), 0.5)]
    with pytest.raises(ObstacleError, match=r"goal \(2, 0.1\) lies inside pillar 1 \(centre \(2, 0\), radius 0.5") as e:
        plan_bug2((0.0, 0.0), (2.0, 0.1), circles)
    assert e.value.obstacle == 1
    with pytest.raises(ObstacleError, match=r"start .* pillar 0 .* \+ clearance 0.2") as e:
        plan_bug2((5.0, 5.6), (0.0, 0.0), circles, clearance=0.2)
    assert e.value.obstacle == 0


@pytest.mark.parametrize("k90", range(4))
def test_tangent_pillar(k90):
    """A pillar touching the m-line (distance exactly r) is passed straight, touching but never entering."""
    for r in (0.25, 1.0, 0.3):
        circles = [(_rotate((5.0, r), k90), r), (_rotate((2.0, -r), k90), r)]
        start, goal = _rotate((0.0, 0.0), k90), _rotate((10.0, 0.0), k90)
        for path in plan_both(start, goal, circles).values():
            assert path.length == pytest.approx(10.0, rel=1e-12) and not path.detours
            assert _clear(path, circles, 0.0) >= -1e-9
    rng = np.random.default_rng(7)
    for _ in range(50):  # diagonal lines: the distance is r up to rounding
        m1, u, n, D = _frame(rng)
        r = rng.uniform(0.1, 1.0)
        circles = [(m1 + rng.uniform(0.3, 0.7) * D * u + r * n, r)]
        for path in plan_both(m1, m1 + D * u, circles).values():
            assert path.length == pytest.approx(D, rel=1e-12)
            assert _clear(path, circles, 0.0) >= -1e-9


def test_sampling_and_evaluation():
    """sample() holds every primitive end, steps at most ds; point_at/tangent_at match it and jump at corners."""
    circles = [((2.5, 0.2), 0.6), ((5.2, -0.3), 0.5), ((5.9, 0.1), 0.6)]
    path = plan_bug2((0.0, 0.0), (10.0, 0.0), circles, 0.05, "right")
    ds = 0.01
    pts, s = path.sample(ds)
    assert pts.shape == (len(s), 2) and s[0] == 0.0 and s[-1] == path.length
    assert set(path.breaks) <= set(s)
    assert np.all(np.diff(s) <= ds + 1e-12) and np.all(np.diff(s) > 0)
    assert np.all(np.hypot(*np.diff(pts, axis=0).T) <= np.diff(s) + 1e-12)  # chords never exceed arcs
    np.testing.assert_array_equal(pts[0], (0.0, 0.0))
    np.testing.assert_array_equal(pts[-1], (10.0, 0.0))
    np.testing.assert_allclose(path.point_at(s), pts, atol=1e-12)
    for prim, s0, s1 in zip(path.primitives, path.breaks[:-1], path.breaks[1:], strict=True):
        np.testing.assert_allclose(path.point_at(s0), prim.start, atol=1e-12)
        np.testing.assert_allclose(path.point_at(s1), prim.end, atol=1e-12)
    t = path.tangent_at(s)
    np.testing.assert_allclose(np.hypot(*t.T), 1.0, atol=1e-12)
    for corner in path.corners:
        t0, t1 = path.tangent_at(corner.s, side="before"), path.tangent_at(corner.s)
        turned = math.atan2(t0[0] * t1[1] - t0[1] * t1[0], t0 @ t1)
        assert turned == pytest.approx(corner.angle, abs=1e-9) and abs(turned) > 0.1
    smooth = np.setdiff1d(s, [c.s for c in path.corners])
    np.testing.assert_allclose(path.tangent_at(smooth, "before"), path.tangent_at(smooth), atol=1e-12)


def test_random_scenes_reach_goal_or_report():
    """Random pillar fields: every path is clear, continuous and ends at the goal, else the error says why."""
    rng = np.random.default_rng(8)
    outcomes = {"path": 0, "unreachable": 0}
    for _ in range(60):
        circles = [(rng.uniform(-3, 3, 2), rng.uniform(0.2, 0.8)) for _ in range(rng.integers(1, 9))]
        c = rng.uniform(0, 0.1)
        ends = []
        while len(ends) < 2:
            p = rng.uniform(-4, 4, 2)
            if min_distance_to_circles(p[None], circles)[0] > c + 1e-6:
                ends.append(p)
        for turn, path in plan_both(ends[0], ends[1], circles, c).items():
            if isinstance(path, UnreachableGoalError):
                outcomes["unreachable"] += 1
                assert isinstance(plan_both(ends[0], ends[1], circles, c)["left" if turn == "right" else "right"],
                                  UnreachableGoalError)  # Bug2 is complete: the other turn fails too
                continue
            outcomes["path"] += 1
            pts, s = path.sample(5e-3)
            assert _clear(path, circles, c) >= -1e-9
            assert np.all(np.hypot(*np.diff(pts, axis=0).T) <= np.diff(s) + 1e-9)
            np.testing.assert_array_equal(pts[-1], ends[1])
            gaps = [np.hypot(*(d.hit - ends[1])) for d in path.detours]
            assert all(b < a for a, b in zip(gaps, gaps[1:]))  # hit points approach the goal
    assert outcomes["path"] > 50


def test_smoothed_curve_matches_the_quadrature_sum():
    """The smoothed curve (closed form inside a primitive, quadrature across junctions) equals the Gaussian
    quadrature sum_k w_k p(s + tau_k) of the raw line-arc-line curve at every s, to 1e-12 m; on the arc's
    middle it lies at radius r exp(-sigma^2 / (2 r^2)) (the untruncated Gaussian's closed form) to 0.5 um."""
    from planner.bug2.rounding import SmoothedCurve

    r, sigma = 0.05, 0.004
    arc = Arc(np.array([0.3, 0.05]), r, -math.pi / 2, math.pi)
    prims = [Line(np.array([0.0, 0.0]), arc.start), arc, Line(arc.end, np.array([0.0, 0.1]))]
    curve = SmoothedCurve(prims, sigma, 0.2)
    s = np.linspace(0.0, curve.length, 3001)
    tau = np.linspace(-4.0, 4.0, 321) * sigma
    w = np.exp(-0.5 * (tau / sigma) ** 2)
    w /= w.sum()
    ref = np.array([w @ curve._raw(x + tau) for x in s])
    np.testing.assert_allclose(curve.point(s), ref, rtol=0, atol=1e-12)
    mid = curve.point(np.array([0.3 + r * math.pi / 2]))[0]
    assert np.hypot(*(mid - arc.center)) == pytest.approx(r * math.exp(-sigma**2 / (2 * r**2)), abs=5e-7)
