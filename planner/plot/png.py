"""PNG writing: figures saved as 128-colour palette images (a third of the RGBA size, same look).

The figure is rendered once to RGBA (its Agg canvas' own buffer: no intermediate PNG to encode
and decode again), quantised to white and the fast octree (Pillow's; about 10x faster than median
cut, and its palette compresses better) of the pixels that are not white, and written at zlib
level 7, where a palette image costs a fifth of level 9's time for 10 % more bytes. A figure
redrawn with other data can keep the pixels of what never changes (:class:`Stamp`) instead of
drawing that text again.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

INK_COLOURS = 127  # palette entries for the pixels that are not white (white has its own): the bytes of
# 256 entries over the whole figure, a fifth of their error
COMPRESS_LEVEL = 7
_WHITE = 0xFFFFFFFF  # an opaque white RGBA pixel as one 32-bit word


@dataclass(frozen=True)
class Stamp:
    """A block of a figure's pixels drawn once (text that never changes: axis labels, a legend), laid
    over each later rendering by darkening: the darker of the two in each channel, which is the stamp
    where the rendering is white and the rendering where the stamp is, so that the block needs no
    alpha and neither hides the other.

    Attributes:
        row, col: The block's top-left pixel (row 0 at the top).
        rgb: Its pixels. Shape (h, w, 3), uint8.
    """

    row: int
    col: int
    rgb: np.ndarray

    @classmethod
    def of(cls, fig: Figure, artist: Artist) -> Stamp:
        """The pixels under ``artist``'s extent (and a pixel around it) in ``fig``'s last rendering."""
        canvas = cast(FigureCanvasAgg, fig.canvas)
        renderer = canvas.get_renderer()
        box = artist.get_window_extent(renderer)
        height, width = int(renderer.height), int(renderer.width)
        top, bottom = max(0, math.floor(height - box.y1) - 1), min(height, math.ceil(height - box.y0) + 1)
        left, right = max(0, math.floor(box.x0) - 1), min(width, math.ceil(box.x1) + 1)
        pixels = np.asarray(canvas.buffer_rgba())
        return cls(top, left, pixels[top:bottom, left:right, :3].copy())

    def lay(self, pixels: np.ndarray) -> None:
        """Darken ``pixels`` (shape (H, W, 3 or 4), uint8, written in place) with the stamp."""
        h, w = self.rgb.shape[:2]
        block = pixels[self.row:self.row + h, self.col:self.col + w, :3]
        np.minimum(block, self.rgb, out=block)


def save_png(fig: Figure, path: Path | str, dpi: float | None = None, stamps: Sequence[Stamp] = ()) -> Path:
    """Render ``fig`` and write it as a palette PNG at ``path``.

    Matplotlib's Agg output is RGBA; quantising it to a palette (:func:`_quantised`: no dithering,
    so flat areas stay flat and lines keep their colour to within a few levels) writes about a
    third of the bytes, which keeps the committed ``results/`` small.

    Args:
        fig: A figure with an Agg canvas.
        path: Output file; its folder is created.
        dpi: Resolution in [dots per inch]; default the figure's.
        stamps: Pixels drawn once and kept (:class:`Stamp`), laid over the rendered figure (at the
            figure's own dpi only).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    dpi = fig.dpi if dpi is None else dpi
    if dpi == fig.dpi:  # what savefig does at the figure's own dpi, without copying the pixels out
        canvas = cast(FigureCanvasAgg, fig.canvas)
        canvas.draw()
        pixels = np.asarray(canvas.buffer_rgba())
    else:
        buf = io.BytesIO()
        fig.savefig(buf, format="raw", dpi=dpi)
        width, height = (int(v) for v in fig.get_size_inches() * dpi)  # Agg's canvas size at this dpi
        pixels = np.frombuffer(buf.getbuffer(), np.uint8).reshape(height, width, 4)
    for stamp in stamps if dpi == fig.dpi else ():
        stamp.lay(pixels)
    quantised = _quantised(pixels)
    quantised.save(path, format="PNG", compress_level=COMPRESS_LEVEL)
    return path


def _quantised(pixels: np.ndarray) -> Image.Image:
    """The palette image of ``pixels`` (shape (H, W, 4), uint8, opaque): white exactly, and the other
    pixels' :data:`INK_COLOURS` octree colours, each pixel mapped to its nearest entry.

    A figure is mostly white: the palette is worked out from the pixels that are not (a tenth of them),
    which is cheaper and closer to them than an octree of the whole figure (which put white at 254,
    and the figure's pixels 1.1 levels off their own on average: these, 0.2), and only those pixels
    are mapped to it (Pillow's mapping to a given palette: each to its nearest entry)."""
    height, width = pixels.shape[:2]
    words = np.ascontiguousarray(pixels).view(np.uint32).ravel()
    inked = words != _WHITE
    ink = words[inked]
    palette: list[int] = []
    index = np.zeros(len(words), np.uint8)
    if len(ink):
        inks = Image.frombuffer("RGBA", (len(ink), 1), ink, "raw", "RGBA", 0, 1).convert("RGB")
        octree = inks.quantize(INK_COLOURS, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
        entries = np.asarray(octree.getpalette(), np.uint8).reshape(-1, 3)
        used = sorted(cast(int, i) for _, i in octree.getcolors(256) or ())  # the rest are unset (black)
        palette = entries[used].ravel().tolist()
        holder = Image.new("P", (1, 1))
        holder.putpalette(palette + [255, 255, 255])
        index[:] = len(used)  # white
        index[inked] = np.asarray(inks.quantize(palette=holder, dither=Image.Dither.NONE)).ravel()
    image = Image.frombuffer("P", (width, height), index, "raw", "P", 0, 1)
    image.putpalette(palette + [255, 255, 255])
    return image
