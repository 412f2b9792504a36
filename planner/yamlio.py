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
        try:
            data, node = _parse(text, FAST_LOADER)
        except yaml.YAMLError:  # said again by the pure-Python parser, whose messages name the context
            data, node = _parse(text, yaml.SafeLoader)
        lines: dict[tuple, int] = {}
        if node is not None:
            _index(node, (), lines)
    except _DuplicateKey as e:  # YAML takes the last silently: one of the two is a mistake
        field = ".".join(_key_text(x) for x in e.key).replace(".[", "[")
        raise error(str(path), field, f"duplicate key (also on line {e.first}): give it once", e.line) from None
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


#: libyaml's parser where PyYAML was built with it (7x faster on the problem files), else PyYAML's own
FAST_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _parse(text: str, loader_class: type) -> tuple[Any, yaml.Node | None]:
    """One parse: what ``yaml.safe_load`` does (compose, then construct), keeping the node tree for the lines."""
    loader = loader_class(text)
    try:
        node = loader.get_single_node()
        return (None if node is None else loader.construct_document(node)), node
    finally:
        loader.dispose()


class _DuplicateKey(Exception):
    """A mapping gives ``key`` (a key path) twice: on line ``first`` and again on ``line``."""

    def __init__(self, key: tuple, first: int, line: int):
        super().__init__(key)
        self.key, self.first, self.line = key, first, line


def _index(node: yaml.Node, key: tuple, lines: dict[tuple, int]) -> None:
    lines[key] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for k, v in node.value:
            sub = key + (k.value,)
            if isinstance(k, yaml.ScalarNode) and k.value != "<<":  # (a merge key may repeat)
                if k.value in seen:
                    raise _DuplicateKey(sub, seen[k.value], k.start_mark.line + 1)
                seen[k.value] = k.start_mark.line + 1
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
        field, msg, loc = _explain(model, e.errors())
        raise error(str(path), field, msg, line_of(lines, loc)) from None


def _explain(model: type[BaseModel], errors: Sequence[Mapping[str, Any]]) -> tuple[str, str, tuple]:
    """The dotted field, the message and the location (for the line) of the error that says most."""
    errors = [_untagged(model, err) for err in errors]
    first, loc = _most_specific(errors)
    if first["type"] == "missing":  # a required field mistyped is also an unknown one: name the typo
        typo = [err for err in errors if err["type"] == "extra_forbidden" and _loc_of(err)[:-1] == loc[:-1]]
        if typo:
            first, loc = typo[0], _loc_of(typo[0])
    msg = first["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if first["type"] in ("union_tag_invalid", "union_tag_not_found"):
        msg, loc = _tag_message(first, loc)
    elif first["type"] not in ("missing", "extra_forbidden") and "input" in first and not isinstance(
        first["input"], (dict, list)
    ):
        if "got" not in msg:
            msg = f"{msg}, got {first['input']!r}"
    if first["type"] == "extra_forbidden":
        msg = _unknown_field(model, loc, first.get("tags", {}))
    elif first["type"] == "literal_error" and isinstance(first.get("input"), str):
        msg += _did_you_mean(first["input"], re.findall(r"'([^']*)'", first.get("ctx", {}).get("expected", "")))
    field = ".".join(_key_text(x) for x in loc).replace(".[", "[")
    return field, msg, loc


def _untagged(model: type[BaseModel], err: Mapping[str, Any]) -> dict:
    """``err`` with a discriminated union's tag taken out of its location (``task.line.waypoint`` ->
    ``task.waypoint``); ``tags`` holds, for the last such union, each member model by its tag."""
    out = dict(err)
    loc, clean, tags = tuple(err["loc"]), [], {}
    m: Any = model
    i = 0
    while i < len(loc):
        k = loc[i]
        clean.append(k)
        i += 1
        f = m.model_fields.get(k) if isinstance(m, type) and issubclass(m, BaseModel) and isinstance(k, str) else None
        if f is None:
            m = None
            continue
        members = _tagged_members(f)
        if members and i < len(loc) and loc[i] in members:
            tags = {"members": members, "tag": loc[i], "depth": len(clean)}
            m = members[loc[i]]
            i += 1
        else:
            m = _model_in(f.annotation)
    out["loc"] = tuple(clean)
    out["tags"] = tags if tags and tags["depth"] == len(clean) - 1 else {}  # the error is in the member itself
    return out


def _tagged_members(f: Any) -> dict[str, type[BaseModel]]:
    """The members of a discriminated-union field by their tag ({} for any other field)."""
    key = f.discriminator
    if not isinstance(key, str):
        return {}
    out = {}
    for member in getattr(f.annotation, "__args__", ()) or ():
        tag = getattr(member.model_fields.get(key), "annotation", None)
        for value in getattr(tag, "__args__", ()) or ():
            out[value] = member
    return out


def _tag_message(err: Mapping[str, Any], loc: tuple) -> tuple[str, tuple]:
    """A missing or unknown ``kind`` (a discriminated union's tag), worded as a Literal's error."""
    key = str(err.get("ctx", {}).get("discriminator", "")).strip("'")
    tags = re.findall(r"'([^']*)'", err.get("ctx", {}).get("expected_tags", ""))
    given = err.get("input", {}).get(key) if isinstance(err.get("input"), dict) else None
    if not tags:  # not_found carries no expected tags: the input had none
        return f"Field required (the {key} of the section)", loc + (key,)
    choices = ", ".join(f"'{t}'" for t in tags[:-1]) + f" or '{tags[-1]}'" if len(tags) > 1 else f"'{tags[0]}'"
    msg = f"Input should be {choices}, got {given!r}"
    if isinstance(given, str):
        msg += _did_you_mean(given, tags)
    return msg, loc + (key,)


def _unknown_field(model: type[BaseModel], loc: tuple, tags: Mapping[str, Any]) -> str:
    """``unknown field`` with the closest allowed one or, for a field another kind of the section
    takes (``clearance`` on a workspace task), the kinds that take it; and the allowed fields."""
    allowed = _allowed_keys(model, loc[:-1], tags)
    name = str(loc[-1])
    others = [tag for tag, m in tags.get("members", {}).items() if tag != tags.get("tag") and name in m.model_fields]
    if others:
        shown = ", ".join(others[:-1]) + f" and {others[-1]}" if len(others) > 1 else others[0]
        hint = f"applies to {shown} tasks, not to {tags['tag']}"
        return hint + (f"; allowed: {', '.join(allowed)}" if allowed else "")
    hint = _did_you_mean(name, allowed)
    return "unknown field" + hint + (f"{' ' if hint else '; '}allowed: {', '.join(allowed)}" if allowed else "")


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


def _loc_of(err: Mapping[str, Any]) -> tuple:
    loc = tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith("function-")))
    return _strip_union_tags(loc)


def _most_specific(errors: Sequence[Mapping[str, Any]]) -> tuple[Mapping[str, Any], tuple]:
    """The first error and its location, or a deeper one at the same place.

    A union (``2.0`` or ``[1, 2, 3]``) reports one error per member: for ``[1, -2]`` the scalar
    member's "not a number" comes first, but the list member's ``[1]: must be positive`` is the
    one that says what is wrong; likewise a list given where a literal word or a list may stand.
    """
    best, best_loc = errors[0], _loc_of(errors[0])
    for err in errors[1:]:
        loc = _loc_of(err)
        deeper = len(loc) > len(best_loc) and loc[:len(best_loc)] == best_loc
        # ``free`` or ``[r, p, y]`` given a list: the literal member's "should be 'free'" says least
        literal = loc == best_loc and best["type"] == "literal_error" and not isinstance(best.get("input"), str)
        if deeper or literal:
            best, best_loc = err, loc
    return best, best_loc


def _strip_union_tags(loc: tuple) -> tuple:
    """Drop pydantic's union-member tags (like ``list[float]`` or ``float``) from a location."""
    out = []
    models = _model_names(BaseModel)
    for x in loc:
        if isinstance(x, str) and (x.startswith(("list[", "tuple[", "dict[", "literal[", "function-"))
                                   or x in ("float", "int", "str", "bool") or x in models):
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


def _allowed_keys(model: type[BaseModel], loc: tuple, tags: Mapping[str, Any] | None = None) -> list[str]:
    m: Any = model
    if tags and tags.get("members"):  # the fields of the union member the tag chose
        return list(tags["members"][tags["tag"]].model_fields)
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
