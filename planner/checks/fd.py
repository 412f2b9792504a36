"""Velocity, acceleration and jerk read from sampled positions alone.

Divided differences (de Boor, *A Practical Guide to Splines*, ch. I; Hermite–Genocchi formula):
for samples q(t_0..t_k), k! q[t_0..t_k] is the mean of the k-th derivative of q weighted by the
B-spline of order k on [t_0, t_k] (non-negative, unit mass) whenever the (k-1)-th derivative is
continuous. Hence, on any sampling, uniform or not,

* ``v`` = q[t_i, t_i+1] is the mean of q_dot over the step,
* ``a`` = 2 q[t_i-1, t_i, t_i+1] a hat-weighted mean of q_ddot over two steps,
* ``j`` = 6 q[t_i-1 .. t_i+2] a B-spline mean of q_dddot over three steps,

and none of them can read above the true peak: an acceleration switch (TOPPRA's bang-bang, an
LSPB blend, a baseline's segment join) is averaged by the acceleration stencil, never seen as a
velocity jump, and a jerk step (Ruckig) likewise by the jerk stencil. Only the jerk stencil sees
an acceleration switch as a spike (~ jump / h): jerk is judged only where a planner claims a jerk
limit, i.e. where acceleration is continuous.

Claimed derivatives (a trajectory's analytic ones, a CSV's columns) are checked against these
means with a hull test: the mean of a derivative over its stencil lies within the range of that
derivative on the stencil, and that range exceeds the hull of the claimed samples by at most
``D h / 4`` (velocity, over one step) or ``D h / 2`` (acceleration, between adjacent samples),
D being the bound of the next derivative. The hull absorbs an isolated switch exactly. The
tolerances therefore are, per sample and joint, with a safety factor 2 on the bound:

* velocity:      ``tol = 2 A h / 4 + 2 delta / h + 1e-6 v_max``, A = max |a| and |claimed q_ddot| nearby;
* acceleration:  ``tol = 2 J h / 2 + 4 delta / h^2 + 0.05 a_max``, J = max |j| nearby;

plus ``1e-8`` of the claimed value (derivative columns are written to 9 digits). The velocity
floor is the verdict's own resolution (a ratio counts as within its limit up to 1 + 1e-6). The
acceleration floor
``0.05 a_max``: an acceleration that switches more often than the samples has sub-sample
structure that the positions' stencil averages and samples of the claim alias. TOPPRA's
acceleration is constant per grid interval in s; where the arm is fast its grid is finer than
1 ms, and on ``m_line_blend`` its q_ddot is a sawtooth of 1 ms period and 2.4 % of the limit in
amplitude, whose 1 kHz samples sit 0.95 % of the limit off the positions' means. Below 5 % of the
limit a wrong acceleration claim is not told from an honest one; it cannot loosen a verdict,
since every rate is judged by the larger of the claim and the positions' reading, and the
velocity check (no floor) catches a trajectory whose positions run faster than its claims.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SAFETY = 2.0          # on the next-derivative bound read from the positions
CLAIM_REL = 1e-8      # relative rounding of claimed derivative columns (9 digits)
MIN_STEP = 1e-6       # [s] samples closer than this to the previous one are dropped (a grid's end point)
EPS_REL = 2.0**-52    # relative rounding of float64 positions (and of %.17g text)
RESOLUTION = 1e-6     # floor of the velocity claims' tolerance, as a fraction of the limit (the verdict's own)
ALIASING = 5e-2       # floor of the acceleration claims' tolerance, as a fraction of the limit


@dataclass(frozen=True)
class Differences:
    """Divided differences of the positions, each the mean of a derivative over its stencil.

    Attributes:
        v: Mean velocity over each step in [rad/s]. Shape (N-1, n), at ``t_v``.
        a: Hat-weighted acceleration at the interior samples in [rad/s^2]. Shape (N-2, n), at ``t[1:-1]``.
        j: B-spline-weighted jerk in [rad/s^3]. Shape (N-3, n), at ``t_j`` (mid-step of the middle step).
        t_v: Mid-step times in [s]. Shape (N-1,).
        t_j: Shape (N-3,).
    """

    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    t_v: np.ndarray
    t_j: np.ndarray


def keep_steps(t: np.ndarray) -> np.ndarray:
    """Indices of the samples kept for differencing: a sample closer than MIN_STEP to the previous
    kept one is dropped, the last sample always kept (it replaces its too-close predecessor)."""
    step = np.diff(t)
    if np.all(step >= MIN_STEP):
        return np.arange(len(t))
    if np.all(step[:-1] >= MIN_STEP):  # only the end point close to its predecessor (a grid's remainder)
        return np.r_[np.arange(len(t) - 2), len(t) - 1]
    keep = [0]
    for i in range(1, len(t)):
        if t[i] - t[keep[-1]] >= MIN_STEP:
            keep.append(i)
        elif i == len(t) - 1 and len(keep) > 1:
            keep[-1] = i
    return np.asarray(keep)


def differences(t: np.ndarray, q: np.ndarray) -> Differences:
    """Divided differences of q(t). t: Sample times in [s], strictly increasing. Shape (N,).
    q: Joint positions in [rad]. Shape (N, n)."""
    h = np.diff(t)[:, None]
    v = np.diff(q, axis=0) / h
    a = 2.0 * np.diff(v, axis=0) / (t[2:] - t[:-2])[:, None]
    j = 3.0 * np.diff(a, axis=0) / (t[3:] - t[:-3])[:, None]
    t_v = 0.5 * (t[1:] + t[:-1])
    return Differences(v, a, j, t_v, t_v[1:-1])


def node_derivatives(t: np.ndarray, q: np.ndarray, d: Differences) -> tuple[np.ndarray, np.ndarray]:
    """q_dot and q_ddot at the samples from the positions: the derivatives of the interpolating
    quadratic (velocity) and cubic (acceleration, at the ends) in Newton form; second order
    inside, first to second order at the ends. Shapes (N, n). Needs N >= 4."""
    qd = np.empty_like(q)
    h = np.diff(t)[:, None]
    q012 = d.a / 2.0  # q[t_i-1, t_i, t_i+1]
    qd[1:-1] = d.v[:-1] + q012 * h[:-1]
    qd[0] = d.v[0] - q012[0] * h[0]
    qd[-1] = d.v[-1] + q012[-1] * h[-1]
    qdd = np.empty_like(q)
    qdd[1:-1] = d.a
    qdd[0] = d.a[0] + d.j[0] / 3.0 * ((t[0] - t[1]) + (t[0] - t[2]))
    qdd[-1] = d.a[-1] + d.j[-1] / 3.0 * ((t[-1] - t[-2]) + (t[-1] - t[-3]))
    return qd, qdd


def _window_max(x: np.ndarray, lo: int, hi: int, size: int) -> np.ndarray:
    """max |x[k]| for k in [i + lo, i + hi], for i in range(size); out-of-range k ignored. x: (M, n)."""
    m, n = x.shape
    out = np.zeros((size, n))
    ax = np.abs(x)
    for s in range(lo, hi + 1):
        i0, i1 = max(0, -s), min(size, m - s)
        if i1 > i0:
            out[i0:i1] = np.maximum(out[i0:i1], ax[i0 + s:i1 + s])
    return out


@dataclass(frozen=True)
class Mismatch:
    """Worst disagreement of a claimed derivative with the positions.

    Attributes:
        name: ``"qd"`` or ``"qdd"``.
        ratio: max residual / tolerance (> 1: rejected).
        joint: 1-based joint of the worst sample.
        t: Its time in [s].
        residual: Its residual in the derivative's unit.
        tol: Its tolerance.
    """

    name: str
    ratio: float
    joint: int
    t: float
    residual: float
    tol: float


def _worst(name: str, t: np.ndarray, r: np.ndarray, tol: np.ndarray) -> Mismatch:
    rr = r / tol
    k, j = np.unravel_index(int(np.argmax(rr)), rr.shape)
    return Mismatch(name, float(rr[k, j]), int(j) + 1, float(t[k]), float(r[k, j]), float(tol[k, j]))


def _hull_residual(mean: np.ndarray, *claimed: np.ndarray) -> np.ndarray:
    lo = np.minimum.reduce(claimed)
    hi = np.maximum.reduce(claimed)
    return np.maximum(np.maximum(lo - mean, mean - hi), 0.0)


def velocity_mismatch(t: np.ndarray, d: Differences, qd: np.ndarray, qdd: np.ndarray, delta: np.ndarray,
                      v_max: np.ndarray) -> Mismatch:
    """Claimed q_dot (N, n) against the mean velocity of each step (see the module docstring).

    The acceleration bound A is the larger of the positions' and the claimed q_ddot (N, n) near the
    step: an acceleration that switches faster than the samples is averaged away by the positions'
    stencil but not by the claim, and a claim can widen the tolerance only up to its own judged limit.
    delta: Rounding of the positions in [rad]. Shape (n,). v_max: Velocity limits in [rad/s]. Shape (n,).
    """
    h = np.diff(t)[:, None]
    r = _hull_residual(d.v, qd[:-1], qd[1:])
    # a[k] sits at sample k + 1; step i touches samples i, i + 1: the stencils k = i - 2 .. i + 1.
    A = np.maximum(_window_max(d.a, -2, 1, len(h)), _window_max(qdd, -1, 2, len(h)))
    claim = np.maximum(np.abs(qd[:-1]), np.abs(qd[1:]))
    tol = SAFETY * A * h / 4 + 2 * delta / h + CLAIM_REL * claim + RESOLUTION * v_max
    return _worst("qd", d.t_v, r, tol)


def acceleration_mismatch(t: np.ndarray, d: Differences, qdd: np.ndarray, delta: np.ndarray,
                          a_max: np.ndarray) -> Mismatch:
    """Claimed q_ddot (N, n) against the hat-weighted acceleration at each interior sample.

    Besides the step-derived bound the tolerance has a floor of ALIASING times the limit a_max
    (n,) in [rad/s^2]: see the module docstring.
    """
    h = np.maximum(t[1:-1] - t[:-2], t[2:] - t[1:-1])[:, None]
    r = _hull_residual(d.a, qdd[:-2], qdd[1:-1], qdd[2:])
    # j[k] spans samples k .. k + 3; a[i] spans i .. i + 2: the stencils k = i - 2 .. i + 1 overlap it.
    J = _window_max(d.j, -2, 1, len(h)) if len(d.j) else np.zeros_like(h * d.a)
    claim = np.maximum.reduce([np.abs(qdd[:-2]), np.abs(qdd[1:-1]), np.abs(qdd[2:])])
    tol = SAFETY * J * h / 2 + 4 * delta / h**2 + CLAIM_REL * claim + ALIASING * a_max
    return _worst("qdd", t[1:-1], r, tol)


def start_end_velocity_bound(t: np.ndarray, d: Differences, qdd: np.ndarray,
                             delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Error bounds of :func:`node_derivatives`' end velocities in [rad/s], each of shape (n,).

    The quadratic's derivative misses q_dot(t_0) by h_1 (h_1 + h_2) / 6 |q_dddot|. The jerk bound
    is the larger of the positions' third differences and the steps of q_ddot (N, n) over the two
    end steps: a jerk burst shorter than the stencil (a jerk-limited start) is averaged down by
    the former, not by the latter.
    """
    def bound(h1: float, h2: float, jerk: np.ndarray) -> np.ndarray:
        return SAFETY * h1 * (h1 + h2) / 6 * jerk + 4 * delta / h1 + 1e-12
    h = np.diff(t)[:, None]
    steps = np.abs(np.diff(qdd, axis=0)) / h
    j0 = np.maximum(np.abs(d.j[:2]).max(axis=0), steps[:2].max(axis=0))
    j1 = np.maximum(np.abs(d.j[-2:]).max(axis=0), steps[-2:].max(axis=0))
    return bound(t[1] - t[0], t[2] - t[1], j0), bound(t[-1] - t[-2], t[-2] - t[-3], j1)


def rounding(q: np.ndarray) -> np.ndarray:
    """Rounding of float64 positions per joint in [rad]: half an ulp of the largest |q|. Shape (n,)."""
    return EPS_REL * np.maximum(np.abs(q).max(axis=0), 1.0)
