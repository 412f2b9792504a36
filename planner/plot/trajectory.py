"""Figures of planned trajectories and of planner comparisons, by their historical import path.

* :func:`plot_joints` (:mod:`planner.plot.joints`): q, q_dot, q_ddot, q_dddot and tau against
  time, with the limits.
* :func:`plot_tool_path` (:mod:`planner.plot.tool_path`): the end-effector paths in 3-D and in
  their widest 2-D view, with waypoints, a reference path and the pillars.
* :func:`plot_comparison`, :func:`plot_overview` (:mod:`planner.plot.comparison`): one problem's
  durations per planner against the baseline; speed-up over the baseline per problem and planner.

Every function draws on a :class:`~matplotlib.figure.Figure` with the Agg canvas (no pyplot, no
global state), writes a PNG and returns its path. A planner keeps its colour in every figure.
"""

from planner.plot.comparison import plot_comparison, plot_overview
from planner.plot.joints import plot_joints
from planner.plot.style import planner_colour
from planner.plot.tool_path import plot_tool_path

__all__ = ["plot_comparison", "plot_joints", "plot_overview", "plot_tool_path", "planner_colour"]
