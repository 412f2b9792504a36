"""What a joint-trajectory figure shows, worked out from the samples (numpy only, no matplotlib).

:func:`joint_panels` reduces a 1 kHz trajectory to the curves (an :func:`~planner.plot.envelope.envelope`
at the figure's pixel width), limit lines, axis ranges, notes and marks of the five panels of
:func:`planner.plot.joints.plot_joints`. The result is small and pickles cheaply, so a worker that
sampled the trajectory can hand the drawing to another.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.limits import Limits
from planner.plot import DPI
from planner.plot.envelope import axes_columns, envelope

FIGSIZE = (10.0, 11.0)  # [in]
MARGINS = {"left": 0.08, "right": 0.90, "top": 0.95, "bottom": 0.05, "hspace": 0.12}  # fixed: no tight_layout
COLUMNS = axes_columns(FIGSIZE[0], MARGINS["left"], MARGINS["right"], DPI)
LABELS = (r"$q$ [rad]", r"$\dot{q}$ [rad/s]", r"$\ddot{q}$ [rad/s$^2$]", r"$\dddot{q}$ [rad/s$^3$]", r"$\tau$ [N m]")
LIMIT_GREY = "0.45"


@dataclass(frozen=True)
class LimitLine:
    """A dashed horizontal limit line: value, colour ("0.45" when all joints share it) and opacity."""

    y: float
    colour: str
    alpha: float = 1.0


@dataclass(frozen=True)
class Panel:
    """One panel: each joint's thinned curve ``(t [s], y)`` (None: not computed), its limit lines,
    its y range (None: automatic), a note in its top right corner, and marks per joint (times in [s])
    on its top edge."""

    curves: list[tuple[np.ndarray, np.ndarray]] | None
    limits: list[LimitLine] = field(default_factory=list)
    ylim: tuple[float, float] | None = None
    note: str = ""
    marks: list[np.ndarray] = field(default_factory=list)


@dataclass(frozen=True)
class JointPanels:
    """The five panels (q, q_dot, q_ddot, q_dddot, tau) of one trajectory and its time span [s]."""

    panels: tuple[Panel, ...]
    n_joints: int
    t_span: tuple[float, float] | None


def joint_colours(n: int) -> list[str]:
    """Joint j's colour in every panel."""
    return [f"C{j % 10}" for j in range(n)]


def joint_panels(t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, qddd: np.ndarray,
                 tau: np.ndarray | None, limits: Limits) -> JointPanels:
    """The panels of a sampled trajectory (see :func:`planner.plot.joints.plot_joints`).

    Args:
        t: Sample times in [s]. Shape (N,).
        q: Joint positions in [rad]. Shape (N, n).
        qd: Joint velocities in [rad/s]. Shape (N, n).
        qdd: Joint accelerations in [rad/s^2]. Shape (N, n).
        qddd: Joint jerks in [rad/s^3]. Shape (N, n).
        tau: Joint torques in [N m]. Shape (N, n); None leaves the panel empty.
        limits: The limits the trajectory was planned for.
    """
    t = np.asarray(t, float)
    q, qd, qdd, qddd = (np.asarray(a, float) for a in (q, qd, qdd, qddd))
    n = q.shape[1]
    colours = joint_colours(n)
    span = (float(t[0]), float(t[-1])) if len(t) else None

    def curves(data):
        return [envelope(t, data[:, j], COLUMNS, span) for j in range(n)]

    position = Panel(curves(q), *_position_limits(q, limits, colours))
    rates = [_rate_panel(curves(d), *_shown_limits(d, lim, colours, unit))
             for d, lim, unit in ((qd, limits.v_max, "rad/s"), (qdd, limits.a_max, "rad/s²"))]
    jerk_lines, off_axis = _shown_limits(qddd, limits.j_max, colours, "rad/s³")
    ylim, clipped, marks = _jerk_range(t, qdd, qddd, limits)
    jerk = Panel(curves(qddd), jerk_lines, ylim, "; ".join(x for x in (clipped, off_axis) if x), marks)
    torque = Panel(None)
    if tau is not None:
        tau = np.asarray(tau, float)
        torque = _rate_panel(curves(tau), *_shown_limits(tau, limits.tau_max, colours, "N m"))
    return JointPanels((position, *rates, jerk, torque), n, span)


def _rate_panel(curves: list, lines: list[LimitLine], note: str) -> Panel:
    return Panel(curves, lines, None, note)


def _finite(*arrays) -> np.ndarray:
    v = np.concatenate([np.asarray(a, float).ravel() for a in arrays])
    return v[np.isfinite(v)]


def _rate_lines(bound, colours: list[str]) -> list[LimitLine]:
    """Lines at -bound and +bound per joint (one grey pair when all joints share them)."""
    if bound is None:
        return []
    upper = np.asarray(bound, float)
    lower = -upper
    if np.allclose(lower, lower[0]) and np.allclose(upper, upper[0]):
        return [LimitLine(v, LIMIT_GREY) for v in {float(lower[0]), float(upper[0])}]
    return [LimitLine(float(v), c, 0.8) for j, c in enumerate(colours) for v in (lower[j], upper[j])]


OFF_AXIS = 0.05  # limit lines are left off a panel whose data stay below this share of every bound


def _shown_limits(data: np.ndarray, bound, colours: list[str], unit: str) -> tuple[list[LimitLine], str]:
    """The limit lines of a rate panel (:func:`_rate_lines`), and a note; none, and a note saying how far off
    they are, when the data stay below :data:`OFF_AXIS` of every joint's bound: drawn, they would squash the
    curves to a flat line (a Panda's 7500 rad/s³ jerk limits against a toppra trajectory's few hundred)."""
    if bound is None:
        return [], ""
    v = np.abs(_finite(data))
    peak = float(v.max()) if len(v) else 0.0
    least = float(np.min(bound))
    if peak < OFF_AXIS * least:
        return [], f"limit ±{least:.3g} {unit} off the axis (peak {peak:.3g})"
    return _rate_lines(bound, colours), ""


def _position_limits(q: np.ndarray, limits: Limits, colours: list[str]):
    """Position limit lines, each only if the axis stays within 1.5x the data range, and the y range."""
    v = _finite(q)
    if not len(v):
        return [], None
    lo, hi = float(v.min()), float(v.max())
    span = max(hi - lo, 1e-3)
    same = np.allclose(limits.q_min, limits.q_min[0]) and np.allclose(limits.q_max, limits.q_max[0])
    lines = []
    for j, c in enumerate(colours):
        for x in (float(limits.q_min[j]), float(limits.q_max[j])):
            if max(hi, x) - min(lo, x) <= 1.5 * span and not (same and j > 0):
                lines.append(LimitLine(x, LIMIT_GREY if same else c, 0.8))
    lo, hi = min([lo, *(ln.y for ln in lines)]), max([hi, *(ln.y for ln in lines)])
    pad = 0.05 * max(hi - lo, 1e-3)
    return lines, (lo - pad, hi + pad)


def jerk_bound(qddd: np.ndarray, limits: Limits) -> float:
    """A robust half-range for the jerk axis in [rad/s^3]: 3 j_max, else 1.5x the 99.5th
    percentile of |q_dddot| but at least 10 a_max (a_max reached in 0.1 s), so that jerk
    only at acceleration jumps (zero, or round-off, elsewhere) still gives a readable scale."""
    if limits.j_max is not None:
        return 3.0 * float(np.max(limits.j_max))
    v = np.abs(_finite(qddd))
    p = float(np.percentile(v, 99.5)) if len(v) else 0.0
    return max(1.5 * p, 10.0 * float(np.max(limits.a_max)))


def _jerk_range(t: np.ndarray, qdd: np.ndarray, qddd: np.ndarray, limits: Limits):
    """The jerk axis clipped to :func:`jerk_bound` (with a note when the data exceed it), and the
    acceleration jumps the jerk samples do not show (piecewise-constant acceleration: the jerk
    there is unbounded), as times per joint."""
    v = np.abs(_finite(qddd))
    bound = jerk_bound(qddd, limits)
    ylim, note = None, ""
    if len(v) and v.max() > bound * 1.05:
        ylim, note = (-bound * 1.05, bound * 1.05), f"clipped at ±{bound:.3g} (peak {v.max():.3g} rad/s³)"
    elif limits.j_max is None and (not len(v) or v.max() < 1e-9 * bound):
        ylim = (-bound, bound)
    if len(t) < 2:
        return ylim, note, []
    with np.errstate(invalid="ignore"):
        rate = np.abs(np.diff(qdd, axis=0)) / np.diff(t)[:, None]
        shown = np.maximum(np.abs(qddd[:-1]), np.abs(qddd[1:]))
        jumps = (rate > bound) & (rate > 2.0 * shown)
    marks = [t[1:][jumps[:, j]] for j in range(qdd.shape[1])] if jumps.any() else []
    return ylim, note, marks


__all__ = ["JointPanels", "LimitLine", "Panel", "jerk_bound", "joint_colours", "joint_panels"]
