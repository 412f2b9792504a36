"""One trajectory representation for every planner.

A :class:`Trajectory` is a sequence of segments laid end to end in time. A segment is either a
joint-space piecewise polynomial q(t) (:class:`JointPolySegment`: the baselines, Ruckig in joint
space) or a geometric path q(s) timed by a piecewise polynomial s(t) (:class:`PathSegment`:
TOPPRA, Ruckig on the path parameter, ``topp_jerk``), evaluated with the chain rule
q_dot = q' s_dot, q_ddot = q'' s_dot^2 + q' s_ddot, q_dddot = q''' s_dot^3 + 3 q'' s_dot s_ddot + q' s_dddot.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from planner.ppoly import PPoly


class PathLike(Protocol):
    """What a timing law needs of a geometric path q(s): its length and ``eval(s, order)``.

    :class:`~planner.paths.base.GeometricPath` is one; so are the windows and spliced paths the
    online executors time. ``eval`` returns the ``order``-th derivative at every s, shape (N, n).
    """

    @property
    def length(self) -> float: ...

    def eval(self, s: np.ndarray, order: int = 0) -> np.ndarray: ...


@dataclass(frozen=True)
class JointPolySegment:
    """Joint positions as a piecewise polynomial of time.

    Attributes:
        poly: a :class:`~planner.ppoly.PPoly` with breakpoints from 0 to ``duration`` in [s] and values
            of shape (n,) in [rad].
    """

    poly: PPoly

    @property
    def duration(self) -> float:
        return float(self.poly.x[-1] - self.poly.x[0])

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        t = np.clip(t, self.poly.x[0], self.poly.x[-1])
        return tuple(self.poly(t, nu) for nu in range(4))


@dataclass(frozen=True)
class PathSegment:
    """A geometric path followed exactly, timed by s(t).

    Attributes:
        path: A :class:`~planner.paths.base.GeometricPath` q(s).
        s_of_t: ``PPoly`` s(t), t from 0 to ``duration`` in [s], s from 0 to ``path.length``.
    """

    path: PathLike
    s_of_t: PPoly

    @property
    def duration(self) -> float:
        return float(self.s_of_t.x[-1] - self.s_of_t.x[0])

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        t = np.clip(t, self.s_of_t.x[0], self.s_of_t.x[-1])
        derivs = getattr(self.s_of_t, "derivatives", None)  # ours: one interval search; scipy's PPoly too
        s, sd, sdd, sddd = derivs(t, 4) if derivs else (self.s_of_t(t, k) for k in range(4))
        s = np.clip(s, 0.0, self.path.length)
        sd, sdd, sddd = sd[:, None], sdd[:, None], sddd[:, None]
        upto = getattr(self.path, "eval_upto", None)  # one interval search for every order, where the path has it
        q, dq, ddq, dddq = upto(s, 4) if upto else (self.path.eval(s, k) for k in range(4))
        qd = dq * sd
        qdd = ddq * sd**2 + dq * sdd
        qddd = dddq * sd**3 + 3 * ddq * sd * sdd + dq * sddd
        return q, qd, qdd, qddd


@dataclass(frozen=True)
class Trajectory:
    """Segments laid end to end; evaluated at any time for q, q_dot, q_ddot, q_dddot.

    Attributes:
        segments: The segments in time order.
        jerk_defined: False where q_dddot is not bounded (piecewise constant acceleration, blends
            with acceleration jumps): the verifier then reports the jerk but does not judge it.
    """

    segments: tuple
    jerk_defined: bool = True
    info: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(sum(seg.duration for seg in self.segments))

    @property
    def n_joints(self) -> int:
        q, *_ = self.evaluate(np.array([0.0]))
        return q.shape[1]

    def boundaries(self) -> np.ndarray:
        """Start time of every segment and the end time, in [s]. Shape (len(segments) + 1,)."""
        return np.concatenate([[0.0], np.cumsum([seg.duration for seg in self.segments])])

    def evaluate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """q, q_dot, q_ddot, q_dddot at times ``t`` in [s]; each of shape (N, n)."""
        times = np.atleast_1d(np.asarray(t, float))
        bounds = self.boundaries()
        idx = np.clip(np.searchsorted(bounds, times, side="right") - 1, 0, len(self.segments) - 1)
        out: list[np.ndarray] | None = None
        for k, seg in enumerate(self.segments):
            mask = idx == k
            if not mask.any():
                continue
            vals = seg.evaluate(times[mask] - bounds[k])
            if out is None:
                out = [np.empty((len(times), v.shape[1])) for v in vals]
            for o, v in zip(out, vals):
                o[mask] = v
        if out is None:
            raise ValueError("no segment covers the times: the trajectory has no segments or no times")
        q, qd, qdd, qddd = out
        return q, qd, qdd, qddd

    def sample(self, dt: float = 1e-3) -> tuple[np.ndarray, ...]:
        """Uniform samples every ``dt`` [s], the end time included: (t, q, qd, qdd, qddd).

        The last sampling is kept (read-only arrays), so that the verifier, the CSV and the figure
        of one trajectory share one evaluation.
        """
        kept = self.__dict__.get("_samples")
        if kept is not None and kept[0] == dt:
            return kept[1]
        T = self.duration
        n = int(np.floor(T / dt + 1e-9)) + 1
        t = np.arange(n) * dt
        if T - t[-1] > 1e-12:
            t = np.append(t, T)
        out = (t, *self.evaluate(t))
        for a in out:
            a.flags.writeable = False
        object.__setattr__(self, "_samples", (dt, out))
        return out

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "_samples"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)


Segment = JointPolySegment | PathSegment
"""One segment of a :class:`Trajectory`: a joint-space polynomial or a timed geometric path."""


def concatenate(trajectories: list[Trajectory]) -> Trajectory:
    """One trajectory running the given ones in order."""
    segs = tuple(s for tr in trajectories for s in tr.segments)
    return Trajectory(segs, jerk_defined=all(tr.jerk_defined for tr in trajectories))
