"""Figures: the only package that imports matplotlib (Agg backend, files only).

The modules that work out what a figure shows from the samples (:mod:`~planner.plot.envelope`,
:mod:`~planner.plot.joint_panels`) use numpy only; the drawing modules import matplotlib.
"""

DPI = 110  # [dots per inch] of the trajectory, tool-path and comparison figures
