"""YAML reading with line numbers, so that validation errors can say ``file:line: field``."""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable, Mapping, Sequence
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
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise error(str(path), "", f"cannot read: {e.strerror or e}") from e
    except UnicodeDecodeError as e:
        raise error(str(path), "", f"cannot read: not UTF-8 text ({e.reason} at byte {e.start})") from e
    try:
        # One parse: what yaml.safe_load does (compose, then construct), keeping the node tree for the lines.
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
            data = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
        lines: dict[tuple, int] = {}
        if node is not None:
            _index(node, (), lines)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        context, start = getattr(e, "context", None), getattr(e, "context_mark", None)
        if context and start is not None and start.line + 1 != line:  # e.g. an unclosed [ opened lines before
            problem += f" ({context} opened on line {start.line + 1})"
        raise error(str(path), "", f"malformed YAML: {problem}", line) from e
    except RecursionError:
        raise error(str(path), "", "malformed YAML: nested too deeply", None) from None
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
    if data is None:
        raise error(str(path), "", "the file is empty", 1)
    if not isinstance(data, dict):
        raise error(str(path), "", f"expected a mapping at the top level, got {type(data).__name__}", 1)
    try:
        return model.model_validate(data, context=context)
    except ValidationError as e:
        errors = e.errors()
        first, loc = _most_specific(errors)
        if first["type"] == "missing":  # a required field mistyped is also an unknown one: name the typo
            typo = [err for err in errors if err["type"] == "extra_forbidden" and tuple(err["loc"][:-1]) == loc[:-1]]
            if typo:
                first, loc = typo[0], tuple(typo[0]["loc"])
        field = ".".join(_key_text(x) for x in loc).replace(".[", "[")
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
            hint = _did_you_mean(str(loc[-1]), allowed)
            msg = "unknown field" + hint + (f"{' ' if hint else '; '}allowed: {', '.join(allowed)}" if allowed else "")
        elif first["type"] == "literal_error" and isinstance(first.get("input"), str):
            msg += _did_you_mean(first["input"], re.findall(r"'([^']*)'", first.get("ctx", {}).get("expected", "")))
        raise error(str(path), field, msg, line_of(lines, loc)) from None


def _did_you_mean(word: str, choices: list[str]) -> str:
    """``"; did you mean `waypoints`?"`` for the choice closest to a mistyped ``word``, or ""."""
    close = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return f"; did you mean `{close[0]}`?" if close else ""


def _key_text(x: Any) -> str:
    """A location step as text: ``[2]`` for an index, the key itself, or quoted when blank or unprintable."""
    if isinstance(x, int):
        return f"[{x}]"
    x = str(x)
    return x if x and x.isprintable() and x.strip() == x else repr(x)


def _most_specific(errors: Sequence[Mapping[str, Any]]) -> tuple[Mapping[str, Any], tuple]:
    """The first error and its location, or a deeper one at the same place.

    A union (``2.0`` or ``[1, 2, 3]``) reports one error per member: for ``[1, -2]`` the scalar
    member's "not a number" comes first, but the list member's ``[1]: must be positive`` is the
    one that says what is wrong.
    """
    def loc_of(err: Mapping[str, Any]) -> tuple:
        loc = tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith("function-")))
        return _strip_union_tags(loc)

    best, best_loc = errors[0], loc_of(errors[0])
    for err in errors[1:]:
        loc = loc_of(err)
        if len(loc) > len(best_loc) and loc[:len(best_loc)] == best_loc:
            best, best_loc = err, loc
    return best, best_loc


def _strip_union_tags(loc: tuple) -> tuple:
    """Drop pydantic's union-member tags (like ``list[float]`` or ``float``) from a location."""
    out = []
    models = _model_names(BaseModel)
    for x in loc:
        if isinstance(x, str) and (x.startswith(("list[", "tuple[", "dict[")) or x in ("float", "int", "str", "bool")
                                   or x in models):
            continue
        out.append(x)
    return tuple(out)


def _model_names(cls: type) -> set[str]:
    """Names of every pydantic model class: a union member that is a model is tagged with its class name."""
    out: set[str] = set()
    subs: list[type] = cls.__subclasses__()
    for sub in subs:
        out.add(sub.__name__)
        out |= _model_names(sub)
    return out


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
