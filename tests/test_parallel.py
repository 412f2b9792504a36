"""Planar 3-RRR (seed §5): IK, FK, singularities, workspace, task and figures.

References are independent of the code under test: the geometry of the issue written out in
plain numpy below, closed forms of the seed's symmetric poses, scipy least squares from many
starts for FK, finite differences for the Jacobians, and Monte Carlo sampling for the area.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import least_squares

import planner
from planner.errors import UnreachableError
from planner.robot.parallel import MODES, Parallel3RRR
from planner.robot.parallel_workspace import area_convergence, base_triangle_area, workspace
from planner.tasks_parallel import run_parallel_workspace

S, L, RB, RP = 170.0, 130.0, 290.0, 130.0                     # seed §5.1
PB = np.array([[0.0, 0.0], [RB * math.sqrt(3), 0.0], [RB * math.sqrt(3) / 2, 1.5 * RB]])   # eq. 32-34
CENTROID = np.array([RB * math.sqrt(3) / 2, RB / 2])           # the seed's {B}, eq. 39


def ref_platform(x, y, a):
    """PP_i = C + R(a) (C->PP_i), C->PP_i = -r_p (cos(pi/6 + 2pi(i-1)/3), sin(...)) (docs/seed-errata.md)."""
    out = []
    for i in range(3):
        phi = math.pi / 6 + 2 * math.pi * i / 3
        ux, uy = -RP * math.cos(phi), -RP * math.sin(phi)
        out.append([x + math.cos(a) * ux - math.sin(a) * uy, y + math.sin(a) * ux + math.cos(a) * uy])
    return np.array(out)


def ref_elbows(theta):
    """M_i = PB_i + S (cos theta_i, sin theta_i)."""
    return np.array([PB[i] + S * np.array([math.cos(theta[i]), math.sin(theta[i])]) for i in range(3)])


def link_errors(x, y, a, theta):
    """Largest deviation of |PB_i M_i| from S and of |M_i PP_i| from L, in mm."""
    M, PP = ref_elbows(theta), ref_platform(x, y, a)
    return (np.max(np.abs(np.linalg.norm(M - PB, axis=1) - S)),
            np.max(np.abs(np.linalg.norm(PP - M, axis=1) - L)))


def same_pose(p, q, tol=1e-6):
    """Poses equal in position [mm] and in orientation modulo 2 pi [rad]."""
    da = (p[2] - q[2] + math.pi) % (2 * math.pi) - math.pi
    return abs(p[0] - q[0]) < tol and abs(p[1] - q[1]) < tol and abs(da) < tol


def random_reachable_poses(robot, n, seed):
    """Seeded random poses inside the base triangle, |a| < 0.6 rad, kept where every leg reaches."""
    rng = np.random.default_rng(seed)
    poses = []
    while len(poses) < n:
        w = rng.dirichlet([1, 1, 1])
        c = w @ PB
        a = rng.uniform(-0.6, 0.6)
        d = np.linalg.norm(ref_platform(c[0], c[1], a) - PB, axis=1)
        if np.all((d >= S - L) & (d <= S + L)):
            poses.append((float(c[0]), float(c[1]), float(a)))
    return poses


@pytest.fixture(scope="module")
def robot() -> Parallel3RRR:
    return planner.load_robot("rrr3")


def test_model_file(robot):
    """models/rrr3.yaml loads as a Parallel3RRR with the seed's S, L, radii, vertices and centroid."""
    assert isinstance(robot, Parallel3RRR)
    assert (robot.name, robot.kind, robot.n_joints) == ("rrr3", "planar_3rrr", 3)
    assert (robot.S, robot.L, robot.r_base, robot.r_platform) == (S, L, RB, RP)
    np.testing.assert_allclose(robot.base_vertices, PB, atol=1e-12)
    np.testing.assert_allclose(robot.centroid, CENTROID, atol=1e-12)
    np.testing.assert_allclose(robot.platform_vertices(10.0, -20.0, 0.3), ref_platform(10.0, -20.0, 0.3), atol=1e-12)


def test_ik_fk_round_trip(robot):
    """On seeded random poses every IK mode has links S and L to 1e-9 mm and FK recovers the pose."""
    for pose in random_reachable_poses(robot, 10, seed=0):
        modes = robot.ik_modes(*pose)
        assert [s for s, _ in modes] == list(MODES)
        for signs, theta in modes:
            es, el = link_errors(*pose, theta)
            assert es < 1e-9 and el < 1e-9
            M, PP = ref_elbows(theta), ref_platform(*pose)
            d, m = PP - PB, M - PB
            side = d[:, 0] * m[:, 1] - d[:, 1] * m[:, 0]      # + elbow: left of PB_i -> PP_i
            assert np.all(np.sign(side) == np.array(signs))
            sols = robot.fk(theta)
            assert 1 <= len(sols) <= 6
            assert any(same_pose(s, pose) for s in sols)
            for s in sols:
                assert max(link_errors(*s, theta)) < 1e-9


def test_fk_finds_every_assembly_mode_least_squares_finds(robot):
    """FK returns every solution that scipy least squares finds from 40 seeded starts (6 here)."""
    theta = np.array([0.53231943, 2.45062345, -1.62486737])   # a pose's working mode with 6 assembly modes
    sols = robot.fk(theta)
    rng = np.random.default_rng(3)
    M = ref_elbows(theta)
    found = []
    for _ in range(40):
        p0 = [rng.uniform(-100, 600), rng.uniform(-100, 550), rng.uniform(-math.pi, math.pi)]
        res = least_squares(lambda p: np.linalg.norm(ref_platform(*p) - M, axis=1) - L, p0,
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.max(np.abs(res.fun)) < 1e-8 and not any(same_pose(res.x, q, 1e-5) for q in found):
            found.append(res.x)
    assert len(found) == len(sols) == 6
    for q in found:
        assert any(same_pose(s, q, 1e-5) for s in sols)


def test_seed_figure_9_closed_form(robot):
    """Figure 9 (a = 0, C = B): each PP_i is 160 mm from PB_i on the line to B; theta = gamma +- delta."""
    rho = RB - RP
    delta = math.acos((S ** 2 + rho ** 2 - L ** 2) / (2 * S * rho))
    gamma = np.radians([30.0, 150.0, -90.0])                    # directions PB_i -> B
    modes = robot.ik_modes(*CENTROID, 0.0)
    assert len(modes) == 8
    for signs, theta in modes:
        expect = gamma + np.array(signs) * delta
        np.testing.assert_allclose(np.angle(np.exp(1j * (theta - expect))), 0.0, atol=1e-12)


@pytest.mark.parametrize("pose", [
    (CENTROID[0], CENTROID[1], 0.0),                 # Figure 9: a = 0, C = B
    (CENTROID[0], CENTROID[1], math.pi / 18),        # Figure 10: a = pi/18, C = B
    (CENTROID[0], CENTROID[1] + 20.0, math.pi / 14),  # Figure 11: a = pi/14, C = B - [0, -20, 0]
])
def test_seed_figure_poses_reachable(robot, pose):
    """The poses of Figures 9-11 are reachable in all 8 working modes, both elbow choices valid."""
    modes = robot.ik_modes(*pose)
    assert len(modes) == 8
    elbows = [ref_elbows(t) for _, t in modes]
    for (_, theta), _M in zip(modes, elbows):
        assert max(link_errors(*pose, theta)) < 1e-9
        assert robot.singularity(*pose, theta).distance > 0.1
    for i in range(3):                               # each leg's two elbows are distinct points
        assert len({tuple(np.round(M[i], 6)) for M in elbows}) == 2


def test_jacobians_match_finite_differences(robot):
    """A and B are the derivatives of |PP_i - M_i|^2 / 2 in the pose and (negated) in theta."""
    pose = np.array(random_reachable_poses(robot, 1, seed=5)[0])
    theta = robot.ik(*pose)[2]

    def phi(p, t):
        return 0.5 * np.sum((ref_platform(*p) - ref_elbows(t)) ** 2, axis=1)

    h = 1e-6
    A_fd = np.column_stack([(phi(pose + h * e, theta) - phi(pose - h * e, theta)) / (2 * h) for e in np.eye(3)])
    B_fd = -np.column_stack([(phi(pose, theta + h * e) - phi(pose, theta - h * e)) / (2 * h) for e in np.eye(3)])
    A, B = robot.jacobians(*pose, theta)
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-4)
    np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-4)


@pytest.mark.parametrize("rho", [S + L, S - L])
def test_type1_leg_stretched_or_folded(robot, rho):
    """A pose with leg 1 fully stretched (or folded) is type I on leg 1 only; B loses rank."""
    phi = math.radians(20.0)
    pp1 = rho * np.array([math.cos(phi), math.sin(phi)])
    c = pp1 - ref_platform(0.0, 0.0, 0.0)[0]                    # C = PP1 - C->PP1 at a = 0
    modes = robot.ik_modes(c[0], c[1], 0.0)
    assert len(modes) == 4                                      # leg 1 has a single elbow
    for _, theta in modes:
        sing = robot.singularity(c[0], c[1], 0.0, theta)
        assert sing.is_type1 and sing.legs_type1 == (1,)
        assert sing.type1 < 1e-6
        assert np.linalg.matrix_rank(sing.B, tol=1e-6 * S * L) == 2
        assert not sing.is_type2
    assert np.nanmax(robot.singularity_distance(c[0], c[1], 0.0)) < 1e-6


def test_type2_distal_links_concurrent(robot):
    """Elbows on the circle of radius r_p + L about C = B: the distal lines meet at C; type II."""
    a = math.acos(((RP + L) ** 2 + RB ** 2 - S ** 2) / (2 * (RP + L) * RB))   # |C + 260 w_i - PB_i| = S
    PP = ref_platform(*CENTROID, a)
    w = (PP - CENTROID) / RP
    M_ref = CENTROID + (RP + L) * w
    assert np.allclose(np.linalg.norm(M_ref - PB, axis=1), S)
    hits = 0
    for _, theta in robot.ik_modes(*CENTROID, a):
        sing = robot.singularity(*CENTROID, a, theta)
        if np.allclose(ref_elbows(theta), M_ref, atol=1e-6):
            hits += 1
            assert sing.is_type2 and sing.type2 < 1e-9
            assert np.linalg.matrix_rank(sing.A, tol=1e-6 * np.abs(sing.A).max()) == 2
            assert sing.type1 > 0.5 and not sing.is_type1
        else:
            assert sing.type2 > 0.1
    assert hits == 1


def test_type2_distal_links_parallel(robot):
    """All distal links along +y (a configuration built by least squares): type II, A of rank 2."""
    up = np.array([0.0, 1.0])
    res = least_squares(lambda p: np.linalg.norm(ref_platform(*p) - L * up - PB, axis=1) - S,
                        [251.0, 275.0, 0.3], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.max(np.abs(res.fun)) < 1e-9
    x, y, a = res.x
    M = ref_platform(x, y, a) - L * up
    theta = np.arctan2(M[:, 1] - PB[:, 1], M[:, 0] - PB[:, 0])
    sing = robot.singularity(x, y, a, theta)
    assert sing.is_type2 and not sing.is_type1


def test_singularity_distance_vectorised(robot):
    """The grid measure equals the per-configuration measure, maximised over working modes."""
    poses = random_reachable_poses(robot, 5, seed=7)
    x, y, a = (np.array(v) for v in zip(*poses))
    grid = robot.singularity_distance(x, y, a)
    for k, pose in enumerate(poses):
        best = max(robot.singularity(*pose, t).distance for t in robot.ik(*pose))
        assert grid[k] == pytest.approx(best, abs=1e-12)
        assert 0.0 < grid[k] <= 1.0
    assert np.isnan(robot.singularity_distance(1000.0, 1000.0, 0.0))


def test_unreachable_names_leg_and_excess(robot):
    """C = (r_b sqrt3/2, 0), a = 0: PP3 is 435 - 130 = 305 mm from PB3, 5 mm beyond S + L; only leg 3."""
    with pytest.raises(UnreachableError) as err:
        robot.ik(RB * math.sqrt(3) / 2, 0.0, 0.0)
    e = err.value
    assert e.joint == 3 and e.distance == pytest.approx(305.0) and e.reach == S + L
    assert "leg 3" in str(e) and "5.000 mm beyond" in str(e)
    assert "leg 1" not in str(e) and "leg 2" not in str(e)


def test_unreachable_inside_dead_zone(robot):
    """PP1 on PB1 (C = PB1 - C->PP1, a = 0) is 40 mm inside |S - L|: leg 1 is named."""
    c = -ref_platform(0.0, 0.0, 0.0)[0]
    with pytest.raises(UnreachableError) as err:
        robot.ik(c[0], c[1], 0.0)
    assert err.value.joint == 1 and err.value.reach == S - L
    assert "leg 1" in str(err.value) and "40.000 mm inside" in str(err.value)


def test_workspace_seed_grid_and_annuli(robot):
    """The seed's 25 x 25 lattice; feasible points are exactly the lattice points in the triangle and all annuli."""
    for a in (0.0, math.pi / 14):
        ws = workspace(robot, a, 25)
        assert ws.grid ** 2 == 625
        P = ws.points
        lam = np.linalg.solve(np.vstack([PB.T, np.ones(3)]), np.vstack([P.T, np.ones(len(P))]))
        assert np.all(lam >= -1e-9)                              # every kept point is in the triangle
        d = np.array([np.linalg.norm(ref_platform(px, py, a) - PB, axis=1) for px, py in P])
        in_annuli = np.all((d >= S - L) & (d <= S + L), axis=1)
        np.testing.assert_array_equal(ws.feasible, in_annuli)
        assert 0 < ws.n_feasible < ws.n_points
        assert ws.area_mm2 == pytest.approx(ws.n_feasible * ws.dx * ws.dy)


def test_workspace_threefold_symmetry(robot):
    """At a = 0 the feasible set is invariant under the 120 deg rotation about the centroid."""
    rng = np.random.default_rng(11)
    pts = rng.dirichlet([1, 1, 1], size=20000) @ PB
    c, s = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    rot = CENTROID + (pts - CENTROID) @ np.array([[c, s], [-s, c]])
    f0 = robot.reachable(pts[:, 0], pts[:, 1], 0.0)
    f1 = robot.reachable(rot[:, 0], rot[:, 1], 0.0)
    assert 0.3 < f0.mean() < 0.9
    np.testing.assert_array_equal(f0, f1)
    ws = workspace(robot, 0.0, 101)                              # the lattice is mirror-symmetric at a = 0
    X = ws.points
    key = {tuple(np.round(p, 6)) for p in X[ws.feasible]}
    mirrored = {tuple(np.round([2 * CENTROID[0] - p[0], p[1]], 6)) for p in X[ws.feasible]}
    assert key == mirrored


def test_workspace_area_converges_to_monte_carlo(robot):
    """Lattice areas settle under refinement and agree with a seeded Monte Carlo estimate."""
    rng = np.random.default_rng(2)
    n = 200_000
    for a in (0.0, math.pi / 14):
        table = dict(area_convergence(robot, a, (50, 100, 200, 400)))
        assert abs(table[400] - table[200]) < 0.005 * table[400]
        pts = rng.dirichlet([1, 1, 1], size=n) @ PB
        PP = np.stack([ref_platform(0.0, 0.0, a)[i] + pts for i in range(3)], axis=1)
        d = np.linalg.norm(PP - PB, axis=2)
        p = np.mean(np.all((d >= S - L) & (d <= S + L), axis=1))
        mc = p * 3 * math.sqrt(3) / 4 * RB ** 2
        sigma = 3 * math.sqrt(3) / 4 * RB ** 2 * math.sqrt(p * (1 - p) / n)
        assert abs(table[400] - mc) < 4 * sigma + 0.003 * mc
    assert base_triangle_area(robot) == pytest.approx(3 * math.sqrt(3) / 4 * RB ** 2)


def test_task_and_figures(robot, tmp_path):
    """run_parallel_workspace returns a JSON-ready dict and writes the two PNG figures."""
    out = run_parallel_workspace(robot, math.pi / 14, 12, tmp_path, center=(CENTROID[0], CENTROID[1] + 20.0))
    json.dumps(out)
    assert [r["grid"] for r in out["refinement"]] == [12, 24, 48, 96, 192]
    assert out["n_feasible"] <= out["n_points"] and out["area_mm2"] > 0
    assert out["configuration"]["reachable"] and len(out["configuration"]["modes"]) == 8
    for key in ("workspace", "configuration"):
        assert (tmp_path / out["files"][key]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    far = run_parallel_workspace(robot, 0.0, 8, None, center=(1000.0, 0.0))
    assert not far["configuration"]["reachable"] and "leg" in far["configuration"]["error"]
    assert far["files"] == {}
