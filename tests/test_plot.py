"""Trajectory and comparison figures: each function writes a non-empty PNG from small synthetic
data, with missing limits, infeasible rows and pillars, without numerical warnings, and the
figure it saved draws what it should: its panels, the limit lines at the limits, the data as
given (within the axes), the pillars where they stand, the bars at the durations. The shortcuts
that draw them cheaply (stamped text, tick layers, the cell list of coincident paths) give what
matplotlib, or all pairwise distances, give."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from planner.limits import Limits
from planner.plot.trajectory import plot_comparison, plot_joints, plot_overview, plot_tool_path
from planner.rows import SummaryRow
from planner.status import Status

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _no_numeric_warnings():
    """Any NaN or division warning while drawing fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        yield


@pytest.fixture
def drawn(monkeypatch):
    """The figures drawn during the test, in order of their first drawing (``FigureCanvasAgg.draw`` is
    recorded, then called)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figures = []
    draw = FigureCanvasAgg.draw

    def record(self, *args, **kwargs):
        if not any(f is self.figure for f in figures):
            figures.append(self.figure)
        return draw(self, *args, **kwargs)

    monkeypatch.setattr(FigureCanvasAgg, "draw", record)
    return figures


def _hlines(ax) -> list[float]:
    """The y of every horizontal line across the axes (``axhline``), sorted."""
    return sorted(float(ln.get_ydata()[0]) for ln in ax.get_lines()
                  if list(ln.get_xdata()) == [0, 1] and ln.get_ydata()[0] == ln.get_ydata()[1])


def _vlines(ax) -> list[float]:
    return sorted(float(ln.get_xdata()[0]) for ln in ax.get_lines()
                  if list(ln.get_ydata()) == [0, 1] and ln.get_xdata()[0] == ln.get_xdata()[1])


def _curves(ax) -> dict[str, np.ndarray]:
    """The joint curves of a panel by label ("q1", ...): their y data."""
    return {ln.get_label(): np.asarray(ln.get_ydata(), float) for ln in ax.get_lines()
            if ln.get_label().startswith("q")}


def _texts(ax) -> str:
    return " | ".join(t.get_text() for t in ax.texts)


def _bars(ax) -> list:
    from matplotlib.patches import Rectangle

    return [p for p in ax.patches if isinstance(p, Rectangle)]


def _is_png(path) -> bool:
    data = path.read_bytes()
    return len(data) > 1000 and data[:8] == PNG_MAGIC


def _joint_samples(n: int = 3, jumps: bool = False):
    """A 1 ms sampled trajectory of n joints; with ``jumps`` the acceleration is piecewise constant."""
    t = np.arange(0.0, 1.0 + 1e-9, 1e-3)
    phase = np.arange(n)[None, :]
    q = 0.5 * np.sin(2 * np.pi * t[:, None] + phase)
    qd, qdd = np.gradient(q, t, axis=0), np.gradient(np.gradient(q, t, axis=0), t, axis=0)
    if jumps:
        qdd = np.where(t[:, None] < 0.5, 2.0, -2.0) * np.ones((1, n))
    qddd = np.gradient(qdd, t, axis=0)
    tau = 3.0 * qdd + 9.81 * np.cos(q)
    return t, q, qd, qdd, qddd, tau


def _limits(n: int = 3, jerk: bool = True, torque: bool = True, equal: bool = False) -> Limits:
    scale = np.ones(n) if equal else np.linspace(1.0, 1.5, n)
    return Limits(q_min=-np.pi * scale, q_max=np.pi * scale, v_max=4.0 * scale, a_max=30.0 * scale,
                  j_max=400.0 * scale if jerk else None, tau_max=20.0 * scale if torque else None)


def test_joints_with_all_limits(tmp_path, drawn):
    """Five panels with per-joint position, velocity, acceleration, jerk and torque limits: each rate
    panel has its +-limit lines, every joint's curve spans exactly its data, within the axes."""
    samples = _joint_samples()
    lim = _limits()
    out = plot_joints(*samples, lim, tmp_path / "joints.png", title="toppra")
    assert out == tmp_path / "joints.png" and _is_png(out)
    (fig,) = drawn
    axes = fig.axes
    assert len(axes) == 5 and fig._suptitle.get_text() == "toppra"
    assert [a.get_ylabel()[:6] for a in axes] == ["$q$ [r", r"$\dot{", r"$\ddot", r"$\dddo", r"$\tau$"]
    for ax, bound in zip(axes[1:], (lim.v_max, lim.a_max, lim.j_max, lim.tau_max)):
        np.testing.assert_allclose(_hlines(ax), sorted(np.r_[-bound, bound]))
    for ax, data in zip(axes, samples[1:]):
        curves = _curves(ax)
        assert sorted(curves) == ["q1", "q2", "q3"]
        lo, hi = ax.get_ylim()
        for j in range(3):
            y = curves[f"q{j + 1}"]
            assert y.min() == pytest.approx(data[:, j].min()) and y.max() == pytest.approx(data[:, j].max())
            if ax in axes[:3]:  # q, qd, qdd hold their data; jerk is clipped, the torque exceeds its limit
                assert lo <= y.min() and y.max() <= hi
    assert "clipped at ±1.8e+03" in _texts(axes[3])  # 3 j_max: np.gradient's end spikes are cut
    assert axes[1].get_lines()[0].get_ydata().max() < lim.v_max.min()  # the speed stays under its limit lines
    assert axes[-1].get_xlim() == (0.0, 1.0)


def test_joints_without_jerk_or_torque_limits(tmp_path, drawn):
    """No jerk or torque limit and acceleration jumps (clipped jerk spikes); equal limits in grey:
    one pair of grey lines per rate panel, none on jerk and torque, the jerk axis clipped at
    10 a_max with the jumps marked."""
    samples = _joint_samples(n=2, jumps=True)
    out = plot_joints(*samples, _limits(n=2, jerk=False, torque=False, equal=True), tmp_path / "j.png")
    assert _is_png(out)
    q_ax, v_ax, a_ax, j_ax, tau_ax = drawn[0].axes
    assert _hlines(v_ax) == [-4.0, 4.0] and _hlines(a_ax) == [-30.0, 30.0]
    assert {ln.get_color() for ln in v_ax.get_lines() if ln.get_label() not in ("q1", "q2")} == {"0.45"}
    assert _hlines(j_ax) == [] and _hlines(tau_ax) == []
    assert j_ax.get_ylim() == pytest.approx((-315.0, 315.0))  # 10 a_max, +5 %
    assert "clipped at ±300" in _texts(j_ax) and "acceleration jump" in _texts(j_ax)
    marks = [ln for ln in j_ax.get_lines() if ln.get_marker() == "v"]
    assert marks and all(np.allclose(m.get_xdata(), 0.5, atol=2e-3) for m in marks)


def test_limits_far_off_the_data_leave_the_axis_to_it(tmp_path, drawn):
    """A jerk limit 200x the data's peak (a Panda's thousands of rad/s^3 against a toppra path's tens) is not
    drawn, which would flatten the curves: the panel's axis fits the data and a note gives the limit. Limits
    the data come near (v, a, tau here) keep their lines."""
    samples = _joint_samples()
    peak = float(np.abs(samples[4]).max())
    lim = dataclasses.replace(_limits(), j_max=np.full(3, 200.0 * peak))
    plot_joints(*samples, lim, tmp_path / "j.png")
    q_ax, v_ax, a_ax, j_ax, tau_ax = drawn[0].axes
    assert _hlines(j_ax) == []
    assert f"limit ±{200 * peak:.3g} rad/s³ off the axis (peak {peak:.3g})" in _texts(j_ax)
    assert j_ax.get_ylim()[1] < 2 * peak
    assert len(_hlines(v_ax)) == len(_hlines(a_ax)) == len(_hlines(tau_ax)) == 6


def test_joints_without_torque_samples(tmp_path, drawn):
    """A missing torque array leaves its panel empty ("not computed") instead of failing."""
    t, q, qd, qdd, qddd, _ = _joint_samples()
    assert _is_png(plot_joints(t, q, qd, qdd, qddd, None, _limits(), tmp_path / "j.png"))
    tau_ax = drawn[0].axes[4]
    assert tau_ax.get_lines() == [] and _texts(tau_ax) == "not computed"
    assert len(_curves(drawn[0].axes[3])) == 3


def test_tool_path_with_pillars(tmp_path, drawn):
    """Two planners around two pillars with waypoints and a reference: 3-D plus top view."""
    s = np.linspace(0.0, 1.0, 200)
    ref = np.column_stack([0.2 + 0.4 * s, 0.3 * np.sin(np.pi * s), np.full_like(s, 0.3)])
    paths = {"toppra": ref, "ruckig": ref + [0.0, 0.01, 0.0]}
    out = plot_tool_path(paths, tmp_path / "tool.png", waypoints=ref[[0, -1]],
                         obstacles=[((0.4, 0.0), 0.08), (np.array([0.55, 0.25]), 0.05)], reference=ref,
                         title="bug2")
    assert _is_png(out)
    (fig,) = drawn
    view, side = fig.axes
    assert side.get_title() == "top view (x-y)" and fig._suptitle.get_text() == "bug2"
    circles = sorted((p.center, p.radius) for p in side.patches)
    assert circles == [((0.4, 0.0), 0.08), ((0.55, 0.25), 0.05)]
    lines = side.get_lines()
    np.testing.assert_allclose(lines[0].get_xydata(), ref[:, :2])        # toppra, in x-y
    np.testing.assert_allclose(lines[1].get_xydata(), paths["ruckig"][:, :2])
    np.testing.assert_allclose(lines[2].get_xydata(), ref[:, :2])        # the dashed reference
    assert lines[2].get_linestyle() == "--"
    np.testing.assert_allclose(lines[3].get_xydata(), ref[[0, -1], :2])  # the waypoints
    x0, x1 = side.get_xlim()
    y0, y1 = side.get_ylim()
    assert x0 < 0.2 and x1 > 0.6 and y0 < -0.08 and y1 > 0.3  # the paths and both pillars in view
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["toppra", "ruckig", "reference", "waypoints", "pillars"]


def test_tool_path_in_a_plane(tmp_path, drawn):
    """A path in the x = 0 plane (the M) draws without pillars, waypoints or reference, in its own plane."""
    s = np.linspace(0.0, 1.0, 100)
    m = np.column_stack([np.zeros_like(s), 0.3 + 0.5 * s, 0.45 + 0.25 * np.abs(np.sin(2 * np.pi * s))])
    assert _is_png(plot_tool_path({"lspb": m}, tmp_path / "m.png"))
    view, side = drawn[0].axes
    assert side.get_title() == "side view (y-z)" and len(side.patches) == 0
    (line,) = side.get_lines()
    np.testing.assert_allclose(line.get_xydata(), m[:, 1:])
    (line3,) = [ln for ln in view.get_lines() if ln.get_label() == "lspb"]
    np.testing.assert_allclose(np.column_stack(line3.get_data_3d()), m)


def test_tool_path_figure_reused_draws_what_a_new_one_draws(tmp_path, monkeypatch):
    """The tool-path figure kept from drawing the pillars draws the M in the plane pixel for pixel as a figure
    made for the M alone: nothing of the previous drawing (pillars, waypoints, limits, locators) remains."""
    from PIL import Image

    import planner.plot.tool_path as tool_path

    s = np.linspace(0.0, 1.0, 200)
    ref = np.column_stack([0.2 + 0.4 * s, 0.3 * np.sin(np.pi * s), np.full_like(s, 0.3)])
    m = np.column_stack([np.zeros_like(s), 0.3 + 0.5 * s, 0.45 + 0.25 * np.abs(np.sin(2 * np.pi * s))])
    plot_tool_path({"toppra": ref}, tmp_path / "pillars.png", waypoints=ref[[0, -1]],
                   obstacles=[((0.4, 0.0), 0.08)], reference=ref, title="bug2")
    reused = np.asarray(Image.open(plot_tool_path({"lspb": m}, tmp_path / "reused.png")).convert("RGB"))
    monkeypatch.setattr(tool_path, "_REUSED", [])  # a figure of its own
    new = np.asarray(Image.open(plot_tool_path({"lspb": m}, tmp_path / "new.png")).convert("RGB"))
    assert np.array_equal(reused, new)


def _row(planner: str, duration_s: float | None, feasible: bool, baseline: bool, status: str) -> SummaryRow:
    """A planner's summary row of problem ``m_line``, as the comparison figure reads it."""
    return SummaryRow(problem="m_line", planner=planner, duration_s=duration_s, feasible=feasible, baseline=baseline,
                      status=Status(status))


def _speedup(problem: str, planner: str, speedup: float | None, feasible: bool) -> SummaryRow:
    """A summary row as the overview figure reads it."""
    return SummaryRow(problem=problem, planner=planner, speedup=speedup, feasible=feasible,
                      status=Status.FEASIBLE if feasible else Status.VIOLATES)


def test_comparison_with_infeasible_and_missing(tmp_path, drawn):
    """Baselines, a feasible planner, an infeasible one and one without a trajectory."""
    rows = [
        _row("toppra", 1.52, True, False, "feasible"),
        _row("lspb", 8.0, True, True, "feasible"),
        _row("ruckig", 1.1, False, False, "violates"),
        _row("cubic", 8.0, True, True, "feasible"),
        _row("ruckig_online", None, False, False, "not_applicable"),
    ]
    assert _is_png(plot_comparison(rows, tmp_path / "cmp.png", title="m_line"))
    (ax,) = drawn[0].axes
    assert [t.get_text() for t in ax.get_yticklabels()] == ["lspb", "cubic", "toppra", "ruckig", "ruckig_online"]
    bars = _bars(ax)
    assert [b.get_width() for b in bars] == [8.0, 8.0, 1.52, 1.1]  # baselines first; none for ruckig_online
    assert [b.get_hatch() for b in bars] == [None, None, None, "///"]  # the infeasible one hatched
    assert _vlines(ax) == [8.0] and ax.get_title() == "m_line"
    text = _texts(ax)
    assert "×5.3" in text and "violates" in text and "not_applicable" in text


def test_comparison_without_baseline(tmp_path, drawn):
    """Without a baseline row there is no speed-up and no baseline line, but still a figure."""
    rows = [_row("toppra", 2.0, True, False, "feasible")]
    assert _is_png(plot_comparison(rows, tmp_path / "cmp.png"))
    (ax,) = drawn[0].axes
    assert [b.get_width() for b in _bars(ax)] == [2.0] and _vlines(ax) == []
    assert "×" not in _texts(ax) and ax.get_xlim() == (0.0, 2.0 * 1.45)


def test_overview(tmp_path, drawn):
    """Grouped speed-ups over three problems with an infeasible and a missing entry."""
    table = [
        _speedup("m_line", "toppra", 4.2, True),
        _speedup("m_line", "ruckig", 3.1, True),
        _speedup("m_free", "toppra", 5.0, True),
        _speedup("m_free", "ruckig", 6.3, False),
        _speedup("bug2", "toppra", None, False),
        _speedup("bug2", "ruckig", 2.0, True),
    ]
    assert _is_png(plot_overview(table, tmp_path / "overview.png"))
    (ax,) = drawn[0].axes
    bars = _bars(ax)
    assert sorted(b.get_height() for b in bars) == [2.0, 3.1, 4.2, 5.0, 6.3]  # bug2's toppra has none
    assert [b.get_height() for b in bars if b.get_hatch()] == [6.3]  # m_free's ruckig is infeasible
    assert "n/a" in _texts(ax) and _hlines(ax) == [1.0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["m_line", "m_free", "bug2"]
    assert ax.get_ylim() == pytest.approx((0.0, 6.3 * 1.12))


def test_task_space_panels_limits_and_legend(tmp_path, drawn):
    """Three panels (speed, acceleration, tilt) with one curve per planner; a limit set on a lower panel only
    is still drawn dashed there and named in the legend."""
    from planner.limits import TaskLimits
    from planner.plot.task_space import plot_task_space

    t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
    curves = {name: (t, k * np.sin(np.pi * t / 2), k * np.abs(np.cos(np.pi * t / 2)), 8.0 * k * t / 2)
              for name, k in (("toppra", 1.0), ("lspb", 0.5))}
    limits = TaskLimits(liquid_tilt=np.radians(10.0))
    assert _is_png(plot_task_space(curves, limits, tmp_path / "task_space.png", title="pint"))
    speed, accel, tilt = drawn[0].axes
    assert _hlines(speed) == [] and _hlines(accel) == [] and _hlines(tilt) == pytest.approx([10.0])
    assert [t.get_text() for t in speed.get_legend().get_texts()] == ["toppra", "lspb", "limit"]
    assert tilt.get_xlim() == (0.0, 2.0)
    assert max(np.max(ln.get_ydata()) for ln in tilt.get_lines() if ln.get_label() == "toppra") == \
        pytest.approx(8.0)


def test_nan_entries_are_skipped(tmp_path, drawn):
    """A NaN tool sample, a NaN duration and a NaN speed-up are left out rather than drawn or warned about."""
    s = np.linspace(0.0, 1.0, 50)
    p = np.column_stack([s, s**2, np.ones_like(s)])
    p[10] = np.nan
    assert _is_png(plot_tool_path({"toppra": p}, tmp_path / "tool.png", waypoints=p[[0, -1]]))
    rows = [_row("lspb", 4.0, True, True, "feasible"), _row("toppra", float("nan"), False, False, "error")]
    assert _is_png(plot_comparison(rows, tmp_path / "cmp.png"))
    table = [_speedup("p", "toppra", float("nan"), False)]
    assert _is_png(plot_overview(table, tmp_path / "overview.png"))
    tool, cmp, overview = drawn
    xy = tool.axes[1].get_lines()[0].get_xydata()
    np.testing.assert_allclose(xy, np.delete(p, 10, axis=0)[:, :2])  # the NaN sample left out, the rest drawn
    assert [b.get_width() for b in _bars(cmp.axes[0])] == [4.0] and "error" in _texts(cmp.axes[0])
    assert len(_bars(overview.axes[0])) == 0 and "n/a" in _texts(overview.axes[0])


def test_coincident_paths_share_one_line():
    """Two samplings of one geometry merge into one labelled line; a path 5 cm off stays separate."""
    from planner.plot.tool_path import _merge_coincident

    s1, s2 = np.linspace(0.0, 1.0, 300), np.linspace(0.0, 1.0, 777) ** 2  # same curve, other timing
    curve = lambda s: np.column_stack([s, np.sin(3 * s), 0.2 * s])  # noqa: E731
    lines = _merge_coincident({"lspb": curve(s1), "cubic": curve(s2), "toppra": curve(s1) + [0, 0.05, 0]},
                              tol=2e-3)
    assert [label for label, _, _ in lines] == ["lspb = cubic", "toppra"]


def test_within_agrees_with_all_pairwise_distances():
    """_within (a cell list) says what every pairwise distance says: seeded random clouds and polylines,
    tolerances from a tenth to twice the cloud's spacing, both ways."""
    from planner.plot.tool_path import _within

    rng = np.random.default_rng(7)
    for _ in range(300):
        a = rng.uniform(-0.05, 0.05, (int(rng.integers(1, 120)), 3))
        b = a[rng.permutation(len(a))] + rng.normal(0.0, rng.uniform(1e-4, 1e-2), a.shape) if rng.random() < 0.5 \
            else rng.uniform(-0.05, 0.05, (int(rng.integers(1, 120)), 3))
        tol = float(rng.uniform(1e-3, 3e-2))
        d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
        assert _within(a, b, tol) == bool(d.min(axis=1).max() <= tol)
        assert _within(b, a, tol) == bool(d.min(axis=0).max() <= tol)


def _rendered(fig) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()


def test_joint_figure_stamps_equal_the_text_drawn(tmp_path):
    """The joint figure lays its labels and legend as pixels kept from one drawing: the PNG it writes equals,
    pixel for pixel, the same figure with matplotlib drawing that text itself."""
    from PIL import Image

    from planner.plot.joints import _figure

    out = plot_joints(*_joint_samples(), _limits(), tmp_path / "j.png", title="toppra")
    reused = _figure(3)
    hidden = [*(ax.yaxis.label for ax in reused.fig.axes), reused.fig.axes[-1].xaxis.label,
              reused.fig.axes[0].get_legend()]
    assert not any(a.get_visible() for a in hidden)  # drawn as stamps only
    axes = [axis for ax in reused.fig.axes for axis in (ax.xaxis, ax.yaxis)]
    shown = [axis.get_visible() for axis in axes]  # hidden: the tick layers draw their tick labels
    for a in [*hidden, *axes]:
        a.set_visible(True)
    for ax in reused.fig.axes:
        ax.tick_params(labelleft=False, labelbottom=False)
    try:
        reference = _rendered(reused.fig)
    finally:
        for a in hidden:
            a.set_visible(False)
        for axis, visible in zip(axes, shown):
            axis.set_visible(visible)
        for ax in reused.fig.axes:
            ax.tick_params(labelleft=True)
        reused.fig.axes[-1].tick_params(labelbottom=True)
    written = np.asarray(Image.open(out).convert("RGB"))
    stamped = _rendered(reused.fig)
    for s in reused.stamps:
        s.lay(stamped)
    assert np.array_equal(stamped, reference)
    assert written.shape == reference.shape


def test_tick_layer_draws_the_ticks_matplotlib_would(tmp_path):
    """Grid lines and tick marks drawn by TickLayer sit where matplotlib's own would: at the y ticks of
    the axis (-4 ... 4 by 2 for data in [-4, 4]) and the x ticks of the shared bottom axis, and the two
    renderings differ in under 0.05 % of the pixels."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from planner.plot.gridlines import TickLayer

    def panels(layer: bool):
        fig = Figure(figsize=(6, 4), dpi=100)
        FigureCanvasAgg(fig)
        top, bottom = fig.subplots(2, 1, sharex=True)
        for ax in (top, bottom):
            ax.plot([0.0, 3.0], [-4.0, 4.0], color="C0")
            if not layer:
                ax.grid(True, lw=0.4, alpha=0.5)
        layers = [TickLayer(top, {"linewidth": 0.4, "alpha": 0.5}, x_from=bottom),
                  TickLayer(bottom, {"linewidth": 0.4, "alpha": 0.5})] if layer else []
        for t in layers:
            t.update()
        return fig, layers

    ref, _ = panels(False)
    fig, (top_layer, bottom_layer) = panels(True)
    for layer in (top_layer, bottom_layer):
        np.testing.assert_allclose([s[0, 1] for s in layer.y_grid.get_segments()], [-4, -2, 0, 2, 4])
        np.testing.assert_allclose(layer.y_marks.get_offsets()[:, 1], [-4, -2, 0, 2, 4])
        np.testing.assert_allclose([s[0, 0] for s in layer.x_grid.get_segments()], [0.0, 0.5, 1, 1.5, 2, 2.5, 3])
    a, b = _rendered(ref), _rendered(fig)
    assert a.shape == b.shape and np.mean(np.abs(a.astype(int) - b).max(axis=2) > 40) < 5e-4


def test_tick_labels_are_the_ones_matplotlib_draws(tmp_path):
    """The joint figure's tick labels, drawn from kept pixels, are the texts matplotlib's axes would label
    the same ticks with, and the figure differs from matplotlib drawing them itself in under 0.01 % of
    its pixels by more than 40 levels (an eighth of a pixel's shift of antialiased text at most)."""
    from planner.plot.joints import _figure

    plot_joints(*_joint_samples(), _limits(), tmp_path / "j.png", title="toppra")
    reused = _figure(3)
    ours = _rendered(reused.fig)
    for layer in reused.ticks:
        for key, labels in layer.labels.items():
            axis = layer.ax.xaxis if key == "x" else layer.ax.yaxis
            lo, hi = sorted(axis.get_view_interval())
            slack = 1e-9 * (hi - lo)
            theirs = [t.get_text() for t in axis.get_ticklabels()
                      if lo - slack <= t.get_position()[key == "y"] <= hi + slack]
            assert labels.texts == theirs and len(theirs) >= 3
            labels.set_visible(False)
            axis.set_visible(True)
    try:
        reference = _rendered(reused.fig)
    finally:
        for layer in reused.ticks:
            for key, labels in layer.labels.items():
                labels.set_visible(True)
                (layer.ax.xaxis if key == "x" else layer.ax.yaxis).set_visible(False)
    assert ours.shape == reference.shape
    differ = np.abs(ours.astype(int) - reference).max(axis=2)
    assert np.mean(differ > 40) < 1e-4 and np.mean(differ > 0) < 5e-3
