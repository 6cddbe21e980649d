"""Independent points in the SIMD lanes of one kernel: the lane engine and the scheduler that feeds it.

The lane kernel (nldyn/_kernels/rk4_lanes.py) advances up to LANES trajectories of one system in one call, each
with its own parameters, step, table, step index and options, every one to the bit as the scalar kernel would.
Two ways to use it:

- :class:`LaneBatch`: advance given integrators and cursors together by the same number of steps (benchmarks,
  tests, callers that hold the integrators themselves);
- :func:`run_in_lanes`: run whole analyses side by side. Each task (a classification of one point, say) runs in
  a thread of its own; its :meth:`Integrator.advance_steps` calls do not run the scalar kernel but wait, and when every
  task is waiting, the scheduler advances all their requests together in lane calls. A request ends when its
  steps are done (a call ends when the first of its requests does); its task then goes on to its next request.
  When a task ends, its lane goes to the next task in the queue, so the lanes stay full. The tasks' Python code
  runs one at a time (the threads take turns), so what each computes is what it computes alone: only the
  arithmetic is shared, and it is the same to the bit.

Requests that the lanes cannot take (more tangent vectors than the lane entries have, a point whose kernel
parameter vector has another length than its system's defaults) run on the scalar kernel in their task's thread;
requests whose lane entry is not compiled yet (nldyn/_kernels/tiers.py) run on the scalar kernel in the
scheduler's round, with the same bits.
"""

from __future__ import annotations

import threading
from collections import deque

import numpy as np

from ._kernels import rk4 as _rk4
from ._kernels.header import lane_count
from ._kernels.signature import MAX_STATIC_TANGENTS
from ._kernels.steppers import Chunk, Request, advance_scalar, every, lane_slot
from .errors import InputError
from .integrator import Cursor, Integrator, compiling

__all__ = ["LaneBatch", "run_in_lanes", "lanes_for"]

# A lane call keeps at most this many rows of samples, records and logs per lane (it ends sooner if needed), so
# that a dense record (every step) of 8 lanes stays at a few MB per call.
MAX_ROWS_PER_CALL = 2**15
_DONE, _SAMPLED, _RECORDED, _BLOCKS, _PIECES = range(5)


def lane_key(integ: Integrator) -> tuple | None:
    """What the integrators sharing one lane engine must have in common (None: this one cannot use lanes)."""
    k = integ.kernels
    if k.lanes < 2 or integ.params.kernel.size != k.n_params:
        return None
    return (id(k), integ.steps_per_table > 0, integ.split, integ.numerics.runaway_bound,
            integ.numerics.execution.kernel_chunk_steps)


def lanes_for(integ: Integrator, cursor: Cursor) -> bool:
    """Whether an advance of ``cursor`` by ``integ`` can run in lanes."""
    return lane_key(integ) is not None and cursor.Y.shape[0] <= MAX_STATIC_TANGENTS


class LaneEngine:
    """The lanes of one kernel (one system, one tabulation and splitting): the lane-last copies of the parameters,
    steps and tables of the integrators that had the lanes last, and one kernel call for a set of requests.

    Each lane keeps the data of the integrator that used it last, so a call whose requests come from the same
    integrators as the previous call copies nothing; a new integrator takes a lane no request of the call needs.
    The tables sit one per lane in ``table``, lane l's from row l * capacity (the capacity grows as needed).
    """

    def __init__(self, integ: Integrator):
        self.key = lane_key(integ)
        if self.key is None:
            raise InputError(f"system {integ.system.name!r}: this point cannot use the lanes (its kernel parameter "
                             "vector differs in length from its system's defaults, or the CPU has no vector lanes)")
        self.kernels = integ.kernels
        self.lanes = L = self.kernels.lanes
        self.dim = integ.system.dim
        self.n_regions = 2**integ.n_switch
        self.tabulated, self.split = integ.steps_per_table > 0, integ.split
        self.bound, self.chunk_steps = integ.numerics.runaway_bound, integ.numerics.execution.kernel_chunk_steps
        self.system = integ.system
        self.holders: list[Integrator | None] = [None] * L
        self.P = np.empty((self.kernels.n_params, L))
        for lane in range(L):
            self.P[:, lane] = integ.params.kernel  # a lane that is never used computes a copy of some point
        self.t0, self.h = np.zeros(L), np.full(L, integ.h)
        self.steps_per_table = np.ones(L, dtype=np.int64)
        self.capacity = integ.table.shape[0] if self.tabulated else 1
        self.table = np.zeros((L * self.capacity, max(integ.table.shape[1], 1)))
        self.table_start = np.arange(L, dtype=np.int64) * self.capacity

    def lanes_of(self, integrators: list[Integrator]) -> list[int]:
        """The lane of each integrator (distinct, at most ``lanes`` of them) in the next call: the one it had if
        its data is still there, else one that none of them holds, which then takes its data."""
        wanted = set(map(id, integrators))
        lanes, free = [], [ln for ln, held in enumerate(self.holders) if held is None or id(held) not in wanted]
        for integ in integrators:
            if lane_key(integ) != self.key:
                raise InputError("an integrator of another system, tabulation, splitting or runaway bound cannot "
                                 "share these lanes")
            lane = next((ln for ln, held in enumerate(self.holders) if held is integ), None)
            if lane is None:
                lane = free.pop(0)
                self._take(lane, integ)
            lanes.append(lane)
        return lanes

    def _take(self, lane: int, integ: Integrator) -> None:
        self.holders[lane] = integ
        self.P[:, lane] = integ.params.kernel
        self.t0[lane], self.h[lane] = integ.t0, integ.h
        self.steps_per_table[lane] = max(integ.steps_per_table, 1)
        if self.tabulated:
            rows = integ.table.shape[0]
            if rows > self.capacity:  # grow: every lane's table moves to its new start
                old, old_cap = self.table, self.capacity
                self.capacity = rows
                self.table = np.zeros((self.lanes * rows, old.shape[1]))
                for ln in range(self.lanes):
                    self.table[ln * rows:ln * rows + old_cap] = old[ln * old_cap:(ln + 1) * old_cap]
                self.table_start = np.arange(self.lanes, dtype=np.int64) * rows
            start = lane * self.capacity
            self.table[start:start + rows] = integ.table

    def entry(self, m: int, twinned: bool, tier: str):
        """The lane entry for ``m`` tangent vectors and the twin on or off, if it is ready (tiers.py), else None."""
        return self.kernels.lane_entry((m, twinned, self.tabulated, self.split), tier)

    def call(self, requests: list[Request], entry) -> None:
        """One lane call of ``entry`` (the lane entry of the requests' tangent count and twin) for ``requests``
        (each holding a lane of this engine, at most one per lane): every one advances by the same number of
        steps, the fewest any of them has left (or fewer, by the call's caps)."""
        L, d = self.lanes, self.dim
        lane_of = self.lanes_of([r.integ for r in requests])
        m = max(r.tangents for r in requests)
        n = min(min(r.remaining for r in requests), self.chunk_steps)
        for r in requests:  # the densest output of the call stays within MAX_ROWS_PER_CALL rows
            for interval in (r.sample_every, r.record_every, r.renorm_every):
                if interval > 0:
                    n = min(n, MAX_ROWS_PER_CALL * interval)
        u = np.zeros((d, L))
        Y = np.zeros((m, d, L))
        tw = np.zeros((d, L))
        i0 = np.zeros(L, dtype=np.int64)
        tangents_on, twin_on = np.zeros(L, dtype=np.bool_), np.zeros(L, dtype=np.bool_)
        twin_d0 = np.zeros(L)
        never = every(0)
        renorm, sample, record = (np.full(L, never, dtype=np.int64) for _ in range(3))
        status = np.full(L, _rk4.DIVERGED, dtype=np.int64)  # lanes without a request stay as they are
        extent = np.zeros((2, d, L))
        most = np.zeros(3, dtype=np.int64)  # the most samples, records and blocks any lane makes in this call
        for r, lane in zip(requests, lane_of):
            cur, first = r.cursor, r.cursor.i
            u[:, lane] = cur.u
            Y[:r.tangents, :, lane] = cur.Y
            tw[:, lane] = cur.twin[0] if r.twinned else cur.u
            i0[lane] = first
            tangents_on[lane], twin_on[lane] = r.tangents > 0, r.twinned
            twin_d0[lane] = r.twin_d0
            renorm[lane], sample[lane], record[lane] = (every(r.renorm_every), every(r.sample_every),
                                                        every(r.record_every))
            status[lane] = _rk4.OK
            extent[:, :, lane] = r.extent
            most = np.maximum(most, r.rows(first, n))
        n_samples, n_records, n_blocks = (int(k) for k in most)
        samples = np.empty((n_samples, d, L))
        records = np.empty((n_records, d, L))
        tangent_log = np.empty((n_blocks, m, L))
        twin_log = np.empty((n_blocks, L))
        regions = np.zeros((self.n_regions, L), dtype=np.int64)
        counts = np.zeros((5, L), dtype=np.int64)
        with compiling(self.system):
            entry(u, Y, tw, self.P, self.t0, self.h, i0, n, self.table, self.table_start, self.steps_per_table,
                  tangents_on, twin_on, twin_d0, renorm, tangent_log, twin_log, sample, samples, record, records,
                  regions, extent, self.bound, status, counts)
        for r, lane in zip(requests, lane_of):
            done = int(counts[_DONE, lane])
            cur = r.cursor
            cur.u = u[:, lane].copy()
            if r.tangents:
                cur.Y = Y[:r.tangents, :, lane].copy()
            if r.twinned:
                cur.twin = tw[None, :, lane].copy()
            cur.i += done
            r.done += done
            r.status = int(status[lane])
            r.extra += int(counts[_PIECES, lane])
            r.regions += regions[:, lane]
            r.extent = extent[:, :, lane].copy()
            ns, nr, nb = (int(counts[k, lane]) for k in (_SAMPLED, _RECORDED, _BLOCKS))
            r.pieces["samples"].append(samples[:ns, :, lane].copy())
            r.pieces["records"].append(records[:nr, :, lane].copy())
            if r.tangents or r.twinned:
                r.pieces["tangent_log"].append(tangent_log[:nb, :r.tangents, lane].copy())
                r.pieces["twin_log"].append(twin_log[:nb, lane].copy() if r.twinned else np.zeros(nb))


class LaneBatch:
    """Integrators of one system that advance together in the lanes of one kernel.

    Parameters
    ----------
    integrators : sequence of Integrator
        One per point, at most the kernel's lane count (``kernels_for(system).lanes``: 8 with AVX-512, else 4), of
        one system, with the same excitation tabulation (on or off), step splitting and runaway bound. Each keeps
        its own parameters, step h, time origin t0 and steps per table.

    Raises
    ------
    InputError
        For an empty batch, more points than lanes, or integrators that cannot share the lanes.
    """

    def __init__(self, integrators):
        items = list(integrators)
        if not items or not all(isinstance(i, Integrator) for i in items):
            raise InputError("LaneBatch needs a non-empty sequence of Integrators")
        keys = {lane_key(i) for i in items}
        if None in keys:
            raise InputError("a point of this batch cannot use the lanes (its kernel parameter vector differs in "
                             "length from its system's defaults, or the CPU has no vector lanes)")
        if len(keys) != 1:
            raise InputError("the points of a lane batch must be of one system (one kernel), with the same "
                             "excitation tabulation, step splitting and runaway bound")
        self.engine = LaneEngine(items[0])
        self.lanes = self.engine.lanes
        if len(items) > self.lanes:
            raise InputError(f"{len(items)} points for a kernel of {self.lanes} lanes; allowed: at most {self.lanes}")
        if len(set(map(id, items))) != len(items):
            raise InputError("an integrator appears twice in the batch; allowed: one lane per integrator")
        self.items = items
        self.count = len(items)

    def advance_steps(self, cursors, n_steps: int, *, sample_every: int = 0, record_every: int = 0,
                renorm_every: int = 0, twin_d0: float = 0.0) -> list[Chunk]:
        """Advance ``cursors`` (one per point, in the order of the integrators) by ``n_steps`` steps with the
        options of :meth:`Integrator.advance_steps`. Returns one Chunk per point, equal to the bit to what that point's
        own ``Integrator.advance_steps`` returns; the cursors move on in place."""
        cursors = list(cursors)
        if len(cursors) != self.count or not all(isinstance(c, Cursor) for c in cursors):
            raise InputError(f"{len(cursors)} cursors for a batch of {self.count} points; allowed: one Cursor each")
        requests = [integ.request(cur, n_steps, sample_every=sample_every, record_every=record_every,
                                  renorm_every=renorm_every, twin_d0=twin_d0)
                    for integ, cur in zip(self.items, cursors)]
        if any(r.cursor.Y.shape[0] > MAX_STATIC_TANGENTS for r in requests):
            raise InputError(f"the lanes carry at most {MAX_STATIC_TANGENTS} tangent vectors")
        for group in tangent_groups(requests):
            m = max(r.tangents for r in group)
            entry = self.engine.entry(m, any(r.twinned for r in group), "specialised")
            while live := [r for r in group if r.remaining > 0]:
                self.engine.call(live, entry)
        return [r.finish() for r in requests]


class _Cancelled(BaseException):
    """Raised in a task's thread when the scheduler stops (an error or Ctrl-C in the caller)."""


class _Scheduler:
    """Runs tasks in threads and their integration requests in lane calls (see the module docstring).

    The tasks' Python code runs one task at a time, by a baton: a task that has something to do (it starts, or
    its request is done) waits for the baton, gets it when the task before it waits for its next request or
    ends, and passes it on the same way; when no task is left to wake, the caller's thread runs the next round.
    Threads that ran Python side by side would fight for the interpreter lock: measured, that doubled the CPU
    time of the classification's Python code.
    """

    def __init__(self, tasks, width: int):
        self.queue = deque(enumerate(tasks))
        self.results: list = [None] * len(tasks)
        self.errors: list = [None] * len(tasks)
        self.width = width
        self.lock = threading.Lock()
        self.round_due = threading.Event()
        self.baton: deque[threading.Event] = deque()
        self.running = 0
        self.waiting: list[Request] = []
        self.engines: dict[tuple, LaneEngine] = {}
        self.cancelled = False
        self.threads: list[threading.Thread] = []

    def _pass_baton(self) -> None:
        """(Under the lock) wake the next task that has something to do, else the caller's thread."""
        if self.baton:
            self.baton.popleft().set()
        elif len(self.waiting) >= self.running:
            self.round_due.set()

    # -- in a task's thread -----------------------------------------------------------------------------
    def submit(self, request: Request) -> Chunk | None:
        """The task's request carried out in a round (None if it cannot use the lanes: the task runs it)."""
        if not lanes_for(request.integ, request.cursor):
            return None
        request.ready = threading.Event()
        with self.lock:
            if self.cancelled:
                raise _Cancelled()
            self.waiting.append(request)
            self._pass_baton()
        request.ready.wait()
        if request.chunk is None:
            raise request.error or _Cancelled()
        return request.chunk

    def _task(self, index: int, task, start: threading.Event) -> None:
        lane_slot(self.submit)
        try:
            start.wait()
            if self.cancelled:
                return
            self.results[index] = task()
        except _Cancelled:
            pass
        except BaseException as exc:  # noqa: BLE001 - delivered to the caller with the task's index
            self.errors[index] = exc
        finally:
            with self.lock:
                self.running -= 1
                self._pass_baton()

    # -- in the caller's thread --------------------------------------------------------------------------
    def run(self) -> tuple[list, list]:
        try:
            while True:
                with self.lock:
                    while self.queue and self.running < self.width:
                        index, task = self.queue.popleft()
                        self.running += 1
                        start = threading.Event()
                        self.baton.append(start)
                        thread = threading.Thread(target=self._task, args=(index, task, start), daemon=True,
                                                  name=f"nldyn-lane-task-{index}")
                        self.threads.append(thread)
                        thread.start()
                    self.round_due.clear()
                    self._pass_baton()
                self.round_due.wait()
                with self.lock:
                    if not self.running and not self.queue:
                        break
                    if self.baton or len(self.waiting) < self.running:
                        continue
                    for request in self._round():
                        self.baton.append(request.ready)
        finally:
            with self.lock:
                self.cancelled = True
                for event in self.baton:
                    event.set()
                for request in self.waiting:
                    request.ready.set()
            for thread in self.threads:
                thread.join(timeout=5.0)
        return self.results, self.errors

    def _round(self) -> list[Request]:
        """Lane calls per engine for the waiting requests (up to its lane count at a time, one tangent count per call,
        :func:`tangent_groups`; the twin on if any has one, so that lanes stay full), or, where that lane entry is
        not ready, each request on its scalar kernel; returns those that are done (finished or failed)."""
        by_engine: dict[tuple, list[Request]] = {}
        for r in self.waiting:
            if r.n_steps == 0:
                r.finish()
                continue
            by_engine.setdefault(lane_key(r.integ), []).append(r)
        for key, requests in by_engine.items():
            engine = self.engines.get(key)
            if engine is None:
                engine = self.engines[key] = LaneEngine(requests[0].integ)
            for same_tangents in tangent_groups(requests):
                for start in range(0, len(same_tangents), engine.lanes):
                    _carry_out(engine, same_tangents[start:start + engine.lanes])
        done = [r for r in self.waiting if r.chunk is not None or r.error is not None]
        self.waiting = [r for r in self.waiting if r.chunk is None and r.error is None]
        return done


def _carry_out(engine: LaneEngine, group: list[Request]) -> None:
    """One lane call of ``engine`` for ``group`` (at most its lane count, one tangent count), or, where that lane
    entry is not ready or a user function raised in the call, each request on its scalar kernel."""
    entry = engine.entry(max(r.tangents for r in group), any(r.twinned for r in group),
                         group[0].integ.numerics.execution.kernels)
    called = entry is not None
    if called:
        try:
            engine.call(group, entry)
        except Exception:  # noqa: BLE001 - one point's (a user function raised): each on its own kernel
            called = False  # the call changed no cursor: each goes on from where it was
    for r in group:
        if not called:
            _scalar(r)
        elif r.remaining == 0:
            r.finish()


def tangent_groups(requests: list) -> list[list]:
    """``requests`` split so that the requests of one lane call that carry tangent vectors carry as many: a lane
    padded with zero vectors would renormalise them to log 0 (a tangent overflow). Requests without tangents join
    the largest group (their lanes skip the renormalisation), so that lanes stay full."""
    groups: dict[int, list] = {}
    for r in requests:
        groups.setdefault(r.tangents, []).append(r)
    bare = groups.pop(0, [])
    if not groups:
        return [bare]
    largest = max(groups, key=lambda m: len(groups[m]))
    groups[largest] = groups[largest] + bare
    return list(groups.values())


def _scalar(r: Request) -> None:
    """The rest of ``r`` (all of it, or what lane calls left) on its integrator's scalar kernel, in this thread; its
    error, if any, goes to its task. The scalar kernel continues from the cursor at the same global step, so the
    result is the same to the bit as a request carried out on either kernel alone."""
    integ = r.integ
    rest = r if r.done == 0 else Request(r.integ, r.cursor, r.remaining, r.sample_every, r.record_every,
                                         r.renorm_every, r.twin_d0)
    if rest is not r:
        rest.regions, rest.extent = r.regions, r.extent  # accumulated in place
    try:
        with compiling(integ.system):
            kernel = integ.kernels.scalar(r.key, integ.numerics.execution.kernels)
            chunk = advance_scalar(kernel, rest, integ.numerics.execution.kernel_chunk_steps)
    except Exception as exc:  # noqa: BLE001 - delivered to the task that made the request
        r.error = exc
        return
    if rest is r:
        r.chunk = chunk
        return
    for name, part in (("samples", chunk.samples), ("records", chunk.records), ("tangent_log", chunk.tangent_log),
                       ("twin_log", chunk.twin_log)):
        r.pieces[name].append(part)
    r.done, r.status, r.extra = r.done + rest.done, rest.status, r.extra + rest.extra
    r.finish()


def run_in_lanes(tasks, width: int | None = None) -> tuple[list, list]:
    """Run ``tasks`` (callables without arguments) side by side, their integrations in shared lane calls.

    ``width``: how many run at once (default: the lane count of this CPU). Returns (results, errors), one entry
    per task in order: a task that raised has None as result and its exception as error. A KeyboardInterrupt in
    the caller stops every task and propagates.
    """
    tasks = list(tasks)
    scheduler = _Scheduler(tasks, width or lane_count())
    return scheduler.run()
