"""The executors a batch runs on: none (in this process), a local process pool, or a dask cluster."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable
from concurrent.futures import Executor
from typing import TYPE_CHECKING

from planner.errors import PlannerError

if TYPE_CHECKING:
    from concurrent.futures import ProcessPoolExecutor

SCHEDULER_TIMEOUT = 10  # [s] to connect to a dask scheduler


def make_executor(workers: int, scheduler: str | None = None) -> tuple[Executor | None, Callable[[], None]]:
    """The executor seam: None (in-process) for 0 workers, a process pool, or a dask cluster.

    :func:`run_batch` asks for one only for more than one problem on more than one worker (or a scheduler).

    ``scheduler`` is a dask scheduler address, or ``local`` for a LocalCluster with ``workers``
    single-threaded worker processes. Returns the executor and a function that shuts it down.
    """
    if scheduler:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as e:
            raise PlannerError("--scheduler needs dask: pip install 'planner[dask]'") from e
        if scheduler == "local":
            cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster)
        else:
            try:
                cluster, client = None, Client(scheduler, timeout=SCHEDULER_TIMEOUT)
            except (OSError, TimeoutError) as e:
                raise PlannerError(f"cannot reach the dask scheduler at {scheduler} within {SCHEDULER_TIMEOUT} s: "
                                   f"{e}") from None
        executor = client.get_executor(pure=False)

        def close():
            client.close()
            if cluster is not None:
                cluster.close()

        return executor, close
    if workers <= 0:
        return None, lambda: None
    pool = local_pool(workers)
    return pool, lambda: pool.shutdown(wait=True, cancel_futures=True)


def local_pool(workers: int) -> ProcessPoolExecutor:
    """A local pool whose workers leave Ctrl-C to the parent, which stops them (:func:`kill_pool`)."""
    from concurrent.futures import ProcessPoolExecutor  # loads multiprocessing: only for a pool

    return ProcessPoolExecutor(max_workers=max(1, workers), initializer=signal.signal,
                               initargs=(signal.SIGINT, signal.SIG_IGN))


def kill_pool(pool: Executor) -> None:
    """Stop a process pool's workers now (SIGTERM), not after their current problems."""
    processes = list(getattr(pool, "_processes", None) or {})  # pid -> Process; private, hence the guard
    for pid in processes:
        try:
            os.kill(pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    pool.shutdown(wait=False, cancel_futures=True)


__all__ = ["make_executor", "local_pool", "kill_pool", "SCHEDULER_TIMEOUT"]
