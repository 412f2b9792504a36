"""Ruckig's online interface: one control period at a time, from any (moving) state.

Berscheid & Kroeger, "Jerk-limited Real-time Trajectory Generation with Arbitrary Target States",
RSS 2021. One call of :meth:`OnlineController.step` per control period computes the next state
from the current one, which may be moving; the target may change at any period and the next
step starts from where the motion is. ``intermediate_positions`` is never set (community Ruckig
sends them to a remote service; there is no network here).
"""

from __future__ import annotations

import numpy as np
import ruckig
from numpy.typing import ArrayLike

from planner.errors import SolverError
from planner.limits import Limits
from planner.ppoly import PPoly
from planner.timing.ruckig_motion import UNLIMITED_JERK

DT = 1e-3          # [s] control period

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

    def reset(self, q: ArrayLike, qd: ArrayLike | None = None, qdd: ArrayLike | None = None) -> None:
        """Set the current state (positions, velocities in units/s, accelerations in units/s^2; shape (n,))."""
        n = self.n
        self._inp.current_position = _vec(q, n)
        self._inp.current_velocity = _vec(0.0 if qd is None else qd, n)
        self._inp.current_acceleration = _vec(0.0 if qdd is None else qdd, n)
        self._finished = False

    def set_target(self, q: ArrayLike, qd: ArrayLike | None = None, qdd: ArrayLike | None = None) -> None:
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

    def run_to_target(self, q0: ArrayLike, qd0: ArrayLike, qdd0: ArrayLike, target_q: ArrayLike,
                      target_qd: ArrayLike | None = None, target_qdd: ArrayLike | None = None,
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


