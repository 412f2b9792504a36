"""Bug2 for the arm: the tool's Bug2 path as rest-to-rest joint paths, chosen for whole-arm clearance.

The tool's planar Bug2 path (:mod:`planner.bug2.plan`) is lifted to the task height z as
:class:`~planner.paths.cartesian.Line3` / :class:`~planner.paths.cartesian.Arc3` primitives and
split at its corners (hit, leave and pillar-switch points, where the tangent jumps): the arm rests
at each corner, since a sharp corner cannot be passed at speed. Each piece becomes a joint path by
dense IK with branch continuity (:func:`~planner.paths.cartesian.joint_path`).

Bug2 keeps only the tool clear. A floor-to-ceiling pillar can also hit the links (docs/seed-errata.md,
"Bug2"): with the arm reaching out from its base, walking round the far side of a pillar puts the
pillar between the base and the tool. With ``turn="auto"`` both directions are built and their
whole-arm clearance computed at every IK sample, with capsules (one per pair of consecutive chain
points, radii from the model file; :mod:`planner.bug2.clearance`); the direction whose arm stays
clear is taken, the shorter if both are.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from planner.bug2.clearance import ArmClearance, arm_clearance, describe, thick_tool_hint
from planner.bug2.geometry import Arc, Bug2Path, Circle, Line
from planner.bug2.plan import TURNS, plan_both, plan_bug2
from planner.errors import InfeasibleError, PathError, PlannerError
from planner.paths.base import SplinePath
from planner.paths.cartesian import Arc3, Curve, Line3, joint_path
from planner.paths.motion import Motion, ik_waypoints

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot

REST_TOL = 1e-6      # [m] m1 and m2 must be reached this closely
_REF_DS = 5e-4       # [m] spacing of the reference polyline
PITCH_CANDIDATES = tuple(float(np.radians(d)) for d in (0, 15, -15, 30, -30, 45, -45))
"""Tool pitches [rad] tried, in order, when a Bug2 task gives none: upright (the seed's pint), then
15, 30 and 45 degrees either way."""


@dataclass(frozen=True)
class _Candidate:
    path: Bug2Path
    segments: tuple[SplinePath, ...]
    piece_s: np.ndarray          # arc length at the start of every piece and at the end, (P + 1,)
    pitches: list                # tool pitch at every rest point, [rad] or None
    q_start: np.ndarray
    clearance: ArmClearance


def bug2_motion(robot: SerialRobot, start: ArrayLike, goal: ArrayLike, circles: Sequence[Circle],
                clearance: float = 0.02, turn: str = "auto",
                pitch: float | None = None, roll: float = 0.0, ds: float = 0.002) -> Motion:
    """The arm's Bug2 task: rest-to-rest joint paths along the tool's Bug2 path, the arm kept clear.

    Args:
        robot: A serial robot.
        start, goal: m1 and m2, tool positions in [m] at the same height z. Shape (3,).
        circles: Pillars as ((cx, cy), r) in [m], floor to ceiling.
        clearance: Margin of the tool point from every pillar surface in [m]. The links are kept
            clear of the pillars by their own capsule radii (models/*.yaml ``radius``).
        turn: "left", "right" (forced; its arm clearance is reported, the verifier judges) or
            "auto" (the direction whose whole arm stays clear, the shorter if both).
        pitch: Tool pitch in [rad] (Lynxmotion psi = q2 + q3 + q4), held along the path. None: the first
            of :data:`PITCH_CANDIDATES` whose whole arm clears (upright first; the note says which).
        roll: Tool roll in [rad].
        ds: IK sampling step along the path in [m].

    Returns:
        The :class:`~planner.paths.motion.Motion`. ``extras``: ``turn``, ``clearances`` (per turn
        built, :meth:`ArmClearance.to_dict`), ``bug2_length`` [m], ``bug2_path`` (the
        :class:`~planner.bug2.geometry.Bug2Path` taken), ``z`` [m], ``pitch`` (per rest point),
        ``waypoint_names`` and ``waypoint_s`` [m] (aligned with ``joint_waypoints``).

    Raises:
        PathError: m1 and m2 at different heights or equal; for a forced turn, IK fails along the path.
        UnreachableError: m1 or m2 out of the arm's reach.
        ObstacleError: m1 or m2 inside an inflated pillar (from :func:`~planner.bug2.plan.plan_bug2`).
        UnreachableGoalError: the pillars enclose the goal (Bug2's walk returns to its hit point).
        InfeasibleError: with ``turn="auto"``, neither direction keeps the whole arm clear; the
            message names the link, the pillar and where.
    """
    start, goal = (np.asarray(p, float).reshape(3) for p in (start, goal))
    if abs(start[2] - goal[2]) > 1e-9:
        raise PathError(f"Bug2 plans in a horizontal plane: m1 z = {start[2]:.6g} m and m2 z = {goal[2]:.6g} m differ")
    if np.linalg.norm(goal - start) <= 1e-9:
        raise PathError(f"m1 and m2 coincide at ({start[0]:.6g}, {start[1]:.6g}, {start[2]:.6g}) m: no path to plan")
    z = float(start[2])
    pillars = [(np.asarray(c, float).reshape(2), float(r)) for c, r in circles]
    ik_waypoints(robot, np.array([start, goal]), pitch)  # m1 and m2 within reach, named as the task's points 1, 2

    if turn == "auto":
        plans = plan_both(start[:2], goal[:2], pillars, clearance)
        errors = [p for p in plans.values() if isinstance(p, PlannerError)]
        if errors:  # obstacle and trap errors hold for both directions alike
            raise errors[0]
    else:
        plans = {turn: plan_bug2(start[:2], goal[:2], pillars, clearance, turn)}

    if pitch is None and robot.ik_orients:
        return _search_pitch(robot, plans, z, pillars, clearance, turn, roll, ds)
    chosen, notes, built = _take_turn(robot, plans, z, pillars, clearance, turn, pitch, roll, ds)
    return _motion(robot, chosen, z, pillars, clearance, pitch, roll, built, notes)


def _search_pitch(robot, plans, z: float, pillars, clearance: float, turn: str, roll: float, ds: float) -> Motion:
    """Bug2 with the first of :data:`PITCH_CANDIDATES` that IK reaches and whose whole arm clears.

    With a forced turn and no candidate clear, the first one IK reaches is taken (the verifier judges);
    with neither, the first candidate's error is raised.
    """
    first_error, fallback = None, None
    for k, psi in enumerate(PITCH_CANDIDATES):
        try:
            chosen, notes, built = _take_turn(robot, plans, z, pillars, clearance, turn, psi, roll, ds)
        except PlannerError as e:
            first_error = first_error or e
            continue
        if chosen.clearance.holds:
            tried = ", ".join(f"{p:.4g}" for p in PITCH_CANDIDATES[:k])
            why = f" ({tried} rad: the arm would not clear or IK fails)" if tried else ""
            notes = [f"tool pitch {psi:.4g} rad chosen, the first candidate whose whole arm clears{why}", *notes]
            return _motion(robot, chosen, z, pillars, clearance, psi, roll, built, notes)
        fallback = fallback or (psi, chosen, notes, built)
    if fallback is None:
        if first_error is None:
            raise PlannerError("Bug2: no tool pitch candidates to try")
        raise first_error
    psi, chosen, notes, built = fallback
    notes = [f"tool pitch {psi:.4g} rad: no candidate keeps the whole arm clear on the forced turn", *notes]
    return _motion(robot, chosen, z, pillars, clearance, psi, roll, built, notes)


def _take_turn(robot, plans, z: float, pillars, clearance: float, turn: str, pitch, roll: float, ds: float):
    """Joint paths of each turn's Bug2 path at ``pitch``, and the turn taken: (chosen, notes, built)."""
    built: dict[str, _Candidate] = {}
    failed: dict[str, PlannerError] = {}
    for name, path in plans.items():
        try:
            built[name] = _build(robot, path, z, pillars, clearance, pitch, roll, ds)
        except PlannerError as e:
            if turn != "auto":
                raise
            failed[name] = e
        if not path.detours and name in built:
            break  # a free m-line: both directions give the same path

    notes: list[str] = []
    if turn == "auto":
        chosen, notes = _choose(robot, built, failed, clearance)
    else:
        chosen = built[turn]
        c = chosen.clearance
        verdict = "clear" if c.holds else "NOT clear (the verifier will judge)"
        notes.append(f"turn {turn} (forced): whole arm {verdict}: {describe(robot, c)}")
    return chosen, notes, built


def lift(prim: Line | Arc, z: float) -> Line3 | Arc3:
    """A planar Bug2 primitive as a Cartesian one at height ``z``."""
    if isinstance(prim, Arc):
        return Arc3(np.array([*prim.center, z]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]),
                    prim.radius, prim.theta0, prim.sweep)
    return Line3(np.array([*prim.p0, z]), np.array([*prim.p1, z]))


def _pieces(path: Bug2Path) -> list[list[int]]:
    """Primitive indices of every rest-to-rest piece: the path split at its corners."""
    cuts = {int(np.argmin(np.abs(path.breaks - c.s))) for c in path.corners}
    pieces: list[list[int]] = []
    cur: list[int] = []
    for k in range(len(path.primitives)):
        if k in cuts and cur:
            pieces.append(cur)
            cur = []
        cur.append(k)
    if cur:
        pieces.append(cur)
    return pieces


def _build(robot, path: Bug2Path, z: float, pillars, clearance: float, pitch, roll: float, ds: float) -> _Candidate:
    """Joint paths of one Bug2 path, piece by piece with branch continuity, and their arm clearance."""
    pieces = _pieces(path)
    piece_s = np.array([path.breaks[p[0]] for p in pieces] + [path.length]) if pieces else np.zeros(1)
    rest = np.array([[*path.point_at(s), z] for s in piece_s])
    Q0, pitches, _ = ik_waypoints(robot, rest, pitch)
    segs, q = [], Q0[0]
    for i, idx in enumerate(pieces):
        curve = Curve(tuple(lift(path.primitives[k], z) for k in idx))
        seg = joint_path(robot, curve, pitches[i], pitches[i + 1], q, segment=i + 1, ds=ds, roll=roll)
        segs.append(seg)
        q = seg.end
    clear = arm_clearance(robot, segs, piece_s, pillars, clearance)
    return _Candidate(path, tuple(segs), piece_s, pitches, Q0[0], clear)


def _choose(robot, built: dict[str, _Candidate], failed: dict[str, PlannerError], margin: float):
    """The direction whose whole arm stays clear (the shorter if both), and notes saying why."""
    ok = {t: c for t, c in built.items() if c.clearance.holds}
    reasons = {t: describe(robot, c.clearance) for t, c in built.items() if not c.clearance.holds}
    reasons.update({t: f"no joint path ({e})" for t, e in failed.items()})
    free_line = any(not c.path.detours for c in built.values())
    if not ok:
        if free_line:
            raise InfeasibleError(f"the m-line is free of pillars for the tool, but the arm is not: "
                                  f"{next(iter(reasons.values()))}", s=_first_s(built))
        text = "; ".join(f"turn {t}: {reasons[t]}" for t in TURNS if t in reasons)
        hint = thick_tool_hint(robot, margin)
        raise InfeasibleError(f"Bug2 cannot keep the whole arm clear either way: {text}{hint}", s=_first_s(built))
    if free_line:
        (c,) = ok.values()
        return c, [f"m-line free: no detour; whole arm clear ({describe(robot, c.clearance)})"]
    if len(ok) == 2:
        t = min(ok, key=lambda k: ok[k].path.length)
        other = "right" if t == "left" else "left"
        return ok[t], [f"both turns keep the whole arm clear (left: {ok['left'].clearance.arm_m * 1e3:.1f} mm, "
                       f"right: {ok['right'].clearance.arm_m * 1e3:.1f} mm); took the shorter, {t} "
                       f"({ok[t].path.length:.4f} m vs {ok[other].path.length:.4f} m)"]
    (t,) = ok
    other = "right" if t == "left" else "left"
    return ok[t], [f"turn {other}: {reasons[other]}; took {t} "
                   f"(whole arm clear: {describe(robot, ok[t].clearance)})"]


def _first_s(built: dict[str, _Candidate]) -> float | None:
    return next((c.clearance.s for c in built.values()), None)


def _motion(robot, c: _Candidate, z: float, pillars, clearance: float, pitch, roll: float,
            built: dict[str, _Candidate], notes: list[str]) -> Motion:
    """Fill the Motion: rest points and bypass points in path order, their configurations, the reference."""
    path = c.path
    corner_kind = {round(float(k.s), 9): k.kind for k in path.corners}
    # Rest points (piece ends) and bypass points, by arc length.
    entries = []  # (s, name, q)
    count = {"hit": 0, "leave": 0, "switch": 0}
    det_of_hit = 0
    for i, s in enumerate(c.piece_s):
        q = c.q_start if i == 0 else c.segments[i - 1].end
        if i == 0:
            name = "m1"
        elif i == len(c.piece_s) - 1:
            name = "m2"
        else:
            kind = corner_kind.get(round(float(s), 9), "switch")
            if kind == "hit":
                count["hit"] += 1
                det_of_hit = count["hit"]
                count["switch"] = 0
                name = f"hit {det_of_hit}"
            elif kind == "leave":
                name = f"leave {det_of_hit}"
            else:
                count["switch"] += 1
                name = f"switch {det_of_hit}.{count['switch']}"
        entries.append((float(s), name, np.asarray(q, float)))
    for k, d in enumerate(path.detours):
        if min(abs(d.s_bypass - e[0]) for e in entries) <= 1e-9:
            continue  # the bypass point is a corner: already a rest point
        i = int(np.clip(np.searchsorted(c.piece_s, d.s_bypass, "right") - 1, 0, len(c.segments) - 1))
        q_path = c.segments[i].eval(np.array([d.s_bypass - c.piece_s[i]]))[0]
        p = np.array([*d.bypass, z])
        q_ik = _ik_at(robot, p, c, i, d.s_bypass, pitch, roll, q_path)
        entries.append((float(d.s_bypass), f"bypass {k + 1}", q_ik))
    entries.sort(key=lambda e: e[0])
    Q = np.array([e[2] for e in entries])
    names = [e[1] for e in entries]
    stops = tuple(i for i, n in enumerate(names) if not n.startswith("bypass"))
    key = {n: [float(v) for v in q] for n, q in zip(names, Q)}
    pts, _ = path.sample(_REF_DS)
    reference = np.column_stack([pts, np.full(len(pts), z)])
    clearances = {t: b.clearance.to_dict() for t, b in built.items()}
    extras = {
        "turn": path.turn, "clearances": clearances, "bug2_length": path.length, "bug2_path": path, "z": z,
        "pitch": list(c.pitches), "waypoint_names": names, "waypoint_s": [e[0] for e in entries],
        "roll": roll,
    }
    notes = list(notes) + [f"Bug2 path {path.length:.4f} m turning {path.turn}, {len(path.detours)} detour(s), "
                           f"{len(c.segments)} rest-to-rest piece(s)"]
    start, goal = np.array([*path.start, z]), np.array([*path.goal, z])
    return Motion(
        segments=c.segments, joint_waypoints=Q, cart_waypoints=np.array([start, goal]),
        waypoint_tol=np.full(2, REST_TOL), reference=reference, stops=stops, notes=tuple(notes),
        key_configurations=key, obstacles=tuple((tuple(map(float, ctr)), r) for ctr, r in pillars),
        clearance=clearance, extras=extras,
    )


def _ik_at(robot, p: np.ndarray, c: _Candidate, piece: int, s: float, pitch, roll: float, q_near: np.ndarray):
    """IK at a point of piece ``piece`` on the branch of its joint path (the exact configuration there)."""
    if c.pitches[piece] is None:
        psi = None
    else:
        s0, s1 = c.piece_s[piece], c.piece_s[piece + 1]
        psi = c.pitches[piece] + (c.pitches[piece + 1] - c.pitches[piece]) * (s - s0) / max(s1 - s0, 1e-12)
    sols = robot.ik(p, pitch=psi, roll=roll, seed=q_near)
    q = min(sols, key=lambda x: float(np.sum((((x - q_near) + np.pi) % (2 * np.pi) - np.pi) ** 2)))
    return q_near + (((q - q_near) + np.pi) % (2 * np.pi) - np.pi)


__all__ = ["PITCH_CANDIDATES", "REST_TOL", "bug2_motion", "lift"]
