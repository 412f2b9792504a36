"""Analytic inverse kinematics of the Lynxmotion 5-DoF arm.

Seed report §3 as corrected in docs/seed-errata.md: the wrist point is r_w = r + L3 sin(psi),
z_w = z - d1 - L3 cos(psi) with psi = q2 + q3 + q4; q3 = +-acos(c3) and q2 = atan2(z_w, r_w) -
atan2(L2 s3, L1 + L2 c3) (Craig §4.7, two-link planar arm).

Branch order (stable): (front, elbow up), (front, elbow down), (back, elbow up), (back, elbow down).
"front" has q1 = atan2(y, x), the arm leaning towards the target; "back" has q1 + pi, the arm
reaching over its shoulder. "Elbow up" puts the elbow above the shoulder-wrist line.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from planner.errors import UnreachableError

if TYPE_CHECKING:
    from planner.robot.serial import SerialRobot

BRANCHES = ("front/elbow-up", "front/elbow-down", "back/elbow-up", "back/elbow-down")
_AXIS_EPS = 1e-9


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in p) + ")"


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


class LynxmotionIK:
    """Closed-form IK for the DH geometry of ``models/lynxmotion.yaml``."""

    def __init__(self, robot: SerialRobot):
        dh = robot.spec.dh
        self.robot = robot
        self.d1 = float(dh[0][2])
        self.L1 = float(dh[2][1])
        self.L2 = float(dh[3][1])
        self.L3 = float(dh[4][2])
        self.reach = self.L1 + self.L2 + self.L3
        self.base = np.array([0.0, 0.0, self.d1])  # the shoulder
        self.q_min, self.q_max = robot.q_min, robot.q_max

    def out_of_reach(self, position: ArrayLike) -> str | None:
        """Why ``position`` is beyond the shoulder's reach L1 + L2 + L3, whatever the pitch, or None."""
        position = np.asarray(position, float)
        dist = float(np.linalg.norm(position - self.base))
        if dist > self.reach + 1e-12:
            return (f"{_fmt(position)} is {dist:.4f} m from the shoulder {_fmt(self.base)}; the reach is "
                    f"{self.reach:.2f} m (L1 + L2 + L3)")
        return None

    def solve_rotation(self, position: ArrayLike, R: ArrayLike, near: ArrayLike | None = None) -> list[np.ndarray]:
        """Every branch that reaches ``position`` with the tool frame's orientation R (3, 3).

        The arm's rotation is Rz(q1) Rx(pi/2) Rz(psi) Rx(-pi/2) Rz(q5) (the model's DH rows): for
        theta1 facing the point and its opposite, psi and q5 follow from R; the branches of
        :meth:`solve` at that pitch and roll whose tool frame is R (to 1e-9 rad) are returned.

        Raises:
            UnreachableError: no branch reaches the pose (the 5-joint arm holds only orientations
                consistent with its vertical plane) or the limits block it.
        """
        from planner.robot.so3 import rotation_angle

        position = np.asarray(position, float)
        out: list[np.ndarray] = []
        q1_front = self._q1(position, near)
        for q1 in (q1_front, q1_front + np.pi):
            c, s = np.cos(q1), np.sin(q1)
            A = np.array([[c, s, 0.0], [0.0, 0.0, 1.0], [s, -c, 0.0]]) @ np.asarray(R, float)  # (Rz(q1) Rx(pi/2))^T R
            psi = float(np.arctan2(-A[0, 2], A[1, 2]))
            cp, sp = np.cos(psi), np.sin(psi)
            C = np.array([[cp, sp, 0.0], [0.0, 0.0, -1.0], [-sp, cp, 0.0]]) @ A  # Rx(-pi/2)^T Rz(psi)^T A = Rz(q5)
            roll = float(np.arctan2(C[1, 0], C[0, 0]))
            try:
                sols = self.solve(position, psi, roll, near)
            except UnreachableError:
                continue
            for q in sols:
                if rotation_angle(self.robot.fk(q)[:3, :3], R) < 1e-9 and all(np.abs(q - o).max() > 1e-9 for o in out):
                    out.append(q)
        if not out:
            raise UnreachableError(
                f"point {_fmt(position)}: no IK branch within the joint limits gives the tool this orientation "
                "(the 5-joint arm holds only orientations whose roll axis lies in its vertical plane)",
                point=position, distance=float(np.linalg.norm(position - self.base)), reach=self.reach)
        return out

    @staticmethod
    def _sides(q1_front: float) -> list[tuple[float, float]]:
        """(sign of the horizontal reach, q1) of the four branches: front twice (elbow up, down), back twice."""
        back = q1_front + np.pi
        return [(1.0, q1_front), (1.0, q1_front), (-1.0, back), (-1.0, back)]

    def _branches(self, position, psi, roll, q1_front):
        """All four branches as (4, 5) with a mask of the geometrically real ones."""
        x, y, z = position
        rho = float(np.hypot(x, y))
        out = np.full((4, 5), np.nan)
        for b, (sign_r, q1) in enumerate(self._sides(q1_front)):
            r = sign_r * rho
            rw = r + self.L3 * np.sin(psi)
            zw = z - self.d1 - self.L3 * np.cos(psi)
            c3 = (rw**2 + zw**2 - self.L1**2 - self.L2**2) / (2 * self.L1 * self.L2)
            if abs(c3) > 1 + 1e-12:
                continue
            c3 = min(1.0, max(-1.0, c3))
            # elbow up: on the front the elbow is above the line when q3 < 0; mirrored on the back.
            s3 = -np.sqrt(1 - c3 * c3) if (b % 2 == 0) == (sign_r > 0) else np.sqrt(1 - c3 * c3)
            q3 = np.arctan2(s3, c3)
            q2 = np.arctan2(zw, rw) - np.arctan2(self.L2 * s3, self.L1 + self.L2 * c3)
            q4 = psi - q2 - q3
            out[b] = [q1, q2, q3, q4, roll]
        out[:, [0, 1, 2, 3, 4]] = np.where(np.isnan(out), np.nan, _wrap(out))
        return out

    def _q1(self, position, near):
        x, y, _ = position
        if np.hypot(x, y) > _AXIS_EPS:
            return float(np.arctan2(y, x))
        return float(near[0]) if near is not None else 0.0

    def _within(self, q):
        return np.all((q >= self.q_min - 1e-12) & (q <= self.q_max + 1e-12), axis=-1)

    def solve(self, position: ArrayLike, pitch: float | None, roll: float,
              near: ArrayLike | None) -> list[np.ndarray]:
        position = np.asarray(position, float)
        dist = float(np.linalg.norm(position - self.base))
        why = self.out_of_reach(position)
        if why is not None:
            raise UnreachableError(f"point {why}", point=position, distance=dist, reach=self.reach)
        if pitch is None:
            pitch = self.choose_pitch(position, near)
        q1 = self._q1(position, near)
        sols = self._branches(position, float(pitch), float(roll), q1)
        real = ~np.isnan(sols[:, 0])
        if not real.any():
            raise UnreachableError(
                f"point {_fmt(position)} with tool pitch {pitch:.4f} rad puts the wrist out of "
                f"the L1 + L2 = {self.L1 + self.L2:.2f} m reach of the shoulder",
                point=position, distance=dist, reach=self.reach,
            )
        ok = real & self._within(np.nan_to_num(sols))
        if not ok.any():
            q = sols[real][0]
            viol = np.maximum(self.q_min - q, q - self.q_max)
            j = int(np.argmax(viol))
            raise UnreachableError(
                f"point {_fmt(position)} with tool pitch {pitch:.4f} rad: every IK branch violates a "
                f"joint limit; e.g. q{j + 1} = {np.degrees(q[j]):.1f} deg outside "
                f"[{np.degrees(self.q_min[j]):.0f}, {np.degrees(self.q_max[j]):.0f}] deg",
                point=position, distance=dist, reach=self.reach, joint=j + 1,
            )
        return [sols[b].copy() for b in range(4) if ok[b]]

    def branch_names(self, position: ArrayLike, pitch: float, roll: float = 0.0,
                     near: ArrayLike | None = None) -> list[str]:
        """Names (see ``BRANCHES``) of the branches :meth:`solve` returns, in its order."""
        sols = self._branches(np.asarray(position, float), float(pitch), float(roll), self._q1(position, near))
        real = ~np.isnan(sols[:, 0])
        ok = real & self._within(np.nan_to_num(sols))
        return [BRANCHES[b] for b in range(4) if ok[b]]

    def _branches_over_pitch(self, position, psis: np.ndarray, q1_front: float) -> np.ndarray:
        """:meth:`_branches` at many pitches at once (roll 0): shape (n, 4, 5), NaN where a branch is not real.

        The same formulas, vectorised over psi for the pitch search. :meth:`_branches` stays scalar: it
        runs once per IK sample along every path, where numpy on one-element arrays doubled the cost
        (m_line's joint paths: 94 ms scalar, 179 ms through this form).
        """
        x, y, z = position
        rho = float(np.hypot(x, y))
        psis = np.asarray(psis, float)
        return self._closed_form(np.full_like(psis, rho), np.full_like(psis, z), psis, q1_front, 0.0)

    def _closed_form(self, rho: np.ndarray, z: np.ndarray, psi: np.ndarray, q1_front: float | np.ndarray,
                     roll: float) -> np.ndarray:
        """The four branches at horizontal reaches ``rho``, heights ``z`` and pitches ``psi`` (each (N,)),
        front azimuth ``q1_front`` (scalar or (N,)): shape (N, 4, 5), NaN where a branch is not real."""
        sin_psi, cos_psi = np.sin(psi), np.cos(psi)
        out = np.full((len(psi), 4, 5), np.nan)
        for b, (sign_r, q1) in enumerate(self._sides(q1_front)):  # type: ignore[arg-type]  # q1_front: (N,) too
            rw = sign_r * rho + self.L3 * sin_psi
            zw = z - self.d1 - self.L3 * cos_psi
            c3 = (rw**2 + zw**2 - self.L1**2 - self.L2**2) / (2 * self.L1 * self.L2)
            real = np.abs(c3) <= 1 + 1e-12
            c3 = np.clip(c3, -1.0, 1.0)
            s3 = np.sqrt(1 - c3 * c3) * (-1.0 if (b % 2 == 0) == (sign_r > 0) else 1.0)
            q3 = np.arctan2(s3, c3)
            q2 = np.arctan2(zw, rw) - np.arctan2(self.L2 * s3, self.L1 + self.L2 * c3)
            rows = np.stack([np.broadcast_to(q1, psi.shape), q2, q3, psi - q2 - q3, np.full_like(psi, roll)], axis=-1)
            out[real, b] = _wrap(rows[real])
        return out

    def branches_along(self, points: ArrayLike, pitches: ArrayLike, roll: float = 0.0) -> tuple[np.ndarray,
                       np.ndarray, np.ndarray]:
        """:meth:`_branches` at many points at once, each at its own pitch (the closed form is elementwise).

        Args:
            points: Tool points in [m]. Shape (N, 3).
            pitches: Tool pitch psi per point in [rad]. Shape (N,).
            roll: Tool roll q5 in [rad].

        Returns:
            The four branches per point, shape (N, 4, 5), NaN where not real; the mask (N, 4) of the
            real ones within the joint limits, as :meth:`solve` returns them; and the mask (N,) of the
            regular points, within reach and off the base axis (where :meth:`solve` takes theta1 from
            its seed). Only at regular points do the branches equal :meth:`solve`'s.
        """
        P = np.atleast_2d(np.asarray(points, float))
        psi = np.asarray(pitches, float)
        x, y, z = P.T
        rho = np.hypot(x, y)
        q1_front = np.arctan2(y, x)
        out = self._closed_form(rho, z, psi, q1_front, roll)
        ok = ~np.isnan(out[..., 0]) & self._within(np.nan_to_num(out))
        regular = (rho > _AXIS_EPS) & (np.linalg.norm(P - self.base, axis=1) <= self.reach + 1e-12)
        return out, ok, regular

    def pitch_scores(self, position: ArrayLike, near: ArrayLike | None = None, n: int = 721) -> tuple[np.ndarray,
                     np.ndarray]:
        """``n`` pitches psi in [-pi, pi] and, per pitch and branch (shape (n, 4)), the score
        min(joint-limit margin, reach margin), -inf where the branch is not real or leaves the limits.

        The joint margin is the distance to the nearest limit of q2..q4 normalised by the joint's
        range; the reach margin is (1 - |c3|) / 2 of the two-link wrist solution.
        """
        position = np.asarray(position, float)
        psis = np.linspace(-np.pi, np.pi, n)
        Q = self._branches_over_pitch(position, psis, self._q1(position, near))
        span = self.q_max - self.q_min
        joint = np.min(np.minimum(Q - self.q_min, self.q_max - Q)[..., 1:4] / span[1:4], axis=-1)
        score = np.minimum(joint, 0.5 * (1 - np.abs(np.cos(Q[..., 2]))))
        ok = ~np.isnan(Q[..., 0]) & self._within(np.nan_to_num(Q))
        return psis, np.where(ok, score, -np.inf)

    def choose_pitch(self, position: ArrayLike, near: ArrayLike | None = None, n: int = 721) -> float:
        """The pitch psi whose best branch has the best :meth:`pitch_scores` score at ``position``."""
        psis, scores = self.pitch_scores(position, near, n)
        best = scores.max(axis=1)
        if not np.isfinite(best).any():
            position = np.asarray(position, float)
            dist = float(np.linalg.norm(position - np.array([0, 0, self.d1])))
            raise UnreachableError(
                f"point {_fmt(position)}: no tool pitch gives an IK solution within the joint limits",
                point=position, distance=dist, reach=self.reach,
            )
        return float(psis[int(np.argmax(best))])

    def choose_common_pitch(self, points: ArrayLike, n: int = 361) -> tuple[float, np.ndarray] | None:
        """One pitch and one branch for every point: the pair whose worst score over the points is best, the
        front branches (facing the points) preferred to reaching over the base.

        Returns:
            The pitch in [rad] and the branch's configuration at the first point, or None if no pitch keeps
            one branch within the limits at every point.
        """
        points = np.atleast_2d(np.asarray(points, float))
        worst = None
        for p in points:
            psis, s = self.pitch_scores(p, n=n)
            worst = s if worst is None else np.minimum(worst, s)
        if worst is None:
            raise ValueError("choose_common_pitch: no points")
        for branches in ((0, 1), (2, 3)):
            w = worst[:, branches]
            if np.isfinite(w).any():
                k, b = np.unravel_index(int(np.argmax(w)), w.shape)
                psi = float(psis[k])
                return psi, self._branches(points[0], psi, 0.0, self._q1(points[0], None))[branches[b]].copy()
        return None

    def singularity_measure(self, Q: ArrayLike) -> np.ndarray:
        """Smallest singular value of the position Jacobian at fixed pitch, per configuration.

        With q4 = psi - q2 - q3, the tool moves with (q1, q2, q3); the Jacobian loses rank on the
        base axis (q1 moves nothing) and with the elbow stretched or folded. Q: (N, 5) -> (N,).
        The Jacobians come from one mapped CasADi call, their singular values from one batched SVD.
        """
        Q = np.atleast_2d(np.asarray(Q, float))
        J = self.robot.call_mapped(self._pitch_jacobian, Q.T)  # (9, N): each 3 x 3 column by column
        return np.linalg.svd(J.T.reshape(-1, 3, 3).transpose(0, 2, 1), compute_uv=False)[:, -1]

    @cached_property
    def _pitch_jacobian(self) -> ca.Function:
        """q -> the position Jacobian's columns for q1, q2 - q4 and q3 - q4, stacked (9,)."""
        q = ca.SX.sym("q", self.robot.n_joints)
        J = self.robot.jacobian_fun(q)[:3, :]
        return ca.Function("pitch_jacobian", [q], [ca.vertcat(J[:, 0], J[:, 1] - J[:, 3], J[:, 2] - J[:, 3])])
