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
requests whose lane entry is not compiled yet (nldyn/_kernels/tiers.py), or that renormalise or record every few
steps (:data:`SHORTEST_LANE_INTERVAL`), run on the scalar kernel in the scheduler's round, with the same bits.
"""

from __future__ import annotations

import threading
from collections import deque

from ._kernels.header import lane_count
from ._kernels.signature import MAX_STATIC_TANGENTS
from ._kernels.steppers import Chunk, Request, advance_scalar, lane_slot
from .errors import InputError
from .integrator import Cursor, Integrator, compiling
from .lane_engine import LaneEngine, lane_key, lanes_for

__all__ = ["LaneBatch", "run_in_lanes", "lanes_for"]


class LaneBatch:
    """Integrators of one system that advance together in the lanes of one kernel.

    Parameters
    ----------
    integrators : sequence of Integrator
        One per point, at most the kernel's lane count (``kernels_for(system).lanes``: 8 with AVX2 or AVX-512,
        else 4), of one system, with the same excitation tabulation (on or off), step splitting and runaway
        bound. Each keeps its own parameters, step h, time origin t0 and steps per table.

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


SHORTEST_LANE_INTERVAL = 8
"""A request that renormalises or records more often than every this many steps runs on the scalar kernel (in the
scheduler's round, with the same bits): the lane kernel leaves its vectorised loop at each of these events, and
with renormalisation every 2 steps its step cost more than the scalar kernel's (gear, measuring window, 8 lanes on
AVX2: 66-70 against 57-64 ns per step and point; every 16 steps: 35-39 against 45-50; docs/performance.md)."""


def _too_eventful(r: Request) -> bool:
    """Whether ``r`` renormalises or records more often than every SHORTEST_LANE_INTERVAL steps."""
    return any(0 < interval < SHORTEST_LANE_INTERVAL for interval in (r.renorm_every, r.record_every))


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
        not ready or the request renormalises or records too often (:data:`SHORTEST_LANE_INTERVAL`), each request
        on its scalar kernel; returns those that are done (finished or failed)."""
        by_engine: dict[tuple, list[Request]] = {}
        for r in self.waiting:
            if r.n_steps == 0:
                r.finish()
            elif _too_eventful(r):
                _scalar(r)
            else:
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
