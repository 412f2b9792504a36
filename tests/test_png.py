"""The palette PNG a figure is written as: white stays exactly white, and every other pixel keeps
matplotlib's own rendering to within a few levels (the few that do not are antialiased edges)."""

from __future__ import annotations

import numpy as np
from PIL import Image

from planner.plot.png import INK_COLOURS, save_png
from planner.plot.style import new_figure


def test_palette_png_keeps_the_rendered_pixels(tmp_path):
    """A figure of many coloured lines, a filled area and text: the PNG has white plus at most
    INK_COLOURS entries, matplotlib's white pixels are white in it, and the others are within 3
    levels on average and 30 at the 99.9th percentile of matplotlib's RGB (as close as an octree of
    256 colours over the whole figure: 2.0 and 24)."""
    fig = new_figure((6.0, 4.0))
    ax = fig.add_subplot()
    t = np.linspace(0.0, 1.0, 400)
    for j in range(8):
        ax.plot(t, np.sin(2 * np.pi * (t + j / 8)), color=f"C{j}", lw=1.2, label=f"q{j + 1}")
    ax.fill_between(t, -0.2, 0.2, color="tab:gray", alpha=0.3)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(r"$\dot{q}$ [rad/s] and some text")
    out = save_png(fig, tmp_path / "f.png")
    fig.canvas.draw()
    reference = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].astype(int)
    written = Image.open(out)
    assert written.mode == "P" and len(written.getcolors(256)) <= INK_COLOURS + 1
    rgb = np.asarray(written.convert("RGB")).astype(int)
    assert rgb.shape == reference.shape
    white = (reference == 255).all(axis=2)
    assert (rgb[white] == 255).all()
    error = np.abs(rgb - reference).max(axis=2)[~white]
    assert error.mean() < 3.0 and np.percentile(error, 99.9) <= 30
