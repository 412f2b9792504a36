"""The machine and the package versions a benchmark ran on."""

from __future__ import annotations

import os
import platform
from importlib import metadata

PACKAGES = ("planner", "numpy", "scipy", "casadi", "toppra", "ruckig", "pinocchio", "osqp", "dask", "distributed")
_DISTRIBUTIONS = {"pinocchio": ("pin", "pinocchio")}  # the PyPI wheel of Pinocchio is called "pin"


def cpu_model() -> str:
    """The CPU model name from /proc/cpuinfo (``platform.processor()`` elsewhere)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_info() -> dict:
    """CPU model, logical cores (and those this process may use), Python, OS, load average."""
    usable: int | None
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        usable = os.cpu_count()
    try:
        load = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:  # pragma: no cover
        load = ""
    return {"cpu": cpu_model(), "cores": os.cpu_count(), "usable_cores": usable,
            "python": f"{platform.python_implementation()} {platform.python_version()}",
            "os": platform.platform(), "load_average": load}


def package_versions() -> dict:
    """Installed version of every package in ``PACKAGES`` (``not installed`` where absent)."""
    out = {}
    for name in PACKAGES:
        out[name] = "not installed"
        for dist in _DISTRIBUTIONS.get(name, (name,)):
            try:
                out[name] = metadata.version(dist)
                break
            except metadata.PackageNotFoundError:
                continue
    return out
