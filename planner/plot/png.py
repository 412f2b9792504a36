"""PNG writing: figures saved as 256-colour palette images (a third of the RGBA size, same look).

The figure is rendered once to raw RGBA (``savefig(format="raw")``: no intermediate PNG to encode
and decode again), quantised by Pillow's fast octree (about 10x faster than median cut, and its
palette compresses better) and written at zlib level 7, where a palette image costs a fifth of
level 9's time for 10 % more bytes.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from PIL import Image

COLOURS = 256  # palette size; line plots on white use far fewer distinct colours
COMPRESS_LEVEL = 7
_WHITE_SNAP = 3  # a palette entry this close to white in every channel becomes white exactly


def save_png(fig: Figure, path: Path | str, dpi: float | None = None) -> Path:
    """Render ``fig`` and write it as a palette PNG at ``path``.

    Matplotlib's Agg output is RGBA; quantising it to a 256-colour palette (octree, no dithering,
    so flat areas stay flat and lines keep their colour to within a few levels) writes about a
    third of the bytes, which keeps the committed ``results/`` small. The octree's bucket
    centres put the white background at 254: the entry nearest white is set to white.

    Args:
        fig: A figure with an Agg canvas.
        path: Output file; its folder is created.
        dpi: Resolution in [dots per inch]; default the figure's.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    dpi = fig.dpi if dpi is None else dpi
    buf = io.BytesIO()
    fig.savefig(buf, format="raw", dpi=dpi)
    width, height = (int(v) for v in fig.get_size_inches() * dpi)  # Agg's canvas size at this dpi
    rgb = Image.frombuffer("RGBA", (width, height), buf.getvalue(), "raw", "RGBA", 0, 1).convert("RGB")
    quantised = rgb.quantize(COLOURS, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    palette = np.asarray(quantised.getpalette(), np.uint8).reshape(-1, 3)
    nearest = int(np.argmin(np.abs(palette.astype(int) - 255).max(axis=1)))
    if np.abs(palette[nearest].astype(int) - 255).max() <= _WHITE_SNAP:
        palette[nearest] = 255
        quantised.putpalette(palette.ravel().tolist())
    quantised.save(path, format="PNG", compress_level=COMPRESS_LEVEL)
    return path
