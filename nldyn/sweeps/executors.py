"""Where sweep points run: in this process, in a local process pool, or on a Dask cluster.

All three offer ``submit(fn, *args) -> future`` and ``wait_any(futures) -> done`` and return the same
numbers: a point's result depends only on its inputs, never on where or in which order it ran.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

from .._inputs import is_integer
from ..errors import InputError


class SerialExecutor:
    """Runs each point at submission, in this process."""

    workers = 1
    where = "serial"

    def submit(self, fn, *args) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args))
        except BaseException as exc:  # delivered to the caller by result()
            fut.set_exception(exc)
        return fut

    def wait_any(self, futures):
        return set(futures)

    def close(self, wait: bool = True):
        pass


class PoolExecutor:
    """A local process pool. On Linux the workers are forked, so kernels already compiled in this process
    need no recompilation. Every point's system is pickled: its importable numba functions by name, its
    lambdas and script functions by value (cloudpickle; nldyn/_importable.py), so a system written in a
    script runs here (and on Dask) as it is."""

    def __init__(self, workers: int):
        method = "fork" if sys.platform.startswith("linux") else "spawn"
        self.workers = workers
        self.where = f"{workers} local processes"
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(method),
                                         initializer=die_with_parent, initargs=(os.getpid(),))

    def submit(self, fn, *args) -> Future:
        return self._pool.submit(fn, *args)

    def wait_any(self, futures):
        return wait(futures, return_when=FIRST_COMPLETED).done

    def close(self, wait: bool = True):
        self._pool.shutdown(wait=wait, cancel_futures=True)


def die_with_parent(parent: int) -> None:
    """Run in each pool worker as it starts: on Linux the kernel sends it SIGTERM when the process that made it
    dies (prctl PR_SET_PDEATHSIG), so a killed sweep leaves no workers behind; elsewhere a daemon thread
    checks once a second that the parent is still there."""
    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
        else:
            if os.getppid() != parent:  # the parent died before prctl took effect
                os._exit(1)
            return
    import threading
    import time

    def watch():
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


class DaskExecutor:
    """A ``dask.distributed`` cluster, given a ``Client`` or a scheduler address (``tcp://host:port``)."""

    def __init__(self, scheduler, timeout: float = 10.0):
        if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not 0 < timeout < 1e6:
            raise InputError(f"scheduler_timeout = {timeout!r}; allowed: a number of seconds in (0, 1e6)")
        if isinstance(scheduler, str) and not scheduler.strip():
            raise InputError("scheduler = ''; allowed: a dask.distributed Client or the address of a running "
                             "scheduler, e.g. tcp://127.0.0.1:8786")
        try:
            import distributed
        except ImportError:
            raise InputError("scheduler given but dask.distributed is not installed; "
                             "pip install 'nldyn[dask]'") from None
        self._distributed = distributed
        if isinstance(scheduler, distributed.Client):
            self.client, self._own = scheduler, False
        elif isinstance(scheduler, str):
            try:
                self.client = distributed.Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"scheduler {scheduler!r} did not answer within {timeout:g} s ({exc}); "
                                 "allowed: the address of a running dask scheduler, e.g. tcp://127.0.0.1:8786"
                                 ) from None
            self._own = True
        else:
            raise InputError(f"scheduler = {scheduler!r}; allowed: a dask.distributed Client or an address string")
        self.workers = max(1, sum(self.client.nthreads().values()))
        self.where = f"dask cluster at {self.client.scheduler.address} ({self.workers} worker threads)"

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def wait_any(self, futures):
        return self._distributed.wait(list(futures), return_when="FIRST_COMPLETED").done

    def close(self, wait: bool = True):
        if self._own:
            self.client.close()


MAX_WORKERS_PER_CORE = 4
"""A local pool has at most this many processes per core (``workers=`` above it is refused)."""


def resolve_workers(workers) -> int:
    """``None`` -> all local cores; else an integer in [1, MAX_WORKERS_PER_CORE x cores]."""
    cores = os.cpu_count() or 1
    if workers is None:
        return cores
    if not is_integer(workers) or workers < 1:
        raise InputError(f"workers = {workers!r}; allowed: None (all {cores} cores) or an integer >= 1")
    if workers > MAX_WORKERS_PER_CORE * cores:
        raise InputError(f"workers = {workers}; allowed: at most {MAX_WORKERS_PER_CORE} per core, "
                         f"{MAX_WORKERS_PER_CORE * cores} on this machine ({cores} cores): more processes only "
                         "compete for the cores (a Dask scheduler spreads over more machines)")
    return int(workers)


def make_executor(workers, scheduler, timeout: float = 10.0, tasks: int | None = None):
    """The executor for ``workers`` / ``scheduler``; ``tasks``, if given, caps a local pool (no more processes
    than pieces of work that can run at once)."""
    if scheduler is not None:
        return DaskExecutor(scheduler, timeout)
    n = resolve_workers(workers)
    if tasks is not None:
        n = max(1, min(n, int(tasks)))
    return SerialExecutor() if n == 1 else PoolExecutor(n)
