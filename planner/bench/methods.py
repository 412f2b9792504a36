"""The methods compared on every case: our planners and toppra used the way its README shows.

- ``toppra``, ``ruckig``, ``topp_jerk`` (where registered) and the 2 s baselines ``lspb``,
  ``cubic``, ``spline``: ours, through ``PLANNERS``.
- ``toppra_readme`` (b): ``toppra.SplineInterpolator`` through the path's knots (a joint line's
  two ends, a spline path's IK samples: the same geometric path), default
  ``JointVelocityConstraint`` + ``JointAccelerationConstraint``, default gridpoints
  (``propose_gridpoints``), default parametrizer (``ParametrizeSpline``), rest to rest per segment.
- ``toppra_readme_torque`` (c): the same plus ``JointTorqueConstraint`` (default Collocation
  discretisation) with Pinocchio's ``rnea`` as the inverse dynamics, the Pinocchio model built
  from the model-file parameters as ``tests/test_dynamics.py`` does.

The output of (b) and (c) is toppra's own trajectory object: a cubic spline in time, used as is
(its PPoly) in a :class:`~planner.trajectory.JointPolySegment`, so the verifier samples exactly
what toppra returned.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cache
from typing import TYPE_CHECKING

import numpy as np

from planner.robot.chain import Payload
from planner.timing import PLANNERS, get_planner
from planner.trajectory import JointPolySegment, Trajectory

if TYPE_CHECKING:
    import pinocchio

    from planner.bench.cases import Case
    from planner.paths.base import GeometricPath
    from planner.robot.serial import SerialRobot

OURS = ("toppra", "ruckig", "topp_jerk")
BASELINES = ("lspb", "cubic", "spline")
README = "toppra_readme"
README_TORQUE = "toppra_readme_torque"
FIXED = "toppra_readme_constaccel"
FIXED_TORQUE = "toppra_readme_torque_interp"
DIAGNOSTICS = {README: FIXED, README_TORQUE: FIXED_TORQUE}
"""Each README form with its two defaults changed (``ParametrizeConstAccel``; Interpolation for torque)."""
_README_FORMS = {README: (False, False), README_TORQUE: (True, False), FIXED: (False, True), FIXED_TORQUE: (True, True)}


@dataclass(frozen=True)
class Run:
    """One method on one case.

    Attributes:
        method: Method name.
        ok: A trajectory came back.
        trajectory: The trajectory, or None.
        solve_ms: Wall time of each repeat in [ms].
        follows_path: The method claims to follow the path (path deviation judged).
        claims_jerk: The method claims the jerk limit (jerk judged).
        message: What the method said (failures).
    """

    method: str
    ok: bool
    trajectory: Trajectory | None
    solve_ms: list = field(default_factory=list)
    follows_path: bool = True
    claims_jerk: bool = False
    message: str = ""

    @property
    def median_ms(self) -> float:
        return float(np.median(self.solve_ms)) if self.solve_ms else float("nan")


def methods_for(case: Case, diagnostics: bool = True) -> list[str]:
    """Every method that applies to ``case``: ours, toppra's README form (b) or (c), the baselines.

    With ``diagnostics`` the README form's variant with the two defaults changed is added last.
    """
    ours = [m for m in OURS if m in PLANNERS]
    readme = README_TORQUE if case.torque else README
    extra = [DIAGNOSTICS[readme]] if diagnostics else []
    return ours + [readme] + [m for m in BASELINES if m in PLANNERS] + extra


def run_method(method: str, case: Case, repeats: int = 1, budget_s: float = float("inf")) -> Run:
    """Run ``method`` on ``case`` up to ``repeats`` times; the trajectory of the first run, every wall time.

    After two runs, repeating stops once the runs took ``budget_s`` [s] in all (slow methods).
    """
    if method in _README_FORMS:
        torque, fixed = _README_FORMS[method]
        once = lambda: toppra_readme(case, torque, fixed)  # noqa: E731
        first = once()
        runs = _repeat(once, first, lambda r: r[1], repeats, budget_s)
        return Run(method, first[0] is not None, first[0], runs, True, False, first[2])
    planner = get_planner(method)
    ctx = case.context()
    if not planner.applies(ctx):
        return Run(method, False, None, [], planner.follows_path, planner.claims_jerk, "does not apply")
    result = planner.plan(ctx)
    runs = _repeat(lambda: planner.plan(ctx), result, lambda r: r.solve_ms, repeats, budget_s)
    return Run(method, result.trajectory is not None, result.trajectory, runs, planner.follows_path,
               planner.claims_jerk, result.message)


def _repeat(once, first, ms_of, repeats: int, budget_s: float) -> list[float]:
    times = [ms_of(first)]
    while len(times) < repeats and not (len(times) >= 2 and sum(times) > budget_s * 1e3):
        times.append(ms_of(once()))
    return times


def knots(path: GeometricPath) -> tuple[np.ndarray, np.ndarray]:
    """Path positions (m,) and joint positions (m, n) that toppra's SplineInterpolator interpolates."""
    s_knots, q_knots = getattr(path, "s_knots", None), getattr(path, "q_knots", None)  # spline and exact paths
    if s_knots is not None and q_knots is not None:
        return np.asarray(s_knots, float), np.asarray(q_knots, float)
    return np.array([0.0, path.length]), path.eval(np.array([0.0, path.length]))


def toppra_readme(case: Case, torque: bool = False, fixed: bool = False) -> tuple[Trajectory | None, float, str]:
    """toppra as its README shows, per segment rest to rest; (trajectory or None, wall time [ms], message).

    ``fixed`` changes two defaults: ``parametrizer="ParametrizeConstAccel"`` and Interpolation
    discretisation for the torque constraint (the diagnostic variants).
    """
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    lim = case.limits
    tau_max = lim.tau_max
    if torque and tau_max is None:
        raise ValueError(f"toppra_readme: case {case.name!r} has no torque bounds for the torque form")
    inv_dyn = _pinocchio_rnea(case.robot.source, tuple(Payload.of(case.payload).vector())) if torque else None
    t0 = time.perf_counter()
    segs = []
    for i, path in enumerate(case.motion.segments):
        if path.length <= 1e-12:
            continue
        ss, qq = knots(path)
        tpath = toppra.SplineInterpolator(ss, qq)
        cons = [constraint.JointVelocityConstraint(np.column_stack([-lim.v_max, lim.v_max])),
                constraint.JointAccelerationConstraint(np.column_stack([-lim.a_max, lim.a_max]))]
        if tau_max is not None and torque:
            scheme = constraint.DiscretizationType.Interpolation if fixed else constraint.DiscretizationType.Collocation
            cons.append(constraint.JointTorqueConstraint(inv_dyn, np.column_stack([-tau_max, tau_max]),
                                                         np.zeros(len(tau_max)), discretization_scheme=scheme))
        try:
            if fixed:
                out = algo.TOPPRA(cons, tpath, parametrizer="ParametrizeConstAccel").compute_trajectory()
            else:
                out = algo.TOPPRA(cons, tpath).compute_trajectory()
        except Exception as e:  # toppra raises bare exceptions on numerical trouble
            return None, (time.perf_counter() - t0) * 1e3, f"segment {i + 1}: toppra raised {type(e).__name__}: {e}"
        if out is None:
            return None, (time.perf_counter() - t0) * 1e3, f"segment {i + 1}: toppra returned None"
        segs.append(ToppraOutputSegment(out) if fixed else JointPolySegment(out.cspl))
    ms = (time.perf_counter() - t0) * 1e3
    return Trajectory(tuple(segs), jerk_defined=False), ms, ""


class ToppraOutputSegment:
    """A toppra output trajectory as a segment: q, q_dot, q_ddot from it, q_dddot by finite differences."""

    def __init__(self, traj):
        self.traj = traj

    @property
    def duration(self) -> float:
        return float(self.traj.duration)

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        t = np.clip(np.atleast_1d(np.asarray(t, float)), 0.0, self.duration)
        q, qd, qdd = (np.atleast_2d(self.traj(t, k)) for k in range(3))
        qddd = np.gradient(qdd, t, axis=0) if len(t) > 1 and np.all(np.diff(t) > 0) else np.zeros_like(qdd)
        return q, qd, qdd, qddd


@cache
def _pinocchio_rnea(model_file: str, payload: tuple[float, ...]):
    """``inv_dyn(q, qd, qdd)`` by ``pin.rnea`` on a Pinocchio model of the model file (cached per file).

    ``payload`` is the 10-vector of :meth:`Payload.vector` as a tuple (hashable).
    """
    import pinocchio as pin

    from planner.robot import load_robot

    model = pinocchio_model(load_robot(model_file), payload)
    data = model.createData()
    return lambda q, qd, qdd: pin.rnea(model, data, np.asarray(q, float), np.asarray(qd, float),
                                       np.asarray(qdd, float))


def pinocchio_model(robot: SerialRobot, payload: float | Payload | tuple[float, ...]) -> pinocchio.Model:
    """A Pinocchio model of ``robot`` from its own source, as a Pinocchio user would build it.

    A URDF model: ``pin.buildModelFromUrdf``, joints off the chain locked at the model's values. A DH
    model: joint i a revolute (or prismatic) Z joint placed by its row: modified (Craig eq. 3.6)
    RotX(alpha) TransX(a) TransZ(d) RotZ(offset); standard RotZ(offset) TransZ(d) TransX(a) RotX(alpha)
    after the joint, where link i's inertial is given and joint i + 1 sits. The payload (a mass in [kg]
    at the tool point, a Payload, or its 10-vector) is a body at the tool frame.
    """
    import pinocchio as pin

    pl = Payload.of(payload) if not isinstance(payload, tuple) else Payload(
        payload[0], np.array(payload[1:4]), _inertia(payload[4:]))
    spec = robot.spec
    if robot.urdf is not None:
        model, parent, tool = _pinocchio_from_urdf(robot)
    else:
        model = pin.Model()
        parent, after = 0, pin.SE3.Identity()
        kinds = spec.joint_types or ["revolute"] * len(spec.dh)
        for i, (row, link) in enumerate(zip(spec.dh, spec.links)):
            joint = pin.JointModelPZ() if kinds[i] == "prismatic" else pin.JointModelRZ()
            if spec.convention == "standard":
                d, offset, a, alpha = row
                parent = model.addJoint(parent, joint, after, f"joint{i + 1}")
                after = (pin.SE3(pin.utils.rotate("z", offset), np.array([0.0, 0.0, d]))
                         * pin.SE3(pin.utils.rotate("x", alpha), np.array([a, 0.0, 0.0])))
            else:
                alpha, a, d = row[:3]
                offset = row[3] if len(row) > 3 else 0.0
                placement = (pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3))
                             * pin.SE3(np.eye(3), np.array([a, 0.0, d]))
                             * pin.SE3(pin.utils.rotate("z", offset), np.zeros(3)))
                parent = model.addJoint(parent, joint, placement, f"joint{i + 1}")
            model.appendBodyToJoint(parent, pin.Inertia(link.mass, np.array(link.com, float), _inertia(link.inertia)),
                                    after)
        tool = after * pin.SE3(robot.tool_pose)
        model.gravity = pin.Motion(np.array(spec.gravity, float), np.zeros(3))
    model.appendBodyToJoint(parent, pin.Inertia(pl.mass, pl.com, pl.inertia), tool)
    return model


def _inertia(inertia) -> np.ndarray:
    if isinstance(inertia, (int, float)):
        return float(inertia) * np.eye(3)
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _pinocchio_from_urdf(robot):
    """(model, the tool link's joint, the tool frame in that joint's frame) from the robot's URDF."""
    import pinocchio as pin

    locked = robot.spec.locked_joints if robot.spec is not None else {}
    full = pin.buildModelFromUrdf(robot.urdf)
    keep = {j.name for j in robot.chain.joints}
    q_ref = pin.neutral(full)
    lock = [jid for jid in range(1, full.njoints) if full.names[jid] not in keep]
    for jid in lock:
        idx = full.joints[jid].idx_q
        if full.joints[jid].nq == 1:
            value = locked.get(full.names[jid], 0.0)
            q_ref[idx] = np.clip(value, full.lowerPositionLimit[idx], full.upperPositionLimit[idx])
    model = pin.buildReducedModel(full, lock, q_ref) if lock else full
    frame = model.frames[model.getFrameId(robot.tool_link, pin.BODY)]
    model.gravity = pin.Motion(np.array(robot.gravity, float), np.zeros(3))
    return model, frame.parentJoint, frame.placement * pin.SE3(robot.tool_pose)
