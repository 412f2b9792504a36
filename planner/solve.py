"""One problem, end to end: problem -> robot -> geometric path -> every planner -> verifier."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from planner import deadline
from planner.paths.motion import Motion
from planner.problem import Expected, Problem
from planner.setup import base_setup, build_setup, with_input
from planner.status import Status, failure
from planner.tasks import TRAJECTORY_TASKS, get_kind, kind_of
from planner.tasks.base import Setup
from planner.timing import PLANNERS, get_planner
from planner.trajectory import Trajectory
from planner.verify import Report, verify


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
        setup: The problem worked out (robot, limits, payload, obstacles, motion); its input is None
            when the task's geometry could not be built (the status says why), the whole Setup None
            when the robot itself could not be loaded.
    """

    problem: str
    kind: str
    status: Status
    message: str
    outcomes: dict
    baseline_s: float | None = None
    extras: dict = field(default_factory=dict)
    solve_ms: float = 0.0
    setup: Setup | None = None

    @property
    def motion(self) -> Motion | None:
        """The task's geometry (trajectory tasks whose geometry was built), else None."""
        return None if self.setup is None else self.setup.motion

    def met_expected(self, expected: Expected | None) -> tuple[bool, str]:
        """Whether the result matches a problem's ``expected`` block, and why not."""
        if expected is None:  # a Problem always has one (default: feasible); None asks for nothing
            return True, ""
        def outcome(status: str) -> str:  # feasible: the older name of an analysis's computed
            return "computed" if status == "feasible" and not get_kind(self.kind).trajectory else status

        wanted = outcome(expected.status)
        if outcome(self.status) != wanted:
            return False, f"expected {wanted}, got {self.status}: {self.message}"
        if expected.message and expected.message not in self.message:
            return False, f"expected the message to contain {expected.message!r}, got {self.message!r}"
        if expected.max_duration is not None:
            best = self.best_duration()
            if best is None or best > expected.max_duration:
                found = "none is feasible" if best is None else f"best {best:.4f} s"
                return False, f"expected a feasible duration <= {expected.max_duration} s, {found}"
        if getattr(expected, "min_area_mm2", None) is not None:
            area = (self.extras.get("parallel") or {}).get("area_mm2")
            if area is None or area < expected.min_area_mm2:
                return False, f"expected a workspace area >= {expected.min_area_mm2} mm^2, got {area}"
        return True, ""

    def best_duration(self) -> float | None:
        d = [o.duration_s for o in self.outcomes.values() if o.feasible]
        return min(d) if d else None


def default_planners(problem: Problem, robot: object = None) -> list[str]:
    """Every planner that applies to the task, baselines first (``robot`` is not read: the task decides)."""
    return kind_of(problem.task).default_planners(problem.task, list(PLANNERS))


def build_motion(problem: Problem, robot: object) -> Motion:
    """The task's geometry (:class:`~planner.paths.motion.Motion`): the :class:`~planner.tasks.base.Setup`'s input.

    Args:
        problem: A loaded problem with a trajectory task.
        robot: The problem's robot, loaded (:meth:`~planner.problem.Problem.robot_model`).

    Raises:
        TypeError: an analysis task (workspace, dynamics), which has no motion.
    """
    motion = build_setup(problem, robot).input
    if not isinstance(motion, Motion):
        raise TypeError(f"a {problem.task.kind} task is an analysis: it has no motion")
    return motion


def solve(problem: Problem, planners: list[str] | None = None, dt: float = 1e-3,
          out_dir: Path | None = None) -> SolveResult:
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
    setup: Setup | None = None
    try:
        setup = base_setup(problem)
        return _solve(problem, setup, planners, dt, out_dir, t0)
    except Exception as e:  # the base Setup (robot, limits) still reaches the outputs
        status, message, extras = failure(e)
        return SolveResult(problem.name, problem.task.kind, status, message, {}, extras=extras,
                           solve_ms=(time.perf_counter() - t0) * 1e3, setup=setup)


def _solve(problem: Problem, setup: Setup, planners: list[str] | None, dt: float, out_dir,
           t0: float) -> SolveResult:
    kind = kind_of(problem.task)
    setup = with_input(setup)
    if not kind.trajectory:
        verdict, note, details = kind.run(setup, out_dir)
        return SolveResult(problem.name, kind.name, Status(verdict), note, {}, extras=details,
                           solve_ms=(time.perf_counter() - t0) * 1e3, setup=setup)
    robot, motion = setup.robot, setup.motion
    names = planners or problem.planners or default_planners(problem, robot)
    options = problem.options.for_planners()
    options.setdefault("lspb", {}).setdefault("accel_factor", problem.baseline.accel_factor)
    for name, given in kind.planner_options(problem.task).items():
        options.setdefault(name, {}).update(given)
    ctx = setup.context(problem.baseline.segment_time, options)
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
            report = verify(res.trajectory, robot, ctx.limits, ctx.payload, motion, judge_jerk=res.claims_jerk,
                            judge_path=res.follows_path, dt=dt)
        outcomes[name] = PlannerOutcome(name, res.status, res.message, res.trajectory, report, res.solve_ms,
                                        planner.baseline, res.extras)
    n_seg = len(motion.joint_waypoints) - 1
    baseline_s = problem.baseline.segment_time * n_seg
    tried = [o for o in outcomes.values() if o.status != Status.NOT_APPLICABLE]
    if any(o.feasible for o in outcomes.values()):
        status, message = Status.FEASIBLE, "; ".join(motion.notes)
    elif not tried:  # say so, rather than "infeasible" with nothing to say
        status = Status.NOT_APPLICABLE
        message = f"no planner asked for applies to this {kind.name} task: " + \
            "; ".join(f"{o.planner}: {o.message}" for o in outcomes.values())
    else:
        from planner.report import common_message

        status = Status.INFEASIBLE
        shared = common_message([_why(o) for o in tried])
        message = f"every planner: {shared}" if shared else "; ".join(f"{o.planner}: {_why(o)}" for o in tried)
    extras = {"notes": list(motion.notes), "key_configurations": motion.key_configurations}
    return SolveResult(problem.name, kind.name, status, message, outcomes, baseline_s, extras,
                       (time.perf_counter() - t0) * 1e3, setup)


def _why(o: PlannerOutcome) -> str:
    if o.report is not None and o.report.violations:
        return ", ".join(o.report.messages[:2])
    return o.message or o.status.value


__all__ = ["solve", "SolveResult", "PlannerOutcome", "build_motion", "TRAJECTORY_TASKS"]
