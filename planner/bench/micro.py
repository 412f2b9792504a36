"""Section 2, the small pieces: Ruckig per calculation, the verifier per second of trajectory, and
the m_line problem end to end (load, IK and joint paths, every planner, verification, outputs)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from planner.bench.table import Row, ratio


def ruckig_us_per_calc(n_calls: int, seed: int = 7, batches: int = 5) -> tuple[float, float]:
    """Median over ``batches`` of the mean wall time of ``Ruckig.calculate`` in [us], and the share that worked.

    States: 5 DoF, current position, velocity and acceleration uniform within the Lynxmotion
    limits (|q| <= 1.5 rad, v = 2 rad/s, a = 7 rad/s^2), target position and velocity likewise at
    zero acceleration, j = 50 rad/s^3; all drawn before the clock starts.
    """
    import ruckig

    rng = np.random.default_rng(seed)
    n, per = 5, max(1, n_calls // batches)
    otg = ruckig.Ruckig(n)
    traj = ruckig.Trajectory(n)
    inputs = []
    for _ in range(per * batches):
        inp = ruckig.InputParameter(n)
        inp.current_position = rng.uniform(-1.5, 1.5, n).tolist()
        inp.current_velocity = rng.uniform(-2.0, 2.0, n).tolist()
        inp.current_acceleration = rng.uniform(-7.0, 7.0, n).tolist()
        inp.target_position = rng.uniform(-1.5, 1.5, n).tolist()
        inp.target_velocity = rng.uniform(-2.0, 2.0, n).tolist()
        inp.target_acceleration = [0.0] * n
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [2.0] * n, [7.0] * n, [50.0] * n
        inputs.append(inp)
    means, worked = [], 0
    for b in range(batches):
        chunk = inputs[b * per:(b + 1) * per]
        t0 = time.perf_counter()
        for inp in chunk:
            try:
                res = otg.calculate(inp, traj)
            except ruckig.RuckigError:
                continue
            worked += res == ruckig.Result.Working
        means.append((time.perf_counter() - t0) / len(chunk) * 1e6)
    return float(np.median(means)), worked / len(inputs)


def end_to_end(problem_file: Path, repeats: int) -> list[Row]:
    """``problem_file`` end to end, as a batch worker does it, with outputs (figures included) to a temp dir.

    Rows (medians over ``repeats``): ``load_ms``, ``path_ms`` (IK and joint paths, timed on its
    own), ``plan_ms`` per planner, ``verify_ms`` (the rest of ``solve``), ``outputs_ms`` and
    ``total_ms``; each with its share of the total.
    """
    from planner.outputs import write_problem_outputs
    from planner.problem import load_problem
    from planner.report import rows_for
    from planner.solve import build_motion, solve

    parts: dict[str, list[float]] = {}

    def add(key, ms):
        parts.setdefault(key, []).append(ms)

    for _ in range(repeats):
        with tempfile.TemporaryDirectory(prefix="planner-bench-") as tmp:
            t0 = time.perf_counter()
            problem = load_problem(problem_file)
            t1 = time.perf_counter()
            result = solve(problem)
            t2 = time.perf_counter()
            write_problem_outputs(problem, result, rows_for(result, problem.expected), Path(tmp), plots=True)
            t3 = time.perf_counter()
            tp = time.perf_counter()
            build_motion(problem, problem.robot_model())
            path_ms = (time.perf_counter() - tp) * 1e3
        plan = {name: o.solve_ms for name, o in result.outcomes.items()}
        add("load_ms", (t1 - t0) * 1e3)
        add("path_ms", path_ms)
        for name, ms in plan.items():
            add(f"plan_ms:{name}", ms)
        add("verify_ms", max(0.0, (t2 - t1) * 1e3 - path_ms - sum(plan.values())))
        add("outputs_ms", (t3 - t2) * 1e3)
        add("total_ms", (t3 - t0) * 1e3)
    total = float(np.median(parts["total_ms"]))
    rows = []
    for key, vals in parts.items():
        metric, _, method = key.partition(":")
        v = float(np.median(vals))
        rows.append(Row("micro", problem_file.stem, method or "end_to_end", metric, v,
                        None if metric == "total_ms" else ratio(v, total), "" if metric == "total_ms" else "total_ms"))
    return rows


IK_TARGET_MS = 50.0  # [ms] issue 11's target for the IK of a 0.5 m Panda line at 1 mm spacing


def ik_path_rows(repeats: int) -> list[Row]:
    """IK along a 0.5 m Panda line at 1 mm spacing (501 full poses, the hand held pointing down): the path
    IK (one CasADi step run by mapaccum) against the 50 ms target, its first call (building the Functions)
    and, as the peer, one robust full-pose solve per sample seeded by the previous one.

    Rows (medians over ``repeats``): ``ik_ms`` of ``ik_path`` (ratio to the target), ``build_ms`` of its
    first call, ``ik_ms`` of ``per_point`` (ratio to ``ik_path``), ``max_error`` of ``ik_path`` (largest
    position [m] or orientation [rad] error over the samples, from FK).
    """
    from planner.robot import load_robot

    robot = load_robot("panda")
    R = np.diag([1.0, -1.0, -1.0])  # roll pi: pointing down
    p0, p1 = np.array([0.45, -0.25, 0.35]), np.array([0.45, 0.25, 0.35])
    s = np.linspace(0.0, 0.5, 501)
    P = p0 + np.outer(s / 0.5, p1 - p0)
    q0 = robot.ik(p0, R, seed=robot.home)[0]
    t0 = time.perf_counter()
    Q = robot.ik_path(P, s, q0, R)
    build = (time.perf_counter() - t0) * 1e3
    fast = []
    for _ in range(max(3, repeats)):
        t0 = time.perf_counter()
        Q = robot.ik_path(P, s, q0, R)
        fast.append((time.perf_counter() - t0) * 1e3)
    T = np.array([robot.fk(q) for q in Q])
    M = np.einsum("ji,njk->nik", R, T[:, :3, :3])
    w = np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], axis=1)
    angle = np.arctan2(np.linalg.norm(w, axis=1) / 2, (np.trace(M, axis1=1, axis2=2) - 1) / 2)
    err = max(float(np.abs(T[:, :3, 3] - P).max()), float(angle.max()))
    t0 = time.perf_counter()
    q = q0
    for p in P[1:]:
        q = robot.ik(p, R, seed=q)[0]
    slow = (time.perf_counter() - t0) * 1e3
    ik = float(np.median(fast))
    case = "panda 0.5 m line, 1 mm (501 poses)"
    return [Row("micro", case, "ik_path", "ik_ms", ik, ratio(ik, IK_TARGET_MS), "target 50 ms"),
            Row("micro", case, "ik_path", "build_ms", build),
            Row("micro", case, "ik_path", "max_error", err),
            Row("micro", case, "per_point", "ik_ms", slow, ratio(slow, ik), "ik_path")]
