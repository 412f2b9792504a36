"""planner.plot.textcache: texts drawn from kept images against matplotlib's own Agg drawing of them."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.transforms import IdentityTransform

from planner.plot import textcache
from planner.plot.textcache import TextCachingCanvas, TextCachingRenderer, caching_canvas

# (text, x, y [px from the lower left], extra Text properties): left and baseline aligned, unrotated, so that
# the anchor matplotlib hands the renderer is the point given, at a kept phase
EXACT = [
    ("t [s]", 40.25, 30.5, {}),
    ("tool speed $|v|$ [m/s$^2$]", 60.0, 200.75, {}),
    ("m_pint — topp_jerk (4.321 s, NOT feasible)", 20.5, 260.25, {"fontsize": 12, "weight": "bold"}),
    ("−1000", 300.75, 120.0, {"color": "tab:red", "alpha": 0.5}),
]
OTHERS = [  # anchors moved by the alignment and rotation: any phase
    ("tool acceleration $|a|$", 30.3, 40.6, {"rotation": 90, "va": "center"}),
    ("−1000\nline two", 300.1, 60.7, {"color": "0.3", "ha": "right"}),
    ("30° turn", 200.0, 80.25, {"rotation": 30}),
]


def _draw(canvas_type, texts, clip: bool = False) -> np.ndarray:
    fig = Figure(figsize=(4.0, 3.0), dpi=100)
    canvas = canvas_type(fig)
    for s, x, y, kw in texts:
        kw = {"va": "baseline", **kw}
        t = fig.text(x, y, s, transform=IdentityTransform(), **kw)
        if clip:
            box = Rectangle((0, 0), 230, 300, transform=IdentityTransform())
            t.set_clip_path(box)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).astype(int)


@pytest.fixture(autouse=True)
def _empty_cache():
    textcache._IMAGES.clear()
    yield
    textcache._IMAGES.clear()


def test_texts_at_quarter_pixels_are_matplotlibs_pixels():
    """Anchored at quarter pixels (the kept phases), plain, mathtext, bold and translucent texts give
    matplotlib's own pixels, to two levels of blending."""
    ours, theirs = _draw(TextCachingCanvas, EXACT), _draw(FigureCanvasAgg, EXACT)
    assert np.abs(ours - theirs).max() <= 2
    assert (theirs[..., :3] < 250).sum() > 1500  # the texts were drawn
    assert len(textcache._IMAGES) == len(EXACT)


def test_clipped_texts_are_matplotlibs_own():
    """A clipped text is drawn by matplotlib itself (compositing an image would move its cut edge by a pixel)."""
    texts = EXACT + OTHERS
    ours, theirs = _draw(TextCachingCanvas, texts, clip=True), _draw(FigureCanvasAgg, texts, clip=True)
    assert np.array_equal(ours, theirs)
    assert len(textcache._IMAGES) == 0


def test_a_text_is_within_an_eighth_of_a_pixel_of_matplotlibs():
    """At any sub-pixel anchor the ink's centre of mass is where matplotlib puts it, to 1/8 px and rounding."""
    rng = np.random.default_rng(7)
    for k in range(9):
        x, y = 150 + rng.uniform(0, 1), 100 + rng.uniform(0, 1)
        s, _, _, kw = OTHERS[k % len(OTHERS)]
        texts = [(s, x, y, kw)]
        ours, theirs = (255 - _draw(c, texts)[..., 0] for c in (TextCachingCanvas, FigureCanvasAgg))
        rows, cols = np.indices(ours.shape)
        for ink in (ours, theirs):
            assert ink.sum() > 0

        def centre(ink):
            return np.array([(rows * ink).sum(), (cols * ink).sum()]) / ink.sum()

        assert np.abs(centre(ours) - centre(theirs)).max() < 0.125 + 0.02


def test_a_text_is_rendered_once_per_phase():
    """Drawn again, or elsewhere at the same phase, a text reuses its image; another phase adds one."""
    _draw(TextCachingCanvas, [("again", 10.25, 10.5, {})])
    assert len(textcache._IMAGES) == 1
    _draw(TextCachingCanvas, [("again", 10.25, 10.5, {}), ("again", 90.25, 55.5, {})])
    assert len(textcache._IMAGES) == 1
    _draw(TextCachingCanvas, [("again", 10.5, 10.5, {})])
    assert len(textcache._IMAGES) == 2


def test_the_cache_is_bounded(monkeypatch):
    monkeypatch.setattr(textcache, "MAX_TEXTS", 3)
    _draw(TextCachingCanvas, [(f"label {k}", 20.0, 10.0 + 20 * k, {}) for k in range(5)])
    assert len(textcache._IMAGES) == 3


def test_caching_canvas_renders_with_the_caching_renderer():
    fig = Figure(figsize=(2.0, 1.0), dpi=100)
    canvas = caching_canvas(fig)
    assert fig.canvas is canvas and isinstance(canvas.get_renderer(), TextCachingRenderer)
    assert canvas.get_renderer() is canvas.get_renderer()  # one renderer per size, as FigureCanvasAgg
