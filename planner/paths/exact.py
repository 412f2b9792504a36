"""Joint paths of Cartesian curves with exact derivatives: every task constraint held to round-off.

A Cartesian task holds n constraints F(q) = y(s) along the curve: the tool position p(s), then what
the task holds besides: the Lynxmotion's tool pitch (q2 + q3 + q4, linear in s) and roll (q5), or a
held tool axis or orientation (error rows whose target is 0), and on a redundant arm the redundancy
resolution, Z^T q = Z^T g(s), with g the IK samples' spline and Z the task Jacobian's null space at
the middle of the path (the path IK's null-space motion, kept). With K = dF/dq square and regular,
differentiating F(q(s)) = y(s) three times gives (Taylor coefficients of F(q + q' e + q'' e^2/2)):

    K q' = y',   K q'' = y'' - D2F[q', q'],   K q''' = y''' - 3 D2F[q', q''] - D3F[q', q', q'].

q(s) itself is the spline corrected by Newton steps on F(q) = y(s). All of it is one CasADi Function
per robot and task, evaluated on whole grids.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from planner.paths.base import GeometricPath, KnotPath, SplinePath
from planner.ppoly import PPoly
from planner.robot.sx_numpy import GRID_MIN, GridEvaluators

if TYPE_CHECKING:  # cartesian imports this module
    from planner.paths.cartesian import Curve
    from planner.paths.tool import ToolTask
    from planner.robot.serial import SerialRobot

_MIN_SIGMA = 1e-3    # smallest singular value of K accepted along the path
_RESIDUAL = 1e-9     # task residual accepted after the Newton step ([m] / [rad])
_BUCKET = 256        # mapped Functions are built for multiples of this many points


def _task_functions(F_fun, n: int) -> tuple[ca.Function, ca.Function, ca.Function]:
    """(F, K = dF/dq), D2F[q', q'] and 3 D2F[q', q''] + D3F[q', q', q'] of F(q), as CasADi Functions."""
    q, q1, q2 = (ca.SX.sym(k, n) for k in ("q", "q1", "q2"))
    F = F_fun(q)
    d1 = ca.jtimes(F, q, q1)
    d2 = ca.jtimes(d1, q, q1)
    r3 = ca.jtimes(d2, q, q1) + 3 * ca.jtimes(d1, q, q2)
    opts = {"cse": True}
    dense = ca.densify  # the buffers hold non-zeros only
    return (ca.Function("task_FK", [q], [dense(F), dense(ca.jacobian(F, q))], opts),
            ca.Function("task_r2", [q, q1], [dense(d2)], opts), ca.Function("task_r3", [q, q1, q2], [dense(r3)], opts))


class _Batched:
    """A CasADi Function evaluated on many points through ``map`` and its zero-copy buffer."""

    def __init__(self, fn: ca.Function):
        self.fn = fn
        self._maps: dict[int, tuple] = {}
        self._grid = GridEvaluators()

    def __getstate__(self):
        return {"fn": self.fn}

    def __setstate__(self, state):
        self.fn, self._maps, self._grid = state["fn"], {}, GridEvaluators()

    def __call__(self, *args: np.ndarray) -> list[np.ndarray]:
        """Each argument (N, k) row by row; each output (N, rows * cols) (a matrix output column-major)."""
        N = len(args[0])
        grid = self._grid.get(self.fn) if N >= GRID_MIN else None
        if grid is not None:  # long grids: each instruction once over all points, by numpy
            return [np.ascontiguousarray(o.T) for o in grid(*(np.asarray(a, float).T for a in args))]
        size = max(_BUCKET, -(-N // _BUCKET) * _BUCKET)
        if size not in self._maps:
            fm = self.fn.map(size)
            buf, run = fm.buffer()
            ins = [np.zeros((size, self.fn.size1_in(i) * self.fn.size2_in(i))) for i in range(self.fn.n_in())]
            outs = [np.zeros((size, self.fn.size1_out(i) * self.fn.size2_out(i))) for i in range(self.fn.n_out())]
            for i, a in enumerate(ins):
                buf.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]  # the size is read off the view
            for i, o in enumerate(outs):
                buf.set_res(i, memoryview(o))  # type: ignore[call-arg, arg-type]
            self._maps[size] = (buf, run, ins, outs)
        _, run, ins, outs = self._maps[size]
        for a, x in zip(ins, args):
            a[:N] = x
        run()
        return [o[:N].copy() for o in outs]


@dataclass(frozen=True, eq=False)
class ExactPath(GeometricPath):
    """q(s) of a Cartesian curve with its first three derivatives exact (see the module docstring).

    Attributes:
        spline: The IK samples' spline, the Newton start (and the knots of toppra's README form).
        funs: The task's F and K, D2F and D3F terms, batched (:func:`_task_functions`).
        targets: Callable s (N,) -> y and its three derivatives, shape (4, N, n).
        Z: The redundancy basis (n, n - m), or None on a square task.
    """

    spline: SplinePath
    funs: tuple
    targets: _Targets
    Z: np.ndarray | None = None
    _last: list = field(default_factory=lambda: [None, None], repr=False, compare=False)

    @property
    def length(self) -> float:
        return self.spline.length

    @property
    def dof(self) -> int:
        return self.spline.dof

    @property
    def s_knots(self) -> np.ndarray:
        return self.spline.s_knots

    @property
    def q_knots(self) -> np.ndarray:
        return self.spline.q_knots

    def hermite(self) -> HermitePath:
        """This path as a :class:`HermitePath` on the IK samples and the curve's kinks."""
        s = np.union1d(self.spline.s_knots, self.targets.curve.kinks())
        s = s[(s >= 0) & (s <= self.length)]
        s = s[np.concatenate([[True], np.diff(s) > 1e-9 * max(self.length, 1.0)])]
        q, dq, ddq = self.all_orders(s, 2)[:3]
        return HermitePath(self.spline.s_knots, self.spline.q_knots, quintic_hermite(s, q, dq, ddq), s)

    def _square(self, F: np.ndarray, K: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Task rows (N, m) and Jacobians (N, m * n column-major) as (N, n) and (N, n, n), redundancy rows added."""
        n = self.dof
        m = F.shape[1]
        K = K.reshape(-1, n, m).transpose(0, 2, 1)
        if self.Z is None:
            return F, K
        Zt = self.Z.T
        return np.hstack([F, q @ self.Z]), np.concatenate([K, np.broadcast_to(Zt, (len(K), *Zt.shape))], axis=1)

    def _pad(self, r: np.ndarray) -> np.ndarray:
        return r if self.Z is None else np.hstack([r, np.zeros((len(r), self.Z.shape[1]))])

    def all_orders(self, s: ArrayLike, top: int = 3) -> list[np.ndarray]:
        """[q, q', ..., q^(top)] at ``s`` in [path units] (top >= 1), each (N, n)."""
        x = np.clip(np.atleast_1d(np.asarray(s, float)), 0.0, self.length)
        last_s, last = self._last
        if last_s is not None and last_s.shape == x.shape and len(last) > top and np.array_equal(last_s, x):
            return last
        fk, r2, r3 = self.funs
        Y = self.targets(x)
        g = self.spline.eval(x)
        F, K = fk(g)
        F, K = self._square(F, K, g)
        Ki = np.linalg.inv(K)  # K at the spline point: K(q) - K(g) = O(|q - g|), about 1e-10 at most

        def solve(b: np.ndarray) -> np.ndarray:
            return np.einsum("nij,nj->ni", Ki, b)

        q = g - solve(F - Y[0])
        out = [q, solve(Y[1])]
        if top >= 2:
            out.append(solve(Y[2] - self._pad(r2(q, out[1])[0])))
        if top >= 3:
            out.append(solve(Y[3] - self._pad(r3(q, out[1], out[2])[0])))
        self._last[:] = [x.copy(), out]
        return out

    def eval(self, s: ArrayLike, order: int = 0) -> np.ndarray:
        return self.all_orders(s, max(order, 2))[order].copy()

    def residual(self, s: ArrayLike) -> float:
        """Largest task residual |F(q(s)) - y(s)| at ``s`` after the Newton step."""
        x = np.clip(np.atleast_1d(np.asarray(s, float)), 0.0, self.length)
        q = self.all_orders(x, 1)[0]
        F = self.funs[0](q)[0]
        if self.Z is not None:
            F = np.hstack([F, q @ self.Z])
        return float(np.max(np.abs(F - self.targets(x)[0])))

    def __getstate__(self):
        return {"spline": self.spline, "funs": self.funs, "targets": self.targets, "Z": self.Z}

    def __setstate__(self, state):
        for k, v in state.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "_last", [None, None])


def quintic_hermite(s: np.ndarray, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> PPoly:
    """The C2 piecewise quintic through q, q', q'' at the knots ``s`` (N,); each array (N, n)."""
    h = np.diff(s)[:, None]
    c0, c1, c2 = q[:-1], dq[:-1], ddq[:-1] / 2
    d0 = q[1:] - (c0 + c1 * h + c2 * h**2)
    d1 = dq[1:] - (c1 + 2 * c2 * h)
    d2 = ddq[1:] - 2 * c2
    c3 = (20 * d0 - 8 * d1 * h + d2 * h**2) / (2 * h**3)
    c4 = (-30 * d0 + 14 * d1 * h - 2 * d2 * h**2) / (2 * h**4)
    c5 = (12 * d0 - 6 * d1 * h + d2 * h**2) / (2 * h**5)
    return PPoly(np.stack([c5, c4, c3, c2, c1, c0]), s)


@dataclass(frozen=True, eq=False)
class HermitePath(KnotPath):
    """The exact path through its IK samples: a C2 quintic through the exact q, q', q'' at every sample
    and curvature kink (:meth:`ExactPath.hermite`). As cheap to evaluate as the spline; off the exact
    path by O(h^6) in q between knots.

    Attributes:
        s_knots: The IK samples' positions in [m] (toppra's README form interpolates them).
        q_knots: The IK samples in [rad]. Shape (N, n).
        poly: The quintic.
    """

    s_knots: np.ndarray
    q_knots: np.ndarray
    poly: PPoly
    grid_knots: np.ndarray
    """The quintic's breakpoints: the samples and the kinks, where a timing grid wants points."""

    @property
    def curve(self) -> PPoly:
        return self.poly


@dataclass(frozen=True)
class _Targets:
    """y(s) and its derivatives: the curve's points mapped by ``P`` (position rows), linear ``extra`` rows
    (value and slope per unit s), and ``Z^T g(s)`` of the spline ``g`` (redundancy rows)."""

    curve: Curve
    P: np.ndarray
    extra0: np.ndarray
    extra1: np.ndarray
    spline: SplinePath | None = None
    Z: np.ndarray | None = None

    def __call__(self, s: np.ndarray) -> np.ndarray:
        D = cast(np.ndarray, self.curve.derivatives(s))  # (4, N, 3): exact_path made sure the curve has them
        parts = [D @ self.P.T]
        if len(self.extra0):
            E = np.zeros((4, len(s), len(self.extra0)))
            E[0] = self.extra0 + s[:, None] * self.extra1
            E[1] = self.extra1
            parts.append(E)
        if self.Z is not None and self.spline is not None:
            G = np.stack([self.spline.eval(s, k) for k in range(4)])
            parts.append(G @ self.Z)
        return np.concatenate(parts, axis=2)


def _cache(robot) -> dict:
    return robot.__dict__.setdefault("_exact_path_cache", {})


def _lynx_funs(robot) -> tuple:
    """F(q) = [tool position; q2 + q3 + q4 (pitch); q5 (roll)] of the analytic Lynxmotion IK, batched."""
    key = "lynxmotion"
    if key not in _cache(robot):
        def F(q):
            return ca.vertcat(robot.fk_fun(q)[:3, 3], q[1] + q[2] + q[3], q[4])

        _cache(robot)[key] = tuple(_Batched(f) for f in _task_functions(F, robot.n_joints))
    return _cache(robot)[key]


def _numeric_funs(robot, mode: str, tail: np.ndarray) -> tuple[tuple, np.ndarray]:
    """The task ``mode``'s error e(q, [0, tail]) as F(q), batched, and the position map P (y = P p(s))."""
    task = robot.ik_task(mode)
    key = (mode, tuple(np.round(tail, 15)))
    if key not in _cache(robot):
        tgt0 = ca.DM(np.concatenate([np.zeros(3), tail]))

        def F(q):
            return ca.substitute(task.e_sym, ca.vertcat(task.q_sym, task.target_sym), ca.vertcat(q, tgt0))

        de = ca.Function("de", [task.q_sym, task.target_sym], [ca.jacobian(task.e_sym, task.target_sym)[:, :3]])
        M = np.asarray(de(np.zeros(robot.n_joints), tgt0))
        _cache(robot)[key] = (tuple(_Batched(f) for f in _task_functions(F, robot.n_joints)), -M)
    return _cache(robot)[key]


def exact_path(robot: SerialRobot, curve: Curve, spline: SplinePath, pitch0: float | None = None,
               pitch1: float | None = None, roll: float = 0.0, tool: ToolTask | None = None) -> ExactPath | None:
    """The exact-derivative path of ``curve`` through the IK samples ``spline``, or None where it does not apply.

    Args:
        robot: The serial arm whose IK made ``spline``.
        curve: The :class:`~planner.paths.cartesian.Curve` in [m].
        spline: The IK samples' spline (its s is the curve's arc length).
        pitch0, pitch1: The analytic IK's tool pitch at the ends in [rad] (Lynxmotion, no ``tool``).
        roll: The analytic IK's tool roll in [rad].
        tool: The :class:`~planner.paths.tool.ToolTask` of numeric IK (None: the analytic IK).

    Returns:
        None for curves without derivatives, orientations that change along the curve, more task rows
        than joints, a task Jacobian near singular on the path, or samples that Newton does not bring
        to the task within 1e-9.
    """
    derivatives = getattr(curve, "derivatives", None)  # a Curve; other curves (Bug2 online's) have none
    if derivatives is None or derivatives(np.zeros(1)) is None:
        return None
    n, L = robot.n_joints, spline.length
    s_k = spline.s_knots
    if tool is None and robot.ik_orients:
        if pitch0 is None or pitch1 is None:
            return None
        slope = (pitch1 - pitch0) / max(L, 1e-300)
        targets = _Targets(curve, np.eye(3), np.array([pitch0, roll]), np.array([slope, 0.0]))
        path = ExactPath(spline, _lynx_funs(robot), targets)
    else:
        if tool is not None and tool.slerped_rotations is not None:
            return None  # a slerped orientation: y(s) is not linear in the rotation
        mode = "position" if tool is None else tool.mode
        from planner.robot.ik_numeric import TaskSpace

        rot = None if tool is None else tool.held_rotation
        axis = None if tool is None else tool.axis
        tail = TaskSpace.target(mode, np.zeros(3), rot, axis)[3:]
        task = robot.ik_task(mode)
        m = task.dim
        if m > n:
            return None
        Z = None
        if m < n:
            mid = len(s_k) // 2
            p_mid = derivatives(s_k[[mid]])[0, 0]
            J = np.asarray(task.jacobian(spline.q_knots[mid], np.concatenate([p_mid, tail])))
            Z = np.linalg.svd(J)[2][m:].T  # (n, n - m)
        funs, P = _numeric_funs(robot, mode, tail)
        targets = _Targets(curve, P, np.zeros(0), np.zeros(0), spline if Z is not None else None, Z)
        path = ExactPath(spline, funs, targets, Z)
    if not _regular(path, s_k) or path.residual(s_k) > _RESIDUAL:
        return None
    return path


def _regular(path: ExactPath, s: np.ndarray) -> bool:
    """Whether K, the redundancy rows included, stays regular (smallest singular value above _MIN_SIGMA)
    at the samples."""
    g = path.spline.eval(s)
    F, K = path.funs[0](g)
    _, K = path._square(F, K, g)
    return bool(np.min(np.linalg.svd(K, compute_uv=False)[:, -1]) >= _MIN_SIGMA)


__all__ = ["ExactPath", "exact_path"]
