"""Compiling kernels in a separate process, into numba's disk cache: nothing long ever compiles in the caller.

A kernel entry takes 10-60 s to compile, in C code that Ctrl-C cannot interrupt. So entries are compiled by a
*builder*, ``python -m nldyn._kernels.build TASK``, a child process that loads the generated modules named in the
task file, compiles the entries named there for their declared types (signature.py), and notes each one in the
module's *ready file* (``<module>.ready``) as soon as numba has written it to the cache. The caller then loads
what is ready from the cache in milliseconds. Two uses:

- :func:`compile_now`: the caller waits (the generic kernel, once per machine); Ctrl-C stops it at once;
- :class:`Background`: the caller goes on with what it has and switches when an entry is ready (tiers.py).

A builder holds an exclusive lock on ``<module>.lock`` while it compiles, so two processes never compile the same
module at once: the second waits, then finds the entries ready. It dies with the process that started it if that
process is killed or interrupted (PR_SET_PDEATHSIG on Linux, and Ctrl-C reaches its process group); what it
finished stays in the cache. A background builder whose starter ends normally finishes its task first (the starter
leaves a *finish file* when it exits), so that the next run finds the kernels ready. Each entry's compile time is
recorded (``compile_costs.json``) and the estimates quoted to the user are medians of those measurements.
"""

from __future__ import annotations

import atexit
import fcntl
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from .._files import write_text
from .._process import parent_death_signal
from . import numba_cache
from .cache_folder import kernels_dir, trusted_kernels_dir

COSTS_FILE = "compile_costs.json"
DEFAULT_COST_S = {"generic": 45.0, "scalar": 15.0, "lanes": 20.0}
"""Compile seconds assumed for an entry kind never measured on this machine: the generic kernel, one entry of a
specialised scalar kernel, one of a lane kernel (measured on the 2-core development machine, 2026-12-24)."""
_KEPT_COSTS = 20  # measurements kept per kind


def _numba_cache() -> str:
    from numba.core import config

    return str(config.CACHE_DIR or "")


def ready_entries(module: Path) -> set[str]:
    """The entries of the generated module at ``module`` (its file) that a builder compiled into the numba cache
    in use (none if its ready file was written for another NUMBA_CACHE_DIR)."""
    try:
        data = json.loads(Path(module).with_suffix(".ready").read_text())
        if data.get("numba_cache", "") != _numba_cache():
            return set()
        return {str(e) for e in data.get("entries", [])}
    except (OSError, ValueError, AttributeError, TypeError):
        return set()


def ready(module: Path, entries) -> bool:
    """Whether every entry in ``entries`` of the module at ``module`` is in the cache."""
    return set(entries) <= ready_entries(module)


def _mark(module: Path, entry: str) -> None:
    """Note ``entry`` in the ready file of the module at ``module`` (the builder holds the module's lock)."""
    done = ready_entries(module) | {entry}
    write_text(Path(module).with_suffix(".ready"),
               json.dumps({"numba_cache": _numba_cache(), "entries": sorted(done)}, indent=1))


COSTS_READ_S = 5.0
"""The costs file is read again at most this often (seconds): the tiers ask for an estimate at every generic kernel
call, and reading it each time cost 0.2 ms per call (a third of a discrete map's basin tracking)."""
_read_costs: dict[tuple, tuple[float, dict]] = {}


def costs() -> dict[str, list[float]]:
    """Measured compile seconds per entry kind (the most recent _KEPT_COSTS of each), read at most every
    COSTS_READ_S seconds (a copy: the caller may change it)."""
    where = (os.environ.get("NLDYN_CACHE_DIR"), os.environ.get("XDG_CACHE_HOME"))  # what kernels_dir() reads
    moment = time.monotonic()
    seen = _read_costs.get(where)
    if seen is None or moment - seen[0] >= COSTS_READ_S:
        try:
            data = json.loads((kernels_dir() / COSTS_FILE).read_text())
            found = {str(k): [float(x) for x in v][-_KEPT_COSTS:] for k, v in data.items()}
        except (OSError, ValueError, AttributeError, TypeError):
            found = {}
        seen = _read_costs[where] = (moment, found)
    return {k: list(v) for k, v in seen[1].items()}


def estimate(kind: str) -> float:
    """Seconds an entry of ``kind`` ("generic", "scalar" or "lanes") takes to compile here: the median of the
    measurements, else DEFAULT_COST_S."""
    found = costs().get(kind)
    return statistics.median(found) if found else DEFAULT_COST_S[kind]


def _record(kind: str, seconds: float) -> None:
    try:
        data = costs()
        data[kind] = (data.get(kind, []) + [round(seconds, 2)])[-_KEPT_COSTS:]
        write_text(kernels_dir() / COSTS_FILE, json.dumps(data, indent=1, sort_keys=True))
        _read_costs.clear()
    except OSError:
        pass  # best effort: an estimate is not worth failing a compile for


@dataclass(frozen=True)
class Entry:
    """One entry to compile: its module, its name there, its signature (source text, numba ``types``), its kind
    for the cost records, and the key noted in the ready file once it is compiled."""

    module: str
    name: str
    signature: str
    kind: str
    key: str


@dataclass(frozen=True)
class Task:
    """What a builder does: load ``modules`` ((name, path) in order: the modules others import first) and compile
    ``entries``; a module in ``eager`` compiles on import (its entries are typed) and is marked ``generic``."""

    modules: tuple[tuple[str, str], ...]
    entries: tuple[Entry, ...] = ()
    eager: tuple[str, ...] = ()

    def write(self) -> Path:
        fd, path = tempfile.mkstemp(prefix="nldyn-build-", suffix=".json", dir=trusted_kernels_dir())
        with os.fdopen(fd, "w") as fh:
            json.dump({"modules": self.modules, "entries": [e.__dict__ for e in self.entries],
                       "eager": self.eager}, fh)
        return Path(path)


PARENT_GONE = signal.SIGUSR1
"""The signal a builder gets when its starter ends (PR_SET_PDEATHSIG): it then finishes its task if the starter left
its finish file, else it exits at once."""


def _spawn(task: Task, nice: int = 0) -> tuple[subprocess.Popen, Path]:
    """A builder for ``task``, and the file its stderr goes to (a file: a pipe nobody reads could fill up)."""
    path = task.write()
    log = path.with_suffix(".log")
    env = {**os.environ, "NLDYN_BUILDER": "1", "NLDYN_BUILDER_PARENT": str(os.getpid())}
    with open(log, "wb") as err:
        proc = subprocess.Popen([sys.executable, "-m", "nldyn._kernels.build", str(path)], env=env,
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err,
                                preexec_fn=lambda: _child_setup(nice))
    return proc, log


def _last_words(log: Path) -> str:
    try:
        text = log.read_text(errors="replace").strip()[-1500:]
    except OSError:
        text = ""
    log.unlink(missing_ok=True)
    return text


def _child_setup(nice: int) -> None:
    """In the builder before it runs: told when the caller ends (its handler, set by :func:`main`, decides);
    lower priority for background builds."""
    signal.signal(PARENT_GONE, signal.SIG_IGN)  # survives the exec: no death before the builder's handler is set
    parent_death_signal(PARENT_GONE)
    if nice:
        try:
            os.nice(nice)
        except OSError:
            pass


def run_now(task: Task, what: str, seconds: float) -> None:
    """Run ``task`` in a builder and wait; one stderr line says what it compiles and about how long it takes.
    Ctrl-C kills the builder and raises KeyboardInterrupt within a fraction of a second. A builder that fails is
    a RuntimeError with its last words."""
    from . import notice

    notice.say(f"compiling {what} (about {max(1, round(seconds))} s)")
    proc, log = _spawn(task)
    try:
        while True:
            try:
                code = proc.wait(timeout=0.1)
                break
            except subprocess.TimeoutExpired:
                continue
    except BaseException:
        proc.kill()
        proc.wait()
        _last_words(log)
        raise
    err = _last_words(log)
    if code != 0:
        raise RuntimeError(f"nldyn could not compile {what} (builder exit status {code}): {err}")


def compile_now(module_name: str, module: Path, what: str) -> None:
    """Compile the typed module ``module_name`` (written already, at ``module``) in a builder and wait
    (:func:`run_now`)."""
    task = Task(((module_name, str(module)),), eager=(module_name,))
    run_now(task, what, estimate("generic"))
    if not ready(module, ("generic",)):
        raise RuntimeError(f"nldyn could not compile {what}: the builder ended without writing it to the cache")


@dataclass(eq=False)
class Background:
    """A builder compiling entries while the caller goes on (see the module docstring)."""

    task: Task
    proc: subprocess.Popen | None = None
    log: Path | None = None
    started: float = field(default_factory=time.monotonic)

    def start(self) -> Background:
        self.proc, self.log = _spawn(self.task, nice=5)
        _STARTED.append(self)
        return self

    def finish_after_exit(self) -> None:
        """Let the builder finish its task after this process ends (its finish file; it then removes its log)."""
        if self.log is not None and self.running:
            try:
                finish_file(self.log).touch()
            except OSError:
                pass

    @property
    def running(self) -> bool:
        if self.proc is None:
            return False
        if self.proc.poll() is None:
            return True
        if self.log is not None:
            _last_words(self.log)
            self.log = None
        return False

    def wait(self) -> None:
        """Wait for the builder to end (Ctrl-C: it is killed and KeyboardInterrupt raised at once)."""
        try:
            while self.running:
                time.sleep(0.1)
        except BaseException:
            self.stop()
            raise

    def stop(self) -> None:
        if self.running:
            self.proc.kill()
            self.proc.wait()


_STARTED: list[Background] = []


@atexit.register
def _finish_started() -> None:
    for background in _STARTED:
        background.finish_after_exit()


def stop_started() -> None:
    """Stop every background builder this process started (an interrupted command: nothing goes on after it)."""
    while _STARTED:
        _STARTED.pop().stop()


def finish_file(log: Path) -> Path:
    """The finish file of the builder whose stderr goes to ``log``."""
    return Path(log).with_suffix(".finish")


def _on_parent_gone(log: Path) -> None:
    """In a builder: when the starter ends, exit at once unless it left the finish file."""
    def handler(signum, frame):
        if not finish_file(log).exists():
            os._exit(128 + signum)
    signal.signal(PARENT_GONE, handler)
    starter = os.environ.get("NLDYN_BUILDER_PARENT", "")
    if starter and str(os.getppid()) != starter and not finish_file(log).exists():  # it ended before the handler
        os._exit(128 + PARENT_GONE)


def _lock(module: Path) -> int:
    fd = os.open(Path(module).with_suffix(".lock"), os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
    fcntl.flock(fd, fcntl.LOCK_EX)
    return fd


def _load(name: str, path: str):
    import importlib.util

    module = sys.modules.get(name)
    if module is None:
        numba_cache.install()
        numba_cache.check_files(Path(path))
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return module


def run_task(path: Path) -> None:
    """The builder's work (in the child process)."""
    from numba import types

    data = json.loads(Path(path).read_text())
    Path(path).unlink(missing_ok=True)
    eager = set(data.get("eager", ()))
    by_module: dict[str, list[dict]] = {}
    for entry in data.get("entries", ()):
        by_module.setdefault(entry["module"], []).append(entry)
    for name, file in data["modules"]:
        file = Path(file)
        if name in eager:
            fd = _lock(file)
            try:
                if not ready(file, ("generic",)):
                    start = time.perf_counter()
                    _load(name, file)
                    _record("generic", time.perf_counter() - start)
                    _mark(file, "generic")
            finally:
                os.close(fd)
            continue
        module = _load(name, file)
        wanted = by_module.get(name, [])
        if not wanted:
            continue
        fd = _lock(file)
        try:
            for entry in wanted:
                if entry["key"] in ready_entries(file):
                    continue
                start = time.perf_counter()
                getattr(module, entry["name"]).compile(eval(entry["signature"], {"types": types}))
                _record(entry["kind"], time.perf_counter() - start)
                _mark(file, entry["key"])
        finally:
            os.close(fd)


def main(path: Path) -> None:
    """A builder's life: its task, then, if its starter has ended meanwhile, the removal of its finish file and
    log (nobody else will read them)."""
    log = Path(path).with_suffix(".log")
    os.umask(0o077)  # whatever the user's umask: every file a builder writes is code or data nldyn trusts
    _on_parent_gone(log)
    run_task(path)
    if finish_file(log).exists():
        finish_file(log).unlink(missing_ok=True)
        log.unlink(missing_ok=True)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
