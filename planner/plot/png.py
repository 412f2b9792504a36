"""PNG writing: figures saved as 256-colour palette images (a third of the RGBA size, same look).

The figure is rendered once to raw RGBA (``savefig(format="raw")``: no intermediate PNG to encode
and decode again), quantised by Pillow's fast octree (about 10x faster than median cut, and its
palette compresses better) and written at zlib level 7, where a palette image costs a fifth of
level 9's time for 10 % more bytes. A figure redrawn with other data can keep the pixels of what never
changes (:class:`Stamp`) instead of drawing that text again.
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

COLOURS = 256  # palette size; line plots on white use far fewer distinct colours
COMPRESS_LEVEL = 7
_WHITE_SNAP = 3  # a palette entry this close to white in every channel becomes white exactly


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

    Matplotlib's Agg output is RGBA; quantising it to a 256-colour palette (octree, no dithering,
    so flat areas stay flat and lines keep their colour to within a few levels) writes about a
    third of the bytes, which keeps the committed ``results/`` small. The octree's bucket
    centres put the white background at 254: the entry nearest white is set to white.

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
    buf = io.BytesIO()
    fig.savefig(buf, format="raw", dpi=dpi)
    width, height = (int(v) for v in fig.get_size_inches() * dpi)  # Agg's canvas size at this dpi
    pixels = np.frombuffer(buf.getbuffer(), np.uint8).reshape(height, width, 4)
    for stamp in stamps if dpi == fig.dpi else ():
        stamp.lay(pixels)
    rgb = Image.frombuffer("RGBA", (width, height), pixels, "raw", "RGBA", 0, 1).convert("RGB")
    quantised = rgb.quantize(COLOURS, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    palette = np.asarray(quantised.getpalette(), np.uint8).reshape(-1, 3)
    nearest = int(np.argmin(np.abs(palette.astype(int) - 255).max(axis=1)))
    if np.abs(palette[nearest].astype(int) - 255).max() <= _WHITE_SNAP:
        palette[nearest] = 255
        quantised.putpalette(palette.ravel().tolist())
    quantised.save(path, format="PNG", compress_level=COMPRESS_LEVEL)
    return path
