"""Task kinds: what a problem asks of the robot, and the :class:`~planner.tasks.base.Setup` it is worked out into."""

from planner.tasks.base import Setup

__all__ = ["Setup"]
