"""The independent feasibility check of a trajectory.

The verifier trusts nothing the planner says. It samples the trajectory (1 kHz by default) or
reads the samples of a CSV, and takes velocity, acceleration and jerk from the sampled positions
by divided differences (:mod:`planner.checks.fd`); the trajectory's own derivatives, or a CSV's
derivative columns, are checked against them and rejected when they disagree beyond a tolerance
derived from the step. A rate is judged by the larger of the two readings, so honest claimed
derivatives can only make a verdict stricter. Torques come from inverse dynamics of the sampled
states; tool and link positions from forward kinematics, judged against the problem's limits,
waypoints, intended path and obstacles with the verifier's own geometry
(:mod:`planner.checks.geometry`). Continuity: a step in q or q_dot larger than the rates explain
is a jump. Violations are typed records (:class:`~planner.checks.records.Violation`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from planner.checks import dynamics, fd, geometry, orientation
from planner.checks.path import distance_to_polyline
from planner.checks.records import Violation
from planner.limits import Limits
from planner.robot.chain import Payload
from planner.verify_report import Report, Samples, Sizing
from planner.verify_task import check_task_space

if TYPE_CHECKING:
    from planner.paths.motion import Motion
    from planner.robot.serial import SerialRobot
    from planner.trajectory import Trajectory

RATIO_TOL = 1e-6      # feasible <=> every ratio <= 1 + RATIO_TOL
PATH_TOL = 1e-3       # [m] allowed deviation from the intended path for path-following planners
ORIENTATION_TOL = 1e-3  # [rad] allowed tool orientation (or axis) error where the task fixes one
REST_TOL = 1e-6       # [rad/s] speed counted as rest


def verify(trajectory: Trajectory, robot: SerialRobot, limits: Limits, payload: float | Payload,
           motion: Motion | None = None, *, judge_jerk: bool = False,
           judge_path: bool = False, dt: float = 1e-3, path_tol: float = PATH_TOL) -> Report:
    """Check a trajectory against the limits and the task.

    Args:
        trajectory: A :class:`~planner.trajectory.Trajectory`.
        robot: The serial robot whose dynamics and kinematics are used.
        limits: Joint limits to judge against.
        payload: Payload in [kg] at the tool point.
        motion: The task's :class:`~planner.paths.motion.Motion` (waypoints, intended path,
            obstacles), or None for limit checks only.
        judge_jerk: Count the jerk ratio in the verdict (planners claiming a jerk limit).
        judge_path: Count the path deviation in the verdict (planners claiming to follow the path).
        dt: Sampling step in [s].
        path_tol: Allowed path deviation in [m] when judged.
    """
    t, q, qd, qdd, qddd = trajectory.sample(dt)
    tau = robot.inverse_dynamics(q, qd, qdd, payload)
    # Segment boundaries are exact rest points: the waypoint check looks there as well as on the grid.
    tb = trajectory.boundaries()
    rests = None if motion is None else (tb, trajectory.evaluate(tb)[0])
    report = verify_samples(t, q, robot, limits, payload, motion, qd=qd, qdd=qdd, judge_jerk=judge_jerk,
                            judge_path=judge_path, dt=dt, path_tol=path_tol, rests=rests, _tau_id=tau)
    return replace(report, samples=Samples(t, q, qd, qdd, qddd, tau))


def verify_samples(t: np.ndarray, q: np.ndarray, robot: SerialRobot, limits: Limits, payload: float | Payload,
                   motion: Motion | None = None, *,
                   qd: np.ndarray | None = None, qdd: np.ndarray | None = None, tau: np.ndarray | None = None,
                   delta: np.ndarray | None = None, judge_jerk: bool = False, judge_path: bool = False,
                   dt: float = 1e-3, path_tol: float = PATH_TOL, rests: tuple | None = None,
                   _tau_id: np.ndarray | None = None) -> Report:
    """Check sampled positions, and any claimed derivatives and torques, against limits and task.

    Args:
        t: Sample times in [s], increasing, steps up to about 1 ms (uniform or not). Shape (N,), N >= 4.
        q: Joint positions in [rad]. Shape (N, n).
        qd, qdd: Claimed velocities [rad/s] and accelerations [rad/s^2], or None to compute them
            from the positions. Shape (N, n).
        tau: Claimed torques in [N m], checked against inverse dynamics, or None. Shape (N, n).
        delta: Rounding of the positions per joint in [rad] (default: float64's). Shape (n,).
        rests: The segment boundaries, where the arm rests exactly: (times (M,) in [s],
            configurations (M, n) in [rad]), for the waypoint and orientation checks, or None
            (a CSV: the samples stand for them).
        robot, limits, payload, motion, judge_jerk, judge_path, dt, path_tol: As :func:`verify`.
        _tau_id: The inverse dynamics of (q, qd, qdd) as :func:`verify` computed them, or None.
    """
    keep = fd.keep_steps(np.asarray(t, float))
    tau_given = None if _tau_id is None else np.asarray(_tau_id, float)[keep]
    t, q = np.asarray(t, float)[keep], np.asarray(q, float)[keep]
    qd, qdd, tau = (None if x is None else np.asarray(x, float)[keep] for x in (qd, qdd, tau))
    delta = fd.rounding(q) if delta is None else np.asarray(delta, float)
    d = fd.differences(t, q)
    qd_fd, qdd_fd = fd.node_derivatives(t, q, d)
    claimed = (qd is not None, qdd is not None)
    source = "claimed" if all(claimed) else "positions" if not any(claimed) else "partly claimed"
    qd = qd_fd if qd is None else qd
    qdd = qdd_fd if qdd is None else qdd
    viol: list[Violation | str] = []  # str: the task-space checks' violations, not yet typed

    v_ratio, a_ratio, j_ratio, mismatch = _rates(t, d, qd, qdd, limits, delta, claimed, judge_jerk, viol)
    continuity = _continuity(t, d, qd, qdd, viol)
    # Torque by inverse dynamics of the sampled states.
    tau_id = robot.inverse_dynamics(q, qd, qdd, payload) if tau_given is None or not all(claimed) else tau_given
    tau_ratio = None
    if tau is not None:
        e_v, e_a = dynamics.derivative_errors(t, d, qd, qdd, delta, *claimed)
        mismatch.append(dynamics.torque_mismatch(robot, t, q, qd, qdd, payload, tau, tau_id, e_v, e_a))
    if limits.tau_max is not None:
        tau_ratio = _rate("torque", [(tau_id, t)] + ([] if tau is None else [(tau, t)]), limits.tau_max, True, viol)
    worst_mismatch = max((m.ratio for m in mismatch), default=None)
    for m in mismatch:
        if m.ratio > 1:
            viol.append(Violation("derivative_mismatch", m.joint, m.t, m.residual, m.tol, m.name))
    margin = _position_margin(t, q, limits, viol)
    rest_start, rest_end = _rest(t, d, qd if claimed[0] else None, qd_fd, qdd, delta, viol)

    geo = {} if motion is None else _task_geometry(robot, t, q, qd, motion, rests, judge_path, path_tol, viol)
    task, task_viol = check_task_space(robot, limits.task, t, q, qd, qdd, RATIO_TOL)
    viol.extend(task_viol)
    power = np.abs(tau_id * qd)
    sizing = Sizing(
        peak_torque=np.abs(tau_id).max(axis=0).tolist(), rms_torque=np.sqrt(np.mean(tau_id**2, axis=0)).tolist(),
        peak_speed=np.abs(qd).max(axis=0).tolist(), peak_power=power.max(axis=0).tolist(),
    )
    return Report(
        feasible=not viol, duration_s=float(t[-1]), dt=dt, max_vel_ratio=v_ratio, max_acc_ratio=a_ratio,
        max_jerk_ratio=j_ratio, max_torque_ratio=tau_ratio, joint_margin_rad=margin, rest_start=rest_start,
        rest_end=rest_end, waypoint_error_m=geo.get("waypoint_error_m"), path_error_m=geo.get("path_error_m"),
        min_clearance_tool_m=geo.get("min_clearance_tool_m"), min_clearance_arm_m=geo.get("min_clearance_arm_m"),
        clearance_link=geo.get("clearance_link"), continuity_ok=continuity,
        jerk_judged=bool(judge_jerk and limits.j_max is not None), path_judged=judge_path, sizing=sizing,
        violations=viol, orientation_error_rad=geo.get("orientation_error_rad"),
        orientation_judged=bool(judge_path and geo.get("orientation_error_rad") is not None), **task,
        derivatives=source, max_mismatch_ratio=worst_mismatch,
    )


def _position_margin(t: np.ndarray, q: np.ndarray, limits: Limits, viol: list) -> float:
    """Smallest distance of q inside its limits in [rad] (negative: outside), the worst sample recorded."""
    inside = np.minimum(q - limits.q_min, limits.q_max - q)
    margin = float(np.min(inside))
    if margin < -1e-9:
        k, j = np.unravel_index(int(np.argmin(inside)), q.shape)
        bad = limits.q_min[j] if q[k, j] < limits.q_min[j] else limits.q_max[j]
        viol.append(Violation("position_limit", int(j) + 1, float(t[k]), float(q[k, j]), float(bad),
                              f"[{limits.q_min[j]:.4f}, {limits.q_max[j]:.4f}]"))
    return margin


def _task_geometry(robot, t: np.ndarray, q: np.ndarray, qd: np.ndarray, motion, rests: tuple | None,
                   judge_path: bool, path_tol: float, viol: list) -> dict:
    """The tool against the task's waypoints, intended path, pillars and fixed orientation: the
    :class:`Report` fields ``waypoint_error_m``, ``path_error_m``, ``min_clearance_*``, ``clearance_link``
    and ``orientation_error_rad`` that apply (the others are None)."""
    out: dict = {}
    tool = robot.tool_positions(q)
    if motion.cart_waypoints is not None:
        extra = tool if rests is None else np.vstack([tool, robot.tool_positions(rests[1])])
        out["waypoint_error_m"] = _waypoints(extra, motion, viol)
    if motion.reference is not None:
        dist = distance_to_polyline(tool, motion.reference)
        out["path_error_m"] = path_err = float(dist.max())
        if judge_path and path_err > path_tol:
            viol.append(Violation("path", None, float(t[int(np.argmax(dist))]), path_err, path_tol))
    if motion.obstacles:
        keys = ("min_clearance_tool_m", "min_clearance_arm_m", "clearance_link")
        out.update(zip(keys, _clearance(robot, q, t, motion, viol)))
    out["orientation_error_rad"] = _orientation(rests, robot, q, qd, t, motion, judge_path, viol)
    return out


def _rate(kind: str, readings, xmax: np.ndarray, judged: bool, viol: list) -> float:
    """Worst |x| / x_max over the readings [(values (M, n), times (M,)), ...]; the first wins a tie."""
    best = (-1.0, 0.0, 0, 0.0)
    for x, tx in readings:
        if not len(x):
            continue
        r = np.abs(x) / xmax
        k, j = np.unravel_index(int(np.argmax(r)), r.shape)
        if r[k, j] > best[0]:
            best = (float(r[k, j]), float(x[k, j]), int(j), float(tx[k]))
    worst, value, jj, tk = best
    if judged and worst > 1 + RATIO_TOL:
        viol.append(Violation(kind, jj + 1, tk, value, float(xmax[jj])))
    return worst


def _rates(t, d, qd, qdd, limits: Limits, delta, claimed: tuple[bool, bool], judge_jerk: bool, viol: list):
    """Velocity, acceleration and jerk ratios, each the larger of the claim's and the positions'
    reading, and the claims' mismatches with the positions (claims only: derivatives computed from
    the positions are none)."""
    step = np.diff(t)[:, None]
    v_ratio = _rate("velocity", [(qd, t), (d.v, d.t_v)], limits.v_max, True, viol)
    a_ratio = _rate("acceleration", [(qdd, t), (d.a, t[1:-1])], limits.a_max, True, viol)
    j_ratio = None
    if limits.j_max is not None:
        j_ratio = _rate("jerk", [(np.diff(qdd, axis=0) / step, t[:-1]), (d.j, d.t_j)], limits.j_max, judge_jerk,
                        viol)
    checks = (fd.velocity_mismatch(t, d, qd, qdd, delta, limits.v_max),
              fd.acceleration_mismatch(t, d, qdd, delta, limits.a_max))
    return v_ratio, a_ratio, j_ratio, [m for m, c in zip(checks, claimed) if c]


def _continuity(t, d, qd, qdd, viol: list) -> bool:
    """No step in q or q_dot beyond what the rates explain."""
    step = np.diff(t)[:, None]
    v_peak = np.maximum(np.abs(qd[:-1]), np.abs(qd[1:])) + np.abs(qdd).max(axis=0) * step
    a_peak = np.abs(qdd).max(axis=0)
    jump_q = np.abs(d.v) - v_peak * 1.5 - 1e-7 / step
    jump_qd = np.abs(np.diff(qd, axis=0) / step) - a_peak * 1.5 - 1e-7 / step
    ok = True
    for name, jump in (("position", jump_q), ("velocity", jump_qd)):
        if np.any(jump > 0):
            k, j = np.unravel_index(int(np.argmax(jump)), jump.shape)
            viol.append(Violation(f"{name}_jump", int(j) + 1, float(t[k]), float(jump[k, j]), 0.0))
            ok = False
    return ok


def _rest(t, d, qd, qd_fd, qdd, delta, viol) -> tuple[bool, bool]:
    """At rest at both ends: the claimed speed (if any) within REST_TOL, the positions' within
    REST_TOL and the end stencils' error bound."""
    b0, b1 = fd.start_end_velocity_bound(t, d, qdd, delta)
    out = []
    for kind, i, bound in (("rest_start", 0, b0), ("rest_end", -1, b1)):
        excess = np.abs(qd_fd[i]) - REST_TOL - bound
        speed = float(np.max(np.abs(qd_fd[i]) - bound))
        if qd is not None:
            excess = np.maximum(excess, np.abs(qd[i]) - REST_TOL)
            speed = max(speed, float(np.abs(qd[i]).max()))
        ok = bool(np.all(excess <= 0))
        if not ok:
            viol.append(Violation(kind, int(np.argmax(excess)) + 1, float(t[i]), speed, REST_TOL))
        out.append(ok)
    return out[0], out[1]


def _waypoints(tool: np.ndarray, motion, viol: list) -> float:
    """Largest distance from a waypoint to the nearest tool point ``tool`` (M, 3) in [m]."""
    P = motion.cart_waypoints
    tol = motion.waypoint_tol if motion.waypoint_tol is not None else np.full(len(P), 1e-6)
    errs = []
    for i, p in enumerate(P):
        e = float(np.min(np.linalg.norm(tool - p, axis=1)))
        errs.append(e)
        if e > tol[i]:
            viol.append(Violation("waypoint", None, None, e, float(tol[i]), f"waypoint {i + 1}"))
    return float(max(errs))


def _orientation(rests, robot, q, qd, t, motion, judged: bool, viol: list) -> float | None:
    """Largest angle [rad] between the sampled tool frame and the orientation (or z-axis) the task fixes.

    Along the whole trajectory for Cartesian lines; at the segment boundaries (the waypoints, where the
    arm rests) for joint lines, which hold the orientation only there: ``rests`` = (times (M,),
    configurations (M, n)), or None to take the samples at rest (|qd| <= REST_TOL). Orientations given per
    waypoint are slerped along the nearest waypoint segment (:mod:`planner.checks.orientation`), along the
    whole trajectory of lines resting at every waypoint, else at the rests. The angle is atan2 of the sine
    and cosine parts (accurate near 0): for a rotation, |vee(M - M^T)| / 2 and (tr M - 1) / 2 with
    M = R_task^T R; for an axis, |z x a| and z . a.
    """
    R_task, axis = getattr(motion, "tool_rotation", None), getattr(motion, "tool_axis", None)
    R_waypoints = getattr(motion, "waypoint_rotations", None)
    if R_task is None and axis is None and R_waypoints is None:
        return None
    # Slerped waypoint orientations are judged along lines that rest at every waypoint; a blend's
    # orientation is the path builder's own (linear in arc length across it): there, at the rests only.
    along = R_waypoints is None or len(motion.stops) == len(motion.cart_waypoints)
    if getattr(motion, "orientation_on_path", False) and along:
        times, Q = t, q
    elif rests is not None:
        times, Q = rests
    else:
        still = np.all(np.abs(qd) <= REST_TOL, axis=1)
        times, Q = t[still], q[still]
    F = robot.fk_fun.map(len(Q))
    T = np.asarray(F(Q.T)).reshape(4, len(Q), 4).transpose(1, 0, 2)  # (N, 4, 4)
    R = T[:, :3, :3]
    if R_waypoints is not None:
        P = np.asarray(motion.cart_waypoints, float)
        err = orientation.angle_between(orientation.slerped_reference(R_waypoints, *orientation.segment_fraction(
            T[:, :3, 3], P)), R)
    elif R_task is not None:
        err = orientation.angle_between(np.broadcast_to(np.asarray(R_task, float), R.shape), R)
    else:
        z, a = R[:, :, 2], np.asarray(axis, float)
        a = a / np.linalg.norm(a)
        err = np.arctan2(np.linalg.norm(np.cross(z, a), axis=1), z @ a)
    k = int(np.argmax(err))
    if judged and err[k] > ORIENTATION_TOL:
        what = "tool axis" if R_task is None and R_waypoints is None else "orientation"
        viol.append(Violation("orientation", None, float(times[k]), float(err[k]), ORIENTATION_TOL, what))
    return float(err[k])


def segment_circle_clearance(A: np.ndarray, B: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    """Distance in the xy plane from segments A->B (..., 3) to a vertical cylinder's surface, in [m]."""
    return geometry.axis_distance(A, B, np.asarray(center, float)) - radius


link_names = geometry.capsule_names


def _clearance(robot, q, t, motion, viol: list):
    """Tool and whole-arm clearance to every pillar; capsules between consecutive chain points."""
    pts = robot.chain_points(q)  # (N, n + 2, 3)
    radii = geometry.capsule_radii(robot)
    names = geometry.capsule_names(robot)
    tool_min, arm_min, arm_where = np.inf, np.inf, None
    for o, (center, radius) in enumerate(motion.obstacles):
        dtool = geometry.point_clearance(pts[:, -1], center, radius)
        k = int(np.argmin(dtool))
        tool_min = min(tool_min, float(dtool[k]))
        if dtool[k] < motion.clearance - 1e-6:
            viol.append(Violation("clearance_tool", None, float(t[k]), float(dtool[k]), motion.clearance,
                                  f"pillar {o}"))
        dist = geometry.capsule_clearance(pts[:, :-1], pts[:, 1:], radii, center, radius)
        ka, link = np.unravel_index(int(np.argmin(dist)), dist.shape)
        if dist[ka, link] < arm_min:
            arm_min, arm_where = float(dist[ka, link]), names[link]
        if dist[ka, link] < -1e-9:
            viol.append(Violation("clearance_arm", None, float(t[ka]), float(dist[ka, link]), 0.0,
                                  f"{names[link]} / pillar {o}"))
    return tool_min, arm_min, arm_where
