"""YAML reading with line numbers, so that validation errors can say ``file:line: field``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError


def load_yaml(path: Path, error: Callable[..., Exception]) -> tuple[Any, dict[tuple, int]]:
    """Read a YAML file with ``yaml.safe_load`` and index the line of every node.

    Args:
        path: The file.
        error: Exception factory ``error(path, field, message, line)``.

    Returns:
        The document and a map from key paths (tuples of keys and list indices) to 1-based lines.
    """
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise error(str(path), "", f"cannot read: {e.strerror or e}") from e
    try:
        data = yaml.safe_load(text)
        node = yaml.compose(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise error(str(path), "", f"malformed YAML: {problem}", line) from e
    lines: dict[tuple, int] = {}
    if node is not None:
        _index(node, (), lines)
    return data, lines


def _index(node: yaml.Node, key: tuple, lines: dict[tuple, int]) -> None:
    lines[key] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            sub = key + (k.value,)
            lines[sub] = k.start_mark.line + 1
            _index(v, sub, lines)
            lines[sub] = k.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            _index(v, key + (i,), lines)


def line_of(lines: dict[tuple, int], loc: tuple) -> int | None:
    """The line of the deepest indexed prefix of ``loc``."""
    loc = tuple(loc)
    for n in range(len(loc), -1, -1):
        if loc[:n] in lines:
            return lines[loc[:n]]
    return None


def validate(model: type[BaseModel], data: Any, path: Path, lines: dict[tuple, int],
             error: Callable[..., Exception], context: dict | None = None) -> Any:
    """Validate ``data`` against a pydantic model, turning the first error into ``error``."""
    if not isinstance(data, dict):
        raise error(str(path), "", f"expected a mapping at the top level, got {type(data).__name__}", 1)
    try:
        return model.model_validate(data, context=context)
    except ValidationError as e:
        first = e.errors()[0]
        loc = tuple(x for x in first["loc"] if not (isinstance(x, str) and x.startswith("function-")))
        loc = _strip_union_tags(loc)
        field = ".".join(str(x) if not isinstance(x, int) else f"[{x}]" for x in loc).replace(".[", "[")
        msg = first["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if first["type"] not in ("missing", "extra_forbidden") and "input" in first and not isinstance(
            first["input"], (dict, list)
        ):
            if "got" not in msg:
                msg = f"{msg}, got {first['input']!r}"
        if first["type"] == "extra_forbidden":
            allowed = _allowed_keys(model, loc[:-1])
            msg = "unknown field" + (f"; allowed: {', '.join(allowed)}" if allowed else "")
        raise error(str(path), field, msg, line_of(lines, loc)) from None


def _strip_union_tags(loc: tuple) -> tuple:
    """Drop pydantic's union-member tags (like ``list[float]`` or ``float``) from a location."""
    out = []
    for x in loc:
        if isinstance(x, str) and (x.startswith(("list[", "tuple[", "dict[")) or x in ("float", "int", "str", "bool")):
            continue
        out.append(x)
    return tuple(out)


def _allowed_keys(model: type[BaseModel], loc: tuple) -> list[str]:
    m: Any = model
    for k in loc:
        if isinstance(k, int) or not (isinstance(m, type) and issubclass(m, BaseModel)):
            continue
        f = m.model_fields.get(k)
        if f is None:
            return []
        m = _model_in(f.annotation)
    if isinstance(m, type) and issubclass(m, BaseModel):
        return list(m.model_fields)
    return []


def _model_in(annotation: Any) -> Any:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for a in getattr(annotation, "__args__", ()) or ():
        found = _model_in(a)
        if found is not None:
            return found
    return None
