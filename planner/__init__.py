"""planner: time-optimal, verified trajectories for robot arms.

The flow: problem file -> robot model -> geometric path -> time parameterisation ->
independent verification -> results.
"""

from planner.errors import PlannerError
from planner.problem import Problem, load_problem
from planner.robot import load_robot
from planner.solve import SolveResult, solve
from planner.verify import verify

__all__ = ["PlannerError", "Problem", "SolveResult", "load_problem", "load_robot", "solve", "verify"]
__version__ = "0.1.0"
