"""Time parameterisation: one module per planner, found through ``PLANNERS``."""

from __future__ import annotations

from planner.errors import UnknownNameError
from planner.timing.base import PlanContext, Planner, PlanResult, Status
from planner.timing.cubic import Cubic
from planner.timing.lspb import Lspb
from planner.timing.ruckig_ import Ruckig
from planner.timing.ruckig_online import RuckigOnline
from planner.timing.spline import Spline
from planner.timing.topp_jerk import ToppJerk
from planner.timing.toppra_ import Toppra

PLANNERS: dict[str, type[Planner]] = {
    "lspb": Lspb,
    "cubic": Cubic,
    "spline": Spline,
    "toppra": Toppra,
    "ruckig": Ruckig,
    "topp_jerk": ToppJerk,
    "ruckig_online": RuckigOnline,
}
"""Every planner by name, baselines first."""


def register(cls: type[Planner]) -> type[Planner]:
    """Add a planner class to ``PLANNERS`` under its ``name``."""
    PLANNERS[cls.name] = cls
    return cls


def get_planner(name: str) -> Planner:
    """A new planner instance by name."""
    try:
        return PLANNERS[name]()
    except KeyError:
        raise UnknownNameError("planner", name, list(PLANNERS)) from None


__all__ = ["PLANNERS", "PlanContext", "PlanResult", "Planner", "Status", "get_planner", "register"]
