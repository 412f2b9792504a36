"""Trajectory CSVs in our format, from ``planner solve`` or any other tool.

Header ``t,q1..qn`` then, each group optional, ``qd1..qdn``, ``qdd1..qddn``, ``tau1..taun``
(other columns are ignored); one row per sample, times increasing, steps up to 1 ms, uniform or
not. A ``.csv.gz`` file is read through gzip. The rounding of each position column is read from
the text itself (half a unit of the last digit written), so that the verifier's tolerances know
how far finite differences of the file can be trusted. Times are taken as exact: write them as
the stamps they are (``planner solve`` writes multiples of 1 ms, and the end time), not rounded
from other values, since a time off by e makes a position look off by q_dot e.
"""

from __future__ import annotations

import gzip
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.checks.fd import EPS_REL
from planner.errors import PlannerError

MAX_STEP = 1e-3        # [s] the longest sampling step accepted
_STEP_SLACK = 1e-9     # [s] for times written with a few digits


class TrajectoryFileError(PlannerError):
    """A trajectory CSV that cannot be read or does not describe a sampled trajectory.

    Attributes:
        path: The file.
        line: 1-based line of the offending row, or None for the whole file.
        detail: The message without the location prefix.
    """

    def __init__(self, path: str | Path, message: str, line: int | None = None):
        self.path = str(path)
        self.line = line
        self.detail = message
        super().__init__(f"{self.path}{f':{line}' if line else ''}: {message}")


@dataclass(frozen=True)
class SampledTrajectory:
    """A trajectory CSV's samples.

    Attributes:
        t: Sample times in [s]. Shape (N,).
        q: Joint positions in [rad]. Shape (N, n).
        qd, qdd: Velocities [rad/s] and accelerations [rad/s^2], or None when the file has none. Shape (N, n).
        tau: Torques in [N m], or None. Shape (N, n).
        delta: Rounding of each position column in [rad]. Shape (n,).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray | None
    qdd: np.ndarray | None
    tau: np.ndarray | None
    delta: np.ndarray

    @property
    def n_joints(self) -> int:
        return self.q.shape[1]


def _text(path: Path) -> str:
    try:
        if path.suffix == ".gz":
            with gzip.open(path, "rt") as f:
                return f.read()
        return path.read_text()
    except (OSError, EOFError, UnicodeDecodeError) as e:
        raise TrajectoryFileError(path, f"cannot read: {e}") from e


def _digits(cell: str) -> tuple[int, int, float]:
    """(significant digits, decimal exponent of the last digit, value) of a number as written."""
    mant, _, exp = cell.strip().lower().lstrip("+-").partition("e")
    whole, _, frac = mant.partition(".")
    sig = (whole + frac).lstrip("0")
    return len(sig), -len(frac) + (int(exp) if exp else 0), float(cell)


def _rounding(cells: list[str]) -> float:
    """Rounding of a column as written, in its unit: the largest half unit of the last digit over
    its cells, a cell being taken at the column's most significant digits when it has fewer (``%g``
    drops trailing zeros: "1.5" from ``%.9g`` is good to 5e-9, not 5e-2)."""
    parsed = [_digits(c) for c in cells]
    most = max(p[0] for p in parsed)
    worst = 0.0
    for _, last, value in parsed:
        if value == 0.0:
            continue
        full = np.floor(np.log10(abs(value))) - most + 1  # last digit's exponent at ``most`` digits
        worst = max(worst, 0.5 * 10.0 ** min(last, full))
    return worst


def _columns(path: Path, header: list[str]) -> tuple[int, dict[str, list[int]]]:
    """n and the column indices of each group present, checking the header."""
    index = {name: i for i, name in enumerate(header)}
    if "t" not in index or "q1" not in index:
        raise TrajectoryFileError(path, f"the header needs t and q1..qn; got {','.join(header)}", 1)
    n = 0
    while f"q{n + 1}" in index:
        n += 1
    groups = {}
    for p in ("q", "qd", "qdd", "tau"):
        have = [f"{p}{j + 1}" for j in range(n) if f"{p}{j + 1}" in index]
        if have and len(have) != n or f"{p}{n + 1}" in index:
            raise TrajectoryFileError(path, f"columns {p}1..{p}{n} must all be present or all absent "
                                            f"(found {', '.join(have) or 'none'} for {n} joints)", 1)
        if have:
            groups[p] = [index[c] for c in have]
    return n, groups


def _first_non_number(rows: list[list[str]]) -> tuple[int, int, str]:
    """(row, column, text) of the first cell that does not read as a number."""
    for i, r in enumerate(rows):
        for j, cell in enumerate(r):
            try:
                float(cell)
            except ValueError:
                return i, j, cell
    return 0, 0, ""  # (numpy refused what float reads: not met in practice)


def read_trajectory_csv(path: str | Path) -> SampledTrajectory:
    """Read and check a trajectory CSV (see the module docstring).

    Raises:
        TrajectoryFileError: Unreadable, a bad header, non-numeric or non-finite values, fewer than
            4 samples, times not increasing, or a step over 1 ms.
    """
    path = Path(path)
    lines = [ln for ln in _text(path).splitlines() if ln.strip()]
    if not lines:
        raise TrajectoryFileError(path, "empty file")
    header = [c.strip() for c in lines[0].split(",")]
    n, groups = _columns(path, header)
    rows = [ln.split(",") for ln in lines[1:]]
    for i, r in enumerate(rows):
        if len(r) != len(header):
            raise TrajectoryFileError(path, f"{len(r)} values for {len(header)} columns", i + 2)
    if not rows:
        raise TrajectoryFileError(path, "no samples: the file has its header only", 1)
    try:
        data = np.loadtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", ndmin=2)
    except ValueError:
        i, j, cell = _first_non_number(rows)
        raise TrajectoryFileError(path, f"not a number in column {header[j]}: {cell.strip()!r}", i + 2) from None
    bad = np.argwhere(~np.isfinite(data))
    if len(bad):
        raise TrajectoryFileError(path, f"non-finite value in column {header[bad[0, 1]]}", int(bad[0, 0]) + 2)
    if len(data) < 4:
        raise TrajectoryFileError(path, f"{len(data)} samples; at least 4 are needed to difference the positions")
    t = data[:, header.index("t")]
    step = np.diff(t)
    if np.any(step <= 0):
        k = int(np.argmax(step <= 0))
        raise TrajectoryFileError(path, f"times must increase: t = {t[k + 1]:.9g} s after {t[k]:.9g} s", k + 3)
    if np.any(step > MAX_STEP + _STEP_SLACK):
        k = int(np.argmax(step))
        raise TrajectoryFileError(path, f"a {step[k] * 1e3:.4g} ms step after t = {t[k]:.9g} s; samples must be at "
                                        f"most {MAX_STEP * 1e3:g} ms apart", k + 3)
    cols = {p: data[:, idx] for p, idx in groups.items()}
    half = np.array([_rounding([r[i] for r in rows]) for i in groups["q"]])
    delta = np.maximum(half, EPS_REL * np.maximum(np.abs(cols["q"]).max(axis=0), 1.0))
    return SampledTrajectory(t, cols["q"], cols.get("qd"), cols.get("qdd"), cols.get("tau"), delta)
