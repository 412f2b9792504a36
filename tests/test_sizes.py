"""Size limits: no module of planner/ over 400 lines, no function or method over 80 (issue 14)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "planner"
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 80

def _modules() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def _name(path: Path) -> str:
    return path.relative_to(PACKAGE).as_posix()


def _functions(tree: ast.AST):
    """Every function and method, nested ones included, with its dotted name."""
    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}{child.name}"
                if not isinstance(child, ast.ClassDef):
                    yield name, child
                yield from walk(child, name + ".")
            else:
                yield from walk(child, prefix)
    yield from walk(tree, "")


def test_the_walk_sees_every_function():
    """The walk finds methods and nested functions, and measures a function from its def (or decorator) to its end."""
    tree = ast.parse("class A:\n    @staticmethod\n    def f():\n        def g():\n            return 1\n"
                     "        return g\n")
    found = {name: node.end_lineno - min([node.lineno] + [d.lineno for d in node.decorator_list]) + 1
             for name, node in _functions(tree)}
    assert found == {"A.f": 5, "A.f.g": 2}


@pytest.mark.parametrize("path", _modules(), ids=_name)
def test_module_and_functions_within_limits(path: Path):
    """The module has at most 400 lines and each of its functions at most 80."""
    text = path.read_text()
    n = len(text.splitlines())
    assert n <= MAX_MODULE_LINES, f"{_name(path)} has {n} lines (at most {MAX_MODULE_LINES}): split it by concept"
    long = []
    for name, node in _functions(ast.parse(text)):
        first = min([node.lineno] + [d.lineno for d in node.decorator_list])
        size = node.end_lineno - first + 1
        if size > MAX_FUNCTION_LINES:
            long.append(f"{name} ({size} lines, line {first})")
    assert not long, f"{_name(path)}: functions over {MAX_FUNCTION_LINES} lines: {', '.join(long)}"

