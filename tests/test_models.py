"""Model files: bad files are reported as ``file:line: field: message``, unknown names list the
alternatives, and models load by name or by path."""

from __future__ import annotations

import numpy as np
import pytest

from planner.errors import ModelFileError, PlannerError, UnknownNameError
from planner.robot import MODELS_DIR, available_models, load_robot

PLANAR = (MODELS_DIR / "planar3r.yaml").read_text()


def write_variant(tmp_path, old: str, new: str, name: str = "bad.yaml"):
    """planar3r.yaml with one textual change, written to tmp_path; returns the path."""
    assert old in PLANAR, old
    path = tmp_path / name
    path.write_text(PLANAR.replace(old, new, 1))
    return path


def line_with(path, text: str) -> int:
    """1-based line of the first occurrence of ``text`` in the file."""
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


def load_error(path) -> ModelFileError:
    with pytest.raises(ModelFileError) as info:
        load_robot(str(path))
    return info.value


def assert_reports(err: ModelFileError, path, field: str, line: int | None, *words: str) -> None:
    msg = str(err)
    assert str(path) in msg
    assert err.path == str(path)
    assert err.field == field
    if field:
        assert f": {field}: " in msg
    if line is not None:
        assert err.line == line
        assert f"{path}:{line}:" in msg
    for w in words:
        assert w in msg, msg


def test_missing_field(tmp_path):
    """A missing required field (limits.velocity) is named with the line of its parent."""
    path = write_variant(tmp_path, "  velocity: 2.0                   # rad/s (Table 2)\n", "")
    err = load_error(path)
    assert_reports(err, path, "limits.velocity", line_with(path, "limits:"), "required")


def test_missing_top_level_field(tmp_path):
    """A missing top-level name is reported as field 'name'."""
    path = write_variant(tmp_path, "name: planar3r\n", "")
    assert_reports(load_error(path), path, "name", None, "required")


def test_wrong_type(tmp_path):
    """A string where a number belongs names the field, its line and the value that arrived."""
    path = write_variant(tmp_path, "payload: 0.9", "payload: heavy")
    assert_reports(load_error(path), path, "payload", line_with(path, "payload:"), "number", "'heavy'")


@pytest.mark.parametrize(
    ("old", "new", "field", "marker"),
    [
        ("payload: 0.9", "payload: .nan", "payload", "payload:"),
        ("[0.0, 0.5, 0.0, 0.0]          # joint 2", "[0.0, .nan, 0.0, 0.0]  # joint 2", "dh[1][1]", "# joint 2"),
        ("velocity: 2.0", "velocity: .inf", "limits.velocity", "velocity:"),
        ("gravity: [0.0, -9.81, 0.0]", "gravity: [0.0, -.inf, 0.0]", "gravity[1]", "gravity:"),
    ],
)
def test_non_finite_number(tmp_path, old, new, field, marker):
    """.nan and .inf are rejected with the exact field (down to the list index) and its line."""
    path = write_variant(tmp_path, old, new)
    assert_reports(load_error(path), path, field, line_with(path, marker), "finite")


@pytest.mark.parametrize("row", ["[0.0, 0.5]", "[0.0, 0.5, 0.0, 0.0, 1.0]"])
def test_wrong_dh_row_length(tmp_path, row):
    """A dh row of other than 3 or 4 numbers is reported as dh[i] on its line."""
    path = write_variant(tmp_path, "[0.0, 0.5, 0.0, 0.0]          # joint 2", f"{row}  # joint 2")
    assert_reports(load_error(path), path, "dh[1]", line_with(path, "# joint 2"), "items")


def test_wrong_number_of_links(tmp_path):
    """Two links for three dh rows: field 'links' on its line, with expected and actual counts."""
    path = write_variant(tmp_path, "  - {mass: 1.0, com: [0.1, 0.0, 0.0], inertia: 0.25, radius: 0.03}\n", "")
    assert_reports(load_error(path), path, "links", line_with(path, "links:"), "expected 3", "got 2")


def test_wrong_number_of_limits(tmp_path):
    """A position limit list of the wrong length names that list."""
    path = write_variant(tmp_path, "position_lower: [-3.141592653589793, ", "position_lower: [")
    err = load_error(path)
    assert str(path) in str(err) and "position_lower" in str(err) and "expected 3" in str(err)


def test_wrong_seed_range_length(tmp_path):
    """seed_ranges lists must have one entry per joint."""
    text = (MODELS_DIR / "lynxmotion.yaml").read_text()
    marker = "  lower: [-3.141592653589793, "
    assert marker in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(marker, "  lower: [", 1))
    err = load_error(path)
    assert str(path) in str(err) and "seed_ranges.lower" in str(err) and "expected 5" in str(err)


def test_unknown_field(tmp_path):
    """A misspelt key is rejected and the allowed keys are listed."""
    path = write_variant(tmp_path, "payload: 0.9", "payload: 0.9\npaylod: 1.0")
    assert_reports(load_error(path), path, "paylod", line_with(path, "paylod:"), "unknown field", "payload")


@pytest.mark.parametrize(
    ("old", "new", "marker"),
    [
        ("tool: [0.2, 0.0, 0.0]", "tool: [0.2, 0.0, 0.0", "links:"),  # the parser notices on a later line
        ("name: planar3r", "name: planar3r\n  bad: : x", "bad:"),
    ],
)
def test_malformed_yaml(tmp_path, old, new, marker):
    """Unparseable YAML is a ModelFileError with file and line, never a yaml.YAMLError."""
    path = write_variant(tmp_path, old, new)
    err = load_error(path)
    assert_reports(err, path, "", None, "malformed YAML")
    assert err.line is not None and err.line <= line_with(path, marker) + 1


@pytest.mark.parametrize("text", ["", "- 1\n- 2\n", "just a string\n"])
def test_not_a_mapping(tmp_path, text):
    """An empty file or a top-level list/scalar is reported on line 1."""
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert_reports(load_error(path), path, "", 1, "mapping")


def test_unknown_robot_name_lists_models():
    """An unknown name raises UnknownNameError (also a KeyError) that lists the available models."""
    with pytest.raises(UnknownNameError) as info:
        load_robot("puma560")
    err = info.value
    assert isinstance(err, PlannerError) and isinstance(err, KeyError)
    assert err.kind == "robot" and err.name == "puma560"
    assert {"lynxmotion", "planar3r"} <= set(err.available)
    assert err.available == available_models()
    for name in err.available:
        assert name in str(err)


def test_load_by_path(tmp_path):
    """A copy of a model file loads by absolute path, and a relative path resolves against relative_to."""
    path = tmp_path / "my_arm.yaml"
    path.write_text((MODELS_DIR / "lynxmotion.yaml").read_text())
    robot = load_robot(str(path))
    named = load_robot("lynxmotion")
    assert robot.n_joints == 5 and robot.name == "lynxmotion"
    q = np.array([0.3, -0.4, 0.5, 0.2, -0.1])
    np.testing.assert_array_equal(robot.fk(q), named.fk(q))
    again = load_robot("my_arm.yaml", relative_to=tmp_path)
    assert again is robot  # cached per resolved file
