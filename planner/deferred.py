"""Imports kept off the start-up path.

TOPPRA imports ``matplotlib.pyplot`` (for its debugging plots), ``scipy.interpolate`` (for
spline paths) and ``scipy.sparse`` (for its ECOS wrapper), none of which we use, at module level;
together they cost more than the rest of a short solve. :func:`deferred` lets such a package
import while those modules stand in as stubs: a name taken from a stub resolves to the real
object, importing the real module, on first use.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class _DeferredName:
    """``module.name``, imported when first called or read."""

    def __init__(self, module: str, name: str):
        self._where = (module, name)

    def _resolve(self) -> Any:
        module, name = self._where
        return getattr(importlib.import_module(module), name)

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self._resolve()(*args, **kwargs)

    def __getattr__(self, attr: str) -> Any:
        if attr.startswith("__"):
            raise AttributeError(attr)
        return getattr(self._resolve(), attr)


class _DeferredModule(types.ModuleType):
    """A stand-in for a module. While its block runs, names read from it are :class:`_DeferredName`;
    afterwards a read imports the real module and delegates."""

    _active = True

    def __getattr__(self, attr: str) -> Any:
        if attr.startswith("__"):
            raise AttributeError(attr)
        if self._active:
            return _DeferredName(self.__name__, attr)
        return getattr(importlib.import_module(self.__name__), attr)


@contextmanager
def deferred(*names: str, shallow: tuple[str, ...] = ()) -> Iterator[None]:
    """Inside the block, importing any of ``names`` (dotted module names) binds a stand-in.

    A module already loaded is left alone. List a package before its submodule to stub both
    (``"matplotlib", "matplotlib.pyplot"``); an unlisted parent is imported for real (``scipy`` for
    ``"scipy.interpolate"``). After the block the stand-ins leave ``sys.modules``, so a later import
    loads the real modules, and what the block bound resolves through them.

    A package in ``shallow`` (listed in ``names`` too) is stubbed without running its ``__init__``, but
    its submodules import for real: yourdfpy needs ``trimesh.transformations`` (plain numpy) to read a
    URDF, and importing ``trimesh`` itself loads scipy's spatial, optimize and linalg (2-4 s).
    """
    stubs: dict[str, _DeferredModule] = {}
    for name in names:
        if name in sys.modules:
            continue
        parent, _, child = name.rpartition(".")
        if parent and parent not in stubs:
            importlib.import_module(parent)
        stub = stubs[name] = _DeferredModule(name)
        stub.__path__ = []  # a package: a submodule import finds its stub in sys.modules
        if name in shallow:  # ... or, for a shallow one, the real submodule file
            spec = importlib.util.find_spec(name)
            stub.__path__ = list(spec.submodule_search_locations or []) if spec else []
        if parent in stubs:
            setattr(stubs[parent], child, stub)
        sys.modules[name] = stub
    try:
        yield
    finally:
        for name, stub in stubs.items():
            stub._active = False
            if sys.modules.get(name) is stub:
                del sys.modules[name]
