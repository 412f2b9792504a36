"""The package's layers hold: no module imports from a layer above its own (issue 14).

Every ``import`` and ``from ... import`` in every module of ``planner/`` is read with ``ast``, those inside
functions included, and resolved to the module it names (relative imports and ``from planner import
deadline`` too). A module may import from its own layer and from the layers below it, never from above.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "planner"

# Lowest first. A module belongs to the layer of the longest prefix below that names it.
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    ("foundation", ("planner.errors", "planner.limits", "planner.yamlio", "planner.ppoly", "planner.deadline",
                    "planner.deferred", "planner.trajectory", "planner.status", "planner.rows")),
    ("robot", ("planner.robot",)),
    # Bug2 sits with the paths; its online executor runs a timing controller and sits with the planners.
    ("paths", ("planner.paths", "planner.bug2")),
    ("timing", ("planner.timing", "planner.bug2.online")),
    ("verify", ("planner.verify", "planner.verify_task", "planner.verify_report", "planner.checks")),
    ("plot", ("planner.plot",)),
    # The task kinds: schemas, checks, builders and analyses (the workspaces draw their figures).
    ("tasks", ("planner.tasks", "planner.tasks_parallel", "planner.tasks_workspace")),
    ("problem", ("planner.problem", "planner.setup", "planner.precheck")),
    # The package root (exactly "planner") re-exports load_problem, load_robot, solve and verify.
    ("results", ("planner.solve", "planner.outputs", "planner.report", "planner.checks.command", "planner")),
    ("batch", ("planner.batch", "planner.batch_figures", "planner.batch_summary", "planner.executors",
               "planner.schedule")),
    ("bench", ("planner.bench",)),
    ("cli", ("planner.cli",)),
]

# Imports that cross a layer upwards today, each with its reason; the list is meant to shrink.
ALLOWED: set[tuple[str, str]] = set()


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(name: str) -> bool:
    rel = Path(*name.split("."))
    return (PACKAGE.parent / rel).with_suffix(".py").is_file() or (PACKAGE.parent / rel / "__init__.py").is_file()


def imports_of(path: Path) -> set[str]:
    """The ``planner`` modules that ``path`` imports, anywhere in the file."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            subs = [f"{target}.{alias.name}" for alias in node.names if _is_module(f"{target}.{alias.name}")]
            found |= set(subs) if subs and len(subs) == len(node.names) else {target, *subs}
    return {m for m in found if m == "planner" or m.startswith("planner.")}


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of the longest prefix naming ``module`` (the root "planner" only itself)."""
    best, best_len = -1, -1
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or (p != "planner" and module.startswith(p + "."))) and len(p) > best_len:
                best, best_len = i, len(p)
    return best


MODULES = sorted(PACKAGE.rglob("*.py"))


def test_the_walk_finds_imports_inside_functions():
    """The walk reads lazy imports: robot/ik_api.py imports ik_numeric inside a method."""
    assert "planner.robot.ik_numeric" in imports_of(PACKAGE / "robot" / "ik_api.py")
    assert "planner.deadline" in imports_of(PACKAGE / "solve.py")  # `from planner import deadline`


def test_every_module_has_a_layer():
    """A new module must be placed in a layer before it can be checked."""
    assert not [_module_name(p) for p in MODULES if layer_of(_module_name(p)) < 0]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_import_from_a_layer_above(path):
    """No module imports from a layer above its own (robot/ nothing from plot/, paths/ nothing from verify)."""
    me = _module_name(path)
    mine = layer_of(me)
    upward = sorted(f"{me} ({LAYERS[mine][0]}) imports {m} ({LAYERS[layer_of(m)][0]})"
                    for m in imports_of(path) if layer_of(m) > mine and (me, m) not in ALLOWED)
    assert not upward


VERIFIER = ("planner.verify", "planner.verify_task", "planner.verify_report", "planner.checks")


def _under(module: str, prefixes: tuple[str, ...]) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def test_the_verifier_and_bug2_share_no_code():
    """The verifier imports nothing from planner.bug2, and planner.bug2 nothing from the verifier (each has its
    own clearance geometry); the layers alone would let the verifier import Bug2."""
    crossing = []
    for path in MODULES:
        me = _module_name(path)
        for mine, theirs in ((VERIFIER, ("planner.bug2",)), (("planner.bug2",), VERIFIER)):
            if _under(me, mine):
                crossing += [f"{me} imports {m}" for m in imports_of(path) if _under(m, theirs)]
    assert not crossing


def test_bug2_online_is_the_only_bug2_module_above_the_paths():
    """The Bug2 package sits with paths/ except its online executor, which sits with timing/."""
    assert layer_of("planner.bug2") == layer_of("planner.bug2.motion") == layer_of("planner.paths")
    assert layer_of("planner.bug2.online") == layer_of("planner.timing")
    assert "planner.bug2.online" not in imports_of(PACKAGE / "bug2" / "__init__.py")


@pytest.mark.parametrize(("low", "high"), [
    ("robot", "plot"), ("robot", "paths"), ("robot", "timing"), ("robot", "verify"),
    ("paths", "verify"), ("paths", "timing"), ("paths", "plot"),
    ("bug2", "timing"), ("bug2", "verify"), ("bug2.plan", "bug2.online"),
    ("timing", "plot"), ("timing", "verify"), ("timing", "solve"),
])
def test_the_issue_pairs_are_ordered(low, high):
    """The layer table itself puts each pair issue 14 names in order (so the walk above enforces them)."""
    assert layer_of(f"planner.{low}") < layer_of(f"planner.{high}")
