"""Problem files: the YAML schema (pydantic v2, ``extra="forbid"``) and the loader.

Every error names the file, the line and the field, e.g.
``problems/m_line.yaml:12: limits.velocity: must be positive, got -2``.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import AfterValidator, BeforeValidator, Field, PrivateAttr

from planner.errors import PlannerError, ProblemFileError, UnknownNameError
from planner.robot.chain import Payload
from planner.robot.interface import SerialArm
from planner.robot.spec import PayloadSpec
from planner.setup import base_setup, limits_for, task_limits_for
from planner.tasks import KINDS, TASK_KINDS, TaskSpec, kind_of
from planner.tasks.base import Setup, TaskKind
from planner.tasks.fields import Count, Finite, Frozen, NonNeg, PerJoint, Positive, Tilt, Vec2
from planner.tasks.findings import Finding
from planner.yamlio import load_yaml, validate


def _known_planner(name: str) -> str:
    from planner.timing import PLANNERS

    if name not in PLANNERS:
        raise ValueError(f"unknown planner, got {name!r}; available: {', '.join(PLANNERS)}")
    return name


PlannerName = Annotated[str, AfterValidator(_known_planner)]


def _folder_name(name: str) -> str:
    """A problem's name names its output folder: one plain folder name (no separator, not . or ..)."""
    if name in (".", "..") or any(c in name for c in "/\\\0") or name != name.strip():
        raise ValueError(f"must be a plain folder name (the problem's output folder), got {name!r}; "
                         "use letters, digits, '-' and '_'")
    return name


def _some_planner(x: Any) -> Any:
    """An empty planner list is a mistake, not a request for every planner."""
    if isinstance(x, list) and not x:
        raise ValueError("the list is empty: name at least one planner, or omit the field for every planner "
                         "that applies")
    return x

if TYPE_CHECKING:  # the union is built at run time from the kinds the registry finds
    from planner.robot.parallel import Parallel3RRR
    from planner.robot.serial import SerialRobot

    Task = Any
else:
    Task = TaskSpec
    """The ``task:`` section: one kind's schema (:mod:`planner.tasks`), chosen by its ``kind``."""


class LimitsSpec(Frozen):
    """Scalar or one value per joint; omitted: the model's."""

    velocity: PerJoint | None = None      # [rad/s]
    acceleration: PerJoint | None = None  # [rad/s^2]
    jerk: PerJoint | None = None          # [rad/s^3]
    torque: PerJoint | None = None        # [N m]; omitted: the model's (if any); null: no torque bound
    tool_speed: Positive | None = None          # [m/s] |v| of the tool point
    tool_acceleration: Positive | None = None   # [m/s^2] |a| of the tool point
    liquid_tilt: Tilt | None = None             # [rad] tilt of a liquid's surface relative to its container


class Cylinder(Frozen):
    center: Vec2      # [m] in the base xy plane
    radius: Positive  # [m]


class Obstacle(Frozen):
    cylinder: Cylinder


class Baseline(Frozen):
    segment_time: Positive = 2.0                       # [s] per segment for lspb, cubic, spline
    accel_factor: Annotated[Finite, Field(ge=1.0)] = 4.0 / 3.0  # lspb blend acceleration / minimum


class Expected(Frozen):
    # computed: an analysis task (workspace, dynamics) ran; feasible is accepted for it as an alias
    status: Literal["feasible", "unreachable", "infeasible", "invalid", "computed"]
    max_duration: Positive | None = None  # [s] best feasible duration must not exceed this
    min_area_mm2: Positive | None = None  # [mm^2] a parallel_workspace's area must not fall below this
    message: str | None = None            # a substring the message must contain


# Options: each omitted value is the planner's own default (named in its comment).
class ToppraOptions(Frozen):
    grid: Annotated[Count, Field(ge=2)] | None = None  # uniform intervals on a Cartesian segment (400; knots added)


class ToppJerkOptions(Frozen):
    grid: Annotated[Count, Field(ge=2)] | None = None  # uniform grid intervals per segment (100)
    qp_solver: Literal["piqp", "osqp"] | None = None   # (piqp)
    exact_joint_lines: bool | None = None              # Ruckig's exact optimum on joint lines w/o torque (true)


class LspbOptions(Frozen):
    accel_factor: Annotated[Finite, Field(ge=1.0)] | None = None  # blend acceleration / minimum (baseline's)
    accel: Positive | None = None                                 # [rad/s^2] the blend acceleration itself


class RuckigOnlineOptions(Frozen):
    dt: Positive | None = None  # [s] control period (1 ms)


class Options(Frozen):
    """Per-planner back-end options; each omitted value is the planner's default."""

    toppra: ToppraOptions | None = None
    topp_jerk: ToppJerkOptions | None = None
    lspb: LspbOptions | None = None
    ruckig_online: RuckigOnlineOptions | None = None

    def for_planners(self) -> dict[str, dict]:
        """The options given, as ``{planner: {option: value}}`` (defaults left to the planners)."""
        return {name: getattr(self, name).model_dump(exclude_none=True)
                for name in type(self).model_fields if getattr(self, name) is not None}


class Problem(Frozen):
    """A validated problem file."""

    name: Annotated[str, AfterValidator(_folder_name)] = ""  # default the file's stem
    robot: str = "lynxmotion"
    task: Task
    limits: LimitsSpec = LimitsSpec()
    payload: NonNeg | PayloadSpec | None = None  # [kg] at the tool point, or {mass, com, inertia}; default the model's
    obstacles: list[Obstacle] = []
    planners: Annotated[list[PlannerName], BeforeValidator(_some_planner)] | None = None  # omitted: all that apply
    baseline: Baseline = Baseline()
    expected: Expected = Expected(status="feasible")  # omitted: the problem is expected to be feasible
    options: Options = Options()  # per-planner back-end options, e.g. {toppra: {grid: 800}}
    _source: str = PrivateAttr(default="")
    _foreseen: Finding | None = PrivateAttr(default=None)  # the expected outcome validate already sees

    @property
    def source(self) -> str:
        """The file this problem was read from, or ""."""
        return self._source

    @property
    def foreseen(self) -> Finding | None:
        """The :class:`~planner.precheck.Finding` that makes this problem end in its expected (unreachable,
        infeasible) outcome, known without solving; or None."""
        return self._foreseen

    def robot_model(self) -> SerialRobot | Parallel3RRR:
        """The robot (models/NAME.yaml or a path relative to the problem file)."""
        from planner.robot import load_robot

        rel = Path(self.source).parent if self.source else None
        return load_robot(self.robot, relative_to=rel)

    def resolved(self, setup: Setup | None = None) -> dict:
        """The fully resolved problem: robot, limits as per-joint arrays, payload, waypoints, obstacles.

        Args:
            setup: This problem's :class:`~planner.tasks.base.Setup` if already built; default built here
                (without the task's input).
        """
        setup = base_setup(self) if setup is None else setup
        out = self.model_dump(mode="json")
        out["robot_file"] = getattr(setup.robot, "source", "")
        if setup.limits is not None:
            out["limits"] = setup.limits.to_dict()
        payload = setup.payload  # None, like the limits, for a robot without them (the 3-RRR)
        if payload is not None:
            out["payload"] = payload if isinstance(payload, (int, float)) else Payload.of(payload).to_dict()
        return out


def load_problem(path: str | Path) -> Problem:
    """Read and validate a problem file.

    Raises:
        ProblemFileError: ``file:line: field: message`` for any malformed or invalid content,
            an unknown robot or limits of the wrong length included.
    """
    path = Path(path)
    data, lines = load_yaml(path, ProblemFileError)
    problem = validate(Problem, data, path, lines, ProblemFileError)
    if not problem.name:
        problem = problem.model_copy(update={"name": path.stem})
    problem._source = str(path)
    try:
        robot = problem.robot_model()
    except UnknownNameError as e:  # the name quoted with repr: a newline in it must not break the line
        if e.resolved is not None:
            raise ProblemFileError(str(path), "robot", f"robot {e.name!r} does not exist: no such file "
                                   f"{str(e.resolved)!r} (a path is relative to the problem file's folder)",
                                   lines.get(("robot",))) from None
        close = difflib.get_close_matches(str(e.name), e.available, n=1)
        hint = f"; did you mean `{close[0]}`?" if close else "."
        raise ProblemFileError(str(path), "robot", f"robot {e.name!r} does not exist{hint} Available: "
                               f"{', '.join(e.available) or '(none)'}", lines.get(("robot",))) from None
    except PlannerError as e:
        raise ProblemFileError(str(path), "robot", f"bad model file: {e}", lines.get(("robot",))) from None
    kind = kind_of(problem.task)
    _check_task(problem, kind, path, lines)
    _check_against_robot(problem, kind, robot, path, lines)
    from planner.precheck import check

    problem._foreseen = check(problem, robot, path, lines)  # reach, joint limits, blended reversals
    return problem


def _task_error(path: Path, lines: dict):
    """``fail(field, message)`` for the task kinds: raises ``file:line: task.<field>: message``."""
    def fail(name: str, message: str) -> None:
        key = ("task",) + tuple(int(x) if x.isdigit() else x for x in name.replace("]", "").split("["))
        raise ProblemFileError(str(path), f"task.{name}", message, lines.get(key) or lines.get(("task",)))

    return fail


def _check_task(problem: Problem, kind: TaskKind, path: Path, lines: dict) -> None:
    """Contradictions between fields, known before solving: each names the field that decides it."""
    expected = problem.expected
    if expected.status == "computed" and kind.trajectory:
        raise ProblemFileError(str(path), "expected.status", "computed is the outcome of analysis tasks; a "
                               f"{kind.name} task is feasible, unreachable, infeasible or invalid",
                               lines.get(("expected", "status")) or lines.get(("expected",)))
    if expected.min_area_mm2 is not None and "min_area_mm2" not in kind.expects:
        having = " or ".join(k.name for k in KINDS.values() if "min_area_mm2" in k.expects)
        raise ProblemFileError(str(path), "expected.min_area_mm2", f"only a {having} task has an area; "
                               f"this task is {kind.name}", lines.get(("expected", "min_area_mm2")))
    kind.check(problem.task, _task_error(path, lines))


def _check_against_robot(problem: Problem, kind: TaskKind, robot: Any, path: Path, lines: dict) -> None:
    """The robot fits the task kind; per-joint values have one value per joint."""
    is_parallel = not isinstance(robot, SerialArm)
    if kind.parallel_robot and not is_parallel:
        raise ProblemFileError(str(path), "robot", f"{kind.name} needs a planar_3rrr robot, got {robot.name!r}",
                               lines.get(("robot",)))
    if is_parallel and not kind.parallel_robot:
        only = ", ".join(k.name for k in KINDS.values() if k.parallel_robot)
        raise ProblemFileError(str(path), "task.kind", f"robot {robot.name!r} is a parallel robot: only {only} "
                               "applies", lines.get(("task", "kind")))
    if is_parallel:
        return
    n = robot.n_joints
    if robot.a_max is None and problem.limits.acceleration is None:
        raise ProblemFileError(str(path), "limits.acceleration", f"required: robot {problem.robot!r} gives no "
                               f"acceleration limits (a URDF has none; rad/s^2, one for all joints or {n} values)",
                               lines.get(("limits", "acceleration")) or lines.get(("limits",)) or lines.get(("robot",)))
    for name in ("velocity", "acceleration", "jerk", "torque"):
        v = getattr(problem.limits, name)
        if isinstance(v, list) and len(v) != n:
            raise ProblemFileError(str(path), f"limits.{name}",
                                   f"expected 1 or {n} values (one per joint), got {len(v)}",
                                   lines.get(("limits", name)))
    kind.check_robot(problem.task, robot, _task_error(path, lines))


def problem_paths(paths: Iterable[str | os.PathLike]) -> list[Path]:
    """Problem files among ``paths`` (files, or folders searched for ``*.yaml``/``*.yml``), sorted."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(sorted([*p.glob("*.yaml"), *p.glob("*.yml")]))
        else:
            out.append(p)
    return out


__all__ = ["Problem", "Task", "load_problem", "limits_for", "task_limits_for", "problem_paths", "TASK_KINDS"]
