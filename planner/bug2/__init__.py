"""Bug2 around floor-to-ceiling pillars, from the tool's planar path to the arm's online run.

One concept per module, in the order a Bug2 task uses them:

- :mod:`~planner.bug2.geometry`: lines, arcs and the :class:`Bug2Path` they make, by arc length.
- :mod:`~planner.bug2.plan`: the Bug2 algorithm (Lumelsky & Stepanov) on inflated pillars.
- :mod:`~planner.bug2.clearance`: the arm as capsules, how close it comes to the pillars.
- :mod:`~planner.bug2.motion`: the arm's Bug2 task, rest-to-rest joint paths, the side chosen for
  whole-arm clearance (:func:`bug2_motion`).
- :mod:`~planner.bug2.rounding`: a detour's corners filleted and smoothed for a follower that
  does not stop.
- :mod:`~planner.bug2.online`: the online executor behind the ``ruckig_online`` planner
  (:mod:`planner.timing.ruckig_online` is its thin adapter).

Layering: the package sits with :mod:`planner.paths` (it imports :mod:`planner.robot` and
:mod:`planner.paths`, nothing above), except :mod:`planner.bug2.online`, which runs a timing
controller and so sits with :mod:`planner.timing`. This ``__init__`` does not import
:mod:`~planner.bug2.online`. The verifier never imports this package, and this package never
imports the verifier: its clearance geometry (:mod:`planner.checks.geometry`) is its own.
"""

from __future__ import annotations

from planner.bug2.clearance import ArmClearance, arm_clearance
from planner.bug2.geometry import Arc, Bug2Path, Circle, Corner, Detour, KeyPoint, Line
from planner.bug2.motion import PITCH_CANDIDATES, bug2_motion
from planner.bug2.plan import TURNS, plan_both, plan_bug2

__all__ = ["PITCH_CANDIDATES", "TURNS", "Arc", "ArmClearance", "Bug2Path", "Circle", "Corner", "Detour", "KeyPoint",
           "Line", "arm_clearance", "bug2_motion", "plan_both", "plan_bug2"]
