"""The planar 3-RRR parallel robot of the seed report (§5): IK, FK, Jacobians, singularities.

Geometry (seed §5.1, eq. 32-34, 36-46, with the platform vertices of docs/seed-errata.md): positions
in [mm] in the frame of base vertex PB1 = (0, 0), PB2 = (r_b sqrt 3, 0), PB3 = (r_b sqrt 3 / 2,
3 r_b / 2); the base centroid, the seed's frame {B} of eq. 39, is B = (r_b sqrt 3 / 2, r_b / 2).
Leg i turns its proximal link to the absolute angle theta_i, so the elbow is
M_i = PB_i + S (cos theta_i, sin theta_i); the platform vertex PP_i = C + R(a) u_i, with
u_i = -r_p (cos(pi/6 + 2 pi (i-1)/3), sin(pi/6 + 2 pi (i-1)/3)), is joined to M_i by the distal
link of length L.

Inverse kinematics is the law of cosines of eq. 50-52, theta_i = gamma_i + sigma_i delta_i, one
elbow sign sigma_i = +-1 per leg: 8 working modes. Forward kinematics, the (at most 6)
assembly modes, is Gosselin & Sefrioui's polynomial reduction (ICAR 1991), in
:mod:`planner.robot.parallel_fk`. Velocities obey A [xd, yd, ad] = B thetad (Gosselin & Angeles,
"Singularity analysis of closed-loop kinematic chains", IEEE TRA 6(3), 1990): type I (B
singular) when a leg is stretched or folded, type II (A singular) when the three distal-link
lines meet in one point or are parallel.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import UnreachableError
from planner.robot.parallel_fk import assembly_modes
from planner.robot.planar import cross2, wrap_angle
from planner.robot.spec import Parallel3RRRSpec

MODES: tuple[tuple[int, int, int], ...] = tuple(itertools.product((1, -1), (1, -1), (1, -1)))
"""The 8 working modes as elbow signs (sigma_1, sigma_2, sigma_3), in the order of ``ik``:
(+,+,+), (+,+,-), (+,-,+), (+,-,-), (-,+,+), ... (the seed's Listing 5 ``combos`` order)."""


@dataclass(frozen=True)
class LegGeometry:
    """Points of the three legs at one configuration, for plotting and checks.

    Attributes:
        base: Base vertices PB_i in [mm]. Shape (3, 2).
        elbows: Elbows M_i in [mm]. Shape (3, 2).
        platform: Platform vertices PP_i in [mm]. Shape (3, 2).
        center: Platform centre C in [mm]. Shape (2,).
    """

    base: np.ndarray
    elbows: np.ndarray
    platform: np.ndarray
    center: np.ndarray


@dataclass(frozen=True)
class Singularity:
    """Distance of one configuration from the two kinds of singularity.

    Attributes:
        type1: min_i |sin(angle at elbow i)| = smallest singular value of B / (S L), in [0, 1];
            0 when a leg is stretched or folded (type I, B loses rank).
        type2: 1 / cond(A_n), in [0, 1], where A_n is A with unit distal directions and the
            moment column divided by r_platform; 0 when the distal-link lines are concurrent
            or parallel (type II, A loses rank).
        legs_type1: 1-based legs whose elbow measure is below ``tol``.
        tol: Threshold used for the flags.
        A: Direct Jacobian, rows [e_x, e_y, w x e] in [mm], [mm], [mm^2]. Shape (3, 3).
        B: IK Jacobian diag(s_i x e_i) in [mm^2]. Shape (3, 3).
    """

    type1: float
    type2: float
    legs_type1: tuple[int, ...]
    tol: float
    A: np.ndarray
    B: np.ndarray

    @property
    def is_type1(self) -> bool:
        """True when some leg is (within ``tol``) stretched or folded."""
        return self.type1 < self.tol

    @property
    def is_type2(self) -> bool:
        """True when the distal-link lines are (within ``tol``) concurrent or parallel."""
        return self.type2 < self.tol

    @property
    def distance(self) -> float:
        """min(type1, type2): 0 on any singularity, at most 1."""
        return min(self.type1, self.type2)


class Parallel3RRR:
    """A planar 3-RRR parallel robot with three actuated base joints (seed §5).

    Attributes:
        name: Model name.
        kind: "planar_3rrr".
        n_joints: 3 actuated joints.
        spec: The validated model file.
        S, L: Proximal and distal link lengths in [mm].
        r_base, r_platform: Circumradii of the base and platform triangles in [mm].
        base_vertices: PB_i in [mm]. Shape (3, 2).
        platform_offsets: u_i = C->PP_i at a = 0 in [mm]. Shape (3, 2).
        centroid: Base centroid B (the seed's frame {B}, eq. 39) in [mm]. Shape (2,).
        reach_min, reach_max: |S - L| and S + L in [mm]: PP_i must lie in this annulus about PB_i.
    """

    kind = "planar_3rrr"
    n_joints = 3
    modes = MODES

    def __init__(self, spec: Parallel3RRRSpec, source: str = ""):
        self.spec = spec
        self.name = spec.name
        self.source = source
        self.S = float(spec.proximal)
        self.L = float(spec.distal)
        self.r_base = float(spec.r_base)
        self.r_platform = float(spec.r_platform)
        rb, rp = self.r_base, self.r_platform
        self.base_vertices = np.array([[0.0, 0.0], [rb * math.sqrt(3.0), 0.0],
                                       [rb * math.sqrt(3.0) / 2.0, 1.5 * rb]])
        phi = np.pi / 6.0 + 2.0 * np.pi * np.arange(3) / 3.0
        self.platform_offsets = -rp * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        self.centroid = self.base_vertices.mean(axis=0)
        self.reach_min = abs(self.S - self.L)
        self.reach_max = self.S + self.L

    def __repr__(self) -> str:
        return (f"Parallel3RRR({self.name!r}, S={self.S:g}, L={self.L:g}, r_base={self.r_base:g}, "
                f"r_platform={self.r_platform:g})")

    # ------------------------------------------------------------------ geometry
    def platform_vertices(self, x: ArrayLike, y: ArrayLike, a: ArrayLike) -> np.ndarray:
        """Platform vertices PP_i = C + R(a) u_i, vectorised over poses.

        Args:
            x, y: Platform centre C in [mm]; scalars or arrays of one broadcast shape (...).
            a: Platform orientation in [rad]; broadcasts with x, y.

        Returns:
            PP_i in [mm]. Shape (..., 3, 2).
        """
        x, y, a = np.broadcast_arrays(*(np.asarray(v, float) for v in (x, y, a)))
        c, s = np.cos(a)[..., None], np.sin(a)[..., None]
        ux, uy = self.platform_offsets[:, 0], self.platform_offsets[:, 1]
        return np.stack([x[..., None] + c * ux - s * uy, y[..., None] + s * ux + c * uy], axis=-1)

    def elbows(self, theta: ArrayLike) -> np.ndarray:
        """Elbows M_i = PB_i + S (cos theta_i, sin theta_i).

        Args:
            theta: Actuated joint angles in [rad]. Shape (..., 3).

        Returns:
            M_i in [mm]. Shape (..., 3, 2).
        """
        theta = np.asarray(theta, float)
        return self.base_vertices + self.S * np.stack([np.cos(theta), np.sin(theta)], axis=-1)

    def legs(self, x: float, y: float, a: float, theta: ArrayLike) -> LegGeometry:
        """Base vertices, elbows and platform vertices of one configuration.

        Args:
            x, y: Platform centre C in [mm].
            a: Platform orientation in [rad].
            theta: Actuated joint angles in [rad]. Shape (3,).
        """
        return LegGeometry(base=self.base_vertices.copy(), elbows=self.elbows(theta),
                           platform=self.platform_vertices(x, y, a), center=np.array([x, y], float))

    def leg_distances(self, x: ArrayLike, y: ArrayLike, a: ArrayLike) -> np.ndarray:
        """|PB_i PP_i| for every leg, vectorised over poses.

        Args:
            x, y: Platform centre in [mm]; broadcast shape (...).
            a: Platform orientation in [rad].

        Returns:
            Distances in [mm]. Shape (..., 3).
        """
        return np.linalg.norm(self.platform_vertices(x, y, a) - self.base_vertices, axis=-1)

    def reachable(self, x: ArrayLike, y: ArrayLike, a: ArrayLike) -> np.ndarray:
        """True where every leg has a real IK solution: |S - L| <= |PB_i PP_i| <= S + L.

        Args:
            x, y: Platform centre in [mm]; broadcast shape (...).
            a: Platform orientation in [rad].

        Returns:
            Boolean array of shape (...).
        """
        d = self.leg_distances(x, y, a)
        return np.all((d >= self.reach_min) & (d <= self.reach_max), axis=-1)

    # ------------------------------------------------------------------ inverse kinematics
    def _leg_angles(self, x, y, a):
        """gamma_i, delta_i of theta_i = gamma_i +- delta_i (eq. 50-51), vectorised; NaN delta if unreachable."""
        d = self.platform_vertices(x, y, a) - self.base_vertices
        rho = np.linalg.norm(d, axis=-1)
        gamma = np.arctan2(d[..., 1], d[..., 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            cos_delta = (self.S ** 2 + rho ** 2 - self.L ** 2) / (2.0 * self.S * rho)
        ok = (rho >= self.reach_min) & (rho <= self.reach_max)
        delta = np.where(ok, np.arccos(np.clip(cos_delta, -1.0, 1.0)), np.nan)
        return gamma, delta, rho

    def ik_mode(self, x: ArrayLike, y: ArrayLike, a: ArrayLike, signs: ArrayLike) -> np.ndarray:
        """Joint angles of one working mode, vectorised over poses (NaN where a leg cannot reach).

        Args:
            x, y: Platform centre in [mm]; broadcast shape (...).
            a: Platform orientation in [rad].
            signs: Elbow signs (sigma_1, sigma_2, sigma_3), each +1 or -1; +1 puts elbow i to the
                left of (counter-clockwise from) the line PB_i -> PP_i.

        Returns:
            theta in [rad], wrapped to [-pi, pi). Shape (..., 3).
        """
        gamma, delta, _ = self._leg_angles(x, y, a)
        return wrap_angle(gamma + np.asarray(signs, float) * delta)

    def ik_modes(self, x: float, y: float, a: float,
                 tol: float = 1e-7) -> list[tuple[tuple[int, int, int], np.ndarray]]:
        """Every real working mode of a pose, with its elbow signs.

        Args:
            x, y: Platform centre C in [mm].
            a: Platform orientation in [rad].
            tol: A leg whose elbow half-angle delta_i is below ``tol`` [rad] (stretched or folded)
                has one solution, reported with sign +1.

        Returns:
            (signs, theta) pairs in the order of :data:`MODES`, theta in [rad] of shape (3,);
            8 pairs unless some leg is exactly stretched or folded.

        Raises:
            UnreachableError: some leg cannot reach its platform vertex; ``joint`` is the first
                such leg (1-based), ``distance`` its |PB_i PP_i| in [mm], ``reach`` the violated
                bound (S + L or |S - L|) in [mm]; the message names every such leg and by how much.
        """
        gamma, delta, rho = self._leg_angles(float(x), float(y), float(a))
        bad = [i for i in range(3) if not np.isfinite(delta[i])]
        if bad:
            parts = []
            for i in bad:
                if rho[i] > self.reach_max:
                    parts.append(f"leg {i + 1}: PP{i + 1} is {rho[i]:.3f} mm from PB{i + 1}, "
                                 f"{rho[i] - self.reach_max:.3f} mm beyond S + L = {self.reach_max:g} mm")
                else:
                    parts.append(f"leg {i + 1}: PP{i + 1} is {rho[i]:.3f} mm from PB{i + 1}, "
                                 f"{self.reach_min - rho[i]:.3f} mm inside |S - L| = {self.reach_min:g} mm")
            i = bad[0]
            raise UnreachableError(
                f"pose (x={x:.3f} mm, y={y:.3f} mm, a={a:.6f} rad) is unreachable: " + "; ".join(parts)
                + f". Each PP_i must lie {self.reach_min:g}..{self.reach_max:g} mm from PB_i.",
                point=np.array([x, y, a], float), distance=float(rho[i]),
                reach=self.reach_max if rho[i] > self.reach_max else self.reach_min, joint=i + 1)
        out = []
        for signs in MODES:
            if any(sg < 0 and delta[i] < tol for i, sg in enumerate(signs)):
                continue
            out.append((signs, wrap_angle(gamma + np.asarray(signs, float) * delta)))
        return out

    def ik(self, x: float, y: float, a: float) -> list[np.ndarray]:
        """Every real working mode (up to 8) of a pose; see :meth:`ik_modes` for order and errors.

        Args:
            x, y: Platform centre C in [mm].
            a: Platform orientation in [rad].

        Returns:
            Joint angles theta in [rad], each of shape (3,), in the order of :data:`MODES`.
        """
        return [theta for _, theta in self.ik_modes(x, y, a)]

    # ------------------------------------------------------------------ forward kinematics
    def constraint_residuals(self, x: float, y: float, a: float, theta: ArrayLike) -> np.ndarray:
        """|M_i PP_i| - L for every leg in [mm]; zero on a valid configuration. Shape (3,)."""
        e = self.platform_vertices(x, y, a) - self.elbows(theta)
        return np.linalg.norm(e, axis=-1) - self.L

    def fk(self, theta: ArrayLike, tol: float = 1e-8) -> list[tuple[float, float, float]]:
        """Every assembly mode (up to 6) of the actuated angles (:func:`~planner.robot.parallel_fk.assembly_modes`).

        Args:
            theta: Actuated joint angles in [rad]. Shape (3,).
            tol: Largest accepted |M_i PP_i| - L in [mm] after polishing.

        Returns:
            Poses (x [mm], y [mm], a [rad]) with a in [-pi, pi), sorted by a; empty when the elbows
            admit no assembly.
        """
        return assembly_modes(self, theta, tol)

    # ------------------------------------------------------------------ Jacobians and singularities
    def jacobians(self, x: float, y: float, a: float, theta: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Direct and inverse Jacobians of the loop closure, A [xd, yd, ad] = B thetad.

        Args:
            x, y: Platform centre in [mm].
            a: Platform orientation in [rad].
            theta: Actuated joint angles in [rad]. Shape (3,).

        Returns:
            A with rows [e_i, w_i x e_i] ([mm], [mm], [mm^2]) and B = diag(s_i x e_i) [mm^2], where
            e_i = PP_i - M_i, s_i = M_i - PB_i, w_i = PP_i - C. Both shape (3, 3).
        """
        PP = self.platform_vertices(x, y, a)
        M = self.elbows(theta)
        e, s, w = PP - M, M - self.base_vertices, PP - np.array([x, y], float)
        A = np.column_stack([e, cross2(w, e)])
        B = np.diag(cross2(s, e))
        return A, B

    def _measures(self, PP: np.ndarray, M: np.ndarray, C: np.ndarray):
        """(type1, type2) measures vectorised over leading axes of PP, M (..., 3, 2) and C (..., 2)."""
        e, s, w = PP - M, M - self.base_vertices, PP - C[..., None, :]
        t1 = np.min(np.abs(cross2(s, e)), axis=-1) / (self.S * self.L)
        eh = e / np.maximum(np.linalg.norm(e, axis=-1, keepdims=True), 1e-300)
        An = np.concatenate([eh, (cross2(w, eh) / self.r_platform)[..., None]], axis=-1)
        sv = np.linalg.svd(An, compute_uv=False)
        t2 = sv[..., -1] / sv[..., 0]
        return t1, t2

    def singularity(self, x: float, y: float, a: float, theta: ArrayLike, tol: float = 1e-6) -> Singularity:
        """Type I and type II measures of one configuration (see :class:`Singularity`).

        Args:
            x, y: Platform centre in [mm].
            a: Platform orientation in [rad].
            theta: Actuated joint angles in [rad]. Shape (3,).
            tol: Threshold below which a measure counts as singular.
        """
        A, B = self.jacobians(x, y, a, theta)
        PP, M = self.platform_vertices(x, y, a), self.elbows(theta)
        t1, t2 = self._measures(PP, M, np.array([x, y], float))
        per_leg = np.abs(np.diag(B)) / (self.S * self.L)
        legs = tuple(int(i) + 1 for i in np.flatnonzero(per_leg < tol))
        return Singularity(type1=float(t1), type2=float(t2), legs_type1=legs, tol=tol, A=A, B=B)

    def singularity_distance(self, x: ArrayLike, y: ArrayLike, a: ArrayLike,
                             signs: Sequence[int] | None = None) -> np.ndarray:
        """min(type I, type II) measure of :class:`Singularity`, vectorised over poses.

        Args:
            x, y: Platform centre in [mm]; broadcast shape (...).
            a: Platform orientation in [rad].
            signs: One working mode's elbow signs, or None for the best of the 8 modes (the
                largest distance any mode reaches at that pose).

        Returns:
            Distance in [0, 1], NaN where the pose is unreachable. Shape (...).
        """
        x, y, a = np.broadcast_arrays(*(np.asarray(v, float) for v in (x, y, a)))
        PP = self.platform_vertices(x, y, a)
        C = np.stack([x, y], axis=-1)
        ok = self.reachable(x, y, a)
        best = np.full(x.shape, np.nan)
        for sg in (MODES if signs is None else [tuple(signs)]):
            theta = self.ik_mode(x, y, a, sg)
            M = self.elbows(np.where(np.isfinite(theta), theta, 0.0))
            with np.errstate(invalid="ignore", divide="ignore"):
                t1, t2 = self._measures(PP, M, C)
            dist = np.where(ok, np.minimum(t1, t2), np.nan)
            best = np.fmax(best, dist)
        return best
