"""One problem, end to end: problem -> robot -> geometric path -> every planner -> verifier."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from planner import deadline
from planner.errors import PathError
from planner.problem import Problem, limits_for
from planner.robot.serial import payload_of
from planner.status import Status, failure
from planner.timing import PLANNERS, PlanContext, get_planner
from planner.trajectory import Trajectory
from planner.verify import Report, verify

TRAJECTORY_TASKS = ("free", "line", "bug2")


@dataclass(frozen=True)
class PlannerOutcome:
    """One planner on one problem: its own answer and the verifier's.

    Attributes:
        feasible: The planner returned a trajectory *and* the verifier passed it.
    """

    planner: str
    status: Status
    message: str
    trajectory: Trajectory | None
    report: Report | None
    solve_ms: float
    baseline: bool
    extras: dict = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return self.status == Status.OK and self.report is not None and self.report.feasible

    @property
    def duration_s(self) -> float | None:
        return None if self.trajectory is None else self.trajectory.duration


@dataclass(frozen=True)
class SolveResult:
    """A problem's outcome.

    Attributes:
        status: ``feasible`` (some planner's trajectory passed the verifier), ``computed`` (an
            analysis task ran), ``unreachable``, ``infeasible``, ``invalid``, ``failed`` (another of
            our errors) or ``error`` (an unexpected exception; its traceback is in ``extras``).
        outcomes: Per planner, in the order run (baselines first).
        baseline_s: Duration of the 2 s-per-segment baselines in [s], or None.
        extras: Task detail: notes, key configurations, analysis tables.
    """

    problem: str
    kind: str
    status: Status
    message: str
    outcomes: dict
    baseline_s: float | None = None
    extras: dict = field(default_factory=dict)
    motion: object | None = None
    solve_ms: float = 0.0

    def met_expected(self, expected) -> tuple[bool, str]:
        """Whether the result matches a problem's ``expected`` block, and why not."""
        if expected is None:  # a Problem always has one (default: feasible); None asks for nothing
            return True, ""
        def outcome(status: str) -> str:  # feasible: the older name of an analysis's computed
            return "computed" if status == "feasible" and self.kind not in TRAJECTORY_TASKS else status

        wanted = outcome(expected.status)
        if outcome(self.status) != wanted:
            return False, f"expected {wanted}, got {self.status}: {self.message}"
        if expected.message and expected.message not in self.message:
            return False, f"expected the message to contain {expected.message!r}, got {self.message!r}"
        if expected.max_duration is not None:
            best = self.best_duration()
            if best is None or best > expected.max_duration:
                return False, f"expected a feasible duration <= {expected.max_duration} s, best {best}"
        if getattr(expected, "min_area_mm2", None) is not None:
            area = (self.extras.get("parallel") or {}).get("area_mm2")
            if area is None or area < expected.min_area_mm2:
                return False, f"expected a workspace area >= {expected.min_area_mm2} mm^2, got {area}"
        return True, ""

    def best_duration(self) -> float | None:
        d = [o.duration_s for o in self.outcomes.values() if o.feasible]
        return min(d) if d else None


def default_planners(problem: Problem, robot) -> list[str]:
    """Every planner that applies to the task, baselines first."""
    names = list(PLANNERS)
    if problem.task.kind != "bug2" or problem.task.sensing_range is None:
        names = [n for n in names if n != "ruckig_online"]
    return names


def build_motion(problem: Problem, robot):
    """The task's geometry (:class:`~planner.paths.motion.Motion`)."""
    from planner.paths.motion import free_motion, ik_waypoints, line_motion

    task = problem.task
    if task.kind == "free" and not task.stop_at_waypoints:
        raise PathError("free motion rests at every waypoint (joint-space corners are sharp); for a motion that "
                        "does not stop, use kind: line with stop_at_waypoints: false and a blend_tolerance")
    if task.kind == "free":
        if task.joint_waypoints is not None:
            return free_motion(robot, np.array(task.joint_waypoints, float))
        P, tool, q_start = _cartesian_task(task, robot)
        Q, _, notes = ik_waypoints(robot, P, task.tool_pitch, q_start=q_start, tool=tool)
        motion = free_motion(robot, Q, P, tuple(notes))
        if tool is not None:
            motion = replace(motion, tool_rotation=tool.held_rotation, tool_axis=tool.axis)
        return motion
    if task.kind == "line":
        P, tool, q_start = _cartesian_task(task, robot)
        motion = line_motion(robot, P, task.tool_pitch, task.stop_at_waypoints, task.blend_tolerance, tool=tool,
                             q_start=q_start)
        if task.stop_at_waypoints and task.blend_tolerance is not None:
            motion = replace(motion, notes=motion.notes + (
                "blend_tolerance unused: stop_at_waypoints is true, so the arm rests at every waypoint",))
        return motion
    if task.kind == "bug2":
        from planner.bug2.motion import bug2_motion

        circles = [(tuple(o.cylinder.center), o.cylinder.radius) for o in problem.obstacles]
        P = np.array(task.waypoints, float)
        return bug2_motion(robot, P[0], P[1], circles, clearance=task.clearance, turn=task.turn,
                           pitch=task.tool_pitch, roll=task.tool_roll)
    raise ValueError(task.kind)


def _cartesian_task(task, robot):
    """Waypoint positions (k, 3), the :class:`~planner.paths.tool.ToolTask` (None: the Lynxmotion's pitch)
    and the start configuration (None: the IK's own choice) of a Cartesian task."""
    from planner.paths.tool import tool_task_for

    rows = np.array(task.waypoints, float)
    q_start = None if task.start_configuration is None else np.array(task.start_configuration, float)
    tool = tool_task_for(task, robot, rows, robot.home if q_start is None else q_start)
    return rows[:, :3], tool, q_start


def solve(problem: Problem, planners: list[str] | None = None, dt: float = 1e-3,
          out_dir=None) -> SolveResult:
    """Solve one problem with every planner and verify each trajectory.

    Args:
        problem: A loaded problem (:func:`planner.load_problem`).
        planners: Planner names; default the problem's list, else every planner that applies.
        dt: Verifier sampling step in [s].
        out_dir: Where analysis tasks (workspaces) write their figures; None writes nothing.

    Returns:
        A :class:`SolveResult`. Failures are statuses, never exceptions: any exception becomes the
        status :func:`planner.status.failure` gives it (an unexpected one ``error``, its traceback
        in ``extras["traceback"]``). Only a :class:`~planner.deadline.Timeout` or a
        ``KeyboardInterrupt`` passes through (neither is an ``Exception``).
    """
    t0 = time.perf_counter()
    try:
        return _solve(problem, planners, dt, out_dir, t0)
    except Exception as e:
        status, message, extras = failure(e)
        return SolveResult(problem.name, problem.task.kind, status, message, {}, extras=extras,
                           solve_ms=(time.perf_counter() - t0) * 1e3)


def _solve(problem: Problem, planners: list[str] | None, dt: float, out_dir, t0: float) -> SolveResult:
    kind = problem.task.kind
    robot = problem.robot_model()
    if kind not in TRAJECTORY_TASKS:
        from planner.analysis import run_analysis

        verdict, note, details = run_analysis(problem, robot, out_dir)
        return SolveResult(problem.name, kind, Status(verdict), note, {}, extras=details,
                           solve_ms=(time.perf_counter() - t0) * 1e3)
    motion = build_motion(problem, robot)

    limits = limits_for(problem, robot)
    payload = robot.payload if problem.payload is None else payload_of(problem.payload)
    names = planners or problem.planners or default_planners(problem, robot)
    options = problem.options.for_planners()
    options.setdefault("lspb", {}).setdefault("accel_factor", problem.baseline.accel_factor)
    if problem.task.sensing_range is not None:
        options.setdefault("ruckig_online", {})["sensing_range"] = problem.task.sensing_range
    ctx = PlanContext(robot, motion, limits, payload, problem.baseline.segment_time, options)
    outcomes = {}
    for name in names:
        deadline.check()
        planner = get_planner(name)
        if not planner.applies(ctx):
            outcomes[name] = PlannerOutcome(name, Status.NOT_APPLICABLE, "does not apply to this task", None, None,
                                            0.0, planner.baseline)
            continue
        res = planner.plan(ctx)
        report = None
        if res.trajectory is not None:
            deadline.check()
            report = verify(res.trajectory, robot, limits, payload, motion, judge_jerk=res.claims_jerk,
                            judge_path=res.follows_path, dt=dt)
        outcomes[name] = PlannerOutcome(name, res.status, res.message, res.trajectory, report, res.solve_ms,
                                        planner.baseline, res.extras)
    n_seg = len(motion.joint_waypoints) - 1
    baseline_s = problem.baseline.segment_time * n_seg
    if any(o.feasible for o in outcomes.values()):
        status, message = Status.FEASIBLE, "; ".join(motion.notes)
    else:
        from planner.report import common_message

        status = Status.INFEASIBLE
        tried = [o for o in outcomes.values() if o.status != Status.NOT_APPLICABLE]
        shared = common_message([_why(o) for o in tried])
        message = f"every planner: {shared}" if shared else "; ".join(f"{o.planner}: {_why(o)}" for o in tried)
    extras = {"notes": list(motion.notes), "key_configurations": motion.key_configurations}
    return SolveResult(problem.name, kind, status, message, outcomes, baseline_s, extras, motion,
                       (time.perf_counter() - t0) * 1e3)


def _why(o: PlannerOutcome) -> str:
    if o.report is not None and o.report.violations:
        return ", ".join(o.report.messages[:2])
    return o.message or o.status.value


__all__ = ["solve", "SolveResult", "PlannerOutcome", "build_motion"]
