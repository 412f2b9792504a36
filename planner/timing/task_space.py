"""Task-space limits along a path: tool speed, tool acceleration and the tilt of a carried liquid.

Along a joint path q(s) the tool point p(s) = FK(q(s)) moves with v = p_s s_dot and
a = p_s s_ddot + p_ss s_dot^2, linear in TOPP's (u, x) = (s_ddot, s_dot^2) (Pham & Pham, T-RO 2018,
§III). The container's axis is c(s) = R(s) c_tool; in the quasi-static model the liquid's surface
is normal to e = a - g, and its tilt is the angle between e and c (issue 12). So

- tool speed:        |p_s|^2 x <= v_max^2, a bound on x;
- tool acceleration: |p_s u + p_ss x| <= a_max, a second-order cone in (u, x);
- liquid tilt:       |P_c e| <= tan(theta) c'e with P_c = I - c c', a second-order cone too.

Both cones are imposed as inner polyhedra: the disc |w| <= r (w two-dimensional: the
acceleration in an orthonormal basis of span(p_s, p_ss), or P_c e in a basis orthogonal to c)
is replaced by the regular ``POLYGON``-gon d_k' w <= r cos(pi / POLYGON), which lies inside the
disc and reaches it at its vertices. The conservatism is at most 1 - cos(pi / 32) = 0.48% of the
acceleration limit and of tan(theta). Rows are returned as A_u u + A_x x + C <= 0 per path
position, for toppra (u, x) and ``topp_jerk`` (u = x' / 2) alike.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from planner.errors import InfeasibleError
from planner.limits import TaskLimits
from planner.ppoly import PPoly
from planner.trajectory import JointPolySegment, PathSegment

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot
    from planner.trajectory import PathLike, Segment

POLYGON = 32  # sides of the inner polygon of each cone: conservatism 1 - cos(pi / 32) = 0.48%

_FUNS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _tool_fun(robot) -> ca.Function:
    """(q, dq, ddq, c_tool) -> [p; J dq; J ddq + (d/dq (J dq)) dq; R c_tool], built once per robot.

    With (dq, ddq) = (q', q'') these are p, p_s, p_ss and c along a path; with (q_dot, q_ddot)
    they are the tool's position, velocity, acceleration and the container axis in time.
    """
    fun = _FUNS.get(robot)
    if fun is None:
        n = robot.n_joints
        q, dq, ddq, c = (ca.SX.sym(name, k) for name, k in (("q", n), ("dq", n), ("ddq", n), ("c", 3)))
        T = robot.fk_fun(q)
        p, R = T[:3, 3], T[:3, :3]
        ps = ca.jtimes(p, q, dq)
        pss = ca.jtimes(p, q, ddq) + ca.jtimes(ps, q, dq)
        fun = ca.Function("tool_path_coefficients", [q, dq, ddq, c], [ca.vertcat(p, ps, pss, R @ c)],
                          ["q", "dq", "ddq", "c"], ["p_ps_pss_c"])
        _FUNS[robot] = fun
    return fun


@dataclass(frozen=True)
class ToolCoefficients:
    """The tool point and its path derivatives at N path positions (or its motion at N times).

    Attributes:
        p: Tool point in [m]. Shape (N, 3).
        p_s: dp/ds (or the velocity in [m/s]). Shape (N, 3).
        p_ss: d^2p/ds^2 (or the acceleration in [m/s^2]). Shape (N, 3).
        c: Container axis in the base frame, unit length. Shape (N, 3).
    """

    p: np.ndarray
    p_s: np.ndarray
    p_ss: np.ndarray
    c: np.ndarray


def tool_coefficients(robot: SerialRobot, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike,
                      axis: ArrayLike) -> ToolCoefficients:
    """p, J dq, J ddq + dJ(dq) dq and R c_tool for samples (N, n) of q, dq, ddq; ``axis`` shape (3,)."""
    q = np.atleast_2d(q)
    N = len(q)
    c = np.broadcast_to(np.asarray(axis, float)[:, None], (3, N))
    out = robot.call_mapped(_tool_fun(robot), q.T, np.atleast_2d(dq).T, np.atleast_2d(ddq).T, c).T
    return ToolCoefficients(out[:, :3], out[:, 3:6], out[:, 6:9], out[:, 9:12])


def path_coefficients(robot: SerialRobot, path: PathLike, s: ArrayLike, axis: ArrayLike) -> ToolCoefficients:
    """p(s), p_s, p_ss and c(s) along ``path`` at path positions ``s`` (N,)."""
    s = np.atleast_1d(np.asarray(s, float))
    q, dq, ddq = (path.eval(s, k) for k in range(3))
    return tool_coefficients(robot, q, dq, ddq, axis)


def tilt_angle(e: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Angle in [rad] between e = a - g and the container axis c; shapes (N, 3) -> (N,)."""
    along = np.einsum("ij,ij->i", e, c)
    across = np.linalg.norm(e - along[:, None] * c, axis=1)
    return np.arctan2(across, along)


def ratios(lim: TaskLimits, v: np.ndarray, a: np.ndarray, c: np.ndarray, gravity: np.ndarray) -> dict:
    """|v| / v_max, |a| / a_max and tilt / theta at every sample (each (N,), or None where no limit is set),
    and the tilt itself in [rad]."""
    out: dict[str, np.ndarray | None] = {"tool_speed": None, "tool_acc": None, "tilt": None}
    if lim.tool_speed is not None:
        out["tool_speed"] = np.linalg.norm(v, axis=1) / lim.tool_speed
    if lim.tool_acceleration is not None:
        out["tool_acc"] = np.linalg.norm(a, axis=1) / lim.tool_acceleration
    out["tilt_rad"] = tilt = tilt_angle(a - gravity, c)
    if lim.liquid_tilt is not None:
        out["tilt"] = tilt / lim.liquid_tilt
    return out


def worst_ratio(r: dict) -> float:
    """The largest of the three ratios of :func:`ratios` (0 where none is set)."""
    return max([0.0] + [float(np.max(r[k])) for k in ("tool_speed", "tool_acc", "tilt") if r[k] is not None])


def _orthonormal_complement(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors b1, b2 (each (N, 3)) orthogonal to the unit vectors c (N, 3) and to each other."""
    helper = np.where(np.abs(c[:, :1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    b1 = np.cross(c, helper)
    b1 /= np.linalg.norm(b1, axis=1, keepdims=True)
    return b1, np.cross(c, b1)


def _disc_rows(wu: np.ndarray, wx: np.ndarray, w0: np.ndarray, radius_u: np.ndarray, radius_x: np.ndarray,
               radius_0: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows of the inner m-gon of |wu u + wx x + w0| <= radius_u u + radius_x x + radius_0 (w: (N, 2)):
    d_k' w - cos(pi / m) radius <= 0 for the m unit directions d_k. Each output (N, m)."""
    ang = 2 * np.pi * np.arange(m) / m
    d = np.column_stack([np.cos(ang), np.sin(ang)])  # (m, 2)
    k = np.cos(np.pi / m)
    return (wu @ d.T - k * radius_u[:, None], wx @ d.T - k * radius_x[:, None], w0 @ d.T - k * radius_0[:, None])


def cone_rows(coef: ToolCoefficients, lim: TaskLimits, gravity: np.ndarray, scale: float = 1.0,
              m: int = POLYGON) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The inner polyhedra of the tool-acceleration and tilt cones as rows A_u u + A_x x + C <= 0.

    Args:
        coef: Path coefficients at N path positions.
        lim: The task-space limits (rows for those set).
        gravity: Gravity in the base frame in [m/s^2]. Shape (3,).
        scale: Factor <= 1 on a_max and tan(theta) (a safety margin).
        m: Sides of each polygon.

    Returns:
        A_u, A_x, C, each shape (N, r); every row divided by its limit's size (a_max, or
        tan(theta) |g|), so that the rows are of order one.
    """
    N = len(coef.p)
    parts = []
    if lim.tool_acceleration is not None:
        # |p_s u + p_ss x| = |L (u, x)| with L' L the Gram matrix of (p_s, p_ss): L = sqrt(Lambda) V'
        B = np.stack([coef.p_s, coef.p_ss], axis=2)  # (N, 3, 2)
        lam, V = np.linalg.eigh(np.einsum("nki,nkj->nij", B, B))
        L = np.sqrt(np.maximum(lam, 0.0))[:, :, None] * np.swapaxes(V, 1, 2)  # (N, 2, 2)
        a_max = lim.tool_acceleration * scale
        zero, one = np.zeros(N), np.ones(N)
        rows = _disc_rows(L[:, :, 0], L[:, :, 1], np.zeros((N, 2)), zero, zero, a_max * one, m)
        parts.append(tuple(r / lim.tool_acceleration for r in rows))
    if lim.liquid_tilt is not None:
        # e = p_s u + p_ss x - g; |P_c e| in the basis (b1, b2) against tan(theta) c'e
        b1, b2 = _orthonormal_complement(coef.c)
        P = np.stack([b1, b2], axis=1)  # (N, 2, 3)
        t = np.tan(lim.liquid_tilt) * scale
        wu, wx, w0 = (np.einsum("nij,nj->ni", P, x) for x in (coef.p_s, coef.p_ss, -np.broadcast_to(gravity, (N, 3))))
        cu, cx = np.einsum("ij,ij->i", coef.c, coef.p_s), np.einsum("ij,ij->i", coef.c, coef.p_ss)
        c0 = -coef.c @ gravity
        rows = _disc_rows(wu, wx, w0, t * cu, t * cx, t * c0, m)
        size = np.tan(lim.liquid_tilt) * float(np.linalg.norm(gravity))
        parts.append(tuple(r / size for r in rows))
    if not parts:
        return np.zeros((N, 0)), np.zeros((N, 0)), np.zeros((N, 0))
    A_u, A_x, C = (np.hstack([p[i] for p in parts]) for i in range(3))
    return A_u, A_x, C


def essential_rows(a_u: np.ndarray, a_x: np.ndarray, c: np.ndarray, u_max: np.ndarray | None = None,
                   x_top: np.ndarray | None = None, tol: float = 1e-9) -> np.ndarray:
    """Which rows A_u u + A_x x + C <= 0 (each (N, r)) to keep: a row parallel to a tighter one (a polygon
    side parallel to a straight line's motion, say) is dropped, and so is one that holds on the whole box
    |u| <= u_max, 0 <= x <= x_top (N,) when given, which must contain every (u, x) the other limits allow.

    The set the rows describe does not change; interior-point QPs stall on many parallel duplicates.
    """
    norm = np.hypot(a_u, a_x)
    live = norm > tol * np.maximum(np.abs(c), 1.0)
    safe = np.where(live, norm, 1.0)
    du, dx, b = a_u / safe, a_x / safe, -c / safe  # unit normal and offset: du u + dx x <= b
    same = (np.abs(du[:, :, None] * dx[:, None, :] - dx[:, :, None] * du[:, None, :]) < tol) & (
        du[:, :, None] * du[:, None, :] + dx[:, :, None] * dx[:, None, :] > 0)
    r = a_u.shape[1]
    order = np.arange(r)
    tighter = (b[:, None, :] < b[:, :, None]) | ((b[:, None, :] == b[:, :, None]) & (order[None, :] < order[:, None]))
    keep = live & ~np.any(same & tighter & live[:, None, :], axis=2)
    keep |= ~live & (c > 0)  # a row without coefficients that fails at rest stays, to be seen as infeasible
    if u_max is not None and x_top is not None:
        corner = np.max(np.stack([a_u * su * u_max[:, None] + a_x * sx * x_top[:, None]
                                  for su in (-1, 1) for sx in (0, 1)]), axis=0) + c
        keep &= ~(corner <= 0) | (c > 0)
    return keep


def path_rows(robot: SerialRobot, path: PathLike, s: np.ndarray, lim: TaskLimits, scale: float = 1.0,
              m: int = POLYGON) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """The rows of :func:`cone_rows` along ``path`` at the path positions ``s``, and the tool speed's
    bound on x there (capped at 1e8; None without a tool-speed limit)."""
    coef = path_coefficients(robot, path, s, lim.container_axis)
    a_u, a_x, c = cone_rows(coef, lim, np.asarray(robot.gravity, float), scale, m)
    top = None if lim.tool_speed is None else np.minimum(x_max(coef, lim, scale), 1e8)
    return a_u, a_x, c, top


def x_max(coef: ToolCoefficients, lim: TaskLimits, scale: float = 1.0) -> np.ndarray:
    """The tool speed's bound on x = s_dot^2: (scale v_max)^2 / |p_s|^2, inf where unbounded. Shape (N,)."""
    if lim.tool_speed is None:
        return np.full(len(coef.p), np.inf)
    with np.errstate(divide="ignore"):
        return (lim.tool_speed * scale) ** 2 / np.einsum("ij,ij->i", coef.p_s, coef.p_s)


def tilt_lambda_max(a: np.ndarray, c: np.ndarray, gravity: np.ndarray, theta: float, cap: float = 1.0,
                    iterations: int = 60) -> np.ndarray:
    """The largest lam in [0, cap] with tilt(lam a - g, c) <= theta at each sample (N,), by bisection.

    The feasible lam form an interval from 0 (a convex cone cut by a ray from a point inside it):
    at rest (lam = 0) the tilt must already hold, which :func:`static_tilt_check` ensures.
    """
    def ok(lam):
        return tilt_angle(lam[:, None] * a - gravity, c) <= theta

    hi = np.full(len(a), float(cap))
    done = ok(hi)
    lo = np.zeros(len(a))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        good = ok(mid)
        lo, hi = np.where(good, mid, lo), np.where(good, hi, mid)
    return np.where(done, cap, lo)


def time_scale(lim: TaskLimits, v: np.ndarray, a: np.ndarray, c: np.ndarray, gravity: np.ndarray) -> float:
    """The uniform time scaling k >= 1 after which the samples hold every task-space limit: slowing by k
    divides v by k and a by k^2 (the tilt follows from a / k^2 - g)."""
    r = ratios(lim, v, a, c, gravity)
    k = 1.0
    if r["tool_speed"] is not None:
        k = max(k, float(r["tool_speed"].max()))
    if r["tool_acc"] is not None:
        k = max(k, float(np.sqrt(r["tool_acc"].max())))
    if lim.liquid_tilt is not None and r["tilt"] is not None and r["tilt"].max() > 1.0:
        bad = r["tilt"] > 1.0
        lam = tilt_lambda_max(a[bad], c[bad], gravity, lim.liquid_tilt)
        k = max(k, float(1.0 / np.sqrt(max(lam.min(), 1e-300))))
    return k


def slow_segment(seg: Segment, k: float) -> Segment:
    """A trajectory segment run k times slower: q(t / k) (v / k, a / k^2, j / k^3)."""

    def scaled(poly: PPoly) -> PPoly:
        deg = poly.c.shape[0] - 1
        f = (1.0 / k) ** (deg - np.arange(deg + 1))
        return PPoly(poly.c * f.reshape(-1, *[1] * (poly.c.ndim - 1)), poly.x * k)

    if isinstance(seg, PathSegment):
        return PathSegment(seg.path, scaled(seg.s_of_t))
    if isinstance(seg, JointPolySegment):
        return JointPolySegment(scaled(seg.poly))
    raise TypeError(f"cannot time-scale a {type(seg).__name__}")


def segment_time_scale(seg: Segment, robot: SerialRobot, lim: TaskLimits, rate: float = 4000.0,
                       safety: float = 1e-4) -> float:
    """The uniform time scaling k >= 1 (times 1 + ``safety`` when > 1) after which a segment holds the task-space
    limits, from samples at ``rate`` [Hz] and at every breakpoint of its polynomial."""
    poly = seg.s_of_t if isinstance(seg, PathSegment) else seg.poly
    t = np.unique(np.concatenate([np.linspace(0.0, seg.duration, max(2, int(seg.duration * rate) + 1)),
                                  np.clip(poly.x - poly.x[0], 0.0, seg.duration)]))
    q, qd, qdd, _ = seg.evaluate(t)
    return samples_time_scale(robot, lim, q, qd, qdd, safety)


def samples_time_scale(robot: SerialRobot, lim: TaskLimits, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                       safety: float = 1e-4) -> float:
    """The uniform time scaling k >= 1 (times 1 + ``safety`` when > 1) after which joint samples q, q_dot,
    q_ddot (each (N, n)) hold the task-space limits."""
    coef = tool_coefficients(robot, q, qd, qdd, lim.container_axis)
    k = time_scale(lim, coef.p_s, coef.p_ss, coef.c, np.asarray(robot.gravity, float))
    return k * (1 + safety) if k > 1.0 else 1.0


def task_limit_names(lim: TaskLimits) -> str:
    """The task-space limits set, in words: e.g. "tool speed, liquid tilt"."""
    names = {"tool_speed": "tool speed", "tool_acceleration": "tool acceleration", "liquid_tilt": "liquid tilt"}
    return ", ".join(words for key, words in names.items() if getattr(lim, key) is not None)


def static_tilt_check(robot: SerialRobot, path: PathLike, lim: TaskLimits | None, segment: int,
                      s: ArrayLike | None = None) -> None:
    """Raise InfeasibleError where the container is tilted past the limit at rest (e = -g) along the path.

    Checked at ``s`` (default 501 points). No speed helps there: slowing down only brings e to -g.
    """
    if lim is None or lim.liquid_tilt is None:
        return
    s = np.linspace(0.0, path.length, 501) if s is None else np.asarray(s, float)
    coef = path_coefficients(robot, path, s, lim.container_axis)
    g = np.asarray(robot.gravity, float)
    rest = tilt_angle(np.broadcast_to(-g, coef.c.shape), coef.c)
    k = int(np.argmax(rest))
    if rest[k] > lim.liquid_tilt:
        p = coef.p[k]
        raise InfeasibleError(
            f"segment {segment}: at rest the container is already tilted {np.degrees(rest[k]):.2f} deg from "
            f"upright at s = {s[k]:.4f} (tool at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m), past the liquid_tilt "
            f"limit {np.degrees(lim.liquid_tilt):.2f} deg: no trajectory can follow this path", s=float(s[k]))


__all__ = ["POLYGON", "ToolCoefficients", "cone_rows", "essential_rows", "path_coefficients", "path_rows",
           "ratios", "samples_time_scale", "segment_time_scale", "slow_segment", "static_tilt_check",
           "tilt_angle", "tilt_lambda_max", "time_scale", "task_limit_names", "tool_coefficients", "worst_ratio",
           "x_max"]
