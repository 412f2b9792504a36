"""planner: time-optimal, verified trajectories for robot arms.

The flow: problem file -> robot model -> geometric path -> time parameterisation ->
independent verification -> results.

The public names load on first use (PEP 562 module ``__getattr__``), so that ``import planner``
stays fast: the solver stack (CasADi, SciPy, TOPPRA, Ruckig) loads only when a name needs it.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

from planner.errors import PlannerError

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs only
    from planner.problem import Problem, load_problem
    from planner.robot import load_robot
    from planner.solve import SolveResult, solve
    from planner.verify import verify

_LAZY = {
    "Problem": "planner.problem",
    "load_problem": "planner.problem",
    "load_robot": "planner.robot",
    "SolveResult": "planner.solve",
    "solve": "planner.solve",
    "verify": "planner.verify",
}


def __getattr__(name: str) -> Any:
    """Import a public name's module on first access."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'planner' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names and the package's submodules loaded so far (not the names this module imports)."""
    submodules = {k for k, v in globals().items()
                  if isinstance(v, types.ModuleType) and v.__name__.startswith("planner.")}
    return sorted({*__all__, "__version__"} | submodules)


class _Package(types.ModuleType):
    """The package module: ``planner.solve`` and ``planner.verify`` stay the functions.

    Importing the submodule ``planner.solve`` binds the module on the package under the same name;
    the public name has always been the function, so the function is bound instead.
    """

    def __setattr__(self, name: str, value: Any) -> None:
        if isinstance(value, types.ModuleType) and value.__name__ == f"{__name__}.{name}" and name in _LAZY:
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


__all__ = ["PlannerError", "Problem", "SolveResult", "load_problem", "load_robot", "solve", "verify"]
__version__ = "0.1.0"
