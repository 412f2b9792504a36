"""PNG writing: figures saved as 256-colour palette images (a third of the RGBA size, same look)."""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.figure import Figure
from PIL import Image

COLOURS = 256  # palette size; line plots on white use far fewer distinct colours


def save_png(fig: Figure, path: Path | str, dpi: float | None = None) -> Path:
    """Render ``fig`` and write it as a palette PNG at ``path``.

    Matplotlib's Agg output is RGBA; quantising it to a 256-colour palette (median cut, no
    dithering, so flat areas stay flat and lines keep their colour) writes about a third of the
    bytes, which keeps the committed ``results/`` small.

    Args:
        fig: A figure with an Agg canvas.
        path: Output file; its folder is created.
        dpi: Resolution in [dots per inch]; default the figure's.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi if dpi is not None else fig.dpi)
    buf.seek(0)
    with Image.open(buf) as im:
        im.convert("RGB").quantize(COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
            path, format="PNG", optimize=True)
    return path
