"""Where sweep points run: in this process, in a local process pool, or on a Dask cluster.

All three offer ``submit(fn, *args) -> future`` and ``wait_any(futures) -> done`` and return the same
numbers: a point's result depends only on its inputs, never on where or in which order it ran.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor, wait

from .._inputs import is_integer
from .._process import parent_death_signal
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
        """Shut the pool down; ``wait=False`` (an error or Ctrl-C) also ends the running workers at once: their
        batches would otherwise run to the end, minutes with long points, before the process could exit."""
        running = [] if wait else list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=wait, cancel_futures=True)
        for process in running:
            process.terminate()
        for process in running:
            process.join(timeout=2.0)


def die_with_parent(parent: int) -> None:
    """Run in each pool worker as it starts: on Linux the kernel sends it SIGTERM when the process that made it
    dies (prctl PR_SET_PDEATHSIG), so a killed sweep leaves no workers behind; elsewhere a daemon thread
    checks once a second that the parent is still there."""
    if parent_death_signal(signal.SIGTERM):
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
    """A ``dask.distributed`` cluster, given a ``Client`` or a scheduler address (``tcp://host:port``).

    Every way of not getting a working cluster is an InputError within ``timeout`` seconds (plus a second or
    two), naming what happened: nothing listening, no answer, an answer that is not Dask's protocol (a dashboard's
    HTTP port, say), a handshake that does not complete, a scheduler without workers, a closed Client. A scheduler
    lost during the sweep is a :class:`SchedulerLost` error, not a file error.
    """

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
        self._submitted: list = []
        if isinstance(scheduler, distributed.Client):
            if scheduler.status != "running":
                raise InputError(f"scheduler = a dask Client that is {scheduler.status!r}; allowed: a running "
                                 "Client (make a new one, or give the scheduler's address)")
            self.client, self._own = scheduler, False
        elif isinstance(scheduler, str):
            probe_scheduler(scheduler, timeout)
            self.client = _connect(distributed, scheduler, timeout)
            self._own = True
        else:
            raise InputError(f"scheduler = {scheduler!r}; allowed: a dask.distributed Client or an address string")
        self.address = self.client.scheduler.address
        try:
            self.client.wait_for_workers(1, timeout=timeout)
        except (TimeoutError, OSError, distributed.TimeoutError):
            self.close()
            raise InputError(f"the Dask scheduler at {self.address} has no workers (none came within {timeout:g} s); "
                             f"start some (dask worker {self.address}) and run again") from None
        self.workers = sum(self.client.nthreads().values())
        self.where = f"dask cluster at {self.address} ({self.workers} worker threads)"

    def submit(self, fn, *args):
        future = self.client.submit(fn, *args, pure=False)
        self._submitted.append(future)
        return future

    def wait_any(self, futures):
        try:
            done = self._distributed.wait(list(futures), return_when="FIRST_COMPLETED").done
        except (OSError, CancelledError, self._distributed.comm.CommClosedError) as exc:
            if isinstance(exc, CancelledError) and self.client.status == "running" and "lost" not in str(exc):
                raise
            raise SchedulerLost(self.address, exc) from None
        if self.client.status != "running" or any(f.status in ("lost", "cancelled") for f in done):
            raise SchedulerLost(self.address, None)
        return done

    def close(self, wait: bool = True):
        if not wait and self.client.status == "running":
            try:
                self.client.cancel([f for f in self._submitted if not f.done()])
            except Exception:  # noqa: BLE001 - a lost scheduler cannot cancel: nothing more to do
                pass
        if self._own:
            self.client.close()


class SchedulerLost(RuntimeError):
    """The Dask scheduler went away during a sweep (the finished points are in its checkpoint, if it has one)."""

    def __init__(self, address: str, cause):
        first = next((line.strip() for line in str(cause).splitlines() if line.strip()), "") if cause else ""
        detail = f" ({type(cause).__name__}: {first})" if cause is not None else ""
        super().__init__(f"the Dask scheduler at {address} was lost during the sweep{detail}; the points finished "
                         "so far are in the checkpoint, if one was given: start the scheduler again and resume "
                         "(resume=True, --resume)")


def probe_scheduler(address: str, timeout: float) -> None:
    """For a ``tcp://host:port`` address: an InputError, within ``timeout`` s, unless something there sends the
    first frame of Dask's handshake (a scheduler writes its own handshake as soon as a client connects: 8 bytes of
    length, then that many bytes). Other addresses (tls://, inproc://) are left to distributed."""
    import socket
    import struct
    from urllib.parse import urlsplit

    text = address if "://" in address else f"tcp://{address}"
    parts = urlsplit(text)
    if parts.scheme != "tcp":
        return
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if not host or port is None:
        raise InputError(f"scheduler {address!r}: expected tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786)")
    deadline = f"within scheduler_timeout = {timeout:g} s"
    try:
        with socket.create_connection((host, port), timeout=timeout) as sock:
            sock.settimeout(timeout)
            head = b""
            while len(head) < 8:
                more = sock.recv(8 - len(head))
                if not more:
                    raise InputError(f"scheduler {address!r} closed the connection without a Dask handshake: it is "
                                     "not a Dask scheduler")
                head += more
    except InputError:
        raise
    except ConnectionRefusedError:
        raise InputError(f"nothing listens at scheduler {address!r} (connection refused); start the scheduler "
                         "(dask scheduler) or give its address") from None
    except TimeoutError:
        raise InputError(f"scheduler {address!r} gave no Dask handshake {deadline}: either nothing answered, or "
                         "what listens there is not a Dask scheduler (a dashboard's HTTP port? a scheduler listens "
                         "on 8786 by default)") from None
    except OSError as exc:
        raise InputError(f"scheduler {address!r} cannot be reached ({exc.strerror or exc})") from None
    (length,) = struct.unpack("<Q", head)
    if not 0 < length < 1 << 24:
        raise InputError(f"scheduler {address!r} answered with bytes that are not Dask's protocol ({head!r}): it is "
                         "not a Dask scheduler")


def _connect(distributed, address: str, timeout: float):
    """``distributed.Client(address)``, given up (an InputError) if it has not connected within ``timeout`` + 5 s:
    its own timeout covers the TCP connect only, not the handshake."""
    import threading

    made: dict = {}

    def connect():
        try:
            made["client"] = distributed.Client(address, timeout=timeout)
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            made["error"] = exc

    thread = threading.Thread(target=connect, daemon=True, name="nldyn-dask-connect")
    thread.start()
    thread.join(timeout + 5.0)
    if thread.is_alive():
        raise InputError(f"scheduler {address!r} did not complete Dask's handshake within {timeout + 5:g} s; is it a "
                         "Dask scheduler of a compatible version?")
    error = made.get("error")
    if isinstance(error, MemoryError):
        raise InputError(f"scheduler {address!r} answered with bytes that are not Dask's protocol: it is not a Dask "
                         "scheduler") from None
    if isinstance(error, (OSError, TimeoutError, ValueError)):
        raise InputError(f"scheduler {address!r} did not answer within {timeout:g} s ({error}); allowed: the address "
                         "of a running dask scheduler, e.g. tcp://127.0.0.1:8786") from None
    if error is not None:
        raise error
    return made["client"]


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
