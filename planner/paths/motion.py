"""A task's geometry as planners and the verifier see it: rest-to-rest joint paths and references.

Builders turn task waypoints into a :class:`Motion`: ``free_motion`` (joint lines, the seed's
"free motion"), ``line_motion`` (straight Cartesian lines, optionally with blended corners).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.errors import PathError, UnreachableError
from planner.paths.base import GeometricPath, JointLine
from planner.paths.blend import blend_polyline
from planner.paths.cartesian import Curve, Line3, joint_path

_REST_TOL = 1e-6  # [m] a resting waypoint must be reached this closely


@dataclass(frozen=True)
class Motion:
    """Geometry of one task.

    Attributes:
        segments: Joint paths, each followed rest-to-rest, in order.
        joint_waypoints: Joint configurations the baselines interpolate, in [rad]. Shape (k, n).
        cart_waypoints: Tool positions the trajectory must pass, in [m]. Shape (k, 3), or None.
        waypoint_tol: Allowed distance of the tool from each waypoint in [m]. Shape (k,).
        reference: The intended tool path, densely sampled, in [m]. Shape (M, 3), or None.
        stops: Indices into ``joint_waypoints`` where the arm rests.
        notes: What the builder chose (pitch, branch, blends) in words.
        key_configurations: Named configurations to report (Bug2: hit, bypass, leave points).
        obstacles: Pillars as (centre (2,), radius) in [m].
        clearance: Margin the tool keeps from a pillar's surface in [m].
    """

    segments: tuple[GeometricPath, ...]
    joint_waypoints: np.ndarray
    cart_waypoints: np.ndarray | None = None
    waypoint_tol: np.ndarray | None = None
    reference: np.ndarray | None = None
    stops: tuple[int, ...] = ()
    notes: tuple[str, ...] = ()
    key_configurations: dict = field(default_factory=dict)
    obstacles: tuple = ()
    clearance: float = 0.0
    extras: dict = field(default_factory=dict)


def ik_waypoints(robot, points: np.ndarray, pitch: float | None, q_start: np.ndarray | None = None
                 ) -> tuple[np.ndarray, list[float | None], list[str]]:
    """IK at every waypoint with branch continuity (the branch nearest the previous one).

    Returns:
        Joint waypoints (k, n), the pitch used at each point, and notes on the choices.

    Raises:
        UnreachableError: naming the 1-based point, its distance and the reach.
    """
    reach_check(robot, points)
    Q, pitches, notes = [], [], []
    q_prev = q_start
    has_pitch = robot.ik_orients
    if has_pitch and pitch is None:  # one pitch for the whole task, so the wrist does not swing between points
        common = robot.choose_common_pitch(points)
        if common is not None:
            pitch, q_first = common
            q_prev = q_first if q_prev is None else q_prev
            notes.append(f"tool pitch chosen {pitch:.4f} rad for every waypoint (the one that keeps all of them "
                         "farthest from the joint limits and the reach boundary)")
        else:
            notes.append("no single tool pitch reaches every waypoint: chosen point by point")
    for i, p in enumerate(np.asarray(points, float)):
        psi = pitch
        try:
            if has_pitch and psi is None:
                psi = robot.choose_pitch(p)
                notes.append(f"point {i + 1}: tool pitch chosen {psi:.4f} rad")
            sols = robot.ik(p, psi if has_pitch else None, near=q_prev)
        except UnreachableError as e:
            raise UnreachableError(f"point {i + 1} {_fmt(p)}: {e}", point=p, index=i + 1, distance=e.distance,
                                   reach=e.reach, joint=e.joint) from e
        if q_prev is None:
            q = sols[0]
            if hasattr(robot._ik, "branch_names"):
                notes.append(f"branch {robot._ik.branch_names(p, psi)[0]} at point 1")
        else:
            q = min(sols, key=lambda c: float(np.sum(((c - q_prev + np.pi) % (2 * np.pi) - np.pi) ** 2)))
            q = q_prev + ((q - q_prev + np.pi) % (2 * np.pi) - np.pi)
        Q.append(q)
        pitches.append(psi if has_pitch else None)
        q_prev = q
    return np.array(Q), pitches, notes


def reach_check(robot, points: np.ndarray) -> None:
    """Raise for the first point beyond the arm's reach, before any IK (pitch-independent)."""
    reach = getattr(robot._ik, "reach", None)
    if reach is None:
        return
    shoulder = np.array([0.0, 0.0, robot._ik.d1])
    for i, p in enumerate(np.asarray(points, float)):
        dist = float(np.linalg.norm(p - shoulder))
        if dist > reach + 1e-12:
            raise UnreachableError(
                f"point {i + 1} {_fmt(p)} is {dist:.4f} m from the shoulder {_fmt(shoulder)}; the reach is "
                f"{reach:.2f} m (L1 + L2 + L3)", point=p, index=i + 1, distance=dist, reach=reach)


def free_motion(robot, joint_waypoints: np.ndarray, cart_waypoints: np.ndarray | None = None,
                notes: tuple[str, ...] = ()) -> Motion:
    """Joint-space lines between joint waypoints, resting at each (the seed's free motion)."""
    Q = np.asarray(joint_waypoints, float)
    segs = tuple(JointLine(Q[i], Q[i + 1]) for i in range(len(Q) - 1))
    dense = np.vstack([seg.eval(np.linspace(0, seg.length, 200)) for seg in segs if seg.length > 0] or [Q])
    reference = robot.tool_positions(dense)
    cart = robot.tool_positions(Q) if cart_waypoints is None else np.asarray(cart_waypoints, float)
    return Motion(
        segments=segs, joint_waypoints=Q, cart_waypoints=cart, waypoint_tol=np.full(len(Q), _REST_TOL),
        reference=reference, stops=tuple(range(len(Q))), notes=tuple(notes),
    )


def line_motion(robot, points: np.ndarray, pitch: float | None, stop_at_waypoints: bool = True,
                blend_tolerance: float | None = None, ds: float = 0.002) -> Motion:
    """Straight Cartesian lines through ``points`` (k, 3), resting at each or with blended corners.

    Raises:
        UnreachableError: a waypoint is out of reach.
        PathError: a sharp corner without rest or blend; a branch jump or singularity on a line.
    """
    P = _dedupe(np.asarray(points, float))
    notes, q_first = [], None
    if pitch is None and robot.ik_orients:  # one pitch and one branch that serve every point of every line
        reach_check(robot, P)
        steps = [max(2, int(np.ceil(np.linalg.norm(b - a) / 0.01)) + 1) for a, b in zip(P[:-1], P[1:])]
        dense = np.vstack([a + (b - a) * np.linspace(0, 1, k)[:, None] for a, b, k in zip(P[:-1], P[1:], steps)])
        common = robot.choose_common_pitch(dense)
        if common is not None:
            pitch, q_first = common
            notes.append(f"tool pitch chosen {pitch:.4f} rad along every line (the one that keeps the whole path "
                         "farthest from the joint limits and the reach boundary)")
    Qw, pitches, more = ik_waypoints(robot, P, pitch, q_start=q_first)
    notes += more
    if stop_at_waypoints or len(P) <= 2:
        segs = []
        for i in range(len(P) - 1):
            curve = Curve((Line3(P[i], P[i + 1]),))
            seg = joint_path(robot, curve, pitches[i], pitches[i + 1], Qw[i], segment=i + 1, ds=ds)
            if np.max(np.abs(seg.end - Qw[i + 1])) > 1e-6:
                Qw[i + 1] = seg.end  # the continuous branch decides the next waypoint's configuration
            segs.append(seg)
        ref = np.vstack([Line3(P[i], P[i + 1]).point(np.linspace(0, Line3(P[i], P[i + 1]).length, 400))
                         for i in range(len(P) - 1)])
        return Motion(tuple(segs), Qw, P, np.full(len(P), _REST_TOL), ref, tuple(range(len(P))), tuple(notes))
    if blend_tolerance is None or blend_tolerance <= 0:
        raise PathError(
            "stop_at_waypoints is false but no blend_tolerance is given: the path would turn a sharp corner at "
            f"waypoint 2 {_fmt(P[1])} without stopping (the velocity would jump there); set blend_tolerance "
            "(m) or stop_at_waypoints: true", segment=2, point=P[1])
    curve, devs = blend_polyline(P, blend_tolerance)
    if pitches[0] is not None and any(abs(p - pitches[0]) > 1e-12 for p in pitches):
        raise PathError("blended corners need one tool pitch along the path; give task.tool_pitch")
    seg = joint_path(robot, curve, pitches[0], pitches[-1], Qw[0], segment=1, ds=ds)
    ref, _ = curve.sample(0.5e-3)
    tol = np.array([_REST_TOL] + [d + 1e-6 for d in devs] + [_REST_TOL])
    notes = list(notes) + [f"corner {i + 2} blended with deviation {d * 1e3:.2f} mm" for i, d in enumerate(devs)]
    return Motion((seg,), Qw, P, tol, ref, (0, len(P) - 1), tuple(notes))


def _dedupe(P: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Drop repeated consecutive waypoints (zero-length segments)."""
    keep = [0] + [i for i in range(1, len(P)) if np.linalg.norm(P[i] - P[i - 1]) > tol]
    if len(keep) < 2 and len(P) >= 2:
        return P[[0, -1]]
    return P[keep]


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in p) + ")"


__all__ = ["Motion", "free_motion", "line_motion", "ik_waypoints", "reach_check"]
