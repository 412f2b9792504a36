"""CasADi Functions cached on disk per robot model (planner.robot.fcache)."""

import casadi as ca
import numpy as np

from planner.robot import fcache, load_robot
from planner.robot.serial import SerialRobot


def _square(calls):
    def build():
        calls.append(1)
        x = ca.SX.sym("x", 2)
        return {"f": ca.Function("f", [x], [x * x + 1])}
    return build


def test_second_call_reads_the_disk_and_a_new_key_builds(tmp_path, monkeypatch):
    """A stored entry is read back (no build) with the same values; another key, or a corrupt file, builds."""
    monkeypatch.setenv("PLANNER_CACHE_DIR", str(tmp_path))
    calls = []
    a = fcache.cached_functions("k1", _square(calls))
    b = fcache.cached_functions("k1", _square(calls))
    assert len(calls) == 1
    x = np.array([0.3, -2.0])
    np.testing.assert_allclose(np.array(b["f"](x)).ravel(), x * x + 1)
    np.testing.assert_allclose(np.array(a["f"](x)), np.array(b["f"](x)))
    fcache.cached_functions("k2", _square(calls))
    assert len(calls) == 2
    (tmp_path / "functions-k1.pkl").write_bytes(b"not a pickle")
    fcache.cached_functions("k1", _square(calls))
    assert len(calls) == 3
    monkeypatch.setenv("PLANNER_CACHE_DIR", "off")
    fcache.cached_functions("k1", _square(calls))
    assert len(calls) == 4 and fcache.cache_dir() is None


def test_cached_robot_dynamics_equal_a_fresh_build(tmp_path, monkeypatch):
    """A robot whose dynamics come from the cache gives the torques of one built from scratch."""
    model = load_robot("lynxmotion")
    monkeypatch.setenv("PLANNER_CACHE_DIR", "off")
    fresh = SerialRobot(model.spec, model.source)
    monkeypatch.setenv("PLANNER_CACHE_DIR", str(tmp_path))
    SerialRobot(model.spec, model.source)  # writes the entry
    assert len(list(tmp_path.glob("functions-*.pkl"))) == 1
    cached = SerialRobot(model.spec, model.source)
    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.uniform(-2, 2, (20, 5)) for _ in range(3))
    np.testing.assert_allclose(cached.inverse_dynamics(q, qd, qdd, 0.9), fresh.inverse_dynamics(q, qd, qdd, 0.9),
                               rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(cached.gravity_torque(q, 0.4), fresh.gravity_torque(q, 0.4), rtol=1e-13, atol=1e-12)


def test_key_changes_with_the_model():
    """Two different chains (or gravities) never share an entry."""
    a = load_robot("lynxmotion")
    g = np.asarray(a.gravity, float)
    assert fcache.cache_key("d", a.chain, g) == fcache.cache_key("d", a.chain, g.copy())
    assert fcache.cache_key("d", a.chain, g) != fcache.cache_key("d", a.chain, -g)
