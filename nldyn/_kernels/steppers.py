"""The stepper seam: a request to advance a trajectory, and the kernels that carry it out.

:class:`Request` is one ``Integrator.advance_steps`` call (a cursor, a step count, what to sample and record, how often
to renormalise tangents and twin); :class:`Chunk` is what it returns. Three kinds of kernel can carry a request out,
and each gives the same bits (tests/test_tiers.py):

- the *generic* kernel (generic.py), compiled once per machine, calling the system's functions through pointers;
- the *specialised* kernel of the system (binding.py), its functions inlined: several times faster per step;
- a *lane slot* of the system's lane kernel (rk4_lanes.py, nldyn/lanes.py): the request rides in one SIMD lane
  of a call shared with other points.

:func:`advance_scalar` runs a request on a scalar kernel (generic or specialised: they take the same arguments,
signature.py) in calls of at most ``numerics.execution.kernel_chunk_steps`` steps, so that Ctrl-C and progress bars are
heard between them. A lane scheduler that runs analyses side by side installs itself for its tasks' threads with
:func:`lane_slot`; :func:`submit` hands a request to it, if there is one.
"""

from __future__ import annotations

import contextvars
import threading
from dataclasses import dataclass, field

import numpy as np

from . import rk4 as _rk4

STATUS = {_rk4.OK: "ok", _rk4.DIVERGED: "diverged", _rk4.TANGENT_OVERFLOW: "tangent overflow"}
NEVER = np.iinfo(np.int64).max


def every(n: int) -> int:
    """A kernel interval from an ``advance`` option: 0 (never) becomes a step count no run reaches."""
    return n if n > 0 else NEVER


def multiples(first: int, last: int, every: int) -> int:
    """How many multiples of ``every`` lie in (first, last]: the samples of a run from step ``first`` to ``last``
    taken every ``every``-th global step (0 for ``every`` <= 0: never)."""
    return 0 if every <= 0 else last // every - first // every


def multiple_steps(first: int, every: int, n: int) -> np.ndarray:
    """The global step indices (n,) of the first ``n`` multiples of ``every`` after step ``first``."""
    start = (first // every + 1) * every if every > 0 else 0
    return start + every * np.arange(n, dtype=np.int64)


@dataclass(frozen=True)
class Chunk:
    """What one advance produced.

    ``samples`` (n_s, dim) every ``sample_every`` steps; ``records`` (n_r, dim) every ``record_every``
    steps with their global step indices ``record_steps``; ``tangent_log`` (blocks, m) and ``twin_log``
    (blocks,) the log growth per renormalisation block; ``region_counts`` steps spent in each switch sign
    pattern; ``extent`` (2, dim) the minimum and maximum of each state component over the steps taken;
    ``status`` one of ``"ok"``, ``"diverged"``, ``"tangent overflow"``; ``steps`` taken.
    """

    status: str
    steps: int
    samples: np.ndarray
    sample_steps: np.ndarray
    records: np.ndarray
    record_steps: np.ndarray
    tangent_log: np.ndarray
    twin_log: np.ndarray
    region_counts: np.ndarray
    extent: np.ndarray
    extra_pieces: int


@dataclass(eq=False)
class Request:
    """One advance: ``n_steps`` steps of ``cursor`` by the integrator ``integ`` with its options, accumulated over
    the kernel calls it takes (scalar or lanes), then returned as a :class:`Chunk` by :meth:`finish`."""

    integ: object
    cursor: object
    n_steps: int
    sample_every: int = 0
    record_every: int = 0
    renorm_every: int = 0
    twin_d0: float = 0.0
    first: int = field(init=False)
    done: int = 0
    status: int = _rk4.OK
    extra: int = 0
    pieces: dict = field(default_factory=lambda: {"samples": [], "records": [], "tangent_log": [], "twin_log": []})
    regions: np.ndarray = field(init=False)
    extent: np.ndarray = field(init=False)
    chunk: Chunk | None = None
    error: BaseException | None = None
    ready: threading.Event | None = None  # set when the chunk or the error is there (lane scheduler)

    def __post_init__(self):
        d = self.integ.system.dim
        self.first = self.cursor.i
        self.regions = np.zeros(2**self.integ.n_switch, dtype=np.int64)
        self.extent = np.array([np.full(d, np.inf), np.full(d, -np.inf)])

    @property
    def remaining(self) -> int:
        return 0 if self.status != _rk4.OK else self.n_steps - self.done

    @property
    def tangents(self) -> int:
        return self.cursor.Y.shape[0]

    @property
    def twinned(self) -> bool:
        return self.cursor.twin.shape[0] > 0

    @property
    def key(self) -> tuple[int, bool, bool, bool]:
        """(tangent vectors, twin, tabulated excitation, splitting): what selects a kernel entry."""
        return self.tangents, self.twinned, self.integ.steps_per_table > 0, self.integ.split

    def rows(self, first: int, n: int) -> tuple[int, int, int]:
        """(samples, records, renormalisation blocks) that ``n`` steps from global step ``first`` produce with
        this request's options (blocks only with tangents or a twin)."""
        def count(k):
            return multiples(first, first + n, k)

        blocks = count(self.renorm_every) if (self.tangents or self.twinned) else 0
        return count(self.sample_every), count(self.record_every), blocks

    def finish(self) -> Chunk:
        d = self.integ.system.dim
        m = self.tangents

        def joined(name, shape):
            parts = self.pieces[name]
            return np.concatenate(parts) if parts else np.empty(shape)

        samples, records = joined("samples", (0, d)), joined("records", (0, d))
        self.chunk = Chunk(
            STATUS[int(self.status)], int(self.done),
            samples, multiple_steps(self.first, self.sample_every, samples.shape[0]),
            records, multiple_steps(self.first, self.record_every, records.shape[0]),
            joined("tangent_log", (0, m)), joined("twin_log", (0,)), self.regions, self.extent, int(self.extra))
        return self.chunk


def advance_scalar(kernel, req: Request, chunk_steps: int) -> Chunk:
    """Carry ``req`` out on a scalar kernel: ``kernel(args)`` takes the kernel's arguments after ``fns``
    (signature.NAMES, in order; the kernel knows its own ``fns``) and returns its tuple (signature.KERNEL_RETURNS).
    The output arrays are allocated once, for the whole request, and passed from their next free row; the cursor
    moves on in place."""
    integ, cur = req.integ, req.cursor
    d = integ.system.dim
    n_steps, first = req.n_steps, cur.i
    n_samples, n_records, blocks = req.rows(first, n_steps)
    samples = np.empty((n_samples, d))
    records = np.empty((n_records, d))
    m, twinned, tabulated, split = req.key
    tangent_log = np.empty((blocks, cur.Y.shape[0]))
    twin_log = np.empty(blocks) if twinned else np.zeros(blocks)  # zeros without a twin, as the lanes give
    status, done, ns, nr, nb, extra = _rk4.OK, 0, 0, 0, 0, 0
    while done < n_steps and status == _rk4.OK:
        steps = min(chunk_steps, n_steps - done)
        # in the order of signature.NAMES (the generated dispatchers check it: tests/test_kernel_signature.py)
        status, did, s_, r_, b_, x_ = kernel((
            cur.u, cur.Y, m, cur.twin, twinned, integ.params.kernel, integ.t0, integ.h, first + done, steps,
            tabulated, integ.table, integ.steps_per_table, split, every(req.renorm_every), tangent_log[nb:],
            float(req.twin_d0), twin_log[nb:], every(req.sample_every), samples[ns:], every(req.record_every),
            records[nr:], req.regions, req.extent, integ.numerics.runaway_bound))
        done, ns, nr, nb, extra = done + int(did), ns + int(s_), nr + int(r_), nb + int(b_), extra + int(x_)
    cur.i += int(done)
    req.status, req.done, req.extra = status, done, extra
    return Chunk(
        STATUS[int(status)], int(done),
        samples[:ns], multiple_steps(first, req.sample_every, ns),
        records[:nr], multiple_steps(first, req.record_every, nr),
        tangent_log[:nb], twin_log[:nb], req.regions, req.extent, int(extra),
    )


_LANE_SLOT: contextvars.ContextVar = contextvars.ContextVar("nldyn_lane_slot", default=None)


def lane_slot(submit) -> contextvars.Token:
    """Install ``submit(request) -> Chunk | None`` as the lane slot of this thread (a lane scheduler's task);
    returns the token to reset it with."""
    return _LANE_SLOT.set(submit)


def submit(req: Request) -> Chunk | None:
    """``req`` carried out in a lane slot, if this thread has one and it takes the request; else None (the caller
    runs a scalar kernel)."""
    slot = _LANE_SLOT.get()
    return None if slot is None else slot(req)
