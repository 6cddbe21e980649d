"""The Python side of the lane-batched kernel: up to LANES parameter points of one system advance together.

:class:`LaneBatch` takes the :class:`~nldyn.integrator.Integrator` of each point (its parameters, step, time
origin and excitation table) and the :class:`~nldyn.integrator.Cursor` of each, and advances them all by the
same number of steps in calls of the kernel in nldyn/_kernels/rk4_lanes.py, returning one
:class:`~nldyn.integrator.Chunk` per point, the same to the bit as that point's own ``Integrator.advance``
(tests/test_lanes.py). A batch of fewer points than lanes fills the others with frozen copies of its last point;
they are never computed.

What the lanes do not carry yet (this is the first part of the lane work): tangent vectors, the twin
trajectory and dense records. Those runs use ``Integrator.advance``.
"""

from __future__ import annotations

import numpy as np

from ._kernels import rk4 as _rk4
from .errors import InputError
from .integrator import _STATUS, Chunk, Cursor, Integrator, _every, compiling, multiple_steps, multiples


class LaneBatch:
    """Integrators of one system that advance together in the lanes of one kernel.

    Parameters
    ----------
    integrators : sequence of Integrator
        One per point, at most the kernel's lane count (``kernels_for(system).lanes``: 8 with AVX-512, else 4), of
        one system, with the same excitation tabulation (steps per table) and step splitting. Each keeps its own
        parameters, step h and time origin t0.

    Raises
    ------
    InputError
        For an empty batch, more points than lanes, or integrators that cannot share the lanes.
    """

    def __init__(self, integrators):
        items = list(integrators)
        if not items or not all(isinstance(i, Integrator) for i in items):
            raise InputError("LaneBatch needs a non-empty sequence of Integrators")
        first = items[0]
        self.kernels, self.lanes = first.kernels, first.kernels.lanes
        if len(items) > self.lanes:
            raise InputError(f"{len(items)} points for a kernel of {self.lanes} lanes; allowed: at most {self.lanes}")
        if any(i.kernels is not first.kernels for i in items):
            raise InputError("the points of a lane batch must be of one system (one kernel)")
        if len({(i.steps_per_table, i.split, i.numerics.runaway_bound) for i in items}) != 1:
            raise InputError("the points of a lane batch must share the steps per excitation table, the step "
                             "splitting and the runaway bound (their table rows line up step by step)")
        self.items = items
        self.count = len(items)
        padded = items + [items[-1]] * (self.lanes - len(items))
        self.P = np.ascontiguousarray(np.stack([i.params.kernel for i in padded]))
        self.t0 = np.array([i.t0 for i in padded])
        self.h = np.array([i.h for i in padded])
        self.tabulated = first.steps_per_table > 0
        self.table = np.ascontiguousarray(np.stack([i.table for i in padded], axis=-1))
        self.steps_per_table = max(first.steps_per_table, 1)
        self.split = first.split
        self.bound = first.numerics.runaway_bound
        self.chunk_steps = first.numerics.kernel_chunk_steps
        self.n_switch = first.n_switch
        self.system = first.system

    def advance(self, cursors, n_steps: int, *, sample_every: int = 0) -> list[Chunk]:
        """Advance ``cursors`` (one per point, all at the same step index, without tangents or twin) by
        ``n_steps`` steps, sampling every ``sample_every``-th global step (0: never). Returns one Chunk per
        point, as :meth:`Integrator.advance` would; the cursors move on in place."""
        cursors = list(cursors)
        d = self.system.dim
        if len(cursors) != self.count or not all(isinstance(c, Cursor) for c in cursors):
            raise InputError(f"{len(cursors)} cursors for a batch of {self.count} points; allowed: one Cursor each")
        if len({c.i for c in cursors}) != 1:
            raise InputError("the cursors of a lane batch must be at the same step index (the lanes share it)")
        if any(c.Y.shape[0] or c.twin.shape[0] for c in cursors):
            raise InputError("the lanes do not carry tangent vectors or a twin yet; use Integrator.advance")
        n_steps = int(n_steps)
        first = cursors[0].i
        every = _every(sample_every)
        total = multiples(first, first + n_steps, sample_every)
        u = np.empty((d, self.lanes))
        for lane in range(self.lanes):
            u[:, lane] = cursors[min(lane, self.count - 1)].u
        samples = np.empty((total, d, self.lanes))
        regions = np.zeros((2**self.n_switch, self.lanes), dtype=np.int64)
        extent = np.empty((2, d, self.lanes))
        extent[0], extent[1] = np.inf, -np.inf
        status = np.full(self.lanes, _rk4.OK, dtype=np.int64)
        status[self.count:] = _rk4.DIVERGED  # padding: frozen from the start, never computed
        done_total = np.zeros(self.lanes, dtype=np.int64)
        extra_total = np.zeros(self.lanes, dtype=np.int64)
        sampled_total = np.zeros(self.lanes, dtype=np.int64)
        done, extra, sampled = (np.empty(self.lanes, dtype=np.int64) for _ in range(3))
        ns, step = 0, 0
        while step < n_steps and (status[:self.count] == _rk4.OK).any():
            steps = min(self.chunk_steps, n_steps - step)
            running = status == _rk4.OK
            with compiling(self.system):
                ns += int(self.kernels.integrate_lanes(
                    u, self.P, self.t0, self.h, first + step, steps, self.tabulated, self.table,
                    self.steps_per_table, self.split, every, samples[ns:], regions, extent, self.bound, status,
                    done, extra, sampled))
            # a lane that was running did `done` steps of this call; one frozen before did none
            done_total += np.where(running, done, 0)
            extra_total += np.where(running, extra, 0)
            sampled_total += np.where(running, sampled, 0)
            step += steps
        chunks = []
        for lane, cur in enumerate(cursors):
            cur.u = u[:, lane].copy()
            cur.i = first + int(done_total[lane])
            n = int(sampled_total[lane])
            chunks.append(Chunk(
                _STATUS[int(status[lane])], int(done_total[lane]), np.ascontiguousarray(samples[:n, :, lane]),
                multiple_steps(first, sample_every, n), np.empty((0, d)), np.empty(0, dtype=np.int64),
                np.empty((0, 0)), np.empty(0),
                regions[:, lane].copy(), np.ascontiguousarray(extent[:, :, lane]), int(extra_total[lane])))
        return chunks
