"""One call of the lane kernel: the engine that packs up to LANES requests of one system into the lane-last arrays of
rk4_lanes.integrate_lanes, runs them, and unpacks what each lane produced (to the bit what the scalar kernel gives)."""

from __future__ import annotations

import numpy as np

from ._kernels import rk4 as _rk4
from ._kernels.signature import MAX_STATIC_TANGENTS
from ._kernels.steppers import Request, every
from .errors import InputError
from .integrator import Cursor, Integrator, compiling

# The rows of counts_io (rk4_lanes.integrate_lanes): per lane, steps done and rows written.
_DONE, _SAMPLED, _RECORDED, _BLOCKS, _PIECES = range(5)
# A lane call keeps at most this many rows of samples, records and logs per lane (it ends sooner if needed), so
# that a dense record (every step) of 8 lanes stays at a few MB per call.
MAX_ROWS_PER_CALL = 2**15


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
    The tables sit one per lane in ``table``, lane l's region from row l * capacity (the capacity grows as needed).
    Lanes whose tables are equal share one region (``owner[l]``: the lane whose region lane l reads): points of one
    parameter point (a grid of initial states, a basin) then read one table, which stays in cache, instead of one
    copy per lane. A lane reads the same numbers either way, so its bits do not depend on the sharing.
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
        self.owner = np.arange(L, dtype=np.int64)

    def lanes_of(self, integrators: list[Integrator]) -> list[int]:
        """The lane of each request's integrator in the next call (distinct lanes, at most ``lanes`` requests): a lane
        that still holds its data if there is one not taken yet, else one that no integrator of the call holds (or,
        when one integrator serves several requests, a spare one), which then takes its data."""
        for integ in integrators:
            if lane_key(integ) != self.key:
                raise InputError("an integrator of another system, tabulation, splitting or runaway bound cannot "
                                 "share these lanes")
        lanes: list[int | None] = [None] * len(integrators)
        taken: set[int] = set()
        for i, integ in enumerate(integrators):
            lane = next((ln for ln, held in enumerate(self.holders) if held is integ and ln not in taken), None)
            if lane is not None:
                lanes[i] = lane
                taken.add(lane)
        wanted = set(map(id, integrators))
        free = [ln for ln, held in enumerate(self.holders)
                if ln not in taken and (held is None or id(held) not in wanted)]
        free += [ln for ln in range(self.lanes) if ln not in taken and ln not in free]
        for i, integ in enumerate(integrators):
            if lanes[i] is None:
                lanes[i] = free.pop(0)
                self._take(lanes[i], integ)
        return lanes

    def _take(self, lane: int, integ: Integrator) -> None:
        self._release(lane)
        self.holders[lane] = integ
        self.P[:, lane] = integ.params.kernel
        self.t0[lane], self.h[lane] = integ.t0, integ.h
        self.steps_per_table[lane] = max(integ.steps_per_table, 1)
        if not self.tabulated:
            return
        same = next((ln for ln, held in enumerate(self.holders) if ln != lane and held is not None
                     and self.owner[ln] == ln and _same_table(held.table, integ.table)), None)
        if same is not None:
            self.owner[lane] = same
        else:
            rows = integ.table.shape[0]
            if rows > self.capacity:
                self._grow(rows)
            start = lane * self.capacity
            self.table[start:start + rows] = integ.table
            self.owner[lane] = lane

    @property
    def table_start(self) -> np.ndarray:
        """The first row of the region each lane reads, (lanes,) int64."""
        return self.owner * self.capacity

    def _release(self, lane: int) -> None:
        """Before ``lane`` takes new data: the lanes that read its region get a copy in the first of them, and read
        that one."""
        readers = [ln for ln in range(self.lanes) if ln != lane and self.owner[ln] == lane]
        if not readers:
            return
        heir, cap = readers[0], self.capacity
        self.table[heir * cap:(heir + 1) * cap] = self.table[lane * cap:(lane + 1) * cap]
        self.owner[readers] = heir

    def _grow(self, rows: int) -> None:
        """Room for ``rows`` rows per lane: every region moves to its new start."""
        old, old_cap = self.table, self.capacity
        self.capacity = rows
        self.table = np.zeros((self.lanes * rows, old.shape[1]))
        for ln in range(self.lanes):
            self.table[ln * rows:ln * rows + old_cap] = old[ln * old_cap:(ln + 1) * old_cap]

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
        out = {"u": u, "Y": Y, "tw": tw, "status": status, "counts": counts, "regions": regions, "extent": extent,
               "samples": samples, "records": records, "tangent_log": tangent_log, "twin_log": twin_log}
        for r, lane in zip(requests, lane_of):
            _hand_back(r, lane, out)


def _same_table(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two excitation tables hold the same numbers (the same array, or equal in shape and every entry)."""
    return a is b or (a.shape == b.shape and np.array_equal(a, b))


def _hand_back(r: Request, lane: int, out: dict) -> None:
    """What lane ``lane`` of a call produced (``out``: the call's arrays by name), into request ``r`` and its
    cursor."""
    u, Y, tw, status, counts = out["u"], out["Y"], out["tw"], out["status"], out["counts"]
    regions, extent, samples, records = out["regions"], out["extent"], out["samples"], out["records"]
    tangent_log, twin_log = out["tangent_log"], out["twin_log"]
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
