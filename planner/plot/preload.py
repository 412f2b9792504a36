"""Imported by the figure workers' fork server (:class:`planner.batch_figures.FigurePool`), once: importing
it loads the drawing modules and draws an empty joint figure, so that every worker forked from the server
starts with matplotlib imported and its font lookups, mathtext parser and tick machinery warm."""

from planner.plot.jobs import warm_up

warm_up()
