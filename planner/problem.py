"""Problem files: the YAML schema (pydantic v2, ``extra="forbid"``) and the loader.

Every error names the file, the line and the field, e.g.
``problems/m_line.yaml:12: limits.velocity: must be positive, got -2``.
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, PrivateAttr, model_validator

from planner.errors import PlannerError, ProblemFileError, UnknownNameError
from planner.robot.chain import Payload
from planner.robot.interface import SerialArm
from planner.robot.spec import PayloadSpec
from planner.setup import base_setup, limits_for, task_limits_for
from planner.tasks.base import Setup
from planner.yamlio import load_yaml, validate


def _not_bool(x: Any) -> Any:
    """YAML's true/false would pass as 1/0: a number field must be given a number."""
    if isinstance(x, bool):
        raise ValueError(f"expected a number, got {str(x).lower()}")
    return x


def _finite(x: float) -> float:
    if not math.isfinite(x):
        raise ValueError(f"must be finite, got {x}")
    return x


def _positive(x: float) -> float:
    if not x > 0:
        raise ValueError(f"must be positive, got {x:g}")
    return x


def _nonneg(x: float) -> float:
    if x < 0:
        raise ValueError(f"must be >= 0, got {x:g}")
    return x


def _length(n: int, what: str) -> BeforeValidator:
    """A before-validator: a list must hold ``n`` items (``what`` says which)."""
    def check(x: Any) -> Any:
        if isinstance(x, (list, tuple)) and len(x) != n:
            raise ValueError(f"expected {n} values {what}, got {len(x)}")
        return x
    return BeforeValidator(check)


Finite = Annotated[float, BeforeValidator(_not_bool), AfterValidator(_finite)]
Count = Annotated[int, BeforeValidator(_not_bool)]
Positive = Annotated[Finite, AfterValidator(_positive)]
NonNeg = Annotated[Finite, AfterValidator(_nonneg)]
Vec2 = Annotated[list[Finite], _length(2, "[x, y]")]
Vec3 = Annotated[list[Finite], _length(3, "[x, y, z] in m")]


def _waypoint_row(x: Any) -> Any:
    """A Cartesian waypoint: [x, y, z] in m, or [x, y, z, roll, pitch, yaw] with the tool orientation in rad."""
    if isinstance(x, (list, tuple)) and len(x) not in (3, 6):
        raise ValueError(f"expected 3 values [x, y, z] in m or 6 values [x, y, z, roll, pitch, yaw] (m, rad), "
                         f"got {len(x)}")
    return x


Waypoint = Annotated[list[Finite], BeforeValidator(_waypoint_row)]
Rpy = Annotated[list[Finite], _length(3, "[roll, pitch, yaw] in rad")]
PerJoint = Positive | Annotated[list[Positive], Field(min_length=1)]


def _nonzero(v: list[float]) -> list[float]:
    if math.sqrt(sum(x * x for x in v)) <= 1e-12:
        raise ValueError(f"must be a non-zero direction, got {v}")
    return v


def _tilt(x: float) -> float:
    if not 0 < x < math.pi / 2:
        raise ValueError(f"must lie strictly between 0 and pi/2 rad, got {x:g}")
    return x


Direction = Annotated[list[Finite], _length(3, "[x, y, z]"), AfterValidator(_nonzero)]
Tilt = Annotated[Finite, AfterValidator(_tilt)]


def _known_planner(name: str) -> str:
    from planner.timing import PLANNERS

    if name not in PLANNERS:
        raise ValueError(f"unknown planner, got {name!r}; available: {', '.join(PLANNERS)}")
    return name


PlannerName = Annotated[str, AfterValidator(_known_planner)]


def _some_planner(x: Any) -> Any:
    """An empty planner list is a mistake, not a request for every planner."""
    if isinstance(x, list) and not x:
        raise ValueError("the list is empty: name at least one planner, or omit the field for every planner "
                         "that applies")
    return x

TASK_KINDS = ("free", "line", "bug2", "workspace", "parallel_workspace", "dynamics")


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Task(_Frozen):
    """What the robot must do. Fields beyond ``kind`` apply to the kinds named in their comments."""

    kind: Literal["free", "line", "bug2", "workspace", "parallel_workspace", "dynamics"]
    waypoints: list[Waypoint] | None = None        # [m] base frame: free, line, bug2; + [roll, pitch, yaw] (rad)
    joint_waypoints: list[list[Finite]] | None = None  # [rad]: free
    tool_pitch: Finite | None = None               # [rad] psi = q2 + q3 + q4; None: IK chooses
    tool_roll: Finite = 0.0                        # [rad] q5
    tool_orientation: Literal["free"] | Rpy | None = None  # [rad] line, free: held; R = Rz(yaw) Ry(pitch) Rx(roll)
    tool_axis: Direction | None = None                 # line, free: base-frame direction the tool z-axis is held along
    start_configuration: list[Finite] | None = None  # [rad] IK seed of the first waypoint; default the model's home
    stop_at_waypoints: bool = True                 # false: blend the corners
    blend_tolerance: Positive | None = None        # [m] largest deviation at a blended corner
    clearance: NonNeg = 0.02                       # [m] bug2: margin kept from a pillar's surface
    turn: Literal["auto", "left", "right"] = "auto"  # bug2: boundary-following direction
    sensing_range: Positive | None = None          # [m] bug2 online mode
    seed_ranges: bool = False                      # workspace: the seed's +-90 deg plot ranges
    samples_per_joint: Annotated[Count, Field(ge=2, le=60)] = 15  # workspace
    orientation: Finite = 0.0                      # [rad] parallel_workspace: platform angle a
    grid: Annotated[Count, Field(ge=2, le=2000)] = 25  # parallel_workspace: points per side
    center: Vec2 | None = None                     # [mm] parallel_workspace: configuration pose
    q: Finite | list[Finite] | None = None         # [rad] dynamics: joint positions
    qd: Finite | list[Finite] | None = None        # [rad/s] dynamics
    qdd: Finite | list[Finite] | None = None       # [rad/s^2] dynamics
    claimed_torque: list[Finite] | None = None     # [N m] dynamics: the values the seed claims
    container_axis: Direction | None = None        # tool frame, normalised; None: the tool z-axis (limits.liquid_tilt)

    @model_validator(mode="after")
    def _needs(self) -> Task:
        k = self.kind
        if k == "free" and not (self.waypoints or self.joint_waypoints):
            raise ValueError("free needs waypoints (m) or joint_waypoints (rad)")
        if k == "free" and self.waypoints and self.joint_waypoints:
            raise ValueError("give waypoints or joint_waypoints, not both")
        if k in ("free", "line", "bug2") and self.joint_waypoints is None:
            if not self.waypoints or len(self.waypoints) < 2:
                raise ValueError(f"{k} needs at least two waypoints")
        if k == "free" and self.joint_waypoints is not None and len(self.joint_waypoints) < 2:
            raise ValueError("free needs at least two joint_waypoints")
        if k == "bug2":
            wp = self.waypoints or []
            if len(wp) != 2:
                raise ValueError(f"bug2 needs exactly two waypoints [m1, m2], got {len(wp)}")
            if abs(wp[0][2] - wp[1][2]) > 1e-9:
                raise ValueError("bug2 plans in a horizontal plane: m1 and m2 must have the same height z")
        return self


class LimitsSpec(_Frozen):
    """Scalar or one value per joint; omitted: the model's."""

    velocity: PerJoint | None = None      # [rad/s]
    acceleration: PerJoint | None = None  # [rad/s^2]
    jerk: PerJoint | None = None          # [rad/s^3]
    torque: PerJoint | None = None        # [N m]; omitted: the model's (if any); null: no torque bound
    tool_speed: Positive | None = None          # [m/s] |v| of the tool point
    tool_acceleration: Positive | None = None   # [m/s^2] |a| of the tool point
    liquid_tilt: Tilt | None = None             # [rad] tilt of a liquid's surface relative to its container


class Cylinder(_Frozen):
    center: Vec2      # [m] in the base xy plane
    radius: Positive  # [m]


class Obstacle(_Frozen):
    cylinder: Cylinder


class Baseline(_Frozen):
    segment_time: Positive = 2.0                       # [s] per segment for lspb, cubic, spline
    accel_factor: Annotated[Finite, Field(ge=1.0)] = 4.0 / 3.0  # lspb blend acceleration / minimum


class Expected(_Frozen):
    # computed: an analysis task (workspace, dynamics) ran; feasible is accepted for it as an alias
    status: Literal["feasible", "unreachable", "infeasible", "invalid", "computed"]
    max_duration: Positive | None = None  # [s] best feasible duration must not exceed this
    min_area_mm2: Positive | None = None  # [mm^2] a parallel_workspace's area must not fall below this
    message: str | None = None            # a substring the message must contain


# Options: each omitted value is the planner's own default (named in its comment).
class ToppraOptions(_Frozen):
    grid: Annotated[Count, Field(ge=2)] | None = None  # uniform intervals on a Cartesian segment (400; knots added)


class ToppJerkOptions(_Frozen):
    grid: Annotated[Count, Field(ge=2)] | None = None  # uniform grid intervals per segment (100)
    qp_solver: Literal["piqp", "osqp"] | None = None   # (piqp)
    exact_joint_lines: bool | None = None              # Ruckig's exact optimum on joint lines w/o torque (true)


class LspbOptions(_Frozen):
    accel_factor: Annotated[Finite, Field(ge=1.0)] | None = None  # blend acceleration / minimum (baseline's)
    accel: Positive | None = None                                 # [rad/s^2] the blend acceleration itself


class RuckigOnlineOptions(_Frozen):
    dt: Positive | None = None  # [s] control period (1 ms)


class Options(_Frozen):
    """Per-planner back-end options; each omitted value is the planner's default."""

    toppra: ToppraOptions | None = None
    topp_jerk: ToppJerkOptions | None = None
    lspb: LspbOptions | None = None
    ruckig_online: RuckigOnlineOptions | None = None

    def for_planners(self) -> dict[str, dict]:
        """The options given, as ``{planner: {option: value}}`` (defaults left to the planners)."""
        return {name: getattr(self, name).model_dump(exclude_none=True)
                for name in type(self).model_fields if getattr(self, name) is not None}


class Problem(_Frozen):
    """A validated problem file."""

    name: str = ""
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
    _foreseen: Any = PrivateAttr(default=None)  # the expected outcome validate already sees (precheck.Finding)

    @property
    def source(self) -> str:
        """The file this problem was read from, or ""."""
        return self._source

    @property
    def foreseen(self):
        """The :class:`~planner.precheck.Finding` that makes this problem end in its expected (unreachable,
        infeasible) outcome, known without solving; or None."""
        return self._foreseen

    def robot_model(self):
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
            payload = setup.payload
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
        close = difflib.get_close_matches(str(e.name), e.available, n=1)
        hint = f"; did you mean `{close[0]}`?" if close else "."
        raise ProblemFileError(str(path), "robot", f"robot {e.name!r} does not exist{hint} Available: "
                               f"{', '.join(e.available) or '(none)'}", lines.get(("robot",))) from None
    except PlannerError as e:
        raise ProblemFileError(str(path), "robot", f"bad model file: {e}", lines.get(("robot",))) from None
    _check_task(problem, path, lines)
    _check_against_robot(problem, robot, path, lines)
    from planner.precheck import check

    problem._foreseen = check(problem, robot, path, lines)  # reach, joint limits, blended reversals
    return problem


def _check_task(problem: Problem, path: Path, lines: dict) -> None:
    """Contradictions between task fields, known before solving: each names the field that decides it."""
    task = problem.task

    def fail(name: str, message: str) -> None:
        raise ProblemFileError(str(path), f"task.{name}", message, lines.get(("task", name)) or lines.get(("task",)))

    if task.kind in ("free", "line", "bug2"):
        name = "waypoints" if task.joint_waypoints is None else "joint_waypoints"
        pts = [list(map(float, p)) for p in getattr(task, name)]
        if all(len(p) == len(pts[0]) and max(abs(a - b) for a, b in zip(p, pts[0])) <= 1e-12 for p in pts[1:]):
            fail(name, f"every waypoint is {pts[0]}: there is no motion to plan")
    if problem.expected.status == "computed" and task.kind in ("free", "line", "bug2"):
        raise ProblemFileError(str(path), "expected.status", "computed is the outcome of analysis tasks; a "
                               f"{task.kind} task is feasible, unreachable, infeasible or invalid",
                               lines.get(("expected", "status")) or lines.get(("expected",)))
    if problem.expected.min_area_mm2 is not None and task.kind != "parallel_workspace":
        raise ProblemFileError(str(path), "expected.min_area_mm2", f"only a parallel_workspace task has an area; "
                               f"this task is {task.kind}", lines.get(("expected", "min_area_mm2")))
    _check_tool_fields(task, fail)
    if task.kind == "free" and not task.stop_at_waypoints:
        fail("stop_at_waypoints", "free motion rests at every waypoint (joint-space corners are sharp); for a motion "
             "that does not stop, use kind: line with stop_at_waypoints: false and a blend_tolerance")
    if task.kind == "line" and not task.stop_at_waypoints and task.blend_tolerance is None:
        fail("stop_at_waypoints", "false needs task.blend_tolerance (m): without a blend the path turns a sharp "
             "corner without stopping and the velocity would jump there; set blend_tolerance or "
             "stop_at_waypoints: true")


def _check_tool_fields(task: Task, fail) -> None:
    """The tool orientation fields: where they apply and which exclude which."""
    rows = {len(p) for p in task.waypoints or []}
    six = rows == {6}
    if len(rows) > 1:
        fail("waypoints", "mixes rows of 3 and 6 numbers: give every waypoint as [x, y, z] or every one as "
             "[x, y, z, roll, pitch, yaw]")
    given = [name for name in ("tool_orientation", "tool_axis") if getattr(task, name) is not None]
    cartesian = task.kind in ("line", "free") and task.waypoints is not None
    for name in given + (["start_configuration"] if task.start_configuration is not None else []):
        if not cartesian:
            fail(name, f"applies to line tasks and free tasks with Cartesian waypoints, not to {task.kind}"
                 + (" with joint_waypoints" if task.kind == "free" else ""))
    if six and task.kind not in ("line", "free"):
        fail("waypoints", f"rows of six numbers (a tool orientation per waypoint) apply to line and free tasks, "
             f"not to {task.kind}")
    if six and given:
        fail(given[0], "the waypoints already give the tool orientation (rows of six numbers); remove "
             f"task.{given[0]} or give the waypoints as [x, y, z]")
    if len(given) == 2:
        fail("tool_axis", "give task.tool_orientation or task.tool_axis, not both")
    pitch = [name for name, set_ in (("tool_pitch", task.tool_pitch is not None), ("tool_roll", task.tool_roll != 0))
             if set_]
    if pitch and (given or six):
        fail(pitch[0], f"the Lynxmotion's {pitch[0]} and a tool orientation or axis exclude each other; remove one")


def _check_against_robot(problem: Problem, robot, path: Path, lines: dict) -> None:
    kind = problem.task.kind
    is_parallel = not isinstance(robot, SerialArm)
    if kind == "parallel_workspace" and not is_parallel:
        raise ProblemFileError(str(path), "robot", f"parallel_workspace needs a planar_3rrr robot, got {robot.name!r}",
                               lines.get(("robot",)))
    if kind != "parallel_workspace" and is_parallel:
        raise ProblemFileError(str(path), "task.kind", f"robot {robot.name!r} is a parallel robot: only "
                               "parallel_workspace applies", lines.get(("task", "kind")))
    if is_parallel:
        return
    if not robot.ik_orients:
        given = {"tool_pitch": problem.task.tool_pitch is not None, "tool_roll": problem.task.tool_roll != 0}
        orientation = [name for name, set_ in given.items() if set_]
        if orientation:
            raise ProblemFileError(str(path), f"task.{orientation[0]}", f"robot {robot.name!r} has numeric inverse "
                                   "kinematics, which takes no tool pitch or roll; give task.tool_orientation "
                                   "[roll, pitch, yaw] or task.tool_axis instead", lines.get(("task", orientation[0])))
    n = robot.n_joints
    if robot.a_max is None and problem.limits.acceleration is None:
        raise ProblemFileError(str(path), "limits.acceleration", f"required: robot {problem.robot!r} is a bare URDF, "
                               f"which has no acceleration limits (rad/s^2, one for all joints or {n} values)",
                               lines.get(("limits", "acceleration")) or lines.get(("limits",)) or lines.get(("robot",)))
    for name in ("velocity", "acceleration", "jerk", "torque"):
        v = getattr(problem.limits, name)
        if isinstance(v, list) and len(v) != n:
            raise ProblemFileError(str(path), f"limits.{name}",
                                   f"expected 1 or {n} values (one per joint), got {len(v)}",
                                   lines.get(("limits", name)))
    if problem.task.joint_waypoints is not None:
        for i, q in enumerate(problem.task.joint_waypoints):
            if len(q) != n:
                raise ProblemFileError(str(path), f"task.joint_waypoints[{i}]",
                                       f"expected {n} joint values, got {len(q)}",
                                       lines.get(("task", "joint_waypoints", i)))
    q0 = problem.task.start_configuration
    if q0 is not None:
        where = lines.get(("task", "start_configuration"))
        if len(q0) != n:
            raise ProblemFileError(str(path), "task.start_configuration", f"expected {n} joint values, got {len(q0)}",
                                   where)
        out = [j for j in range(n) if not robot.q_min[j] - 1e-12 <= q0[j] <= robot.q_max[j] + 1e-12]
        if out:
            j = out[0]
            raise ProblemFileError(str(path), "task.start_configuration", f"joint {j + 1}: {q0[j]:g} rad is outside "
                                   f"its limits [{robot.q_min[j]:g}, {robot.q_max[j]:g}] rad", where)
    for name in ("q", "qd", "qdd"):
        v = getattr(problem.task, name)
        if isinstance(v, list) and len(v) != n:
            raise ProblemFileError(str(path), f"task.{name}", f"expected 1 or {n} values, got {len(v)}",
                                   lines.get(("task", name)))


def problem_paths(paths) -> list[Path]:
    """Problem files among ``paths`` (files, or folders searched for ``*.yaml``/``*.yml``), sorted."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(sorted([*p.glob("*.yaml"), *p.glob("*.yml")]))
        else:
            out.append(p)
    return out


__all__ = ["Problem", "Task", "load_problem", "limits_for", "task_limits_for", "problem_paths", "TASK_KINDS"]
