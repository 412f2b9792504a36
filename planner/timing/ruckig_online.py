"""``ruckig_online``: Bug2 run online by a jerk-limited Ruckig controller that never stops on the way.

Two parts.

:class:`OnlineController` is the online interface of Ruckig (Berscheid & Kroeger, "Jerk-limited
Real-time Trajectory Generation with Arbitrary Target States", RSS 2021): one call of
:meth:`~OnlineController.step` per control period computes the next state from the current one,
which may be moving; the target may change at any period and the next step starts from where the
motion is. ``intermediate_positions`` is never set (community Ruckig sends them to a remote
service).

:class:`RuckigOnline` drives the tool along Bug2 as a robot would that sees a pillar only when it
comes within its sensing range. Design (Ruckig on the path parameter, one 1-DoF controller at
1 kHz, the joint state by the chain rule q_dot = q' s_dot, q_ddot = q'' s_dot^2 + q' s_ddot):

1. *m-line*: the joint path of the straight line from the tool to m2 (dense IK, branch
   continuity); Ruckig on its arc length s towards (L, 0, 0) under uniform bounds
   (s_dot, s_ddot, s_dddot) holding the joint limits (:func:`planner.timing.ruckig_.path_bounds`),
   its speed capped so that the tool could stop within half the free sensing distance
   (sensing range minus clearance).
2. *sensing*: when the tool comes within the sensing range of a pillar of the next Bug2 detour,
   the detour is rounded: the m-line, the boundary arcs (radius + clearance + ``EXTRA``) and the
   leave line are joined by fillets of radius rho, each tangent to both neighbours and outside the
   pillars (the hit, switch and leave corners are cut on the free side). The controller replans
   from its moving state: it slows on the straight lead-in to the cruise speed of the rounded part
   (the largest constant s_dot with |q'| s_dot <= v, |q''| s_dot^2 <= a, |q'''| s_dot^3 <= j), holds it
   round the pillar and, back on the m-line, returns to phase 1. rho starts at
   min(``RHO_MAX``, (sensing range - clearance) / 4) and halves while the lead-in is too short.
3. The 1 kHz samples (q, q_dot, q_ddot) become a quintic Hermite ``PPoly`` (C2, exact at every
   sample), so the verifier's 1 ms grid sees the controller's own states.

Fillets make the path C1 with curvature jumps, which no jerk-limited follower passes at speed
(the centripetal acceleration would jump): the rounded curve is convolved with a Gaussian of
width sigma = min(``SMOOTH_SIGMA``, rho / 2) in s before IK, spreading each jump over about
4 sigma; it is checked to stay outside every pillar's clearance (the arcs keep ``EXTRA`` for the
smoothing's inward pull). Where a new path takes over (sensing, back on the m-line) it is
spliced onto the old one's (q, q', q'') by a quintic correction fading over ``SPLICE``, so the
joint motion stays C2 across every replan. With a torque limit the kinematic limits are
time-scaled (v kappa, a kappa^2, j kappa^3) and the run repeated until the torques hold.

The planner reports the online duration next to the offline ``ruckig`` plan's, which rests at
every corner; it does not claim to follow the Bug2 path (the verifier judges limits, clearance,
m1 and m2).
"""

from __future__ import annotations

import math

import numpy as np
import ruckig
from scipy.interpolate import PPoly

from planner.errors import InfeasibleError, PathError, PlannerError, SolverError
from planner.limits import Limits
from planner.paths.bug2 import Arc, Bug2Path, Line, min_distance_to_circles
from planner.paths.bug2_motion import lift
from planner.paths.cartesian import Curve, joint_path
from planner.timing.base import PlanContext, Planner
from planner.timing.ruckig_ import UNLIMITED_JERK, path_bounds
from planner.trajectory import JointPolySegment, Trajectory

DT = 1e-3          # [s] control period
RHO_MAX = 0.05     # [m] largest fillet radius
RHO_MIN = 2e-3     # [m] smallest fillet radius tried
EXTRA = 2e-3       # [m] the rounded detour keeps this beyond the clearance (spline deviation)
SMOOTH_SIGMA = 0.015  # [m] width of the Gaussian that spreads a rounded detour's curvature jumps
SPLICE = 0.1       # [m] length over which a new path fades into the state of the old one
TAIL = 0.1         # [m] m-line kept after a detour's last fillet (at most up to m2)
STOP_SHARE = 0.5   # the tool can stop within this share of (sensing range - clearance)
CRUISE_SHARE = 0.97  # share of the largest constant path speed used round a pillar
_DS = 2e-3         # [m] IK sampling step


class OnlineController:
    """Ruckig's online interface: one jerk-limited step per control period from any current state.

    Args:
        n_dof: Degrees of freedom n.
        limits: Velocity, acceleration and jerk limits (``v_max``, ``a_max``, ``j_max``, shape (n,));
            no jerk limit stands for 1e7 units/s^3. Position limits are not enforced (Ruckig's are
            not used; the verifier checks them).
        dt: Control period in [s].
    """

    def __init__(self, n_dof: int, limits: Limits, dt: float = DT):
        self.n = int(n_dof)
        self.dt = float(dt)
        self._otg = ruckig.Ruckig(self.n, self.dt)
        self._inp = ruckig.InputParameter(self.n)
        self._out = ruckig.OutputParameter(self.n)
        self._finished = False
        self.set_limits(limits)
        self.reset(np.zeros(self.n))
        self.set_target(np.zeros(self.n))

    def set_limits(self, limits: Limits) -> None:
        """New velocity, acceleration and jerk limits from the next step on."""
        n = self.n
        j = limits.j_max if limits.j_max is not None else np.full(n, UNLIMITED_JERK)
        self._inp.max_velocity = _vec(limits.v_max, n)
        self._inp.max_acceleration = _vec(limits.a_max, n)
        self._inp.max_jerk = _vec(j, n)
        self._finished = False

    def reset(self, q, qd=None, qdd=None) -> None:
        """Set the current state (positions, velocities in units/s, accelerations in units/s^2; shape (n,))."""
        n = self.n
        self._inp.current_position = _vec(q, n)
        self._inp.current_velocity = _vec(0.0 if qd is None else qd, n)
        self._inp.current_acceleration = _vec(0.0 if qdd is None else qdd, n)
        self._finished = False

    def set_target(self, q, qd=None, qdd=None) -> None:
        """Target state (shape (n,)); velocity and acceleration default to rest. Takes effect at the next step."""
        n = self.n
        self._inp.target_position = _vec(q, n)
        self._inp.target_velocity = _vec(0.0 if qd is None else qd, n)
        self._inp.target_acceleration = _vec(0.0 if qdd is None else qdd, n)
        self._finished = False

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The current (q, qd, qdd), each shape (n,)."""
        i = self._inp
        return np.array(i.current_position), np.array(i.current_velocity), np.array(i.current_acceleration)

    @property
    def finished(self) -> bool:
        """Whether the last step reached the target state."""
        return self._finished

    def step(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance one control period; returns the new (q, qd, qdd), each shape (n,).

        Raises:
            SolverError: Ruckig rejected the input or found no trajectory (its error chained).
        """
        try:
            result = self._otg.update(self._inp, self._out)
        except ruckig.RuckigError as e:
            raise SolverError(f"ruckig (online) failed: {e}") from e
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            raise SolverError(f"ruckig (online) failed: {result} from state {self.state} to target "
                              f"{list(self._inp.target_position)}")
        self._finished = result == ruckig.Result.Finished
        out = self._out
        out.pass_to_input(self._inp)
        return np.array(out.new_position), np.array(out.new_velocity), np.array(out.new_acceleration)

    def plan(self) -> ruckig.Trajectory:
        """The whole trajectory Ruckig would follow from the current state to the target (no stepping)."""
        traj = ruckig.Trajectory(self.n)
        try:
            result = ruckig.Ruckig(self.n).calculate(self._inp, traj)
        except ruckig.RuckigError as e:
            raise SolverError(f"ruckig (online) failed: {e}") from e
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            raise SolverError(f"ruckig (online) failed: {result}")
        return traj

    def run_to_target(self, q0, qd0, qdd0, target_q, target_qd=None, target_qdd=None,
                      max_steps: int = 100_000) -> tuple[np.ndarray, ...]:
        """Run from a (possibly moving) state to a target state.

        Returns:
            (t, q, qd, qdd): times in [s], shape (N,), and states at them, each shape (N, n); the first
            row is the initial state, the last the first period at or after arrival (Ruckig carries the
            target state on at its acceleration for the rest of that period).

        Raises:
            SolverError: Ruckig failed, or the target was not reached within ``max_steps``.
        """
        self.reset(q0, qd0, qdd0)
        self.set_target(target_q, target_qd, target_qdd)
        inp, out, update = self._inp, self._out, self._otg.update
        rows = [(inp.current_position, inp.current_velocity, inp.current_acceleration)]
        working = ruckig.Result.Working
        for _ in range(max_steps):  # step() unrolled: this loop runs for every control period
            try:
                result = update(inp, out)
            except ruckig.RuckigError as e:
                raise SolverError(f"ruckig (online) failed: {e}") from e
            if result != working and result != ruckig.Result.Finished:
                raise SolverError(f"ruckig (online) failed: {result}")
            rows.append((out.new_position, out.new_velocity, out.new_acceleration))
            out.pass_to_input(inp)
            if result != working:
                self._finished = True
                break
        else:
            raise SolverError(f"ruckig (online) did not reach the target in {max_steps} steps")
        q, qd, qdd = (np.array([r[k] for r in rows]) for k in range(3))
        return np.arange(len(rows)) * self.dt, q, qd, qdd


def _vec(x, n: int) -> list[float]:
    return np.broadcast_to(np.asarray(x, float), (n,)).astype(float).tolist()


def hermite_ppoly(t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> PPoly:
    """Quintic Hermite interpolation of sampled states: C2, exact q, qd, qdd at every sample.

    Args:
        t: Sample times in [s], increasing. Shape (N,).
        q, qd, qdd: States at the samples. Shape (N, n).
    """
    h = np.diff(t)[:, None]
    q0, q1, v0, v1, a0, a1 = q[:-1], q[1:], qd[:-1], qd[1:], qdd[:-1], qdd[1:]
    dq = q1 - q0
    c3 = (20 * dq - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h**2) / (2 * h**3)
    c4 = (-30 * dq + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4)
    c5 = (12 * dq - 6 * (v1 + v0) * h + (a1 - a0) * h**2) / (2 * h**5)
    return PPoly(np.stack([c5, c4, c3, a0 / 2, v0, q0]), t)


class _Window:
    """A stretch [s0, s1] of a path, itself a path (for :func:`path_bounds` on part of it)."""

    def __init__(self, path, s0: float, s1: float):
        self.path, self.s0, self.length = path, float(s0), float(s1 - s0)

    def eval(self, s, order: int = 0):
        return self.path.eval(np.asarray(s, float) + self.s0, order)


def cruise_speed(path, limits: Limits, s0: float, s1: float) -> float:
    """Largest constant s_dot on [s0, s1] with |q'| s_dot <= v, |q''| s_dot^2 <= a, |q'''| s_dot^3 <= j.

    Sampled every 0.25 mm at most, finer than the 2 mm IK knots on which a spline's q''' is constant.
    """
    s = np.linspace(s0, s1, max(2001, int(np.ceil((s1 - s0) / 2.5e-4)) + 1))
    d1, d2, d3 = (np.abs(path.eval(s, k)) for k in (1, 2, 3))
    j = limits.j_max if limits.j_max is not None else np.full_like(limits.v_max, UNLIMITED_JERK)
    with np.errstate(divide="ignore"):
        return float(min(np.min(limits.v_max / d1), np.min(np.sqrt(limits.a_max / d2)), np.min(np.cbrt(j / d3))))


def stop_distance(v: float, a: float, j: float) -> float:
    """Distance a jerk-limited 1-DoF motion needs to stop from speed v (acceleration 0); v, a, j > 0."""
    if v * j >= a * a:
        return v * v / (2 * a) + v * a / (2 * j)
    return v * math.sqrt(v / j)


def _s_limits(sd: float, sdd: float, sddd: float) -> Limits:
    """Limits of the 1-DoF path parameter: s_dot, s_ddot, s_dddot bounds."""
    one = lambda x: np.array([float(x)])  # noqa: E731
    return Limits(q_min=one(-1e9), q_max=one(1e9), v_max=one(sd), a_max=one(sdd), j_max=one(sddd))


def line_bounds(path, limits: Limits, stop_within: float) -> tuple[float, float, float]:
    """Uniform path bounds along a line, the speed capped so that a stop takes at most ``stop_within`` [m].

    The largest share beta of the velocity bound (on a geometric grid) whose bounds are positive and
    stop in time.
    """
    best = None
    for beta in np.geomspace(1.0, 1e-3, 61):
        b = path_bounds(path, limits, float(beta))
        if min(b) <= 0 or not np.all(np.isfinite(b)):
            continue
        if stop_distance(*b) <= stop_within:
            return b
        best = b
    if best is None:
        raise InfeasibleError("ruckig_online: no path-parameter limits satisfy the joint limits along the m-line")
    raise InfeasibleError(f"ruckig_online: the tool cannot stop within {stop_within * 1e3:.1f} mm at any speed "
                          "the m-line allows; increase the sensing range")


# ----------------------------------------------------------------------------- rounded detours
def _ang(v) -> float:
    return math.atan2(float(v[1]), float(v[0]))


def _arc(center, radius: float, a0: float, a1: float, sign: float) -> Arc:
    """Arc from angle a0 to a1 turning with ``sign`` (+1 counter-clockwise)."""
    return Arc(center, radius, a0, sign * ((sign * (a1 - a0)) % (2 * math.pi)))


def _fillet_line_circle(p, u, n_free, c, R: float, rho: float, first: bool):
    """Fillet of radius rho tangent to the line p + t u (its centre on side n_free) and outside circle (c, R).

    Returns (centre, t of the line tangency, circle tangency point), the smaller t if ``first``, or None.
    """
    w = p + rho * n_free - c
    b = float(w @ u)
    disc = b * b - (float(w @ w) - (R + rho) ** 2)
    if disc < 0:
        return None
    t = -b - math.sqrt(disc) if first else -b + math.sqrt(disc)
    F = p + t * u + rho * n_free
    return F, t, c + R * (F - c) / (R + rho)


def _fillet_circles(ci, ri: float, cj, rj: float, rho: float, corner):
    """Fillet of radius rho outside both circles, the one nearer ``corner``: (centre, tangency on i, on j)."""
    a, b = ri + rho, rj + rho
    d = float(np.hypot(*(cj - ci)))
    if d <= 0 or d > a + b or d < abs(a - b):
        return None
    x = (d * d + a * a - b * b) / (2 * d)
    h = math.sqrt(max(a * a - x * x, 0.0))
    e = (cj - ci) / d
    nrm = np.array([-e[1], e[0]])
    F = min((ci + x * e + h * nrm, ci + x * e - h * nrm), key=lambda f: float(np.hypot(*(f - corner))))
    return F, ci + ri * (F - ci) / a, cj + rj * (F - cj) / b


def rounded_detour(path: Bug2Path, k: int, p_from: np.ndarray, rho: float, extra: float, tail: float
                   ) -> tuple[list, float, float] | None:
    """Detour ``k`` of a Bug2 path from the tool at ``p_from`` (on the m-line), its corners filleted.

    Args:
        path: The Bug2 path (its arcs have radius r + clearance).
        k: 0-based detour index.
        p_from: Tool position on the m-line before the hit point in [m]. Shape (2,).
        rho: Fillet radius in [m].
        extra: Added to every arc radius in [m].
        tail: Length of m-line kept after the last fillet in [m] (at most up to the goal).

    Returns:
        (primitives, s where the first fillet starts, s where the last one ends), or None when rho
        does not fit (the lead-in, an arc or the leave line too short).
    """
    d = path.detours[k]
    arcs = [p for p, s0 in zip(path.primitives, path.breaks[:-1])
            if isinstance(p, Arc) and d.s_hit - 1e-9 <= s0 < d.s_leave - 1e-9]
    sigma = 1.0 if arcs[0].sweep > 0 else -1.0          # the pillar arcs' turn
    free = lambda u: -sigma * np.array([-u[1], u[0]])   # noqa: E731 - the fillets' side of a line
    m = path.goal - path.start
    m = m / np.hypot(*m)
    u_in = m if float((d.hit - p_from) @ m) >= 0 else -m
    to_goal = path.goal - d.leave
    if np.hypot(*to_goal) <= 1e-9:
        return None  # a leave point at the goal: nothing to fillet onto
    u_out = m if float(to_goal @ m) >= 0 else -m
    circles = [(a.center, a.radius + extra) for a in arcs]
    first = _fillet_line_circle(p_from, u_in, free(u_in), *circles[0], rho, True)
    last = _fillet_line_circle(d.leave, u_out, free(u_out), *circles[-1], rho, False)
    if first is None or last is None or first[1] <= 0:
        return None
    room = float(to_goal @ u_out)
    if last[1] <= 0 or last[1] >= room:
        return None
    prims: list = [Line(p_from, p_from + first[1] * u_in)]
    fillets = [(first[0], prims[0].end, first[2])]  # (centre, entry, exit)
    for i in range(len(arcs) - 1):
        f = _fillet_circles(*circles[i], *circles[i + 1], rho, arcs[i].end)
        if f is None:
            return None
        fillets.append(f)
    fillets.append((last[0], last[2], d.leave + last[1] * u_out))
    for i, (F, a_in, a_out) in enumerate(fillets):
        prims.append(_arc(F, rho, _ang(a_in - F), _ang(a_out - F), -sigma))
        if i < len(arcs):
            c, R = circles[i]
            nxt = fillets[i + 1][1]
            arc = _arc(c, R, _ang(a_out - c), _ang(nxt - c), sigma)
            if abs(arc.sweep) > abs(arcs[i].sweep) + 1e-6:
                return None  # the fillets at both ends of this arc overlap
            prims.append(arc)
    end = fillets[-1][2]
    prims.append(Line(end, end + min(tail, room - last[1]) * u_out))
    s_first = prims[0].length
    s_last = sum(p.length for p in prims[:-1])
    return prims, s_first, s_last


# ----------------------------------------------------------------------------- the planner
class RuckigOnline(Planner):
    """Online Bug2: jerk-limited Ruckig on the path parameter, detours rounded when a pillar is sensed."""

    name = "ruckig_online"
    follows_path = False
    claims_jerk = True

    def applies(self, ctx: PlanContext) -> bool:
        return (ctx.motion is not None and "bug2_path" in getattr(ctx.motion, "extras", {})
                and ctx.options.get("ruckig_online", {}).get("sensing_range") is not None)

    def _plan(self, ctx: PlanContext):
        opts = ctx.options.get("ruckig_online", {})
        sensing, dt = float(opts["sensing_range"]), float(opts.get("dt", DT))
        kappa, notes = 1.0, []
        for _ in range(8):
            run = _OnlineBug2(ctx, sensing, dt, ctx.limits if kappa == 1.0 else ctx.limits.scaled(kappa))
            t, q, qd, qdd = run.run()
            ratio = _torque_ratio(ctx, q, qd, qdd)
            if ratio <= 1.0:
                break
            kappa *= 0.98 / math.sqrt(ratio)
        else:
            raise InfeasibleError(f"ruckig_online: the torques exceed their bounds {ratio:.3f}x even with the "
                                  f"kinematic limits time-scaled by {kappa:.3f}")
        if kappa < 1.0:
            notes.append(f"kinematic limits scaled by {kappa:.4f} (v), {kappa**2:.4f} (a), {kappa**3:.4f} (j) "
                         "to meet the torque bounds")
        traj = Trajectory((JointPolySegment(hermite_ppoly(t, q, qd, qdd)),), jerk_defined=True)
        extras = dict(run.extras, torque_scale=kappa)
        offline = _offline_duration(ctx)
        extras["online_duration_s"] = float(t[-1])
        extras["offline_duration_s"] = offline
        speed = np.linalg.norm(qd, axis=1)
        extras["min_joint_speed_inside"] = float(speed[1:-1].min()) if len(speed) > 2 else 0.0
        off = f"{offline:.3f} s" if offline is not None else "n/a"
        msg = (f"online Bug2 at {1 / run.dt:.0f} Hz, sensing range {run.sensing * 1e3:.0f} mm: {t[-1]:.3f} s "
               f"without stopping (offline ruckig, resting at every corner: {off}); " + "; ".join(run.events + notes))
        return traj, msg, extras


def _torque_ratio(ctx: PlanContext, q, qd, qdd) -> float:
    """Peak |tau| / tau_max over the samples (0 without a torque bound); gravity alone too much raises."""
    tau_max = ctx.limits.tau_max
    if tau_max is None:
        return 0.0
    g = float(np.max(np.abs(ctx.robot.gravity_torque(q, ctx.payload)) / tau_max))
    if g > 1.0:
        raise InfeasibleError(f"ruckig_online: holding the arm against gravity alone needs {g:.3f}x the torque "
                              "bound somewhere along the path")
    return float(np.max(np.abs(ctx.robot.inverse_dynamics(q, qd, qdd, ctx.payload)) / tau_max))


def _offline_duration(ctx: PlanContext) -> float | None:
    from planner.timing.ruckig_ import Ruckig

    res = Ruckig().plan(ctx)
    return None if res.trajectory is None else float(res.trajectory.duration)


class _SmoothedCurve:
    """A rounded detour with its curvature jumps spread out: the planar curve p(s) convolved with a
    Gaussian of standard deviation ``sigma`` [m] in s, at height ``z``.

    A jerk-limited follower cannot pass a curvature jump at speed (the centripetal acceleration
    would jump); the convolution makes the curve C-infinity, leaves the straight ends exact (the
    end lines are extended beyond them), pulls arcs towards their centres by about
    sigma^2 / (2 r) and is evaluated by quadrature at every sample, so that IK sees a smooth
    curve. s stays the parameter of the unsmoothed curve (close to arc length).
    """

    def __init__(self, prims, sigma: float, z: float):
        self.path = Bug2Path(prims[0].start, prims[-1].end, tuple(prims))
        self.length, self.sigma, self.z = self.path.length, float(sigma), float(z)
        tau = np.linspace(-4.0, 4.0, 321) * self.sigma
        w = np.exp(-0.5 * (tau / self.sigma) ** 2)
        self._tau, self._w = tau, w / w.sum()
        self._t0 = prims[0].eval(np.array([0.0]), 1)[0]
        self._t1 = prims[-1].eval(np.array([prims[-1].length]), 1)[0]

    def _raw(self, s: np.ndarray) -> np.ndarray:
        out = self.path.eval(np.clip(s, 0.0, self.length))
        before, after = s < 0, s > self.length
        out[before] = self.path.start + s[before, None] * self._t0
        out[after] = self.path.goal + (s[after, None] - self.length) * self._t1
        return out

    def point(self, s) -> np.ndarray:
        """Smoothed planar points at parameters ``s`` [m]. Shape (N, 2)."""
        s = np.atleast_1d(np.asarray(s, float))
        grid = (s[:, None] + self._tau[None]).ravel()
        return np.einsum("nk,nkj->nj", np.broadcast_to(self._w, (len(s), len(self._w))),
                         self._raw(grid).reshape(len(s), len(self._tau), 2))

    def sample(self, ds: float) -> tuple[np.ndarray, np.ndarray]:
        """Points (N, 3) in [m] and their parameters s (N,), spaced at most ``ds``."""
        s = np.linspace(0.0, self.length, max(2, int(np.ceil(self.length / ds)) + 1))
        p = self.point(s)
        return np.column_stack([p, np.full(len(s), self.z)]), s


class _Spliced:
    """A path plus a quintic correction fading out over ``ell`` [m], so that it starts exactly at
    (q, q', q'') of the path it takes over from: the joint state stays C2 across a switch."""

    def __init__(self, path, state: tuple[np.ndarray, np.ndarray, np.ndarray], ell: float):
        self.path, self.length, self.dof = path, path.length, path.dof
        self.ell = min(ell, path.length)
        d = [state[k] - path.eval(np.array([0.0]), k)[0] for k in range(3)]
        self.offset = float(np.max(np.abs(d[0])))
        z = np.zeros_like(d[0])
        self._fade = hermite_ppoly(np.array([0.0, self.ell]), np.array([d[0], z]), np.array([d[1], z]),
                                   np.array([d[2], z]))

    def eval(self, s, order: int = 0) -> np.ndarray:
        s = np.clip(np.atleast_1d(np.asarray(s, float)), 0.0, self.length)
        inside = (s < self.ell)[:, None]
        return self.path.eval(s, order) + np.where(inside, self._fade(np.minimum(s, self.ell), order), 0.0)


class _Reject(Exception):
    """A fillet radius that does not do (internal)."""


class _OnlineBug2:
    """One online run: phases on successive paths, every control period recorded."""

    def __init__(self, ctx: PlanContext, sensing: float, dt: float, limits: Limits):
        m = ctx.motion
        ex = m.extras
        self.robot, self.limits, self.dt = ctx.robot, limits, dt
        self.bug2: Bug2Path = ex["bug2_path"]
        self.z = float(ex["z"])
        self.roll = float(ex.get("roll", 0.0))
        pitches = ex.get("pitch", [None])
        if pitches[0] is not None and max(pitches) - min(pitches) > 1e-12:
            raise PathError("ruckig_online needs one tool pitch along the whole path; give task.tool_pitch")
        self.pitch = pitches[0]
        self.sensing, self.clearance = sensing, float(m.clearance)
        if not sensing > self.clearance:
            raise InfeasibleError(f"ruckig_online: the sensing range {sensing:.4g} m must exceed the clearance "
                                  f"{self.clearance:.4g} m")
        self.free = sensing - self.clearance
        self.rho0 = min(RHO_MAX, self.free / 4)
        self.pillars = [(np.asarray(c, float), float(r)) for c, r in m.obstacles]
        self.q0 = np.asarray(m.joint_waypoints[0], float)
        self.ctl = OnlineController(1, _s_limits(1, 1, 1), dt)
        self.records: list[tuple[object, list]] = []   # (path, [(s, sd, sdd), ...])
        self.events: list[str] = []
        self.extras: dict = {"fillet_radius_m": [], "cruise_speed": [], "sensed_at": [], "splice_offset_rad": []}
        self.segment = 0

    # -- paths
    def _joint_path(self, prims2d, prev=None, sigma: float = 0.0):
        """Joint path along planar primitives (smoothed if ``sigma`` > 0), C2-spliced onto ``prev`` = (path, s);
        returns it with its Cartesian curve."""
        self.segment += 1
        q_start = self.q0 if prev is None else prev[0].eval(np.array([prev[1]]))[0]
        if sigma > 0:
            curve = _SmoothedCurve(prims2d, sigma, self.z)
        else:
            curve = Curve(tuple(lift(p, self.z) for p in prims2d))
        path = joint_path(self.robot, curve, self.pitch, self.pitch, q_start, self.segment, _DS, self.roll)
        if prev is not None:
            state = tuple(prev[0].eval(np.array([prev[1]]), k)[0] for k in range(3))
            path = _Spliced(path, state, SPLICE)
        return path, curve

    # -- stepping
    def _record(self, path, rows):
        if self.records and self.records[-1][0] is path:
            self.records[-1][1].extend(rows)
        else:
            self.records.append((path, rows))

    def _steps(self, path, until=None, max_steps: int = 200_000) -> tuple[float, float, float]:
        """Step the controller on ``path`` until it reaches its target or ``until(s)`` holds; the last state."""
        rows = []
        for _ in range(max_steps):
            s, sd, sdd = self.ctl.step()
            rows.append((float(s[0]), float(sd[0]), float(sdd[0])))
            if self.ctl.finished or (until is not None and until(rows[-1][0])):
                break
        else:
            raise SolverError(f"ruckig_online: no progress in {max_steps} control periods")
        self._record(path, rows)
        return rows[-1]

    def run(self):
        lim, bug2 = self.limits, self.bug2
        goal = bug2.goal
        p, prev, sd, sdd = bug2.start.copy(), None, 0.0, 0.0
        k = 0
        while np.hypot(*(goal - p)) > 1e-9:
            # 1. along the m-line towards m2
            line, _ = self._joint_path([Line(p, goal)], prev)
            b = line_bounds(line, lim, STOP_SHARE * self.free)
            if sd > b[0]:  # back from a detour faster than the cap: that speed's bounds
                b = path_bounds(line, lim, min(1.0, sd / path_bounds(line, lim, 1.0)[0] * (1 + 1e-9)))
            self.ctl.reset([0.0], [sd], [sdd])
            self.ctl.set_limits(_s_limits(*b))
            self.ctl.set_target([line.length])
            u = (goal - p) / np.hypot(*(goal - p))
            sensed = None
            if k < len(bug2.detours):
                group = [self.pillars[i] for i in bug2.detours[k].pillars]
                sensed = lambda s: min_distance_to_circles((p + s * u)[None], group)[0] <= self.sensing  # noqa: E731
            s_now = 0.0
            if sensed is None or not sensed(0.0):
                s_now, sd, sdd = self._steps(line, sensed)
                if sensed is None or not sensed(s_now):
                    break  # at m2
            p, prev = p + s_now * u, (line, s_now)
            self.extras["sensed_at"].append(p.tolist())
            # 2. round the pillars of detour k
            p, prev, sd, sdd = self._detour(k, p, prev, sd, sdd)
            k += 1
        return self._samples()

    def _detour(self, k: int, p, prev, sd: float, sdd: float):
        """Replan from the moving state onto detour k; returns the state back on the m-line."""
        reasons, rho = [], self.rho0
        while rho >= RHO_MIN:
            try:
                plan = self._round(k, p, prev, sd, sdd, rho)
                break
            except _Reject as e:
                reasons.append(f"fillet {rho * 1e3:.1f} mm: {e}")
                rho /= 2
        else:
            raise InfeasibleError(f"ruckig_online: cannot round detour {k + 1} (pillars "
                                  f"{list(self.bug2.detours[k].pillars)}) from where it is sensed: " + "; ".join(reasons))
        path, curve, s_in, s_out, v_c, b = plan
        pillars = ", ".join(str(i) for i in self.bug2.detours[k].pillars)
        self.events.append(f"detour {k + 1}: pillar {pillars} sensed at {sd:.3f} m/s, replanned onto fillets "
                           f"{rho * 1e3:.1f} mm, round at {v_c:.3f} m/s" + (f" ({'; '.join(reasons)})" if reasons else ""))
        self.extras["fillet_radius_m"].append(rho)
        self.extras["cruise_speed"].append(v_c)
        self.extras["splice_offset_rad"].append(path.offset)
        self.ctl.reset([0.0], [sd], [sdd])
        self.ctl.set_limits(_s_limits(*b))
        self.ctl.set_target([s_in], [v_c], [0.0])
        self._steps(path)                                     # slow down on the lead-in
        self.ctl.set_limits(_s_limits(v_c * (1 + 1e-9), max(b[1], 1e-3), max(b[2], 1e-3)))
        self.ctl.set_target([s_out], [v_c], [0.0])
        s, sd, sdd = self._steps(path)                        # round the pillar at constant speed
        return curve.point(s)[0], (path, s), sd, sdd

    def _round(self, k: int, p, prev, sd: float, sdd: float, rho: float):
        """The rounded detour k with fillets ``rho`` [m], its lead-in end, cruise end, cruise speed and the
        lead-in's path bounds; raises :class:`_Reject` saying why it does not do."""
        lim = self.limits
        got = rounded_detour(self.bug2, k, p, rho, EXTRA, TAIL)
        if got is None:
            raise _Reject("does not fit between the sensing point, the arcs and m2")
        prims, s_first, s_last = got
        inflated = [(c, r + self.clearance) for c, r in self.pillars]
        sigma = min(SMOOTH_SIGMA, rho / 2)
        if s_first <= sigma:
            raise _Reject("no straight lead-in left")
        try:
            path, curve = self._joint_path(prims, prev, sigma)
        except PlannerError as e:
            raise _Reject(str(e)) from e
        gap = float(min_distance_to_circles(curve.point(np.linspace(0.0, path.length, 2000)), inflated).min())
        if gap < 0.0:
            raise _Reject(f"the rounded curve comes {-gap * 1e3:.2f} mm inside the clearance of a pillar")
        s_out = min(s_last + 3 * sigma, path.length)
        why = "no path-parameter bounds on the lead-in"
        for s_in in s_first - sigma * np.array([1.0, 2.0, 3.0, 4.0]):  # the latest lead-in end that works
            if s_in <= 0:
                break
            v_c = CRUISE_SHARE * cruise_speed(path, lim, s_in, s_out)
            lead = _Window(path, 0.0, s_in)
            beta = max(sd, v_c) / path_bounds(lead, lim, 1.0)[0]
            b = path_bounds(lead, lim, min(1.0, beta * (1 + 1e-9)))
            if min(b) <= 0:
                continue
            left = float(np.hypot(*(self.bug2.goal - curve.point(s_out)[0])))
            if path.length - s_out > 10 * _DS:  # the m-line after the detour: its bounds at v_c
                tail = _Window(path, s_out, path.length)
                b_out = path_bounds(tail, lim, min(1.0, v_c / path_bounds(tail, lim, 1.0)[0] * (1 + 1e-9)))
            else:
                b_out = b
            if min(b_out) <= 0 or left < 1.5 * stop_distance(v_c, b_out[1], b_out[2]):
                raise _Reject(f"{left * 1e3:.0f} mm after the detour are too few to stop at m2")
            self.ctl.reset([0.0], [sd], [sdd])
            self.ctl.set_limits(_s_limits(*b))
            self.ctl.set_target([s_in], [v_c], [0.0])
            traj = self.ctl.plan()
            tt = np.arange(self.dt, traj.duration + self.dt, self.dt)  # moving forward after t = 0
            if min(traj.at_time(float(x))[1][0] for x in tt) > 0.0:
                return path, curve, s_in, s_out, v_c, b
            why = (f"the lead-in of {s_in * 1e3:.0f} mm is too short to go from {sd:.3f} to {v_c:.3f} m/s "
                   "without reversing")
        raise _Reject(why)

    def _samples(self):
        """Joint samples of every recorded control period, with the initial rest state first."""
        blocks = []
        for path, rows in self.records:
            if not rows:
                continue
            a = np.array(rows)
            if not blocks:
                a = np.vstack([[0.0, 0.0, 0.0], a])
            s, sd, sdd = a[:, 0], a[:, 1:2], a[:, 2:3]
            d1, d2 = path.eval(s, 1), path.eval(s, 2)
            blocks.append((path.eval(s), d1 * sd, d2 * sd**2 + d1 * sdd))
        if not blocks:
            raise InfeasibleError("ruckig_online: m1 and m2 coincide, there is no motion to run")
        q, qd, qdd = (np.vstack([b[i] for b in blocks]) for i in range(3))
        qd[-1] = 0.0
        qdd[-1] = 0.0
        return np.arange(len(q)) * self.dt, q, qd, qdd


__all__ = ["OnlineController", "RuckigOnline", "hermite_ppoly", "rounded_detour", "cruise_speed", "stop_distance"]
