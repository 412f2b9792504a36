"""A task's geometry as planners and the verifier see it: rest-to-rest joint paths and references.

Builders turn task waypoints into a :class:`Motion`: ``free_motion`` (joint lines, the seed's
"free motion"), ``line_motion`` (straight Cartesian lines, optionally with blended corners).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from planner.errors import PathError, UnreachableError
from planner.paths.base import GeometricPath, JointLine
from planner.paths.blend import blend_polyline
from planner.paths.cartesian import Curve, Line3, joint_path

if TYPE_CHECKING:
    from planner.paths.tool import ToolTask
    from planner.robot.serial import SerialRobot

_REST_TOL = 1e-6  # [m] a resting waypoint must be reached this closely
_CORNER_SLACK = 2e-5  # [m] beyond its deviation, a blended corner's allowance (numeric IK tasks)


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
        tool_rotation: Tool orientation the task fixes (3, 3) in the base frame, or None.
        tool_axis: Base-frame direction the task holds the tool z-axis along (3,), or None.
        orientation_on_path: The fixed orientation or axis holds along the whole path (Cartesian
            lines), not only at the waypoints (joint lines between them).
        waypoint_rotations: The tool orientation each of ``cart_waypoints`` gives (rows of six numbers),
            slerped along the lines between them, when they differ (k, 3, 3); else None.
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
    tool_rotation: np.ndarray | None = None
    tool_axis: np.ndarray | None = None
    orientation_on_path: bool = False
    waypoint_rotations: np.ndarray | None = None


def ik_waypoints(robot: SerialRobot, points: np.ndarray, pitch: float | None, q_start: np.ndarray | None = None,
                 tool: ToolTask | None = None) -> tuple[np.ndarray, list[float | None], list[str]]:
    """IK at every waypoint with branch continuity (the branch nearest the previous one).

    Args:
        robot: A serial arm.
        points: Waypoints in [m]. Shape (k, 3).
        pitch: Tool pitch in [rad] for the analytic Lynxmotion IK; None: chosen.
        q_start: Seed of the first waypoint in [rad], shape (n,) (default: the model's home, or the
            analytic IK's best branch).
        tool: A :class:`~planner.paths.tool.ToolTask`: the orientation or axis at each waypoint, each
            solve seeded by the previous waypoint's configuration.

    Returns:
        Joint waypoints (k, n), the pitch used at each point, and notes on the choices.

    Raises:
        UnreachableError: naming the 1-based point, its distance and the reach.
    """
    reach_check(robot, points)
    if tool is not None:
        return _tool_waypoints(robot, np.asarray(points, float), q_start, tool)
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
            sols = robot.ik(p, pitch=psi if has_pitch else None, seed=q_prev)
        except UnreachableError as e:
            raise UnreachableError(f"point {i + 1} {_fmt(p)}: {e}", point=p, index=i + 1, distance=e.distance,
                                   reach=e.reach, joint=e.joint) from e
        if q_prev is None:
            q = sols[0]
            branch = robot.ik_branch_name(p, psi) if has_pitch and psi is not None else None
            if branch is not None:
                notes.append(f"branch {branch} at point 1")
        else:
            q = min(sols, key=lambda c: float(np.sum(((c - q_prev + np.pi) % (2 * np.pi) - np.pi) ** 2)))
            q = q_prev + ((q - q_prev + np.pi) % (2 * np.pi) - np.pi)
        Q.append(q)
        pitches.append(psi if has_pitch else None)
        q_prev = q
    return np.array(Q), pitches, notes


def _tool_waypoints(robot, P: np.ndarray, q_start, tool) -> tuple[np.ndarray, list[float | None], list[str]]:
    """IK of each waypoint's position and orientation or axis, seeded by the previous configuration."""
    Q: list[np.ndarray] = []
    q_prev = robot.home if q_start is None else np.asarray(q_start, float)
    for i, p in enumerate(P):
        try:
            sols = robot.ik(p, tool.rotation(i), axis=tool.axis, seed=q_prev)
        except UnreachableError as e:
            raise UnreachableError(f"point {i + 1} {_fmt(p)}: {e}", point=p, index=i + 1, distance=e.distance,
                                   reach=e.reach, joint=e.joint) from e
        q = min(sols, key=lambda c: float(np.sum((c - q_prev) ** 2)))
        Q.append(q)
        q_prev = q
    no_pitch: list[float | None] = [None] * len(P)
    return np.array(Q), no_pitch, [tool.why] if tool.why else []


def reach_check(robot: SerialRobot, points: np.ndarray) -> None:
    """Raise for the first point beyond the arm's reach, before any IK (orientation-independent)."""
    robot.check_reach(points)


def free_motion(robot: SerialRobot, joint_waypoints: np.ndarray, cart_waypoints: np.ndarray | None = None,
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


def line_motion(robot: SerialRobot, points: np.ndarray, pitch: float | None, stop_at_waypoints: bool = True,
                blend_tolerance: float | None = None, ds: float = 0.002, tool: ToolTask | None = None,
                q_start: np.ndarray | None = None) -> Motion:
    """Straight Cartesian lines through ``points`` (k, 3), resting at each or with blended corners.

    Args:
        tool: A :class:`~planner.paths.tool.ToolTask` for ``points``: numeric IK of the position and
            the orientation or axis along every line; None: the analytic IK's pitch (``pitch``).
        q_start: IK seed of the first waypoint in [rad] (with ``tool``; default the model's home).

    Raises:
        UnreachableError: a waypoint is out of reach; with ``tool``, a sample of a line that leaves the
            workspace, hits a joint limit or passes a singularity.
        PathError: a sharp corner without rest or blend; a branch jump or singularity on a line.
    """
    if tool is not None:
        return _tool_line_motion(robot, np.asarray(points, float), tool, q_start, stop_at_waypoints,
                                 blend_tolerance, ds)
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
        ref = _polyline_reference(P)
        return Motion(tuple(segs), Qw, P, np.full(len(P), _REST_TOL), ref, tuple(range(len(P))), tuple(notes))
    blend_tolerance = _require_blend_tolerance(P, blend_tolerance)
    curve, devs = blend_polyline(P, blend_tolerance)
    p0 = pitches[0]
    if p0 is not None and any(p is not None and abs(p - p0) > 1e-12 for p in pitches):
        raise PathError("blended corners need one tool pitch along the path; give task.tool_pitch")
    seg = joint_path(robot, curve, pitches[0], pitches[-1], Qw[0], segment=1, ds=ds)
    ref, _ = curve.sample(0.5e-3)
    tol = np.array([_REST_TOL] + [d + 1e-6 for d in devs] + [_REST_TOL])
    notes = list(notes) + [f"corner {i + 2} blended with deviation {d * 1e3:.2f} mm" for i, d in enumerate(devs)]
    return Motion((seg,), Qw, P, tol, ref, (0, len(P) - 1), tuple(notes))


def _tool_line_motion(robot, points: np.ndarray, tool, q_start, stop_at_waypoints: bool,
                      blend_tolerance: float | None, ds: float) -> Motion:
    """:func:`line_motion` by numeric IK along the lines, the tool task held or slerped."""
    keep = _kept(points)
    P, tool = points[keep], tool.subset(keep)
    Qw, _, notes = ik_waypoints(robot, P[:1], None, q_start, tool.subset([0]))
    reach_check(robot, P)
    Qw = np.vstack([Qw, np.zeros((len(P) - 1, robot.n_joints))])
    rest = Qw[0]
    held = {"tool_rotation": tool.held_rotation, "tool_axis": tool.axis, "orientation_on_path": True,
            "waypoint_rotations": tool.slerped_rotations}
    if stop_at_waypoints or len(P) <= 2:
        segs = []
        for i in range(len(P) - 1):
            curve = Curve((Line3(P[i], P[i + 1]),))
            seg = joint_path(robot, curve, None, None, Qw[i], segment=i + 1, ds=ds, tool=tool.subset([i, i + 1]),
                             q_rest=rest)
            Qw[i + 1] = seg.end  # the path continues from the previous configuration
            segs.append(seg)
        ref = _polyline_reference(P)
        return Motion(tuple(segs), Qw, P, np.full(len(P), _REST_TOL), ref, tuple(range(len(P))), tuple(notes),
                      **held)
    blend_tolerance = _require_blend_tolerance(P, blend_tolerance)
    curve, devs = blend_polyline(P, blend_tolerance)
    seg = joint_path(robot, curve, None, None, Qw[0], segment=1, ds=ds, tool=tool, q_rest=rest)
    Qw[-1] = seg.end
    for i in range(1, len(P) - 1):  # a corner's configuration: its IK seeded from the nearest point of the path
        near = seg.eval(_nearest_s(curve, P[i]))[0]
        Qw[i] = _tool_waypoints(robot, P[i:i + 1], near, tool.subset([i]))[0][0]
    ref, _ = curve.sample(0.5e-3)
    # a corner is passed at its deviation; the nearest 1 kHz sample of a fast tool lies up to ~10 um farther
    tol = np.array([_REST_TOL] + [d + _CORNER_SLACK for d in devs] + [_REST_TOL])
    notes = list(notes) + [f"corner {i + 2} blended with deviation {d * 1e3:.2f} mm" for i, d in enumerate(devs)]
    return Motion((seg,), Qw, P, tol, ref, (0, len(P) - 1), tuple(notes), **held)


def _nearest_s(curve, p: np.ndarray) -> np.ndarray:
    """The arc length of ``curve``'s sample nearest p, as a (1,) array (a blended corner's configuration)."""
    pts, s = curve.sample(1e-3)
    return s[[int(np.argmin(np.linalg.norm(pts - p, axis=1)))]]


def _kept(P: np.ndarray, tol: float = 1e-9) -> list[int]:
    """Indices of the waypoints kept when repeated consecutive ones (zero-length segments) are dropped."""
    keep = [0] + [i for i in range(1, len(P)) if np.linalg.norm(P[i, :3] - P[i - 1, :3]) > tol]
    if len(keep) < 2 and len(P) >= 2:
        return [0, len(P) - 1]
    return keep


def _dedupe(P: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Drop repeated consecutive waypoints (zero-length segments)."""
    return P[_kept(P, tol)]


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in p) + ")"


__all__ = ["Motion", "free_motion", "line_motion", "ik_waypoints", "reach_check"]


def _polyline_reference(P: np.ndarray) -> np.ndarray:
    """The straight lines through the points ``P`` (k, 3) in [m], 400 samples each: the verifier's reference."""
    return np.vstack([Line3(P[i], P[i + 1]).point(np.linspace(0, Line3(P[i], P[i + 1]).length, 400))
                      for i in range(len(P) - 1)])


def _require_blend_tolerance(P: np.ndarray, blend_tolerance: float | None) -> float:
    """A blended path's ``blend_tolerance`` in [m]; raises unless it is given and positive."""
    if blend_tolerance is None or blend_tolerance <= 0:
        raise PathError(
            "stop_at_waypoints is false but no blend_tolerance is given: the path would turn a sharp corner at "
            f"waypoint 2 {_fmt(P[1])} without stopping (the velocity would jump there); set blend_tolerance "
            "(m) or stop_at_waypoints: true", segment=2, point=P[1])
    return blend_tolerance
