"""The independent feasibility check of a trajectory.

The verifier never reads a planner's internal state: it samples the trajectory on a uniform
grid (1 kHz by default), recomputes torques by inverse dynamics of the sampled states, the tool
and link positions by forward kinematics, and compares them with the problem's limits,
waypoints, intended path and obstacles. Jerk comes from finite differences of the sampled
acceleration (its mean over each step, never above the true peak); continuity from the sampled
positions and velocities themselves (a step larger than the peak rate allows is a jump).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from planner.limits import Limits

RATIO_TOL = 1e-6      # feasible <=> every ratio <= 1 + RATIO_TOL
PATH_TOL = 1e-3       # [m] allowed deviation from the intended path for path-following planners
ORIENTATION_TOL = 1e-3  # [rad] allowed tool orientation (or axis) error where the task fixes one
REST_TOL = 1e-6       # [rad/s] speed counted as rest


@dataclass(frozen=True)
class Sizing:
    """What an actuator must deliver, per joint (the seed's question ii). Arrays of shape (n,)."""

    peak_torque: list
    rms_torque: list
    peak_speed: list
    peak_power: list


@dataclass(frozen=True)
class Report:
    """The verifier's findings. Ratios are max |x| / x_max over samples and joints.

    Attributes:
        feasible: Every judged ratio <= 1 + 1e-6 and every geometric check within tolerance.
        violations: Each failed check in words, naming the joint (1-based) and the time.
        orientation_error_rad: Largest angle between the tool orientation (or z-axis) and the one
            the task fixes, along the path (Cartesian lines) or at the waypoints (joint lines), or None.
        orientation_judged: Whether it counted in the verdict (path-following planners).
    """

    feasible: bool
    duration_s: float
    dt: float
    max_vel_ratio: float
    max_acc_ratio: float
    max_jerk_ratio: float | None
    max_torque_ratio: float | None
    joint_margin_rad: float
    rest_start: bool
    rest_end: bool
    waypoint_error_m: float | None
    path_error_m: float | None
    min_clearance_tool_m: float | None
    min_clearance_arm_m: float | None
    clearance_link: str | None
    continuity_ok: bool
    jerk_judged: bool
    path_judged: bool
    sizing: Sizing
    violations: list = field(default_factory=list)
    orientation_error_rad: float | None = None
    orientation_judged: bool = False

    def to_dict(self) -> dict:
        return asdict(self)


def verify(trajectory, robot, limits: Limits, payload: float, motion=None, *, judge_jerk: bool = False,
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
    t, q, qd, qdd, _ = trajectory.sample(dt)
    viol: list[str] = []

    def ratio(name: str, x: np.ndarray, xmax: np.ndarray, judged: bool = True, unit: str = "") -> float:
        r = np.abs(x) / xmax
        k, j = np.unravel_index(int(np.argmax(r)), r.shape)
        worst = float(r[k, j])
        if judged and worst > 1 + RATIO_TOL:
            viol.append(f"{name} on joint {j + 1} at t = {t[k]:.3f} s: |{x[k, j]:.4g}| {unit} exceeds "
                        f"{xmax[j]:.4g} {unit} (ratio {worst:.4f})")
        return worst

    # Velocity and acceleration: the analytic values and finite differences of the samples.
    step = np.diff(t)[:, None]
    vel_fd = np.diff(q, axis=0) / step if len(t) > 1 else np.zeros((0, q.shape[1]))
    acc_fd = np.diff(qd, axis=0) / step if len(t) > 1 else np.zeros((0, q.shape[1]))
    v_ratio = ratio("velocity", qd, limits.v_max, unit="rad/s")
    a_ratio = ratio("acceleration", qdd, limits.a_max, unit="rad/s^2")
    jerk = np.diff(qdd, axis=0) / step if len(t) > 1 else np.zeros((1, q.shape[1]))
    j_ratio = None
    if limits.j_max is not None and len(jerk):
        j_ratio = ratio("jerk", jerk, limits.j_max, judged=judge_jerk, unit="rad/s^3")
    # Continuity: no step in q or q_dot beyond what the sampled rates explain.
    continuity = True
    if len(t) > 1:
        v_peak = np.maximum(np.abs(qd[:-1]), np.abs(qd[1:])) + np.abs(qdd).max(axis=0) * step
        a_peak = np.abs(qdd).max(axis=0)
        jump_q = np.abs(vel_fd) - v_peak * 1.5 - 1e-7 / step
        jump_qd = np.abs(acc_fd) - a_peak * 1.5 - 1e-7 / step
        for name, jump in (("position", jump_q), ("velocity", jump_qd)):
            if np.any(jump > 0):
                k, j = np.unravel_index(int(np.argmax(jump)), jump.shape)
                viol.append(f"{name} jump on joint {j + 1} at t = {t[k]:.3f} s")
                continuity = False
    # Torque by inverse dynamics of the sampled states.
    tau = robot.inverse_dynamics(q, qd, qdd, payload)
    tau_ratio = None
    if limits.tau_max is not None:
        tau_ratio = ratio("torque", tau, limits.tau_max, unit="N m")
    margin = float(np.min(np.minimum(q - limits.q_min, limits.q_max - q)))
    if margin < -1e-9:
        k, j = np.unravel_index(int(np.argmin(np.minimum(q - limits.q_min, limits.q_max - q))), q.shape)
        viol.append(f"position limit on joint {j + 1} at t = {t[k]:.3f} s: q = {q[k, j]:.4f} rad outside "
                    f"[{limits.q_min[j]:.4f}, {limits.q_max[j]:.4f}]")
    rest_start = bool(np.all(np.abs(qd[0]) <= REST_TOL))
    rest_end = bool(np.all(np.abs(qd[-1]) <= REST_TOL))
    if not rest_start:
        viol.append(f"not at rest at the start: |qd| = {np.abs(qd[0]).max():.3g} rad/s")
    if not rest_end:
        viol.append(f"not at rest at the end: |qd| = {np.abs(qd[-1]).max():.3g} rad/s")

    wp_err = path_err = clear_tool = clear_arm = orient_err = None
    clear_link = None
    if motion is not None:
        tool = robot.tool_positions(q)
        if motion.cart_waypoints is not None:
            wp_err, wp_viol = _waypoints(trajectory, robot, tool, t, motion)
            viol.extend(wp_viol)
        if motion.reference is not None:
            d = _distance_to_polyline(tool, motion.reference)
            path_err = float(d.max())
            if judge_path and path_err > path_tol:
                k = int(np.argmax(d))
                viol.append(f"path deviation {path_err * 1e3:.2f} mm at t = {t[k]:.3f} s exceeds "
                            f"{path_tol * 1e3:.2f} mm")
        if motion.obstacles:
            clear_tool, clear_arm, clear_link, cviol = _clearance(robot, q, t, motion)
            viol.extend(cviol)
        orient_err, orient_viol = _orientation(trajectory, robot, q, t, motion, judge_path)
        viol.extend(orient_viol)

    power = np.abs(tau * qd)
    sizing = Sizing(
        peak_torque=np.abs(tau).max(axis=0).tolist(), rms_torque=np.sqrt(np.mean(tau**2, axis=0)).tolist(),
        peak_speed=np.abs(qd).max(axis=0).tolist(), peak_power=power.max(axis=0).tolist(),
    )
    return Report(
        feasible=not viol, duration_s=float(t[-1]), dt=dt, max_vel_ratio=v_ratio, max_acc_ratio=a_ratio,
        max_jerk_ratio=j_ratio, max_torque_ratio=tau_ratio, joint_margin_rad=margin, rest_start=rest_start,
        rest_end=rest_end, waypoint_error_m=wp_err, path_error_m=path_err, min_clearance_tool_m=clear_tool,
        min_clearance_arm_m=clear_arm, clearance_link=clear_link, continuity_ok=continuity,
        jerk_judged=bool(judge_jerk and limits.j_max is not None), path_judged=judge_path, sizing=sizing,
        violations=viol, orientation_error_rad=orient_err,
        orientation_judged=bool(judge_path and orient_err is not None),
    )


def _waypoints(trajectory, robot, tool, t, motion):
    """Distance from each waypoint to the nearest sampled tool point (in order along the trajectory)."""
    P = motion.cart_waypoints
    tol = motion.waypoint_tol if motion.waypoint_tol is not None else np.full(len(P), 1e-6)
    # Segment boundaries are exact rest points: evaluate there as well as on the grid.
    tb = trajectory.boundaries()
    qb = trajectory.evaluate(tb)[0]
    pts = np.vstack([tool, robot.tool_positions(qb)])
    errs, viol = [], []
    for i, p in enumerate(P):
        e = float(np.min(np.linalg.norm(pts - p, axis=1)))
        errs.append(e)
        if e > tol[i]:
            viol.append(f"waypoint {i + 1} missed by {e * 1e3:.3f} mm (allowed {tol[i] * 1e3:.3f} mm)")
    return float(max(errs)), viol


def _orientation(trajectory, robot, q, t, motion, judged: bool):
    """Largest angle [rad] between the sampled tool frame and the orientation (or z-axis) the task fixes.

    Along the whole trajectory for Cartesian lines; at the segment boundaries (the waypoints, where the
    arm rests) for joint lines, which hold the orientation only there. The angle is atan2 of the sine
    and cosine parts (accurate near 0): for a rotation, |vee(M - M^T)| / 2 and (tr M - 1) / 2 with
    M = R_task^T R; for an axis, |z x a| and z . a.
    """
    R_task, axis = getattr(motion, "tool_rotation", None), getattr(motion, "tool_axis", None)
    if R_task is None and axis is None:
        return None, []
    if getattr(motion, "orientation_on_path", False):
        times, Q = t, q
    else:
        times = trajectory.boundaries()
        Q = trajectory.evaluate(times)[0]
    F = robot.fk_fun.map(len(Q))
    T = np.asarray(F(Q.T)).reshape(4, len(Q), 4).transpose(1, 0, 2)  # (N, 4, 4)
    R = T[:, :3, :3]
    if R_task is not None:
        M = np.einsum("ji,njk->nik", np.asarray(R_task, float), R)
        w = np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], axis=1)
        err = np.arctan2(0.5 * np.linalg.norm(w, axis=1), 0.5 * (np.trace(M, axis1=1, axis2=2) - 1.0))
    else:
        z, a = R[:, :, 2], np.asarray(axis, float) / np.linalg.norm(axis)
        err = np.arctan2(np.linalg.norm(np.cross(z, a), axis=1), z @ a)
    k = int(np.argmax(err))
    viol = []
    if judged and err[k] > ORIENTATION_TOL:
        what = "orientation" if R_task is not None else "tool axis"
        viol.append(f"tool {what} error {err[k]:.4g} rad at t = {times[k]:.3f} s exceeds {ORIENTATION_TOL:g} rad")
    return float(err[k]), viol


def _distance_to_polyline(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each point (N, 3) to the polyline (M, 3), in [m].

    The polyline is first densified so that no edge is longer than 1 mm; the nearest vertex is
    found with a KD-tree and the exact distance taken to the edges within reach of it.
    """
    from scipy.spatial import cKDTree

    poly = _densify(np.asarray(poly, float), 1e-3)
    tree = cKDTree(poly)
    k = min(8, len(poly))
    _, idx = tree.query(points, k=k)
    idx = np.atleast_2d(idx.T).T if k > 1 else idx[:, None]
    best = np.full(len(points), np.inf)
    for shift in (-1, 0):  # the edges before and after each candidate vertex
        i0 = np.clip(idx + shift, 0, len(poly) - 2)
        a, b = poly[i0], poly[i0 + 1]
        ab = b - a
        L2 = np.maximum(np.einsum("nkj,nkj->nk", ab, ab), 1e-300)
        ap = points[:, None, :] - a
        u = np.clip(np.einsum("nkj,nkj->nk", ap, ab) / L2, 0.0, 1.0)
        d = np.linalg.norm(ap - u[..., None] * ab, axis=-1).min(axis=1)
        best = np.minimum(best, d)
    return best


def _densify(poly: np.ndarray, step: float) -> np.ndarray:
    if len(poly) < 2:
        return np.vstack([poly, poly])
    out = [poly[:1]]
    for a, b in zip(poly[:-1], poly[1:]):
        m = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (b - a) * (np.arange(1, m + 1) / m)[:, None])
    return np.vstack(out)


def segment_circle_clearance(A: np.ndarray, B: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    """Distance in the xy plane from segments A->B (..., 3) to a vertical cylinder's surface, in [m]."""
    a, b = A[..., :2], B[..., :2]
    ab = b - a
    L2 = np.einsum("...j,...j->...", ab, ab)
    u = np.where(L2 > 0, np.einsum("...j,...j->...", center - a, ab) / np.maximum(L2, 1e-300), 0.0)
    u = np.clip(u, 0.0, 1.0)
    closest = a + u[..., None] * ab
    return np.linalg.norm(closest - center, axis=-1) - radius


def link_names(robot) -> list[str]:
    """Names of the capsules between chain points: the base column, then link 1..n."""
    return ["base"] + [f"link {i + 1}" for i in range(robot.n_joints)]


def _clearance(robot, q, t, motion):
    """Tool and whole-arm clearance to every pillar; capsules between consecutive chain points."""
    pts = robot.chain_points(q)  # (N, n + 2, 3)
    radii = np.concatenate([[robot.radii[0]], robot.radii])
    names = link_names(robot)
    tool_min, arm_min, arm_where, viol = np.inf, np.inf, None, []
    for o, (center, radius) in enumerate(motion.obstacles):
        center = np.asarray(center, float)
        dtool = np.linalg.norm(pts[:, -1, :2] - center, axis=1) - radius
        k = int(np.argmin(dtool))
        tool_min = min(tool_min, float(dtool[k]))
        if dtool[k] < motion.clearance - 1e-6:
            viol.append(f"tool {dtool[k] * 1e3:.1f} mm from pillar {o} at t = {t[k]:.3f} s "
                        f"(margin {motion.clearance * 1e3:.1f} mm)")
        d = segment_circle_clearance(pts[:, :-1], pts[:, 1:], center, radius) - radii
        k, link = np.unravel_index(int(np.argmin(d)), d.shape)
        if d[k, link] < arm_min:
            arm_min, arm_where = float(d[k, link]), names[link]
        if d[k, link] < -1e-9:
            viol.append(f"{names[link]} hits pillar {o} at t = {t[k]:.3f} s "
                        f"(penetration {-d[k, link] * 1e3:.1f} mm)")
    return tool_min, arm_min, arm_where, viol
