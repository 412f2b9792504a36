"""The verifier's slerped orientation reference (planner.checks.orientation) against scipy's Slerp, and its
verdicts on lines whose rows of six numbers give a rotation per waypoint."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from planner.checks.orientation import angle_between, segment_fraction, slerped_reference
from planner.problem import load_problem
from planner.solve import solve
from planner.verify import verify


def test_slerped_reference_is_scipys_slerp():
    """Random rotations, one pair half a turn apart (the axis from the symmetric part), random fractions."""
    rng = np.random.default_rng(3)
    R = Rotation.random(5, random_state=4).as_matrix()
    R[3] = R[2] @ Rotation.from_rotvec([0.0, np.pi, 0.0]).as_matrix()  # segment 2: a half turn
    i = rng.integers(0, 4, 400)
    u = rng.uniform(0, 1, 400)
    i[:4], u[:4] = [0, 1, 2, 3], [0.0, 1.0, 0.5, 1.0]
    ours = slerped_reference(R, i, u)
    for k in range(4):
        rows = i == k
        ref = Slerp([0.0, 1.0], Rotation.from_matrix(R[k:k + 2]))(u[rows]).as_matrix()
        assert angle_between(ours[rows], ref).max() < 1e-7


def test_segment_fraction_by_hand():
    """An L: (0,0,0) -> (1,0,0) -> (1,1,0); points beside each leg, at the corner, beyond the ends."""
    P = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    pts = np.array([[0.25, 0.1, 0.0], [1.1, 0.75, 0.0], [1.0, 0.0, 0.0], [-0.5, 0.0, 0.0], [1.0, 2.0, 0.2]])
    i, u = segment_fraction(pts, P)
    assert i.tolist() == [0, 1, 0, 0, 1]
    assert u == pytest.approx([0.25, 0.75, 1.0, 0.0, 1.0])


PANDA = """\
name: panda_rows
robot: panda
task:
  kind: line
  waypoints:
    - [0.5, -0.2, 0.4, 3.14159, 0.0, 0.0]
    - [0.5, 0.2, 0.4, 3.14159, 0.3, 0.5]
    - [0.4, 0.2, 0.5, 3.0, 0.0, 0.2]
  stop_at_waypoints: true
planners: [toppra, lspb]
"""


def test_rows_of_six_are_judged_along_the_lines(tmp_path: Path):
    """toppra follows the slerped rows (the error is judged and tiny); lspb (joint interpolation) is measured
    but not judged; the same toppra trajectory against rows turned by 0.02 rad about z at the middle waypoint
    (where the arm rests) fails, 0.02 rad off there."""
    path = tmp_path / "p.yaml"
    path.write_text(PANDA)
    problem = load_problem(path)
    res = solve(problem)
    toppra, lspb = res.outcomes["toppra"], res.outcomes["lspb"]
    assert toppra.feasible and toppra.report.orientation_judged
    assert toppra.report.orientation_error_rad < 1e-6
    assert lspb.report.orientation_error_rad > 1e-3 and not lspb.report.orientation_judged and lspb.feasible
    setup, motion = res.setup, res.setup.motion
    turned = motion.waypoint_rotations.copy()
    turned[1] = Rotation.from_rotvec([0.0, 0.0, 0.02]).as_matrix() @ turned[1]
    report = verify(toppra.trajectory, setup.robot, setup.limits, setup.payload,
                    replace(motion, waypoint_rotations=turned), judge_path=True)
    assert not report.feasible
    assert [v.kind for v in report.violations] == ["orientation"]
    assert report.orientation_error_rad == pytest.approx(0.02, abs=1e-6)
