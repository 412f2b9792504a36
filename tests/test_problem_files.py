"""Problem files: every mistake is reported as ``file:line: field: message`` (one line, no
traceback), any document at all either loads or raises ProblemFileError, and the shipped
problems/*.yaml load."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner import yamlio
from planner.errors import ProblemFileError
from planner.problem import Problem, load_problem
from planner.robot import available_models
from planner.timing import PLANNERS

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"

_JOINT_ROWS = "  joint_waypoints:\n    - [0.0, 0.5, -0.5, 0.0, 0.0]\n    - [0.5, 0.8, -0.9, 0.2, 0.3]\n"

# (name, old text, new text, line, field, message); the base is conftest.FREE_PROBLEM.
CASES = [
    ("unknown key", "  acceleration: 7.0", "  acceleration: 7.0\n  speed: 3.0", 11, "limits.speed",
     "unknown field; did you mean `tool_speed`? allowed: velocity, acceleration, jerk, torque, tool_speed, "
     "tool_acceleration, liquid_tilt"),
    ("unknown top-level key", "planners:", "colour: red\nplanners:", 11, "colour",
     "unknown field; allowed: name, robot, task, limits, payload, obstacles, planners, baseline, expected, options"),
    ("misspelt task key", "  kind: free", "  kind: free\n  wayponts: []", 5, "task.wayponts", None),
    ("wrong type", "velocity: 2.0", "velocity: fast", 9, "limits.velocity",
     "Input should be a valid number, unable to parse string as a number, got 'fast'"),
    ("wrong type in a list", "[0.0, 0.5, -0.5", "[0.0, zero, -0.5", 6, "task.joint_waypoints[0][1]",
     "Input should be a valid number, unable to parse string as a number, got 'zero'"),
    ("negative limit", "velocity: 2.0", "velocity: -2", 9, "limits.velocity", "must be positive, got -2"),
    ("negative per-joint limit", "velocity: 2.0", "velocity: [1, 2, -3, 1, 1]", 9, "limits.velocity[2]",
     "must be positive, got -3"),
    ("zero limit", "acceleration: 7.0", "acceleration: 0", 10, "limits.acceleration", "must be positive, got 0"),
    ("NaN limit", "velocity: 2.0", "velocity: .nan", 9, "limits.velocity", "must be finite, got nan"),
    ("infinite limit", "velocity: 2.0", "velocity: .inf", 9, "limits.velocity", "must be finite, got inf"),
    ("NaN waypoint", "0.8, -0.9", ".nan, -0.9", 7, "task.joint_waypoints[1][1]", "must be finite, got nan"),
    ("missing waypoints", "  joint_waypoints:\n    - [0.0, 0.5, -0.5, 0.0, 0.0]\n    - [0.5, 0.8, -0.9, 0.2, 0.3]\n",
     "", 3, "task", "free needs waypoints (m) or joint_waypoints (rad)"),
    ("one waypoint", "    - [0.5, 0.8, -0.9, 0.2, 0.3]\n", "", 3, "task", "free needs at least two joint_waypoints"),
    ("missing task", "task:\n  kind: free\n  joint_waypoints:\n    - [0.0, 0.5, -0.5, 0.0, 0.0]\n"
     "    - [0.5, 0.8, -0.9, 0.2, 0.3]\n", "", 1, "task", "Field required"),
    ("unknown task kind", "kind: free", "kind: teleport", 4, "task.kind", None),
    ("unknown robot", "robot: lynxmotion", "robot: nosuchbot", 2, "robot",
     f"robot 'nosuchbot' does not exist. Available: {', '.join(available_models())}"),
    ("wrong number of per-joint limits", "velocity: 2.0", "velocity: [1, 2, 3]", 9, "limits.velocity",
     "expected 1 or 5 values (one per joint), got 3"),
    ("wrong number of joint values", "[0.5, 0.8, -0.9, 0.2, 0.3]", "[0.5, 0.8, -0.9]", 7, "task.joint_waypoints[1]",
     "expected 5 joint values, got 3"),
    ("unknown planner", "[cubic, toppra]", "[cubic, warp]", 11, "planners[1]",
     f"unknown planner, got 'warp'; available: {', '.join(PLANNERS)}"),
    ("unknown expected status", "{status: feasible}", "{status: great}", 12, "expected.status", None),
    ("negative payload", "planners:", "payload: -1\nplanners:", 11, "payload", "must be >= 0, got -1"),
    ("name with a path", "name: p", "name: ../elsewhere", 1, "name", "must be a plain folder name (the problem's "
     "output folder), got '../elsewhere'; use letters, digits, '-' and '_'"),
    ("name with a folder", "name: p", "name: sub/dir", 1, "name", None),
    ("unknown key in a list item", "planners:", "obstacles:\n  - cylinder: {center: [0, 0], radius: 0.1, height: 1}\n"
     "planners:", 12, "obstacles[0].cylinder.height", "unknown field; allowed: center, radius"),
    ("tool pitch on a position-only robot", "robot: lynxmotion\ntask:\n  kind: free",
     "robot: planar3r\ntask:\n  kind: free\n  tool_pitch: 0.2", 5, "task.tool_pitch",
     "robot 'planar3r' has numeric inverse kinematics, which takes no tool pitch or roll; give task.tool_orientation "
     "[roll, pitch, yaw] or task.tool_axis instead"),
    ("six-number rows and a tool orientation", _JOINT_ROWS,
     "  tool_orientation: [0, 0, 0]\n  waypoints:\n    - [0.5, 0.0, 0.5, 0, 0, 0]\n    - [0.6, 0.0, 0.5, 0, 0, 0]\n",
     5, "task.tool_orientation", "the waypoints already give the tool orientation (rows of six numbers); remove "
     "task.tool_orientation or give the waypoints as [x, y, z]"),
    ("six-number rows and a tool axis", _JOINT_ROWS,
     "  waypoints:\n    - [0.5, 0.0, 0.5, 0, 0, 0]\n    - [0.6, 0.0, 0.5, 0, 0, 0]\n  tool_axis: [0, 0, -1]\n",
     8, "task.tool_axis", "the waypoints already give the tool orientation (rows of six numbers); remove "
     "task.tool_axis or give the waypoints as [x, y, z]"),
    ("rows of 3 and 6 numbers", _JOINT_ROWS, "  waypoints:\n    - [0.5, 0.0, 0.5, 0, 0, 0]\n    - [0.6, 0.0, 0.5]\n",
     5, "task.waypoints", "mixes rows of 3 and 6 numbers: give every waypoint as [x, y, z] or every one as "
     "[x, y, z, roll, pitch, yaw]"),
    ("orientation and axis", _JOINT_ROWS,
     "  waypoints:\n    - [0.5, 0.0, 0.5]\n    - [0.6, 0.0, 0.5]\n  tool_orientation: free\n  tool_axis: [0, 0, 1]\n",
     9, "task.tool_axis", "give task.tool_orientation or task.tool_axis, not both"),
    ("zero tool axis", _JOINT_ROWS,
     "  waypoints:\n    - [0.5, 0.0, 0.5]\n    - [0.6, 0.0, 0.5]\n  tool_axis: [0, 0, 0]\n", 8,
     "task.tool_axis", "must be a non-zero direction, got [0.0, 0.0, 0.0]"),
    ("tool orientation on joint waypoints", "  kind: free", "  kind: free\n  tool_orientation: [0, 0, 0]", 5,
     "task.tool_orientation", "applies to line tasks and free tasks with Cartesian waypoints, not to free with "
     "joint_waypoints"),
    ("start configuration of the wrong length", _JOINT_ROWS,
     "  waypoints:\n    - [0.5, 0.0, 0.5]\n    - [0.6, 0.0, 0.5]\n  start_configuration: [0, 0]\n", 8,
     "task.start_configuration", "expected 5 joint values, got 2"),
    ("tool pitch with a tool orientation", _JOINT_ROWS,
     "  waypoints:\n    - [0.5, 0.0, 0.5]\n    - [0.6, 0.0, 0.5]\n  tool_pitch: 0.1\n  tool_orientation: free\n", 8,
     "task.tool_pitch", "the Lynxmotion's tool_pitch and a tool orientation or axis exclude each other; remove one"),
    ("no stop and no blend", "  kind: free", "  kind: free\n  stop_at_waypoints: false", 5, "task.stop_at_waypoints",
     "free motion rests at every waypoint (joint-space corners are sharp); for a motion that does not stop, use "
     "kind: line with stop_at_waypoints: false and a blend_tolerance"),
    ("every waypoint the same", "[0.5, 0.8, -0.9, 0.2, 0.3]", "[0.0, 0.5, -0.5, 0.0, 0.0]", 5, "task.joint_waypoints",
     "every waypoint is [0.0, 0.5, -0.5, 0.0, 0.0]: there is no motion to plan"),
    ("boolean limit", "velocity: 2.0", "velocity: true", 9, "limits.velocity", "expected a number, got true"),
    ("duplicate key", "velocity: 2.0", "velocity: 2.0\n  velocity: 3.0", 10, "limits.velocity",
     "duplicate key (also on line 9): give it once"),
    ("duplicate section", "planners:", "limits: {jerk: 5}\nplanners:", 11, "limits",
     "duplicate key (also on line 8): give it once"),
    ("tool pitch in degrees", _JOINT_ROWS, "  waypoints:\n    - [0.5, 0.0, 0.5]\n    - [0.6, 0.0, 0.5]\n"
     "  tool_pitch: 45\n", 8, "task.tool_pitch",
     "must be an angle in rad within +-2 pi (6.2832), got 45 (in degrees? 45 deg is 0.7854 rad)"),
    ("tool orientation in degrees", _JOINT_ROWS, "  waypoints:\n    - [0.5, 0.0, 0.5]\n    - [0.6, 0.0, 0.5]\n"
     "  tool_orientation: [180, 0, 0]\n", 8, "task.tool_orientation[0]",
     "must be an angle in rad within +-2 pi (6.2832), got 180 (in degrees? 180 deg is 3.1416 rad)"),
    ("tool orientation of two angles", _JOINT_ROWS, "  waypoints:\n    - [0.5, 0.0, 0.5]\n    - [0.6, 0.0, 0.5]\n"
     "  tool_orientation: [3.14, 0]\n", 8, "task.tool_orientation",
     "expected 3 values [roll, pitch, yaw] in rad, got 2"),
    ("a row's yaw in degrees", _JOINT_ROWS,
     "  waypoints:\n    - [0.5, 0.0, 0.5, 0, 0, 90]\n    - [0.6, 0.0, 0.5, 0, 0, 0]\n", 6, "task.waypoints[0]",
     "must be an angle in rad within +-2 pi (6.2832), got 90 (in degrees? 90 deg is 1.5708 rad)"),
    ("empty planner list", "[cubic, toppra]", "[]", 11, "planners",
     "the list is empty: name at least one planner, or omit the field for every planner that applies"),
    ("four coordinates", "  joint_waypoints:\n    - [0.0, 0.5, -0.5, 0.0, 0.0]\n    - [0.5, 0.8, -0.9, 0.2, 0.3]\n",
     "  waypoints:\n    - [0.0, 0.3, 0.45, 1.0]\n    - [0.0, 0.8, 0.45]\n", 6, "task.waypoints[0]",
     "expected 3 values [x, y, z] in m or 6 values [x, y, z, roll, pitch, yaw] (m, rad), got 4"),
    ("misspelt planner option", "planners:", "options: {toppra: {gird: 800}}\nplanners:", 11, "options.toppra.gird",
     "unknown field; did you mean `grid`? allowed: grid"),
    ("option of the wrong type", "planners:", "options: {topp_jerk: {grid: abc}}\nplanners:", 11,
     "options.topp_jerk.grid", None),
    ("malformed YAML", "velocity: 2.0", "velocity: 2.0: 3", 9, "",
     "malformed YAML: mapping values are not allowed here"),
    ("malformed YAML, bad indentation", "  acceleration: 7.0", " acceleration: 7.0", 10, "", None),
    ("unclosed flow sequence", "planners: [cubic, toppra]", "planners: [cubic, toppra", 12, "", None),
]


@pytest.mark.parametrize("name, old, new, line, field, message", CASES, ids=[c[0] for c in CASES])
def test_error_names_file_line_and_field(tmp_path, free_problem_text, name, old, new, line, field, message):
    """Each mistake yields ProblemFileError ``file:line: field: message`` on one line, at the exact line."""
    text = free_problem_text("p")
    assert old in text, "the case does not apply to the base problem"
    path = tmp_path / "p.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(ProblemFileError) as info:
        load_problem(path)
    e = info.value
    assert (e.path, e.line, e.field) == (str(path), line, field)
    prefix = f"{path}:{line}: {field + ': ' if field else ''}"
    assert str(e).startswith(prefix)
    if message is not None:
        assert str(e) == prefix + message
        assert e.detail == message
    assert "\n" not in str(e) and "Traceback" not in str(e)


def test_invalid_field_value_names_the_alternatives(tmp_path, free_problem_text):
    """An unknown task kind lists every valid kind in the message."""
    path = tmp_path / "p.yaml"
    path.write_text(free_problem_text().replace("kind: free", "kind: teleport"))
    with pytest.raises(ProblemFileError, match="got 'teleport'") as info:
        load_problem(path)
    for kind in ("free", "line", "bug2", "workspace", "dynamics"):
        assert repr(kind) in str(info.value)


@pytest.mark.parametrize("text, message", [
    ("", "the file is empty"),
    ("- 1\n- 2\n", "expected a mapping at the top level, got list"),
    ("just a string\n", "expected a mapping at the top level, got str"),
    ("a: 1\n---\nb: 2\n", "malformed YAML"),
    ("a: " + "[" * 1000 + "]" * 1000 + "\n", "malformed YAML"),
], ids=["empty", "list", "scalar", "two documents", "nested too deeply"])
def test_whole_file_errors(tmp_path, text, message):
    """A file that is not one YAML mapping is reported against the file, not with a traceback."""
    path = tmp_path / "p.yaml"
    path.write_text(text)
    with pytest.raises(ProblemFileError) as info:
        load_problem(path)
    assert str(info.value).startswith(f"{path}:") and message in str(info.value)


def test_unreadable_files(tmp_path):
    """A missing file and a file that is not UTF-8 text are ProblemFileErrors naming the file."""
    with pytest.raises(ProblemFileError, match="cannot read"):
        load_problem(tmp_path / "nope.yaml")
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(ProblemFileError) as info:
        load_problem(bad)
    assert str(info.value).startswith(str(bad))


@pytest.mark.parametrize("robot", ["two\nlines", "tab\there", ""])
def test_unknown_robot_message_is_one_line(tmp_path, robot):
    """A robot name with a newline, a tab, or nothing is quoted in a one-line message."""
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump({"robot": robot, "task": {"kind": "workspace"}}))
    with pytest.raises(ProblemFileError) as info:
        load_problem(path)
    assert str(info.value) == (f"{path}:1: robot: robot {robot!r} does not exist. "
                               f"Available: {', '.join(available_models())}")


def test_missing_robot_file_names_where_it_was_looked_for(tmp_path):
    """A robot path that does not exist names the file it resolved to, relative to the problem file."""
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump({"robot": "sub/dir/none.yaml", "task": {"kind": "workspace"}}))
    with pytest.raises(ProblemFileError) as info:
        load_problem(path)
    assert str(info.value) == (f"{path}:1: robot: robot 'sub/dir/none.yaml' does not exist: no such file "
                               f"{str(tmp_path / 'sub/dir/none.yaml')!r} (a path is relative to the problem "
                               "file's folder)")


def test_missing_models_folder_says_what_to_do(tmp_path, monkeypatch):
    """Installed without the repository's models/ (a non-editable install), a model name says where they come
    from and how to point at them."""
    import planner.robot

    monkeypatch.setattr(planner.robot, "MODELS_DIR", tmp_path / "models")
    from planner.errors import ModelFileError

    with pytest.raises(ModelFileError, match="the models folder does not exist: the shipped models come with the "
                                             "repository .* or set PLANNER_MODELS"):
        planner.robot.load_robot("lynxmotion")


def test_valid_problem_loads_with_defaults(tmp_path, free_problem_text):
    """The base problem loads; the name defaults to the file stem and the source is the file."""
    path = tmp_path / "stem.yaml"
    path.write_text(free_problem_text("p").replace("name: p\n", ""))
    p = load_problem(path)
    assert (p.name, p.source, p.robot, p.planners) == ("stem", str(path), "lynxmotion", ["cubic", "toppra"])
    assert p.limits.velocity == 2.0 and p.expected.status == "feasible"


@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_problems_load(path):
    """Every problems/*.yaml file loads and states what it expects."""
    load_problem(path)
    assert "expected" in yaml.safe_load(path.read_text())


@pytest.mark.skipif(yamlio.FAST_LOADER is yaml.SafeLoader, reason="PyYAML built without libyaml")
@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.yaml")), ids=lambda p: p.name)
def test_libyaml_reads_what_pyyaml_reads(path):
    """libyaml's parser gives every shipped problem the document and the line of every key that PyYAML's gives."""
    parsed = []
    for loader in (yamlio.FAST_LOADER, yaml.SafeLoader):
        data, node = yamlio._parse(path.read_text(), loader)
        lines: dict = {}
        yamlio._index(node, (), lines)
        parsed.append((data, lines))
    assert parsed[0] == parsed[1] and len(parsed[0][1]) >= 5


# --- hypothesis: any document loads or raises ProblemFileError ----------------------------------

_scalars = (st.none() | st.booleans() | st.integers(-10**6, 10**6)
            | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12)
            | st.sampled_from(["free", "line", "bug2", "workspace", "dynamics", "lynxmotion", "planar3r",
                               "cubic", "toppra", "../models/lynxmotion.yaml", "/", ".", "nosuchbot", "two\nlines",
                               "a/\x00b"]))
_keys = st.sampled_from(["name", "robot", "task", "kind", "limits", "velocity", "joint_waypoints", "waypoints",
                         "planners", "expected", "status", "options", "q", "obstacles", "cylinder"]) \
    | st.text(max_size=8)
_values = st.recursive(_scalars, lambda inner: st.lists(inner, max_size=5) | st.dictionaries(_keys, inner, max_size=5),
                       max_leaves=25)

VALID = {
    "name": "h", "robot": "lynxmotion",
    "task": {"kind": "free", "joint_waypoints": [[0.0, 0.5, -0.5, 0.0, 0.0], [0.5, 0.8, -0.9, 0.2, 0.3]]},
    "limits": {"velocity": 2.0, "acceleration": [7.0, 7.0, 7.0, 7.0, 7.0]},
    "obstacles": [{"cylinder": {"center": [0.3, 0.3], "radius": 0.05}}],
    "planners": ["cubic", "toppra"], "options": {"toppra": {"grid": 100}},
    "baseline": {"segment_time": 2.0}, "expected": {"status": "feasible", "max_duration": 3.0},
}


@st.composite
def _mutated(draw, doc=VALID):
    """A deep copy of ``doc`` with a few nodes replaced, deleted or added."""
    doc = yaml.safe_load(yaml.safe_dump(doc))
    for _ in range(draw(st.integers(1, 3))):
        node = doc
        while isinstance(node, (dict, list)) and node and draw(st.booleans()):
            keys = list(node) if isinstance(node, dict) else list(range(len(node)))
            child = node[draw(st.sampled_from(keys))]
            if not isinstance(child, (dict, list)):
                break
            node = child
        if not isinstance(node, (dict, list)):
            continue
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if isinstance(node, dict):
            key = draw(st.sampled_from(list(node))) if node and action != "add" else draw(_keys)
            if action == "delete":
                node.pop(key, None)
            else:
                node[key] = draw(_values)
        elif node and action != "add":
            i = draw(st.integers(0, len(node) - 1))
            if action == "delete":
                del node[i]
            else:
                node[i] = draw(_values)
        else:
            node.append(draw(_values))
    return doc


def _load_text(text: str):
    """Write ``text`` to a fresh file and load it: a Problem or ProblemFileError, nothing else."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "h.yaml"
        path.write_text(text, encoding="utf-8")
        try:
            p = load_problem(path)
        except ProblemFileError as e:
            assert str(e).startswith(str(path)) and "\n" not in str(e)
            return e
        assert isinstance(p, Problem)
        return p


_settings = settings(max_examples=100, deadline=None, derandomize=True, database=None,
                     suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@_settings
@given(_values)
def test_random_documents_load_or_raise_problem_file_error(doc):
    """Random nested dicts, lists and scalars, dumped as YAML, give a Problem or a ProblemFileError."""
    _load_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))


@_settings
@given(_mutated())
def test_mutated_problems_load_or_raise_problem_file_error(doc):
    """Mutations of a valid problem give a Problem or a ProblemFileError."""
    _load_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))


@_settings
@given(st.text(alphabet=st.sampled_from(list("abkn: -[]{},.#'\"\n\t&*!|>?%@`0123456789")), max_size=60))
def test_random_text_loads_or_raises_problem_file_error(text):
    """Arbitrary YAML-ish text gives a Problem or a ProblemFileError."""
    _load_text(text)


def test_valid_dict_roundtrip():
    """The unmutated base document of the hypothesis tests is a valid problem."""
    p = _load_text(yaml.safe_dump(VALID, sort_keys=False))
    assert isinstance(p, Problem) and p.name == "h" and math.isclose(p.expected.max_duration, 3.0)


TWO_POINT_LINE = """\
robot: lynxmotion
task:
  kind: line
  waypoints: [[0.0, 0.3, 0.45], [0.0, 0.8, 0.45]]
  tool_pitch: 0.0
  stop_at_waypoints: STOP
"""


def test_a_two_point_line_that_does_not_stop_needs_no_blend(tmp_path):
    """Without an interior corner there is nothing to blend: ``stop_at_waypoints: false`` needs no tolerance.
    The field takes YAML's booleans only: the string "no" is a mistake, not false."""
    path = tmp_path / "p.yaml"
    path.write_text(TWO_POINT_LINE.replace("STOP", "false"))
    assert load_problem(path).task.stop_at_waypoints is False
    path.write_text(TWO_POINT_LINE.replace("STOP", '"no"'))
    with pytest.raises(ProblemFileError, match=r"p.yaml:6: task.stop_at_waypoints: Input should be a valid boolean, "
                                               r"got 'no'"):
        load_problem(path)
    three = TWO_POINT_LINE.replace("STOP", "false").replace("[0.0, 0.8, 0.45]]", "[0.0, 0.8, 0.45], [0.0, 0.8, 0.6]]")
    path.write_text(three)
    with pytest.raises(ProblemFileError, match="false needs task.blend_tolerance"):
        load_problem(path)
