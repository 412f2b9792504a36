"""Per-problem outputs under ``DIR/<problem>/``, written atomically.

``problem.json`` (the resolved problem), ``<planner>.csv`` (1 ms samples:
``t,q1..qn,qd1..qdn,qdd1..qddn,tau1..taun``, positions exact, the rest to 9 significant digits;
``<planner>.csv.gz`` instead with ``gzip``), plots, and last ``result.json`` — its presence (with
the problem file's hash) marks the outputs complete for ``--resume``. :func:`read_trajectory_csv`
reads either form.
"""

from __future__ import annotations

import gzip
import hashlib
import io
import json
import os
import secrets
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner import deadline
from planner.rows import SummaryRow
from planner.setup import base_setup

if TYPE_CHECKING:
    from planner.problem import Problem
    from planner.robot.serial import SerialRobot
    from planner.solve import SolveResult

RESULT_FILE = "result.json"
SAMPLE_DT = 1e-3  # [s] the trajectory CSVs' and figures' sampling step (the verifier's default rate)


STAGE_MARK = ".partial-"  # a problem's outputs are written into ``.<name>.partial-<id>`` and renamed into place


def atomic_write(path: Path, data: str | bytes) -> None:
    """Write to a temporary file beside ``path`` and rename it into place.

    The file is created with mode 0666 less the umask (0644 under the usual 022), as ``open``
    would; ``tempfile.mkstemp`` would give 0600.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = str(path.parent / f".{path.name}.{secrets.token_hex(4)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def stage_folder(out: Path, name: str) -> Path:
    """A new, empty hidden folder in ``out`` to write problem ``name``'s outputs into (see :func:`commit_folder`)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    stage = out / f".{name}{STAGE_MARK}{secrets.token_hex(4)}"
    stage.mkdir(0o777)
    return stage


def commit_folder(stage: Path, final: Path) -> None:
    """Rename a finished staging folder to ``final``, replacing an older folder of that name."""
    stage, final = Path(stage), Path(final)
    old = None
    if final.exists():
        old = final.with_name(f".{final.name}{STAGE_MARK}old-{secrets.token_hex(4)}")
        os.replace(final, old)
    os.replace(stage, final)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def discard_stages(out: Path) -> None:
    """Remove the staging folders left in ``out`` by problems that did not finish (an interrupted run)."""
    for d in Path(out).glob(f".*{STAGE_MARK}*"):
        if d.is_dir():
            shutil.rmtree(d, ignore_errors=True)


def display_path(path: str | os.PathLike) -> str:
    """``path`` relative to the working directory when it lies below it (outputs must not name /tmp/...)."""
    if not path:
        return ""
    p = Path(path).resolve()
    try:
        return p.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(path)


def file_hash(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def completed_rows(problem_dir: Path, source: str | Path, planners: list[str] | None = None,
                   plots: bool = False) -> list[SummaryRow] | None:
    """The rows of a finished earlier run of this very problem file with the same planners (and, with ``plots``,
    one that drew its figures), or None (none, or a ``result.json`` that does not read: the problem is solved
    again)."""
    data = _result_json(Path(problem_dir) / RESULT_FILE)
    if data is None or data.get("source_hash") != file_hash(source) or data.get("planners_requested") != planners:
        return None
    if plots and data.get("plots") is False:  # a --no-plots run (older files, without the key, drew them)
        return None
    return _rows_of(data)


def folder_rows(out: Path) -> dict[str, list[SummaryRow]]:
    """The summary rows of every complete problem folder in ``out`` (its ``result.json``), by problem name;
    a folder whose ``result.json`` does not read is left out."""
    found = {}
    for f in sorted(Path(out).glob(f"*/{RESULT_FILE}")):
        data = _result_json(f)
        rows = None if data is None else _rows_of(data)
        if data is not None and rows:
            found[data.get("problem") or f.parent.name] = rows
    return found


def _result_json(path: Path) -> dict | None:
    """A ``result.json``'s content, or None when it is absent or not a JSON object."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _rows_of(data: dict) -> list[SummaryRow] | None:
    """The summary rows a ``result.json`` holds, or None when they are missing or not rows."""
    rows = data.get("rows")
    if not isinstance(rows, list):
        return None
    try:
        return [SummaryRow.from_dict(r) for r in rows]
    except (TypeError, ValueError):
        return None


def trajectory_csv(t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray) -> str:
    """A sampled trajectory as CSV text, header ``t,q1..qn,qd1..qdn,qdd1..qddn,tau1..taun``.

    The values are those ``numpy.savetxt`` writes with positions at ``%.17g`` (exact doubles, for the
    verifier's finite differences) and the rest at ``%.9g``, bit for bit once read back, but each
    written in its shortest form (``0.1``, not ``0.10000000000000001``), by orjson's C formatter:
    a quarter of the time of one Python format operation over all rows. Non-finite values (which
    orjson cannot write) fall back to that format operation.

    Args:
        t: Sample times in [s]. Shape (N,).
        q: Joint positions in [rad]. Shape (N, n).
        qd: Joint velocities in [rad/s]. Shape (N, n).
        qdd: Joint accelerations in [rad/s^2]. Shape (N, n).
        tau: Joint torques in [N m] (inverse dynamics of the samples). Shape (N, n).
    """
    n = q.shape[1]
    header = ",".join(["t"] + [f"{p}{j + 1}" for p in ("q", "qd", "qdd", "tau") for j in range(n)])
    data = np.column_stack([t, q, qd, qdd, tau]) + 0.0  # + 0.0: no "-0" in the file
    if not len(data) or not np.isfinite(data).all():
        # Positions at full precision: the verifier differentiates them (at 9 digits, rounding alone moves
        # a 1 kHz second difference by ~1e-3 of a 7 rad/s^2 limit).
        row = ",".join(["%.9g"] + ["%.17g"] * n + ["%.9g"] * (3 * n)) + "\n"
        return header + "\n" + (row * len(data)) % tuple(data.ravel().tolist())
    import orjson

    data[:, 0] = round_significant(data[:, 0])
    data[:, 1 + n:] = round_significant(data[:, 1 + n:])
    body = orjson.dumps(np.ascontiguousarray(data), option=orjson.OPT_SERIALIZE_NUMPY)
    return header + "\n" + body[2:-2].replace(b"],[", b"\n").decode() + "\n"


def round_significant(x: np.ndarray, digits: int = 9) -> np.ndarray:
    """``x`` rounded to ``digits`` significant digits: each value equals ``float(f"{v:.{digits}g}")``.

    Vectorised: ``rint(x 10^k) / 10^k`` is that value wherever the scaled product lies clear of a
    rounding tie (it is within 1e-7 of exact, below 10^digits) and ``10^k`` is exact (|k| <= 22);
    the few other values, and zeros and non-finite ones, go through the Python format.
    """
    x = np.asarray(x, float)
    a = np.abs(x)
    finite = np.isfinite(a) & (a > 0)
    with np.errstate(over="ignore", invalid="ignore"):  # the values that overflow are not safe, formatted below
        out, safe = _scaled_rounding(x, a, finite, digits)
    if not safe.all():
        fmt = f"%.{digits}g"
        flat, bad = out.reshape(-1), np.flatnonzero(~safe.reshape(-1))
        flat[bad] = [float(fmt % v) for v in x.reshape(-1)[bad].tolist()]
    return out


_POW10 = 10.0 ** np.arange(23)  # exact powers of ten, 10^0 .. 10^22


def _scaled_rounding(x: np.ndarray, a: np.ndarray, finite: np.ndarray, digits: int) -> tuple[np.ndarray, np.ndarray]:
    """``rint(x 10^k) / 10^k`` and where it is exactly the printf rounding (:func:`round_significant`)."""
    k = (digits - 1) - np.floor(np.log10(np.where(finite, a, 1.0))).astype(np.int64)
    p = _POW10[np.minimum(np.abs(k), 22)]
    up = k >= 0  # the usual case; below, values of 10^digits and more
    if up.all():
        scaled = x * p
        m = np.rint(scaled)
        out = m / p
    else:
        scaled = np.where(up, x * p, x / p)
        m = np.rint(scaled)
        out = np.where(up, m / p, m * p)
    # Clear of a tie, and of an exponent that log10 may have misjudged (|x| 10^k not within 1e-9 of
    # the range [10^(digits-1), 10^digits) it has when k is right).
    lo, hi = _POW10[digits - 1] * (1 + 1e-9), _POW10[digits] * (1 - 1e-9)
    size = np.abs(scaled)
    safe = (np.abs(np.abs(scaled - m) - 0.5) > 1e-6) & (size > lo) & (size < hi) & (np.abs(k) <= 22) & finite
    return out, safe | (a == 0)


def write_trajectory_csv(path: Path, text: str, compress: bool = False) -> Path:
    """Write a trajectory CSV as ``path`` (``<planner>.csv``), or gzip-compressed as ``<path>.gz``.

    The gzip member carries no time stamp, so equal trajectories give equal files.
    """
    path = Path(path)
    if not compress:
        atomic_write(path, text)
        return path
    gz = path.with_name(path.name + ".gz")
    atomic_write(gz, gzip.compress(text.encode(), compresslevel=6, mtime=0))
    return gz


def trajectory_file(problem_dir: Path, planner: str) -> Path | None:
    """A planner's trajectory CSV in a problem's output folder, plain or ``.csv.gz``, or None."""
    for name in (f"{planner}.csv", f"{planner}.csv.gz"):
        f = Path(problem_dir) / name
        if f.exists():
            return f
    return None


def read_trajectory_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """The header and the samples (shape (N, 1 + 4 n)) of a trajectory CSV, plain or gzip-compressed."""
    path = Path(path)
    raw = path.read_bytes()
    text = (gzip.decompress(raw) if raw[:2] == b"\x1f\x8b" else raw).decode()
    header, _, body = text.partition("\n")
    data = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2)
    return header.split(","), data


def key_configurations_csv(keys: dict, robot: SerialRobot) -> str:
    """Named configurations (Bug2's m1, hit, bypass, leave, m2 points) with their tool points by FK."""
    n = robot.n_joints
    lines = [",".join(["name"] + [f"q{j + 1}" for j in range(n)] + ["x", "y", "z"])]
    for name, q in keys.items():
        p = robot.fk(np.asarray(q, float))[:3, 3]
        lines.append(",".join([name] + [f"{v:.9g}" for v in q] + [f"{v:.6g}" for v in p]))
    return "\n".join(lines) + "\n"


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, (str, int, float, bool)) or x is None:
        return x
    return str(x)


def write_problem_outputs(problem: Problem, result: SolveResult, rows: list[SummaryRow], out_dir: Path,
                          plots: bool = True, planners: list[str] | None = None, compress: bool = False,
                          folder: Path | None = None, figures: list | None = None) -> Path:
    """Write everything for one solved problem; returns its folder.

    ``planners`` is the planner list the run was asked for (None: the problem's own), recorded so
    that ``--resume`` re-solves a problem asked for with other planners. ``compress`` writes the
    trajectories as ``<planner>.csv.gz`` (the other form of the same planner is removed). ``folder``
    (default ``out_dir/<name>``) is where the files go: the batch passes a staging folder. ``figures``,
    when given, receives the figures as :class:`~planner.plot.jobs.FigureJob` instead of their being
    drawn here: the batch draws them on its workers before it renames the folder into place.
    """
    d = Path(out_dir) / problem.name if folder is None else Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    try:
        resolved = problem.resolved(result.setup)
        if "robot_file" in resolved:
            resolved["robot_file"] = display_path(resolved["robot_file"])
    except Exception as e:  # a problem whose robot cannot load still gets its result written
        resolved = {"name": problem.name, "error": str(e)}
    atomic_write(d / "problem.json", json.dumps(_jsonable(resolved), indent=2) + "\n")
    if result.outcomes:
        setup = result.setup if result.setup is not None else base_setup(problem)  # a result made by hand
        robot, limits, payload = setup.robot, setup.limits, setup.payload
        samples = {}  # planner -> (t, q, qd, qdd, qddd, tau) at 1 ms, for its CSV and its figures
        for name, o in result.outcomes.items():
            if o.trajectory is not None:
                deadline.check()
                kept = o.report.samples if o.report is not None and o.report.dt == SAMPLE_DT else None
                if kept is not None:  # what the verifier judged
                    t, q, qd, qdd, qddd, tau = kept.t, kept.q, kept.qd, kept.qdd, kept.qddd, kept.tau
                else:
                    t, q, qd, qdd, qddd = o.trajectory.sample(SAMPLE_DT)
                    tau = robot.inverse_dynamics(q, qd, qdd, payload)
                samples[name] = (t, q, qd, qdd, qddd, tau)
                written = write_trajectory_csv(d / f"{name}.csv", trajectory_csv(t, q, qd, qdd, tau), compress)
                stale = d / (f"{name}.csv" if compress else f"{name}.csv.gz")
                if stale != written and stale.exists():
                    stale.unlink()
        keys = result.extras.get("key_configurations") or {}
        if keys:
            atomic_write(d / "key_configurations.csv", key_configurations_csv(keys, robot))
        if plots:
            from planner.plot.jobs import problem_figures

            jobs = problem_figures(problem, result, rows, robot, limits, samples, d)
            if figures is not None:  # drawn by the caller (the batch, on its workers)
                figures.extend(jobs)
            else:
                for job in jobs:
                    deadline.check()
                    job.draw()
    data = {
        "problem": problem.name, "source": display_path(problem.source),
        "source_hash": file_hash(problem.source) if problem.source else None,
        "planners_requested": planners, "plots": plots,
        "status": result.status, "message": result.message, "baseline_s": result.baseline_s,
        "extras": _jsonable(result.extras),
        "planners": {name: {"status": o.status.value, "message": o.message, "solve_ms": o.solve_ms,
                            "duration_s": o.duration_s, "extras": _jsonable(o.extras),
                            "report": None if o.report is None else _jsonable(o.report.to_dict())}
                     for name, o in result.outcomes.items()},
        "rows": _jsonable([r.to_dict() for r in rows]),
    }
    atomic_write(d / RESULT_FILE, json.dumps(data, indent=2) + "\n")
    return d
