"""Typed public contracts: every public parameter and return in planner/ is annotated (issue 14, item 6).

Public means a function whose name does not start with ``_``, at the top level of a public module (no
part of its path starts with ``_``, ``__init__.py`` aside) or a method of a public top-level class;
``self`` and ``cls`` need no annotation. Modules are read with ``ast``, nothing is imported.
"""

from __future__ import annotations

import ast
from fnmatch import fnmatch
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "planner"

# Files being changed elsewhere while their annotations were added: to be emptied.
ALLOWED_FILES: tuple[str, ...] = ()

# Single annotations that wait on a file above, with why.
ALLOWED_MISSING = {
    # Its truthful return, SerialRobot | Parallel3RRR, fails plot/animate.py, which checks hasattr(robot,
    # "chain_points") and then reads tool_positions and radii: isinstance(robot, SerialRobot) there fixes it.
    "robot/__init__.py": {"load_robot: return"},
}


def _name(path: Path) -> str:
    return path.relative_to(PACKAGE).as_posix()


def _public_module(path: Path) -> bool:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return not any(p.startswith("_") and p != "__init__" for p in parts)


def _public_functions(tree: ast.Module):
    """(dotted name, node, is a method) of every public function and public class's public method."""
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not node.name.startswith("_"):
            yield node.name, node, False
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)) and not item.name.startswith("_"):
                    yield f"{node.name}.{item.name}", item, True


def missing_annotations(source: str) -> list[str]:
    """``"name: param"`` and ``"name: return"`` for every public parameter or return without an annotation."""
    out = []
    for name, fn, method in _public_functions(ast.parse(source)):
        a = fn.args
        params = [*a.posonlyargs, *a.args, *([a.vararg] if a.vararg else []), *a.kwonlyargs,
                  *([a.kwarg] if a.kwarg else [])]
        static = any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in fn.decorator_list)
        if method and not static and params and params[0].arg in ("self", "cls"):
            params = params[1:]
        out += [f"{name}: {p.arg}" for p in params if p.annotation is None]
        if fn.returns is None:
            out.append(f"{name}: return")
    return out


def test_the_walk_finds_what_is_missing():
    """The walk reports unannotated parameters and returns of public functions and methods, and nothing else."""
    source = (
        "def f(a, b: int, *args, c=1, **kw) -> None: ...\n"
        "def g(x: int): ...\n"
        "def _private(a): ...\n"
        "class A:\n"
        "    def m(self, y) -> int: ...\n"
        "    @classmethod\n"
        "    def k(cls) -> None: ...\n"
        "    @staticmethod\n"
        "    def s(z: int, w) -> None: ...\n"
        "    def _hidden(self, v): ...\n"
        "    def __init__(self, u): ...\n"
        "class _B:\n"
        "    def m(self, y): ...\n"
        "def outer() -> None:\n"
        "    def inner(v): ...\n"
    )
    assert missing_annotations(source) == ["f: a", "f: args", "f: c", "f: kw", "g: return", "A.m: y", "A.s: w"]


MODULES = [p for p in sorted(PACKAGE.rglob("*.py")) if _public_module(p)]


@pytest.mark.parametrize("path", MODULES, ids=_name)
def test_public_signatures_are_annotated(path: Path):
    """Every public parameter and return of the module is annotated (the allow-lists aside)."""
    name = _name(path)
    if any(fnmatch(name, pattern) for pattern in ALLOWED_FILES):
        pytest.skip("allowed for now: annotated where it is being changed")
    missing = [m for m in missing_annotations(path.read_text()) if m not in ALLOWED_MISSING.get(name, set())]
    assert not missing, f"{name}: unannotated public parameters or returns: {', '.join(missing)}"


def test_allowed_missing_is_still_missing():
    """Each single allowance still names an annotation that is missing (none is left over once added)."""
    for name, allowed in ALLOWED_MISSING.items():
        assert allowed <= set(missing_annotations((PACKAGE / name).read_text())), name
