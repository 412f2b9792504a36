"""Task kinds (issue 14): one module per kind under planner/tasks/, found by the registry; each kind's
schema takes only its own fields; no module outside planner/tasks/ (and the robot loader) dispatches on
a task kind."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest
from pydantic import BaseModel, TypeAdapter, ValidationError

import planner.tasks
from planner.errors import ProblemFileError
from planner.problem import TASK_KINDS, load_problem
from planner.solve import TRAJECTORY_TASKS
from planner.tasks import KINDS, discover, get_kind, task_union

PACKAGE = Path(planner.tasks.__file__).resolve().parents[1]


def _write(tmp_path: Path, task: str, robot: str = "lynxmotion", extra: str = "") -> Path:
    path = tmp_path / "p.yaml"
    path.write_text(f"robot: {robot}\ntask:\n{task}{extra}")
    return path


def test_the_registry_holds_the_six_kinds_in_their_order():
    """TASK_KINDS and TRAJECTORY_TASKS, derived from the registry, are what they always were."""
    assert TASK_KINDS == ("free", "line", "bug2", "workspace", "parallel_workspace", "dynamics")
    assert TRAJECTORY_TASKS == ("free", "line", "bug2")
    assert {p.stem for p in (PACKAGE / "tasks").glob("*.py") if "\nKIND = " in p.read_text()} == set(TASK_KINDS)


@pytest.mark.parametrize("task, field, line, message", [
    ("  kind: workspace\n  clearance: 0.05\n", "task.clearance", 4,
     "applies to bug2 tasks, not to workspace; allowed: kind, seed_ranges, samples_per_joint"),
    ("  kind: line\n  waypoints: [[0.0, 0.3, 0.45], [0.0, 0.8, 0.45]]\n  joint_waypoints: [[0, 0, 0, 0, 0]]\n",
     "task.joint_waypoints", 5, "applies to free tasks, not to line; allowed: kind, waypoints,"),
    ("  kind: dynamics\n  tool_pitch: 0.0\n", "task.tool_pitch", 4,
     "applies to free, line and bug2 tasks, not to dynamics; allowed: kind, q, qd, qdd, claimed_torque"),
    ("  kind: bug2\n  waypoints: [[0.7, -0.4, 0.3], [0.7, 0.4, 0.3]]\n  blend_tolerance: 0.01\n",
     "task.blend_tolerance", 5, "applies to line tasks, not to bug2; allowed: kind, waypoints,"),
    ("  kind: workspace\n  clearence: 0.05\n", "task.clearence", 4,
     "unknown field; allowed: kind, seed_ranges, samples_per_joint"),
    ("  kind: workspace\n  sample_per_joint: 5\n", "task.sample_per_joint", 4,
     "unknown field; did you mean `samples_per_joint`? allowed: kind, seed_ranges, samples_per_joint"),
], ids=["clearance on workspace", "joint_waypoints on line", "tool_pitch on dynamics", "blend on bug2",
        "unknown anywhere", "typo"])
def test_a_kind_rejects_another_kinds_field(tmp_path, task, field, line, message):
    """A field of another kind is an error naming the kinds that take it and the fields this one allows."""
    path = _write(tmp_path, task)
    with pytest.raises(ProblemFileError) as info:
        load_problem(path)
    e = info.value
    assert (e.line, e.field) == (line, field) and e.detail.startswith(message), str(e)
    assert str(e).startswith(f"{path}:{line}: {field}: ")


@pytest.mark.parametrize("task, message", [
    ("  kind: teleport\n", "Input should be 'free', 'line', 'bug2', 'workspace', 'parallel_workspace' or "
                           "'dynamics', got 'teleport'"),
    ("  kind: workspce\n", "Input should be 'free', 'line', 'bug2', 'workspace', 'parallel_workspace' or "
                           "'dynamics', got 'workspce'; did you mean `workspace`?"),
    ("  kind: 5\n", "Input should be 'free', 'line', 'bug2', 'workspace', 'parallel_workspace' or "
                    "'dynamics', got 5"),
], ids=["unknown", "typo", "number"])
def test_an_unknown_kind_lists_the_kinds(tmp_path, task, message):
    """An unknown ``kind`` is reported at task.kind with every registered kind (and the closest one)."""
    with pytest.raises(ProblemFileError) as info:
        load_problem(_write(tmp_path, task))
    assert (info.value.field, info.value.line, info.value.detail) == ("task.kind", 3, message)


def test_a_task_without_kind_names_the_field(tmp_path):
    """A task section with no ``kind`` says the kind is required."""
    with pytest.raises(ProblemFileError) as info:
        load_problem(_write(tmp_path, "  samples_per_joint: 5\n"))
    assert info.value.field == "task.kind" and info.value.detail.startswith("Field required")


NEW_KIND = '''
from typing import Literal

from planner.tasks.base import TaskKind
from planner.tasks.fields import Frozen, Positive


class HelloTask(Frozen):
    kind: Literal["hello"]
    loudness: Positive = 1.0


class Hello(TaskKind):
    name = "hello"
    schema = HelloTask
    trajectory = False
    rank = 3

    def run(self, setup, out_dir):
        return "computed", f"hello at {setup.task.loudness:g}", {}


KIND = Hello()
'''


def test_a_new_kind_is_one_new_file(tmp_path, monkeypatch):
    """A module with a KIND dropped beside the others is found, ordered by rank, and its schema joins the union."""
    (tmp_path / "hello.py").write_text(NEW_KIND)
    monkeypatch.setattr(planner.tasks, "__path__", [*planner.tasks.__path__, str(tmp_path)])
    monkeypatch.delitem(sys.modules, "planner.tasks.hello", raising=False)
    try:
        kinds = discover()
    finally:
        sys.modules.pop("planner.tasks.hello", None)
    assert tuple(kinds) == TASK_KINDS[:3] + ("hello",) + TASK_KINDS[3:]  # rank 3 as workspace's, then by name
    union = TypeAdapter(task_union(kinds))
    assert union.validate_python({"kind": "hello", "loudness": 2.0}).loudness == 2.0
    assert union.validate_python({"kind": "workspace"}).samples_per_joint == 15
    with pytest.raises(ValidationError):
        union.validate_python({"kind": "hello", "clearance": 0.1})
    assert not kinds["hello"].trajectory and "hello" not in KINDS  # the shipped registry is untouched


def test_each_schema_forbids_unknown_fields():
    """Every kind's schema is frozen and forbids extra fields."""
    for kind in KINDS.values():
        assert issubclass(kind.schema, BaseModel) and kind.schema.model_config.get("extra") == "forbid"
        assert get_kind(kind.name) is kind


def _task_kind_dispatch(path: Path) -> list[str]:
    """Comparisons of something named ``kind`` with a task kind's name (``kind == "bug2"``,
    ``task.kind in ("free", "line")``), as ``file:line``."""
    names = set(TASK_KINDS)

    def is_kind(node: ast.AST) -> bool:
        return (isinstance(node, ast.Name) and node.id == "kind") or (isinstance(node, ast.Attribute)
                                                                       and node.attr == "kind")

    def mentions_task_kind(node: ast.AST) -> bool:
        return any(isinstance(n, ast.Constant) and n.value in names for n in ast.walk(node))

    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if any(is_kind(s) for s in sides) and any(mentions_task_kind(s) for s in sides if not is_kind(s)):
                found.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}")
    return found


def test_the_dispatch_test_sees_a_dispatch(tmp_path):
    """The walk below flags ``kind == "bug2"`` and ``task.kind in ("free", "line")`` (and not ``kind == "hit"``)."""
    f = tmp_path / "planner" / "x.py"
    f.parent.mkdir()
    f.write_text('if kind == "bug2":\n    pass\nok = task.kind in ("free", "line")\nno = kind == "hit"\n')
    global PACKAGE
    real, PACKAGE = PACKAGE, f.parent
    try:
        assert _task_kind_dispatch(f) == ["planner/x.py:1", "planner/x.py:3"]
    finally:
        PACKAGE = real


def test_no_task_kind_dispatch_outside_the_registry():
    """No module outside planner/tasks/ and the robot loader compares a kind with a task kind's name."""
    allowed = {PACKAGE / "robot" / "__init__.py"}
    found = [hit for p in sorted(PACKAGE.rglob("*.py")) if "tasks" not in p.relative_to(PACKAGE).parts[:1]
             and p not in allowed for hit in _task_kind_dispatch(p)]
    assert not found
