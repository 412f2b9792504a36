"""An axis' tick labels as pixels kept per text, instead of text laid out and rendered at every drawing.

A joint figure's ten axes cost about half of its drawing: matplotlib lays out, renders and measures
every tick label as its own text artist, and the axis places its label by their extents.
:class:`TickLabels` is one artist per axis that draws the same labels (the axis' own formatter at the
ticks :class:`~planner.plot.gridlines.TickLayer` draws, in the font, colour, alignment and place of
the axis' first tick label) from RGBA images of the label rendered once per text and sub-pixel
phase: a label of the same text at the same phase is the same pixels. The phase is kept to a
quarter pixel, so that a label lies within an eighth of a pixel of where matplotlib would draw it.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import cast

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axis import Axis, XAxis
from matplotlib.backend_bases import RendererBase
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.text import Text
from matplotlib.transforms import IdentityTransform

PHASES = 4  # sub-pixel positions per pixel a label's image is rendered at
_MARGIN = 3  # [px] around a label's extent in its image


class TickLabels(Artist):
    """The major tick labels of ``axis``, drawn as kept images (set them with :meth:`set_ticks`).

    The axis itself is then hidden by its owner. Where the formatter needs an offset or a scale
    ("1e3", "+1.57"), :meth:`set_ticks` reports it and the owner lets the axis draw its own labels.

    Args:
        axis: The axis whose labels these are (its formatter, its first tick label's style and place).
    """

    zorder = 2.5  # where the axis draws its labels

    def __init__(self, axis: Axis):
        super().__init__()
        self.axis = axis
        self.set_clip_on(False)
        self._ticks: list[tuple[float, str]] = []

    def set_ticks(self, locs: np.ndarray) -> bool:
        """Label the ticks at ``locs`` (data coordinates) as the axis' formatter would; False (and no
        labels) when the formatter wants an offset text, which these labels do not draw."""
        formatter = self.axis.get_major_formatter()
        texts = formatter.format_ticks(list(locs))
        if formatter.get_offset():
            self._ticks = []
            return False
        self._ticks = [(float(v), s) for v, s in zip(locs, texts) if s]
        self.stale = True
        return True

    @property
    def texts(self) -> list[str]:
        """The labels drawn, in tick order."""
        return [s for _, s in self._ticks]

    def draw(self, renderer: RendererBase) -> None:
        """Lay each label's kept image at its tick (``renderer`` is a figure's Agg renderer)."""
        if not self.get_visible() or not self._ticks:
            return
        template = self.axis.get_major_ticks(1)[0].label1  # its visibility is the axis' (tick_params), not ours
        style = (template.get_fontproperties(), to_rgba(template.get_color()), template.get_horizontalalignment(),
                 template.get_verticalalignment(), float(template.get_rotation()))
        along_x = isinstance(self.axis, XAxis)
        anchors = template.get_transform().transform([(v, 0.0) if along_x else (0.0, v) for v, _ in self._ticks])
        dpi = cast(float, renderer.points_to_pixels(72.0))  # [dots per inch] the renderer's
        gc = renderer.new_gc()
        for (x, y), (_, text) in zip(anchors, self._ticks):
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            col, row = math.floor(x), math.floor(y)
            phase_x, phase_y = round((x - col) * PHASES), round((y - row) * PHASES)
            image, left, bottom = _label_image(text, *style, phase_x, phase_y, dpi)
            if image.size:
                renderer.draw_image(gc, col + left, row + bottom, image)
        gc.restore()
        self.stale = False


@lru_cache(maxsize=4096)
def _label_image(text: str, font: FontProperties, colour, ha: str, va: str, rotation: float, phase_x: int,
                 phase_y: int, dpi: float) -> tuple[np.ndarray, int, int]:
    """The RGBA pixels (rows bottom up) of ``text`` drawn by matplotlib with its anchor at (``phase_x``,
    ``phase_y``) / :data:`PHASES` [px], and their lower-left corner relative to that anchor's pixel
    (x right, y up)."""
    label = Text(0.0, 0.0, text, fontproperties=font, color=colour, ha=ha, va=va, rotation=rotation,
                 transform=IdentityTransform())
    label.set_figure(_scratch(dpi))  # its dpi sizes the text
    probe = RendererAgg(1, 1, dpi)
    box = label.get_window_extent(probe, dpi=dpi)
    width = math.ceil(box.width) + 2 * _MARGIN + 2
    height = math.ceil(box.height) + 2 * _MARGIN + 2
    col, row = _MARGIN + 1 - math.floor(box.x0), _MARGIN + 1 - math.floor(box.y0)  # the anchor's pixel
    label.set_position((col + phase_x / PHASES, row + phase_y / PHASES))
    canvas = RendererAgg(width, height, dpi)
    label.draw(canvas)
    pixels = np.asarray(canvas.buffer_rgba())
    rows, cols = np.nonzero(pixels[:, :, 3])
    if not len(rows):
        return np.zeros((0, 0, 4), np.uint8), 0, 0
    top, bottom, left, right = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    image = pixels[top:bottom, left:right][::-1].copy()  # draw_image takes rows bottom up
    return image, int(left - col), int(height - bottom - row)



@lru_cache(maxsize=8)
def _scratch(dpi: float) -> Figure:
    """A figure at ``dpi`` for labels to be laid out in (never drawn)."""
    return Figure(dpi=dpi)


__all__ = ["PHASES", "TickLabels"]
