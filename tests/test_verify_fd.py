"""The verifier reads rates from the sampled positions and trusts no claimed derivative: a
trajectory whose positions run 25 % fast but whose derivatives are scaled to look in-limit is
rejected, by the verifier and by ``planner verify`` on its CSV; the honest one passes."""

from __future__ import annotations

import gzip
from dataclasses import dataclass

import numpy as np
import pytest

from planner.checks import fd
from planner.checks.csv_io import TrajectoryFileError, read_trajectory_csv
from planner.cli import main
from planner.outputs import trajectory_csv
from planner.problem import limits_for, load_problem
from planner.solve import solve
from planner.verify import verify, verify_samples

FAST = 1.25


@dataclass(frozen=True)
class Lying:
    """q(FAST t) with the derivatives of q(t) at FAST t: positions 25 % fast, claims scaled down."""

    honest: object

    @property
    def duration(self) -> float:
        return self.honest.duration / FAST

    def boundaries(self) -> np.ndarray:
        return self.honest.boundaries() / FAST

    def evaluate(self, t) -> tuple[np.ndarray, ...]:
        return self.honest.evaluate(np.asarray(t, float) * FAST)

    def sample(self, dt: float = 1e-3) -> tuple[np.ndarray, ...]:
        t = np.arange(int(np.floor(self.duration / dt + 1e-9)) + 1) * dt
        if self.duration - t[-1] > 1e-12:
            t = np.append(t, self.duration)
        return (t, *self.evaluate(t))


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    """A free problem file, its robot and limits, and TOPPRA's trajectory on it (at the limits)."""
    from conftest import FREE_PROBLEM  # tests/ is on sys.path (pytest prepends a test file's folder)

    folder = tmp_path_factory.mktemp("verify_fd")
    path = folder / "p.yaml"
    path.write_text(FREE_PROBLEM.format(name="p", status="feasible", q1_end=0.5, velocity=2.0))
    problem = load_problem(path)
    res = solve(problem, planners=["toppra"])
    robot = problem.robot_model()
    return path, robot, limits_for(problem, robot), res.motion, res.outcomes["toppra"].trajectory


def _csv(path, traj, robot, step=None, seed=0, columns=True):
    """Write ``traj`` as our CSV; with ``step`` = (lo, hi) at random steps in that range [s]."""
    if step is None:
        t, q, qd, qdd, _ = traj.sample(1e-3)
    else:
        rng = np.random.default_rng(seed)
        t = np.cumsum(np.r_[0.0, rng.uniform(*step, int(traj.duration / step[0]) + 2)])
        t = np.append(np.round(t[t < traj.duration], 6), traj.duration)  # microsecond stamps: 9 digits hold them
        q, qd, qdd, _ = traj.evaluate(t)
    tau = robot.inverse_dynamics(q, qd, qdd, robot.payload)
    text = trajectory_csv(t, q, qd, qdd, tau)
    if not columns:
        n = q.shape[1]
        text = "\n".join(",".join(line.split(",")[:n + 1]) for line in text.splitlines()) + "\n"
    path.write_text(text)
    return path


def run(*argv) -> int:
    try:
        return main([str(a) for a in argv])
    except SystemExit as e:
        return int(e.code)


def test_lying_trajectory_is_rejected(case):
    """Positions 25 % fast, derivatives scaled to look in-limit: the claims pass a claims-only check,
    the verifier reads 1.25x the speed and 1.5625x the acceleration from the positions and rejects."""
    _, robot, lim, motion, honest = case
    good = verify(honest, robot, lim, robot.payload, motion)
    assert good.feasible and good.max_mismatch_ratio < 0.5
    lie = Lying(honest)
    _, _, qd, qdd, _ = lie.sample(1e-3)
    assert np.max(np.abs(qd) / lim.v_max) <= 1 and np.max(np.abs(qdd) / lim.a_max) <= 1  # the claims look in-limit
    rep = verify(lie, robot, lim, robot.payload, motion)
    assert not rep.feasible
    assert rep.max_vel_ratio == pytest.approx(FAST * good.max_vel_ratio, rel=2e-3)
    assert rep.max_acc_ratio == pytest.approx(FAST**2 * good.max_acc_ratio, rel=2e-2)
    kinds = {v.kind for v in rep.violations}
    assert {"velocity", "acceleration", "derivative_mismatch"} <= kinds
    mismatch = [v for v in rep.violations if v.kind == "derivative_mismatch"]
    assert {v.where for v in mismatch} >= {"qd"} and all(abs(v.value) > v.limit for v in mismatch)


def test_planner_verify_on_honest_and_lying_csv(case, tmp_path):
    """``planner verify``: the honest CSV exits 0; the lying one exits 1, also as .csv.gz."""
    problem, robot, _, _, honest = case
    assert run("verify", _csv(tmp_path / "honest.csv", honest, robot), "--problem", problem) == 0
    lie = _csv(tmp_path / "lie.csv", Lying(honest), robot)
    assert run("verify", lie, "--problem", problem) == 1
    gz = tmp_path / "lie.csv.gz"
    gz.write_bytes(gzip.compress(lie.read_bytes()))
    assert run("verify", gz, "--problem", problem) == 1


def test_lie_in_the_torque_column_is_rejected(case, tmp_path, capsys):
    """Torque columns scaled down by 20 % disagree with inverse dynamics of the samples: exit 1."""
    problem, robot, _, _, honest = case
    path = _csv(tmp_path / "honest.csv", honest, robot)
    tr = read_trajectory_csv(path)
    text = trajectory_csv(tr.t, tr.q, tr.qd, tr.qdd, tr.tau * 0.8)
    (tmp_path / "tau.csv").write_text(text)
    assert run("verify", tmp_path / "tau.csv", "--problem", problem) == 1
    assert "claimed tau on joint" in capsys.readouterr().out


def test_non_uniform_and_position_only_csv_accepted(case, tmp_path):
    """Random steps of 0.2-1 ms pass, with derivative columns and without them (computed then)."""
    problem, robot, lim, motion, honest = case
    path = _csv(tmp_path / "nu.csv", honest, robot, step=(2e-4, 1e-3))
    steps = np.diff(read_trajectory_csv(path).t)
    assert steps.max() <= 1e-3 and steps.min() < 0.5e-3
    assert run("verify", path, "--problem", problem) == 0
    bare = _csv(tmp_path / "bare.csv", honest, robot, step=(2e-4, 1e-3), columns=False)
    tr = read_trajectory_csv(bare)
    assert tr.qd is None and tr.tau is None
    rep = verify_samples(tr.t, tr.q, robot, lim, robot.payload, motion, delta=tr.delta)
    ref = verify(honest, robot, lim, robot.payload, motion)
    assert rep.feasible and rep.derivatives == "positions"
    assert rep.max_vel_ratio == pytest.approx(ref.max_vel_ratio, abs=1e-3)
    assert rep.max_acc_ratio <= ref.max_acc_ratio + 1e-6  # stencils average, never read above the peak
    assert run("verify", bare, "--problem", problem) == 0


def test_gap_and_bad_files_exit_3(case, tmp_path):
    """A step over 1 ms, a missing q column or a non-number is an invalid CSV (3); no file is usage (2)."""
    problem, robot, _, _, honest = case
    path = _csv(tmp_path / "ok.csv", honest, robot)
    lines = path.read_text().splitlines()
    gap = tmp_path / "gap.csv"
    gap.write_text("\n".join(lines[:101] + lines[102:]) + "\n")  # one sample left out: a 2 ms step
    with pytest.raises(TrajectoryFileError, match=r"gap.csv:102: a 2 ms step after t = 0.099 s"):
        read_trajectory_csv(gap)
    assert run("verify", gap, "--problem", problem) == 3
    bad_header = tmp_path / "header.csv"
    bad_header.write_text("\n".join([lines[0].replace("q3,", "")] + [",".join(r.split(",")[:3] + r.split(",")[4:])
                                                                     for r in lines[1:]]) + "\n")
    assert run("verify", bad_header, "--problem", problem) == 3
    nan = tmp_path / "nan.csv"
    nan.write_text("\n".join(lines[:5] + ["x" + lines[5]] + lines[6:]) + "\n")
    assert run("verify", nan, "--problem", problem) == 3
    with pytest.raises(TrajectoryFileError, match=r"nan.csv:6: not a number in column t: 'x0.004'"):
        read_trajectory_csv(nan)
    header_only = tmp_path / "header_only.csv"
    header_only.write_text(lines[0] + "\n")
    with pytest.raises(TrajectoryFileError, match=r"header_only.csv:1: no samples: the file has its header only"):
        read_trajectory_csv(header_only)
    assert run("verify", tmp_path / "none.csv", "--problem", problem) == 2
    assert run("verify", path) == 2  # --problem is required


def test_positions_too_fast_with_honest_derivatives_exit_1(case, tmp_path, capsys):
    """The same positions 25 % fast, derivatives honestly scaled: no mismatch, but over the limits: exit 1."""
    problem, robot, _, _, honest = case
    t, q, qd, qdd, _ = Lying(honest).sample(1e-3)
    tau = robot.inverse_dynamics(q, qd * FAST, qdd * FAST**2, robot.payload)
    (tmp_path / "fast.csv").write_text(trajectory_csv(t, q, qd * FAST, qdd * FAST**2, tau))
    assert run("verify", tmp_path / "fast.csv", "--problem", problem) == 1
    out = capsys.readouterr().out
    assert "velocity on joint" in out and "claimed" not in out.split("derivatives")[1].split("\n", 1)[1]


def test_stencils_never_read_above_the_peak():
    """Across an acceleration switch (a trapezoid, bang-bang) and a jerk step, on random non-uniform
    steps: |v| <= max |q_dot|, |a| <= max |q_ddot| exactly, and a cubic's jerk is read exactly."""
    rng = np.random.default_rng(1)
    t = np.cumsum(np.r_[0.0, rng.uniform(1e-4, 1e-3, 3000)])
    T = t[-1]
    a0, tb = 7.0, T / 3  # accelerate, cruise, decelerate: acceleration jumps +-7 at tb and T - tb
    qdd_true = np.where(t < tb, a0, np.where(t > T - tb, -a0, 0.0))
    q = np.where(t < tb, a0 * t**2 / 2, np.where(t > T - tb, a0 * tb * (T - tb) - a0 * (T - t) ** 2 / 2,
                                                  a0 * tb**2 / 2 + a0 * tb * (t - tb)))
    d = fd.differences(t, q[:, None])
    assert np.abs(d.v).max() <= a0 * tb * (1 + 1e-9)
    assert np.abs(d.a).max() <= a0 + 4 * fd.rounding(q[:, None])[0] / 1e-4**2  # + rounding at the smallest step
    assert np.abs(d.a[:, 0] - qdd_true[1:-1]).max() > 1.0  # the switches are averaged, not reproduced
    cubic = fd.differences(t, (2.0 * t**3 - t**2)[:, None])
    assert np.allclose(cubic.j, 12.0, atol=0.02)  # rounding: 8 delta / h^3 at the smallest steps
    assert np.allclose(cubic.a[:, 0], 12.0 * t[1:-1] - 2.0 + 4.0 * (t[2:] + t[:-2] - 2 * t[1:-1]), atol=1e-6)
