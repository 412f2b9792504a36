"""Section 3: batch throughput on 1 and 2 local workers and on a dask LocalCluster of 2 workers.

The problems are cheap free motions (two or three random joint waypoints, planners ``cubic`` and
``toppra``) written to a temp dir and solved with outputs but no figures (``--no-plots``). The
executor is started and warmed (every worker has solved one of the problems, without outputs)
before the clock starts; its start-up is reported on its own.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from planner.bench.table import Row, ratio

CONFIGS = (("1 worker", 1, None), ("2 workers", 2, None), ("dask LocalCluster, 2 workers", 2, "local"))


def write_problems(folder: Path, n: int, seed: int = 11) -> list[Path]:
    """``n`` free-motion problem files in ``folder``, 2 or 3 joint waypoints each."""
    rng = np.random.default_rng(seed)
    paths = []
    for i in range(n):
        Q = rng.uniform(-1.2, 1.2, size=(int(rng.integers(2, 4)), 5))
        rows = "\n".join("    - [" + ", ".join(f"{x:.6f}" for x in q) + "]" for q in Q)
        text = (f"name: bench_{i:03d}\nrobot: lynxmotion\ntask:\n  kind: free\n  joint_waypoints:\n{rows}\n"
                "planners: [cubic, toppra]\nexpected: {status: feasible}\n")
        p = folder / f"bench_{i:03d}.yaml"
        p.write_text(text)
        paths.append(p)
    return paths


def _warm(problem_file: str, pause: float) -> int:
    """Solve one problem in a worker (imports, robot, CasADi maps); then hold it a moment so others get work."""
    import os

    from planner.batch import solve_file

    solve_file(problem_file, None, None, plots=False)
    time.sleep(pause)
    return os.getpid()


def run_scaling(n_problems: int) -> list[Row]:
    """Problems per second per configuration, with the speed-up over 1 worker."""
    from concurrent.futures import wait

    from planner.batch import make_executor, run_batch

    rows, base = [], None
    with tempfile.TemporaryDirectory(prefix="planner-bench-") as tmp:
        folder = Path(tmp) / "problems"
        folder.mkdir()
        files = write_problems(folder, n_problems)
        for label, workers, scheduler in CONFIGS:
            out = Path(tmp) / f"out-{workers}-{scheduler or 'pool'}"
            t0 = time.perf_counter()
            executor, close = make_executor(workers, scheduler)
            assert executor is not None, "every configuration has a worker"  # None only for 0 workers
            try:
                wait([executor.submit(_warm, str(files[0]), 0.3) for _ in range(2 * workers)])
                t1 = time.perf_counter()
                batch = run_batch(files, out, workers=workers, plots=False, executor=executor)
                t2 = time.perf_counter()
            finally:
                close()
            n_ok = sum(batch.met.values())
            rate = n_problems / (t2 - t1)
            base = rate if base is None else base
            rows += [Row("batch", label, "run_batch", "problems_per_s", rate, ratio(rate, base), "1 worker"),
                     Row("batch", label, "run_batch", "startup_s", t1 - t0),
                     Row("batch", label, "run_batch", "problems_met", float(n_ok), n_ok / n_problems, "problems")]
    return rows
