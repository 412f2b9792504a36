"""CasADi Functions cached on disk, per robot model.

Building the Newton-Euler Functions symbolically costs about half a second per robot and process
(most of a short solve's start-up); deserialising them costs a few milliseconds. Each entry is keyed
by a hash of everything the Functions are built from — the model data, the CasADi version and the
source of the modules that build them — so an edited model or builder never reads a stale entry.

The cache lives in ``$PLANNER_CACHE_DIR``, else ``$XDG_CACHE_HOME/planner``, else
``~/.cache/planner``; ``PLANNER_CACHE_DIR=off`` disables it. It is never part of the repository.
Any failure to read or write it falls back to building.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from collections.abc import Callable
from pathlib import Path

import casadi as ca

_BUILDERS = ("serial.py", "chain.py", "newton_euler.py")  # the modules whose code shapes the Functions


def cache_dir() -> Path | None:
    """The cache folder, or None when disabled."""
    env = os.environ.get("PLANNER_CACHE_DIR")
    if env:
        return None if env.lower() == "off" else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "planner"


def cache_key(*parts: object) -> str:
    """A hash of ``parts`` (pickled), the CasADi version and the builder modules' source."""
    h = hashlib.sha256()
    h.update(ca.__version__.encode())  # type: ignore[attr-defined]  # set at import; casadi does not declare it
    here = Path(__file__).resolve().parent
    for name in _BUILDERS:
        f = here / name
        h.update(f.read_bytes() if f.exists() else name.encode())
    h.update(pickle.dumps(parts, protocol=4))
    return h.hexdigest()[:32]


def cached_functions(key: str, build: Callable[[], dict[str, ca.Function]]) -> dict[str, ca.Function]:
    """The Functions stored under ``key``, else ``build()`` (then stored)."""
    folder = cache_dir()
    if folder is None:
        return build()
    f = folder / f"functions-{key}.pkl"
    try:
        stored = pickle.loads(f.read_bytes())
        return {name: ca.Function.deserialize(text) for name, text in stored.items()}
    except (OSError, ValueError, EOFError, pickle.UnpicklingError, RuntimeError, TypeError, AttributeError):
        pass
    funs = build()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".functions-", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(pickle.dumps({name: fun.serialize() for name, fun in funs.items()}, protocol=4))
            os.replace(tmp, f)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError:
        pass
    return funs
