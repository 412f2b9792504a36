"""Sampled workspace of the Lynxmotion arm (seed §2): the reach from the shoulder stays within
L1 + L2 + L3 = 1.2 m and nearly attains it, the sampled points are the FK of the sampled joints,
and the CLI entry point writes a figure and a JSON summary."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planner.errors import ModelFileError
from planner.robot import load_robot
from planner.robot.workspace import sample_workspace
from planner.tasks_workspace import run_workspace

REACH = 0.5 + 0.5 + 0.2  # L1 + L2 + L3 in [m], seed Table 1
SHOULDER = np.array([0.0, 0.0, 0.2])  # (0, 0, d1)


@pytest.fixture(scope="module")
def arm():
    return load_robot("lynxmotion")


@pytest.fixture(scope="module")
def seed_ws(arm):
    return sample_workspace(arm, samples_per_joint=11, seed_ranges=True)


def test_seed_ranges_reach(seed_ws):
    """With the seed's ranges no sample is farther than 1.2 m from the shoulder; the stretched arm
    (theta4 = -pi/2, a grid end point) reaches exactly 1.2 m."""
    ext = seed_ws.extent
    np.testing.assert_allclose(ext.shoulder, SHOULDER, atol=1e-15)
    assert ext.max_reach <= REACH + 1e-12
    assert ext.max_reach == pytest.approx(REACH, abs=1e-9)
    r = np.linalg.norm(seed_ws.points - SHOULDER, axis=1)
    assert r.max() == pytest.approx(ext.max_reach)
    assert (ext.z[0], ext.z[1]) == pytest.approx((0.2 - REACH, 0.2 + REACH), abs=1e-9)
    # docs/seed-errata.md: M point 1, (0, 0, 0.5), 0.3 m from the shoulder, is unreachable under these
    # ranges (the elbow bends at most 90 deg, so the tool stays about 0.51 m away).
    assert ext.min_reach > 0.3


def test_samples_are_fk_of_sampled_joints(arm, seed_ws):
    """Each sampled point equals robot.fk of its configuration; configurations lie in the seed
    ranges and the wrist roll (which does not move the tool point) is held at 0."""
    Q, P = seed_ws.Q, seed_ws.points
    assert Q.shape == (11**4, 5) and P.shape == (11**4, 3)
    assert seed_ws.fixed == (4,)
    np.testing.assert_array_equal(Q[:, 4], 0.0)
    assert np.all(Q >= seed_ws.lower - 1e-15) and np.all(Q <= seed_ws.upper + 1e-15)
    np.testing.assert_allclose(seed_ws.lower[1:4], -np.pi / 2)
    idx = np.random.default_rng(30).choice(len(Q), 300, replace=False)
    for k in idx:
        np.testing.assert_allclose(P[k], arm.fk(Q[k])[:3, 3], rtol=0, atol=1e-12)


def test_full_limits_cover_the_reach(arm, seed_ws):
    """With the +-150 deg limits the samples nearly reach 1.2 m in every direction and fold closer
    to the shoulder than the seed ranges allow."""
    ws = sample_workspace(arm, samples_per_joint=11)
    ext = ws.extent
    assert ws.ranges == "limits"
    assert REACH * 0.99 <= ext.max_reach <= REACH + 1e-12
    assert ext.z[0] <= 0.2 - 0.97 * REACH and ext.z[1] >= 0.2 + 0.97 * REACH
    for lo, hi in (ext.x, ext.y):
        assert lo <= -0.95 * REACH and hi >= 0.95 * REACH  # theta1 steps 360/11 deg
    assert ext.min_reach < seed_ws.extent.min_reach


def test_run_workspace_writes_files(tmp_path):
    """run_workspace returns a JSON-serialisable summary and writes the PNG and JSON it names."""
    summary = run_workspace("lynxmotion", seed_ranges=True, out_dir=tmp_path, samples_per_joint=7)
    assert json.loads(json.dumps(summary)) == summary
    assert summary["ranges"] == "seed" and summary["n_points"] == 7**4 and summary["sampling"] == "grid"
    assert summary["fixed_joints"] == [5]
    assert summary["extent"]["max_reach"] <= REACH + 1e-12
    png, js = (tmp_path / name for name in ("workspace_lynxmotion_seed.png", "workspace_lynxmotion_seed.json"))
    assert summary["files"] == [png.name, js.name]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads(js.read_text()) == summary


def test_run_workspace_without_output():
    """Without out_dir nothing is written and the summary lists no files."""
    summary = run_workspace("planar3r", seed_ranges=False, out_dir=None, samples_per_joint=9)
    assert summary["files"] == [] and summary["extent"]["z"] == [0.0, 0.0]
    assert summary["extent"]["max_reach"] == pytest.approx(REACH)


def test_seed_ranges_missing():
    """Asking for seed ranges of a model file without them names the file and the field."""
    with pytest.raises(ModelFileError, match="seed_ranges") as info:
        run_workspace("planar3r", seed_ranges=True, out_dir=None)
    assert "planar3r.yaml" in str(info.value)
