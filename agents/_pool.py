"""Tasks on worker processes that stop with the caller: when the caller is interrupted
(Ctrl-C, SIGTERM through :func:`gyro_env.cli.run`) or a task fails, pending tasks are
cancelled and the workers terminated; when the caller dies without a chance to clean up
(SIGKILL, a crash), the workers die with it (:func:`_die_with_parent`), so no orphaned
simulation keeps running or writes a result after its caller is gone.
:func:`run_tasks` runs the same tasks on those processes or on Ray (one or more machines).

The workers are spawned (a fresh interpreter each), not forked from the caller: the caller
may already run OpenMP threads (torch's, numba's parallel kernels), and a child forked from
such a process can hang in its first parallel region. Spawned, the caller is their parent,
so the kernel's parent-death signal reaches them (a fork server would be their parent and
outlive the caller)."""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Sequence

__all__ = ["map_tasks", "run_tasks", "check_ray_address"]

_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent_pid: int) -> None:
    """This process gets SIGKILL the moment ``parent_pid`` (its parent) dies: the kernel's
    parent-death signal on Linux (it needs no Python thread, so it acts even inside a long
    compiled call); elsewhere a daemon thread that watches for the parent to change."""
    if sys.platform.startswith("linux"):
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0:
            if os.getppid() != parent_pid:              # it died before the signal was set
                os._exit(1)
            return

    def watch():
        import time
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)
    threading.Thread(target=watch, daemon=True, name="parent-watch").start()


def _worker_init(parent_pid: int) -> None:
    """Workers leave Ctrl-C to the caller (which stops them), die on SIGTERM -- a handler
    inherited from the caller (the commands turn SIGTERM into KeyboardInterrupt) would let
    a worker catch the signal as a task's exception and live on -- and die with the caller."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent(parent_pid)


def map_tasks(fn: Callable, tasks: Sequence[tuple], *, workers: int, bar=None,
              on_result: Callable | None = None) -> list:
    """``[fn(*t) for t in tasks]``, on ``workers`` processes when more than one (results in
    task order); ``bar.update()`` and ``on_result(index, result)`` after each."""
    results: list = [None] * len(tasks)

    def done(j, r):
        results[j] = r
        if on_result is not None:
            on_result(j, r)
        if bar is not None:
            bar.update()

    if workers <= 1 or len(tasks) <= 1:
        for j, t in enumerate(tasks):
            done(j, fn(*t))
        return results
    pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)), initializer=_worker_init,
                               initargs=(os.getpid(),),
                               mp_context=multiprocessing.get_context("spawn"))
    try:
        futs = {pool.submit(fn, *t): j for j, t in enumerate(tasks)}
        for f in as_completed(futs):
            done(futs[f], f.result())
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


def run_tasks(fn: Callable, tasks: Sequence[tuple], *, backend: str = "local", workers: int = 2,
              ray_address: str | None = None, progress: bool = False, desc: str = "",
              unit: str = "task", on_result: Callable | None = None) -> list:
    """``[fn(*t) for t in tasks]`` on local worker processes (``backend="local"``, see
    :func:`map_tasks`) or as Ray tasks of one CPU each (``backend="ray"``:
    ``ray.init(address=ray_address)`` when given, else a local Ray of ``workers`` CPUs, shut
    down again if started here). The same function runs either way, so deterministic tasks
    give identical results. ``on_result(index, result)`` is called as each task finishes
    (in completion order); the results are returned in task order."""
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray'; got {backend!r}")
    bar = None
    if progress:
        from gyro_env._util.optional import progress_bar
        bar = progress_bar(total=len(tasks), desc=desc or backend, unit=unit)
    try:
        if backend == "local":
            return map_tasks(fn, tasks, workers=workers, bar=bar, on_result=on_result)
        return _ray_tasks(fn, tasks, workers, ray_address, bar, on_result)
    finally:
        if bar is not None:
            bar.close()


def _ray_tasks(fn, tasks, workers, ray_address, bar, on_result) -> list:
    from gyro_env._util.optional import require
    ray = require("ray", "the Ray backend")
    started = False
    if not ray.is_initialized():
        check_ray_address(ray_address)
        ray.init(address=ray_address, num_cpus=None if ray_address else workers,
                 include_dashboard=False, log_to_driver=False)
        started = True
    results: list = [None] * len(tasks)
    refs: dict = {}
    try:
        remote = ray.remote(num_cpus=1)(fn)
        refs = {remote.remote(*t): j for j, t in enumerate(tasks)}
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for r in ready:
                j = refs[r]
                results[j] = ray.get(r)
                if on_result is not None:
                    on_result(j, results[j])
                if bar is not None:
                    bar.update()
    except BaseException:
        for r in refs:
            ray.cancel(r, force=True)
        raise
    finally:
        if started:
            ray.shutdown()
    return results


def check_ray_address(address: str | None, timeout_s: float = 10.0) -> None:
    """Fail within ``timeout_s`` with a clear message if a Ray head at ``address``
    (``host:port`` or ``ray://host:port``; ``None``/``"auto"``/``"local"``: nothing to check)
    does not answer; ``ray.init`` itself can wait indefinitely for one."""
    import socket
    if address in (None, "", "auto", "local"):
        return
    hostport = address.split("://", 1)[-1]
    host, sep, port = hostport.rpartition(":")
    if not sep or not port.isdigit() or not host:
        raise ValueError(f"ray address {address!r}: expected host:port or ray://host:port")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise ConnectionError(f"no Ray head answers at {address} within {timeout_s:g} s "
                              f"({exc.strerror or exc})") from None
