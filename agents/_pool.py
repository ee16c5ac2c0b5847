"""Tasks on worker processes that stop with the caller: when the caller is interrupted
(Ctrl-C, SIGTERM through :func:`gyro_env.cli.run`) or a task fails, pending tasks are
cancelled and the workers terminated, so no orphaned simulation keeps running.

The workers come from a fork server, not from forking the caller: the caller may already
run OpenMP threads (torch's, numba's parallel kernels), and a child forked from such a
process can hang in its first parallel region."""

from __future__ import annotations

import multiprocessing
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Sequence

__all__ = ["map_tasks"]


def _worker_init() -> None:
    """Workers leave Ctrl-C to the caller (which stops them) and die on SIGTERM: a handler
    inherited from the caller (the commands turn SIGTERM into KeyboardInterrupt) would let
    a worker catch the signal as a task's exception and live on."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def map_tasks(fn: Callable, tasks: Sequence[tuple], *, workers: int, bar=None) -> list:
    """``[fn(*t) for t in tasks]``, on ``workers`` processes when more than one (results in
    task order); ``bar.update()`` after each."""
    results: list = [None] * len(tasks)
    if workers <= 1 or len(tasks) <= 1:
        for j, t in enumerate(tasks):
            results[j] = fn(*t)
            if bar is not None:
                bar.update()
        return results
    pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)), initializer=_worker_init,
                               mp_context=multiprocessing.get_context("forkserver"))
    try:
        futs = {pool.submit(fn, *t): j for j, t in enumerate(tasks)}
        for f in as_completed(futs):
            results[futs[f]] = f.result()
            if bar is not None:
                bar.update()
    except BaseException:
        procs = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)
        raise
    pool.shutdown(wait=True)
    return results
