"""Which kernel carries out a request: the generic one at once, the specialised one once it pays, never a wait.

:class:`SystemKernels` holds, for one system in one process, everything its integrations need:

- the generic kernel (generic.py) and the system's wrappers (wrappers.py): ready after about a second for a new
  system, a few milliseconds for one seen before; they also serve ``tabulate``, ``evaluate`` and ``jacobian``;
- the specialised entries (binding.py) that a builder (build.py) has compiled into the disk cache, loaded when
  first asked for and then never compiled again in this process (numba's ``disable_compile``);
- the tier policy, ``numerics.execution.kernels``:

  ``"generic"``      the generic kernel only;
  ``"cached"``       a specialised entry where the cache has one, else the generic kernel; nothing compiles;
  ``"specialised"``  the specialised entry of every request (compiled first, in a builder, if need be);
  ``"auto"``         (default) a specialised entry where the cache has one, else the generic kernel; and a
                     builder starts in the background, at low priority, once the generic seconds spent on the
                     system, in this process and in earlier ones (rent.py), reach BUILD_AFTER times the estimated
                     compile time of the entries used (ski rental: what short jobs spend while the compile would
                     run is bounded by it), or when a sweep announces more generic work than that
                     (:meth:`SystemKernels.expect`). Entries switch as soon as each is ready: the results are the
                     same to the bit. A builder finishes its task when the process that started it ends normally
                     (build.py), so the next run finds the kernels ready.

Sweep workers never start builders; they pick up what the parent's builder finished (the ready files, read at
most every READY_POLL_S). A system whose functions are bound in memory (resolve.py) has no module a builder could
load: its specialised entries compile in this process, under the same policy, with one line on stderr.
"""

from __future__ import annotations

import atexit
import multiprocessing
import os
import threading
import time

from . import binding, build, notice, rent
from .binding import entry_name, lane_entry_name, parameter_length, sizes_of
from .generic import generic_module
from .header import lane_count
from .modules import module_path
from .pointers import NO_FNS
from .probe import check_bounds
from .resolve import resolve
from .signature import LITERALS, MAX_STATIC_TANGENTS, NAMES, kernel_signature, lane_signature
from .wrappers import wrappers

BUILD_AFTER = 0.5
"""auto: a background builder starts once the generic seconds spent on a system reach this fraction of the
estimated compile time of the entries it used."""
READY_POLL_S = 1.0
"""auto: the ready files of a system's specialised modules are read at most this often per process."""

_LITERAL_NAMES = {a.name for a in LITERALS}
# positions, in the arguments after fns, of those a specialised entry takes (its literal ones are constants)
_PLAIN = [i for i, name in enumerate(NAMES[1:]) if name not in _LITERAL_NAMES]
_SCALAR_SIGNATURE = kernel_signature([n for n in NAMES if n not in _LITERAL_NAMES])
_LANE_SIGNATURE = lane_signature()


def entry_kernel(entry):
    """A specialised entry (one per literal combination, binding.STATIC_KEYS) as a scalar kernel: a callable taking
    the arguments after ``fns`` (steppers.advance_scalar)."""
    return lambda rest: entry(NO_FNS, *[rest[i] for i in _PLAIN])


def _worker() -> bool:
    return multiprocessing.parent_process() is not None or os.environ.get("NLDYN_BUILDER") == "1"


class SystemKernels:
    """The kernels of one system in this process (see the module docstring)."""

    def __init__(self, system):
        check_bounds(system)
        self.system_name = system.name
        self.dim = system.dim
        self.resolved = resolve(system)
        self.sizes = sizes_of(system)
        self.n_params = parameter_length(system)
        self.lanes = lane_count()
        # a discrete map runs on the generic map kernel only: its specialised and lane kernels would be RK4's
        self.discrete = bool(system.discrete)
        self.generic = generic_module(system.dim, self.discrete)
        self.wrappers = wrappers(system, self.resolved, self.sizes)
        self.fns = self.wrappers.fns
        self.plan = None if self.discrete else binding.plan(system, self.resolved)
        self.cached = self.plan is not None
        self._modules = None  # the specialised (scalar, lanes) modules, or Kernels in memory
        self._scalar: dict[tuple, object] = {}
        self._lanes: dict[tuple, object] = {}
        self.spent: dict[tuple, float] = {}
        self.lanes_wanted: set[tuple] = set()
        self.announced = 0.0  # generic seconds a job announced (expect): spent in its worker processes
        self._prior: tuple[dict[tuple, float], set[tuple]] | None = None  # rent of earlier processes, read once
        self.background: build.Background | None = None
        self._handed: set[str] = set()  # entries given to a builder already (not again, even if it failed)
        self._polled = -1e9
        self._ready: set[str] = set()
        self._lock = threading.RLock()

    # -- the generic kernel's helpers ----------------------------------------------------------------------
    def tabulate(self, p, t0: float, h: float, table) -> None:
        self.generic.tabulate_generic(self.fns, p, float(t0), float(h), table)

    def evaluate(self, t: float, u, p, ebuf, du) -> None:
        self.generic.evaluate_generic(self.fns, float(t), u, p, ebuf, du)

    def jacobian(self, t: float, u, p, ebuf, J) -> None:
        self.generic.jacobian_generic(self.fns, float(t), u, p, ebuf, J)

    # -- integrate ------------------------------------------------------------------------------------------
    def scalar(self, key: tuple, tier: str = "auto"):
        """The kernel for requests with ``key`` (Request.key) under ``tier``: a callable taking the arguments
        after ``fns`` (steppers.advance_scalar)."""
        if tier == "auto":
            self._pay_rent()
        if tier != "generic" and key[0] <= MAX_STATIC_TANGENTS and not self.discrete:
            entry = self._specialised(key, tier)
            if entry is not None:
                return entry_kernel(entry)
        generic = self.generic.integrate_generic
        fns = self.fns

        def run(rest):
            start = time.perf_counter()
            try:
                return generic(fns, *rest)
            finally:
                self._spend(key, time.perf_counter() - start, tier)
        return run

    def tier_of(self, key: tuple, tier: str = "auto") -> str:
        """Which tier a request with ``key`` runs on now ("generic" or "specialised")."""
        ready = (tier != "generic" and key[0] <= MAX_STATIC_TANGENTS and not self.discrete
                 and self._specialised(key, tier) is not None)
        return "specialised" if ready else "generic"

    def lane_entry(self, key: tuple, tier: str = "auto"):
        """The lane kernel's entry for ``key`` if it is ready (a callable taking signature.LANE_NAMES but the
        literal ones), else None (the request then runs on a scalar kernel); under ``"specialised"`` it is
        compiled first. Asking marks the entry as wanted by the next build."""
        if tier == "generic" or key[0] > MAX_STATIC_TANGENTS or self.discrete:
            return None
        with self._lock:
            if key in self._lanes:
                return self._lanes[key]
            self.lanes_wanted.add(key)
            if self.plan is None:
                if tier == "specialised" or (tier == "auto" and self._pays_in_memory()):
                    self._in_memory()
                    return self._lanes.setdefault(key, self._modules.integrate_lanes.entries[key])
                return None
            if f"lanes {lane_entry_name(key)}" not in self._poll(tier == "specialised"):
                if tier != "specialised":
                    return None
                self._build_now(lanes=[key])
            self._lanes[key] = self._load(key, lanes=True)
            return self._lanes[key]

    def expect(self, generic_seconds: float) -> None:
        """A job announces about ``generic_seconds`` of generic work to come on this system: under auto, a builder
        starts now if that pays for the compile (see the module docstring)."""
        with self._lock:
            self.announced += generic_seconds
            if self._rent() >= BUILD_AFTER * self.build_estimate():
                self._start_background()

    def generic_seconds(self) -> float:
        """Seconds this process has spent in the generic kernel on this system."""
        with self._lock:
            return sum(self.spent.values())

    def build_estimate(self) -> float:
        """Seconds the entries used so far (and not ready) would take to compile, from build.estimate."""
        ready = self._poll(False)
        scalar = [k for k in self._used() if k[0] <= MAX_STATIC_TANGENTS and f"scalar {entry_name(k)}" not in ready]
        lanes = [k for k in self._lanes_used() if f"lanes {lane_entry_name(k)}" not in ready]
        return len(scalar) * build.estimate("scalar") + len(lanes) * build.estimate("lanes")

    # -- inside -----------------------------------------------------------------------------------------------
    def _spend(self, key: tuple, seconds: float, tier: str) -> None:
        with self._lock:
            self.spent[key] = self.spent.get(key, 0.0) + seconds
            if tier == "auto" and self._rent() >= BUILD_AFTER * self.build_estimate():
                self._start_background()

    def _prior_rent(self) -> tuple[dict[tuple, float], set[tuple]]:
        """(seconds per scalar key, lane keys) that earlier processes recorded (rent.py); read once, and from
        here on this process's own spending is added to the record when it ends."""
        if self._prior is None:
            self._prior = ({}, set())
            if self.plan is not None and not _worker():
                self._prior = rent.read(module_path(self.plan.scalar[0]))
                _RENTERS.append(self)
        return self._prior

    def _used(self) -> dict[tuple, float]:
        """Generic seconds per scalar key, in earlier processes and this one."""
        used = dict(self._prior_rent()[0])
        for key, seconds in self.spent.items():
            used[key] = used.get(key, 0.0) + seconds
        return used

    def _lanes_used(self) -> set[tuple]:
        return self.lanes_wanted | self._prior_rent()[1]

    def _rent(self) -> float:
        """Generic seconds spent on this system: earlier processes, this one, and what a job announced."""
        return sum(self._used().values()) + self.announced

    def _pay_rent(self) -> None:
        """At a request under auto: start the builder if earlier runs have spent enough to pay for it."""
        if self._prior is None and self.plan is not None:
            with self._lock:
                if self._prior_rent()[0] and self._rent() >= BUILD_AFTER * self.build_estimate():
                    self._start_background()

    def record_rent(self) -> None:
        """Add this process's generic seconds (the announced ones spread over the keys used, in proportion) to
        the system's rent file, once."""
        with self._lock:
            spent = dict(self.spent)
            total = sum(spent.values())
            if self.announced and total > 0:
                spent = {k: s * (1 + self.announced / total) for k, s in spent.items()}
            if self.plan is not None:
                rent.add(module_path(self.plan.scalar[0]), spent, set(self.lanes_wanted))
            self.spent, self.announced, self.lanes_wanted = {}, 0.0, set()

    def _poll(self, now: bool) -> set[str]:
        """The ready entries of the system's specialised modules (read at most every READY_POLL_S unless ``now``)."""
        if self.plan is None:
            return set()
        moment = time.monotonic()
        if now or moment - self._polled >= READY_POLL_S:
            self._polled = moment
            self._ready = ({f"scalar {e}" for e in build.ready_entries(module_path(self.plan.scalar[0]))}
                           | {f"lanes {e}" for e in build.ready_entries(module_path(self.plan.lanes[0]))})
        return self._ready

    def _specialised(self, key: tuple, tier: str):
        with self._lock:
            if key in self._scalar:
                return self._scalar[key]
            if self.plan is None:
                if tier == "specialised" or (tier == "auto" and self._pays_in_memory()):
                    self._in_memory()
                    return self._scalar.setdefault(key, self._modules.integrate.entries[key])
                return None
            if f"scalar {entry_name(key)}" not in self._poll(tier == "specialised"):
                if tier != "specialised":
                    return None
                self._build_now(scalar=[key])
            self._scalar[key] = self._load(key, lanes=False)
            return self._scalar[key]

    def _load(self, key: tuple, lanes: bool):
        """A ready entry from numba's cache, for its declared types only: no later call compiles in this
        process (a call with other types is a TypeError, not a 15 s surprise)."""
        if self._modules is None:
            self._modules = binding.load(self.plan)
        module = self._modules
        entry = (module.integrate_lanes.entries if lanes else module.integrate.entries)[key]
        signature = _LANE_SIGNATURE if lanes else _SCALAR_SIGNATURE
        from numba import types

        entry.compile(eval(signature, {"types": types}))
        entry.disable_compile()
        return entry

    def _tasks(self, scalar=None, lanes=None) -> build.Task:
        """A builder's task for the scalar entries ``scalar`` and the lane entries ``lanes`` (keys; default: those
        used so far, the scalar ones by the generic seconds spent on them, the most first) that are neither ready
        nor handed to a builder already."""
        scalar_name, lane_name = self.plan.scalar[0], self.plan.lanes[0]
        skip = self._poll(True) | self._handed
        if scalar is None:
            used = self._used()
            scalar = sorted(used, key=lambda k: -used[k])
        entries = []
        for key in scalar:
            if key[0] <= MAX_STATIC_TANGENTS and f"scalar {entry_name(key)}" not in skip:
                entries.append(build.Entry(scalar_name, entry_name(key), _SCALAR_SIGNATURE, "scalar", entry_name(key)))
        for key in sorted(self._lanes_used()) if lanes is None else lanes:
            if f"lanes {lane_entry_name(key)}" not in skip:
                name = lane_entry_name(key)
                entries.append(build.Entry(lane_name, name, _LANE_SIGNATURE, "lanes", name))
        names = [u.name for u in self.plan.users] + [scalar_name, lane_name]
        modules = [(name, str(module_path(name))) for name in names]
        return build.Task(tuple(modules), tuple(entries))

    def _hand(self, task: build.Task) -> None:
        self._handed |= {f"{'lanes' if e.kind == 'lanes' else 'scalar'} {e.key}" for e in task.entries}

    def _start_background(self) -> None:
        if self.plan is None or _worker() or (self.background is not None and self.background.running):
            return
        task = self._tasks()
        if not task.entries:
            return
        seconds = sum(build.estimate(e.kind) for e in task.entries)
        notice.say(f"compiling the fast kernels of {self.system_name!r} in the background (about {seconds:.0f} s "
                   "of one core); until they are ready the generic kernel runs, with the same results")
        self._hand(task)
        self.background = build.Background(task).start()

    def _build_now(self, scalar=(), lanes=()) -> None:
        """Compile the scalar entries ``scalar`` and lane entries ``lanes`` (keys) in a builder and wait."""
        if self.background is not None:
            self.background.wait()  # it may hold the entries wanted: they are then ready when it ends
        task = self._tasks(list(scalar), list(lanes))
        if task.entries:
            seconds = sum(build.estimate(e.kind) for e in task.entries)
            self._hand(task)
            build.run_now(task, f"the fast kernels of {self.system_name!r}", seconds)
        self._poll(True)

    def _pays_in_memory(self) -> bool:
        return sum(self.spent.values()) >= build.estimate("scalar") and not _worker()

    def _in_memory(self) -> None:
        if self._modules is None:
            notice.say(memory_notice(self.system_name, self.resolved.reason))
            self._modules = binding.in_memory(self.system_name, self.resolved, self.sizes)


def memory_notice(system_name: str, reason: str) -> str:
    """What the user reads when a system's fast kernels compile in this process (resolve.py says why)."""
    return (f"compiling the fast kernels of {system_name!r} in memory, once per process (about "
            f"{build.estimate('scalar'):.0f} s per entry; not cached on disk: {reason})")


_SYSTEMS: dict[tuple, SystemKernels] = {}
_LOCK = threading.Lock()
_RENTERS: list[SystemKernels] = []  # those that read their rent: they add to it when the process ends


@atexit.register
def _record_rents() -> None:
    for kernels in _RENTERS:
        kernels.record_rent()


def kernels_for(system) -> SystemKernels:
    """The kernels of ``system``, made at most once per process per set of functions and sizes: a system
    unpickled in a worker finds the kernels of its original when its functions are imported by name or written
    out (resolve.py)."""
    resolved = resolve(system)
    sizes = sizes_of(system)
    ids = tuple(id(f) for f in resolved.funcs.values())
    key = (system.name, ids if resolved.in_memory else tuple(resolved.paths.values()), sizes)
    with _LOCK:
        found = _SYSTEMS.get(key)
        if found is None:
            found = _SYSTEMS[key] = SystemKernels(system)
        return found
