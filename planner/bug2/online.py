"""Bug2 run online: a jerk-limited Ruckig controller that never stops on the way.

:class:`OnlineBug2` (on :class:`planner.timing.online.OnlineController`) drives the tool along
Bug2 as a robot would that sees a pillar only when it comes within its sensing range; the
``ruckig_online`` planner (:mod:`planner.timing.ruckig_online`) runs it under torque bounds. Design
(Ruckig on the path parameter, one 1-DoF controller at 1 kHz, the joint state by the chain rule
q_dot = q' s_dot, q_ddot = q'' s_dot^2 + q' s_ddot):

1. *m-line*: the joint path of the straight line from the tool to m2 (dense IK, branch
   continuity); Ruckig on its arc length s towards (L, 0, 0) under uniform bounds
   (s_dot, s_ddot, s_dddot) holding the joint limits (:func:`planner.timing.ruckig_motion.path_bounds`),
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

The run does not claim to follow the Bug2 path (the verifier judges limits, clearance, m1 and m2).

This module sits in the timing layer (it runs a timing controller) while living with Bug2; the
rest of :mod:`planner.bug2` sits with the paths.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from planner.bug2.geometry import Bug2Path, Line, min_distance_to_circles
from planner.bug2.motion import lift
from planner.bug2.rounding import SmoothedCurve, rounded_detour
from planner.errors import InfeasibleError, PathError, PlannerError, SolverError
from planner.limits import Limits
from planner.paths.base import SplinePath
from planner.paths.cartesian import Curve, joint_path
from planner.paths.motion import Motion
from planner.timing.online import OnlineController, hermite_ppoly
from planner.timing.ruckig_motion import UNLIMITED_JERK, bounds_table, path_bounds
from planner.trajectory import PathLike

RHO_MAX = 0.05     # [m] largest fillet radius
RHO_MIN = 2e-3     # [m] smallest fillet radius tried
EXTRA = 2e-3       # [m] the rounded detour keeps this beyond the clearance (spline deviation)
SMOOTH_SIGMA = 0.015  # [m] width of the Gaussian that spreads a rounded detour's curvature jumps
SPLICE = 0.1       # [m] length over which a new path fades into the state of the old one
TAIL = 0.1         # [m] m-line kept after a detour's last fillet (at most up to m2)
STOP_SHARE = 0.5   # the tool can stop within this share of (sensing range - clearance)
CRUISE_SHARE = 0.97  # share of the largest constant path speed used round a pillar
_DS = 2e-3         # [m] IK sampling step


class _Window:
    """A stretch [s0, s1] of a path, itself a path (for :func:`path_bounds` on part of it)."""

    def __init__(self, path, s0: float, s1: float):
        self.path, self.s0, self.length = path, float(s0), float(s1 - s0)

    def eval(self, s, order: int = 0):
        return self.path.eval(np.asarray(s, float) + self.s0, order)


def cruise_speed(path: PathLike, limits: Limits, s0: float, s1: float) -> float:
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


def line_bounds(path: PathLike, limits: Limits, stop_within: float) -> tuple[float, float, float]:
    """Uniform path bounds along a line, the speed capped so that a stop takes at most ``stop_within`` [m].

    The largest share beta of the velocity bound (on a geometric grid) whose bounds are positive and
    stop in time.
    """
    best = None
    bounds = bounds_table(path, limits)
    for beta in np.geomspace(1.0, 1e-3, 61):
        b = bounds(float(beta))
        if min(b) <= 0 or not np.all(np.isfinite(b)):
            continue
        if stop_distance(*b) <= stop_within:
            return b
        best = b
    if best is None:
        raise InfeasibleError("ruckig_online: no path-parameter limits satisfy the joint limits along the m-line")
    raise InfeasibleError(f"ruckig_online: the tool cannot stop within {stop_within * 1e3:.1f} mm at any speed "
                          "the m-line allows; increase the sensing range")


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


class OnlineBug2:
    """One online run: phases on successive paths, every control period recorded.

    Args:
        robot: A serial robot.
        motion: The Bug2 task's :class:`~planner.paths.motion.Motion` (:func:`planner.bug2.motion.bug2_motion`).
        sensing: Sensing range in [m]; must exceed the motion's clearance.
        dt: Control period in [s].
        limits: Joint limits the run holds (v, a, j).
    """

    def __init__(self, robot, motion: Motion, sensing: float, dt: float, limits: Limits):
        m = motion
        ex = m.extras
        self.robot, self.limits, self.dt = robot, limits, dt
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
        curve: Curve | SmoothedCurve
        if sigma > 0:
            curve = SmoothedCurve(prims2d, sigma, self.z)
        else:
            curve = Curve(tuple(lift(p, self.z) for p in prims2d))
        # joint_path only samples the curve (points and arc lengths), which a SmoothedCurve does as a Curve
        path: SplinePath | _Spliced = joint_path(self.robot, cast(Curve, curve), self.pitch, self.pitch, q_start,
                                                 self.segment, _DS, self.roll)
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

    def run(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Drive the tool from m1 to m2: the samples (t [s] (N,), q, q_dot, q_ddot (N, n)), one per control period."""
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
                                  f"{list(self.bug2.detours[k].pillars)}) from where it is sensed: "
                                  + "; ".join(reasons))
        path, curve, s_in, s_out, v_c, b = plan
        pillars = ", ".join(str(i) for i in self.bug2.detours[k].pillars)
        why = f" ({'; '.join(reasons)})" if reasons else ""
        self.events.append(f"detour {k + 1}: pillar {pillars} sensed at {sd:.3f} m/s, replanned onto fillets "
                           f"{rho * 1e3:.1f} mm, round at {v_c:.3f} m/s{why}")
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


__all__ = ["OnlineBug2", "cruise_speed", "line_bounds", "stop_distance"]
