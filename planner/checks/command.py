"""``planner verify TRAJECTORY.csv --problem FILE.yaml``: re-check a trajectory CSV.

The CSV (ours, from ``planner solve``, or any other tool's in the same columns) is judged against
the problem's robot, limits and task by the same verifier ``planner solve`` uses. Exit codes:
0 feasible, 1 violates, 2 usage, 3 invalid problem or CSV.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TextIO

from planner.checks.csv_io import TrajectoryFileError, read_trajectory_csv
from planner.errors import PlannerError


def _setup(problem_path: Path):
    """The problem file and its :class:`~planner.tasks.base.Setup` (PlannerError if it has no trajectory)."""
    from planner.problem import load_problem
    from planner.setup import base_setup, with_input
    from planner.tasks import TRAJECTORY_TASKS

    problem = load_problem(problem_path)
    setup = base_setup(problem)
    if not setup.trajectory:
        raise PlannerError(f"{problem_path}: a {problem.task.kind} task has no trajectory to verify "
                           f"(trajectory tasks: {', '.join(TRAJECTORY_TASKS)})")
    return problem, with_input(setup)


def _ratio(name: str, value: float | None, judged: bool = True) -> str:
    if value is None:
        return f"  {name:<14} -"
    return f"  {name:<14} {value:.6g}{'' if judged else '  (reported, not judged)'}"


def run_verify(csv_path: str | Path, problem_path: str | Path, judge_jerk: bool = False,
               judge_path: bool = False, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """Verify a trajectory CSV against a problem; print the ratios and each violation; the exit code.

    ``out`` and ``err`` default to the standard streams."""
    from planner.verify import verify_samples

    out, err = out or sys.stdout, err or sys.stderr
    csv_path, problem_path = Path(csv_path), Path(problem_path)
    for p in (csv_path, problem_path):
        if not p.is_file():
            print(f"planner: error: no such file: {p}", file=err)
            return 2
    try:
        traj = read_trajectory_csv(csv_path)
        problem, setup = _setup(problem_path)
        robot, limits, payload, motion = setup.robot, setup.limits, setup.payload, setup.motion
        if traj.n_joints != robot.n_joints:
            raise TrajectoryFileError(csv_path, f"{traj.n_joints} joints, but {problem.robot} has {robot.n_joints}")
    except PlannerError as e:
        print(f"planner: error: {e}", file=err)
        return 3
    rep = verify_samples(traj.t, traj.q, robot, limits, payload, motion, qd=traj.qd, qdd=traj.qdd, tau=traj.tau,
                         delta=traj.delta, judge_jerk=judge_jerk, judge_path=judge_path)
    steps = traj.t[1:] - traj.t[:-1]
    print(f"{csv_path} against {problem.name} ({problem.robot}, {robot.n_joints} joints): {len(traj.t)} samples "
          f"over {rep.duration_s:.6g} s, steps {steps.min() * 1e3:.4g}-{steps.max() * 1e3:.4g} ms", file=out)
    mm = "" if rep.max_mismatch_ratio is None else f" (worst mismatch {rep.max_mismatch_ratio:.3g} of tolerance)"
    print(f"  derivatives    {rep.derivatives}{mm}", file=out)
    h = float(steps.max())
    noise = 4 * traj.delta / h**2 / limits.a_max
    if noise.max() > 1e-6:  # positions written with fewer digits than %.17g
        print(f"  rounding       positions to +-{traj.delta.max():.2g} rad: the acceleration read from them is "
              f"uncertain by up to {noise.max():.2g} of its limit (write positions with %.17g)", file=out)
    print(_ratio("velocity", rep.max_vel_ratio), file=out)
    print(_ratio("acceleration", rep.max_acc_ratio), file=out)
    print(_ratio("jerk", rep.max_jerk_ratio, rep.jerk_judged), file=out)
    print(_ratio("torque", rep.max_torque_ratio), file=out)
    print(f"  joint margin   {rep.joint_margin_rad:.6g} rad", file=out)
    for name, value in (("waypoint error", rep.waypoint_error_m), ("path error", rep.path_error_m),
                        ("tool clearance", rep.min_clearance_tool_m), ("arm clearance", rep.min_clearance_arm_m)):
        if value is not None:
            print(f"  {name:<14} {value * 1e3:.4g} mm", file=out)
    for m in rep.messages:
        print(f"  violation: {m}", file=out)
    print("feasible" if rep.feasible else f"violates ({len(rep.violations)} violation(s))", file=out)
    return 0 if rep.feasible else 1
