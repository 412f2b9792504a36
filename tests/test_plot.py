"""Trajectory and comparison figures: each function writes a non-empty PNG from small synthetic
data, with missing limits, infeasible rows and pillars, without numerical warnings."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from planner.limits import Limits
from planner.plot.trajectory import plot_comparison, plot_joints, plot_overview, plot_tool_path

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _no_numeric_warnings():
    """Any NaN or division warning while drawing fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        yield


def _is_png(path) -> bool:
    data = path.read_bytes()
    return len(data) > 1000 and data[:8] == PNG_MAGIC


def _joint_samples(n: int = 3, jumps: bool = False):
    """A 1 ms sampled trajectory of n joints; with ``jumps`` the acceleration is piecewise constant."""
    t = np.arange(0.0, 1.0 + 1e-9, 1e-3)
    phase = np.arange(n)[None, :]
    q = 0.5 * np.sin(2 * np.pi * t[:, None] + phase)
    qd, qdd = np.gradient(q, t, axis=0), np.gradient(np.gradient(q, t, axis=0), t, axis=0)
    if jumps:
        qdd = np.where(t[:, None] < 0.5, 2.0, -2.0) * np.ones((1, n))
    qddd = np.gradient(qdd, t, axis=0)
    tau = 3.0 * qdd + 9.81 * np.cos(q)
    return t, q, qd, qdd, qddd, tau


def _limits(n: int = 3, jerk: bool = True, torque: bool = True, equal: bool = False) -> Limits:
    scale = np.ones(n) if equal else np.linspace(1.0, 1.5, n)
    return Limits(q_min=-np.pi * scale, q_max=np.pi * scale, v_max=4.0 * scale, a_max=30.0 * scale,
                  j_max=400.0 * scale if jerk else None, tau_max=20.0 * scale if torque else None)


def test_joints_with_all_limits(tmp_path):
    """Five panels with per-joint position, velocity, acceleration, jerk and torque limits."""
    out = plot_joints(*_joint_samples(), _limits(), tmp_path / "joints.png", title="toppra")
    assert out == tmp_path / "joints.png" and _is_png(out)


def test_joints_without_jerk_or_torque_limits(tmp_path):
    """No jerk or torque limit and acceleration jumps (clipped jerk spikes); equal limits in grey."""
    samples = _joint_samples(n=2, jumps=True)
    out = plot_joints(*samples, _limits(n=2, jerk=False, torque=False, equal=True), tmp_path / "j.png")
    assert _is_png(out)


def test_joints_without_torque_samples(tmp_path):
    """A missing torque array leaves its panel empty instead of failing."""
    t, q, qd, qdd, qddd, _ = _joint_samples()
    assert _is_png(plot_joints(t, q, qd, qdd, qddd, None, _limits(), tmp_path / "j.png"))


def test_tool_path_with_pillars(tmp_path):
    """Two planners around two pillars with waypoints and a reference: 3-D plus top view."""
    s = np.linspace(0.0, 1.0, 200)
    ref = np.column_stack([0.2 + 0.4 * s, 0.3 * np.sin(np.pi * s), np.full_like(s, 0.3)])
    paths = {"toppra": ref, "ruckig": ref + [0.0, 0.01, 0.0]}
    out = plot_tool_path(paths, tmp_path / "tool.png", waypoints=ref[[0, -1]],
                         obstacles=[((0.4, 0.0), 0.08), (np.array([0.55, 0.25]), 0.05)], reference=ref,
                         title="bug2")
    assert _is_png(out)


def test_tool_path_in_a_plane(tmp_path):
    """A path in the x = 0 plane (the M) draws without pillars, waypoints or reference."""
    s = np.linspace(0.0, 1.0, 100)
    m = np.column_stack([np.zeros_like(s), 0.3 + 0.5 * s, 0.45 + 0.25 * np.abs(np.sin(2 * np.pi * s))])
    assert _is_png(plot_tool_path({"lspb": m}, tmp_path / "m.png"))


def test_comparison_with_infeasible_and_missing(tmp_path):
    """Baselines, a feasible planner, an infeasible one and one without a trajectory."""
    rows = [
        {"planner": "toppra", "duration_s": 1.52, "feasible": True, "baseline": False, "status": "ok"},
        {"planner": "lspb", "duration_s": 8.0, "feasible": True, "baseline": True, "status": "ok"},
        {"planner": "ruckig", "duration_s": 1.1, "feasible": False, "baseline": False,
         "status": "torque 1.3x limit at t=0.4 s"},
        {"planner": "cubic", "duration_s": 8.0, "feasible": True, "baseline": True, "status": "ok"},
        {"planner": "ruckig_online", "duration_s": None, "feasible": False, "baseline": False,
         "status": "not_applicable"},
    ]
    assert _is_png(plot_comparison(rows, tmp_path / "cmp.png", title="m_line"))


def test_comparison_without_baseline(tmp_path):
    """Without a baseline row there is no speed-up and no baseline line, but still a figure."""
    rows = [{"planner": "toppra", "duration_s": 2.0, "feasible": True, "baseline": False, "status": "ok"}]
    assert _is_png(plot_comparison(rows, tmp_path / "cmp.png"))


def test_overview(tmp_path):
    """Grouped speed-ups over three problems with an infeasible and a missing entry."""
    table = [
        {"problem": "m_line", "planner": "toppra", "speedup": 4.2, "feasible": True},
        {"problem": "m_line", "planner": "ruckig", "speedup": 3.1, "feasible": True},
        {"problem": "m_free", "planner": "toppra", "speedup": 5.0, "feasible": True},
        {"problem": "m_free", "planner": "ruckig", "speedup": 6.3, "feasible": False},
        {"problem": "bug2", "planner": "toppra", "speedup": None, "feasible": False},
        {"problem": "bug2", "planner": "ruckig", "speedup": 2.0, "feasible": True},
    ]
    assert _is_png(plot_overview(table, tmp_path / "overview.png"))


def test_nan_entries_are_skipped(tmp_path):
    """A NaN tool sample, a NaN duration and a NaN speed-up are left out rather than drawn or warned about."""
    s = np.linspace(0.0, 1.0, 50)
    p = np.column_stack([s, s**2, np.ones_like(s)])
    p[10] = np.nan
    assert _is_png(plot_tool_path({"toppra": p}, tmp_path / "tool.png", waypoints=p[[0, -1]]))
    rows = [{"planner": "lspb", "duration_s": 4.0, "feasible": True, "baseline": True, "status": "ok"},
            {"planner": "toppra", "duration_s": float("nan"), "feasible": False, "baseline": False,
             "status": "error"}]
    assert _is_png(plot_comparison(rows, tmp_path / "cmp.png"))
    table = [{"problem": "p", "planner": "toppra", "speedup": float("nan"), "feasible": False}]
    assert _is_png(plot_overview(table, tmp_path / "overview.png"))


def test_coincident_paths_share_one_line():
    """Two samplings of one geometry merge into one labelled line; a path 5 cm off stays separate."""
    from planner.plot.trajectory import _merge_coincident

    s1, s2 = np.linspace(0.0, 1.0, 300), np.linspace(0.0, 1.0, 777) ** 2  # same curve, other timing
    curve = lambda s: np.column_stack([s, np.sin(3 * s), 0.2 * s])  # noqa: E731
    lines = _merge_coincident({"lspb": curve(s1), "cubic": curve(s2), "toppra": curve(s1) + [0, 0.05, 0]},
                              tol=2e-3)
    assert [label for label, _, _ in lines] == ["lspb = cubic", "toppra"]
