"""planner: time-optimal, verified trajectories for robot arms."""

from planner.errors import PlannerError
from planner.robot import load_robot

__all__ = ["PlannerError", "load_robot"]
__version__ = "0.1.0"
