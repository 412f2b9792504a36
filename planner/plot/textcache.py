"""An Agg canvas whose renderer keeps the pixels of each text it draws, per text and sub-pixel phase.

Matplotlib 3.11's Agg renderer lays out and renders every text glyph by glyph, in Python, each
time a figure is drawn: a fifth of a tool-path or comparison figure's cost, for texts (tick
labels, axis labels, legends, titles) that recur from figure to figure. :class:`TextCachingRenderer`
renders a text once per font, colour, angle and sub-pixel phase into an image of its own, with
matplotlib's own ``draw_text``, and lays that image on the canvas afterwards. The phase is kept to
a quarter pixel (:data:`PHASES`): a text lies within an eighth of a pixel of where matplotlib would
draw it, the same pixels otherwise (to a level or two of blending). Clipped text (whose edge an
image's compositing would place a pixel apart from matplotlib's), TeX text, and text with font
features or a language set are drawn by matplotlib as before.

:func:`caching_canvas` puts a figure on such a canvas; :func:`planner.plot.style.new_figure` does it
for every figure planner draws.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np
from matplotlib.backend_bases import GraphicsContextBase
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.text import Text

PHASES = 4  # sub-pixel positions per pixel a text's image is rendered at
MAX_TEXTS = 4096  # images kept per process (the least recently used go first)
_MARGIN = 4  # [px] around a text's extent in its image

_Entry = tuple[np.ndarray, int, int] | None  # RGBA rows bottom up; column and bottom-row offsets from the anchor
_IMAGES: OrderedDict[tuple, _Entry] = OrderedDict()


class TextCachingRenderer(RendererAgg):
    """:class:`~matplotlib.backends.backend_agg.RendererAgg` drawing each text from a kept image (see the module)."""

    def draw_text(self, gc: GraphicsContextBase, x: float, y: float, s: str, prop: FontProperties, angle: float,
                  ismath: bool | str = False, mtext: Text | None = None) -> None:
        """Draw ``s`` with its anchor at (x, y) [px] (y downwards, as Agg's ``draw_text`` takes it)."""
        clipped = gc.get_clip_rectangle() is not None or gc.get_clip_path()[0] is not None
        if clipped or ismath == "TeX" or (mtext is not None and (mtext.get_fontfeatures() or mtext.get_language())):
            super().draw_text(gc, x, y, s, prop, angle, ismath, mtext)
            return
        col, row = math.floor(x), math.floor(y)
        phase_x, phase_y = round((x - col) * PHASES), round((y - row) * PHASES)
        key = (s, _font_key(prop), float(angle), bool(ismath), tuple(gc.get_rgb()), gc.get_alpha(),
               gc.get_forced_alpha(), gc.get_antialiased(), phase_x, phase_y, self.dpi)
        if key in _IMAGES:
            _IMAGES.move_to_end(key)
            entry = _IMAGES[key]
        else:
            entry = _IMAGES[key] = self._render(gc, s, prop, angle, ismath, mtext, phase_x, phase_y)
            if len(_IMAGES) > MAX_TEXTS:
                _IMAGES.popitem(last=False)
        if entry is not None:
            image, dx, bottom = entry
            # draw_image takes the image's lower-left corner as distances from the canvas' left and bottom
            self.draw_image(gc, col + dx, self.height - (row + bottom), image)

    def _render(self, gc, s, prop, angle, ismath, mtext, phase_x: int, phase_y: int) -> _Entry:
        """``s`` drawn by matplotlib alone, its anchor at the phase, cropped to its pixels; None if it has none."""
        w, h, d = self.get_text_width_height_descent(s, prop, ismath)
        if float(angle) % 360 == 0:  # the text runs right from its anchor, within h + d above and below it
            up = math.ceil(h + d) + _MARGIN
            ax, ay, width, height = _MARGIN + 1, up, math.ceil(w) + 2 * _MARGIN + 2, 2 * up + 1
        else:  # no pixel of the text lies farther from its anchor than its diagonal
            reach = math.ceil(math.hypot(w, h + d)) + _MARGIN
            ax = ay = reach
            width = height = 2 * reach + 2
        scratch = RendererAgg(width, height, self.dpi)
        sgc = scratch.new_gc()
        sgc.copy_properties(gc)
        sgc.set_clip_rectangle(None)
        sgc.set_clip_path(None)
        RendererAgg.draw_text(scratch, sgc, ax + phase_x / PHASES, ay + phase_y / PHASES, s, prop, angle, ismath,
                              mtext)
        sgc.restore()
        pixels = np.asarray(scratch.buffer_rgba())
        ink = pixels[:, :, 3] > 0
        rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
        if not len(rows):
            return None
        top, end, left, right = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
        # a scratch pixel (r, c) lands on the canvas' (r + row - ay, c + col - ax): glyph positions shift by
        # whole pixels with the anchor's pixel
        return pixels[top:end, left:right][::-1].copy(), int(left - ax), int(end - ay)


class TextCachingCanvas(FigureCanvasAgg):
    """:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg` drawing with a :class:`TextCachingRenderer`."""

    def get_renderer(self) -> RendererAgg:
        w, h = self.get_width_height(physical=True)
        key = w, h, self.figure.dpi
        if self._lastKey != key:  # as FigureCanvasAgg: a renderer per size and dpi
            self.renderer = TextCachingRenderer(w, h, self.figure.dpi)
            self._lastKey = key  # type: ignore[assignment]  # FigureCanvasAgg's key (typed None there)
        return self.renderer


def caching_canvas(fig: Figure) -> TextCachingCanvas:
    """Put ``fig`` on a new :class:`TextCachingCanvas` (replacing its canvas) and return it."""
    return TextCachingCanvas(fig)


def _font_key(prop) -> tuple:
    """What of a FontProperties decides its glyphs (it is mutable: its values, not the object, key the images)."""
    return (tuple(prop.get_family()), prop.get_style(), prop.get_variant(), prop.get_weight(), prop.get_stretch(),
            prop.get_size_in_points(), prop.get_file(), prop.get_math_fontfamily())


__all__ = ["MAX_TEXTS", "PHASES", "TextCachingCanvas", "TextCachingRenderer", "caching_canvas"]
