"""Running the points of one or many sweeps through one executor.

A *job* is one sweep's work: its :class:`SweepSpec` and its chains; the spec's analysis computes a point.
:func:`run_jobs` keeps every executor slot busy with points of any job, starts each continuation chain's
next point from the previous point's final state, and hands every finished point to ``record`` at once
(a checkpoint). Several jobs share one pool, so a calibration that scores hundreds of readings forks and
compiles once. A point's result depends only on its inputs, never on where or in which order it ran.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from functools import partial

import numpy as np

from .._kernels.header import lane_count
from .._kernels.tiers import kernels_for
from .._progress import tqdm
from ..errors import InputError
from ..results import PointResult
from .plan import PointTask, SweepSpec, point_params, run_point


@dataclass(frozen=True)
class Job:
    """One sweep's work: ``chains`` of ``spec``."""

    spec: SweepSpec
    chains: list[list[PointTask]]

    @property
    def size(self) -> int:
        return sum(len(c) for c in self.chains)


def seed_state(spec: SweepSpec, chain: list[PointTask], position: int,
               results: dict[int, PointResult]) -> tuple[np.ndarray, str]:
    """The initial state of ``chain[position]`` and where it comes from."""
    ic = spec.initial_states[chain[position].ic]
    if position == 0:
        return ic, "initial condition"
    prev = results[chain[position - 1].index]
    if prev.restart:  # diverged, or no final_state
        return ic, "initial condition (previous point diverged)"
    return np.asarray(prev.final_state, dtype=float), "previous point"


def run_batch(points: list[tuple], lanes: bool = True) -> list:
    """Run ``points`` (each ``(analysis, system, params, settings)`` for :func:`run_point`) in one worker: side by
    side in the lanes of the SIMD kernel (nldyn/lanes.py) if ``lanes``, one after the other otherwise. Returns one
    entry per point, in order: its result, or the exception it raised. The results are the same to the bit as
    those of one :func:`run_point` call each."""
    if not lanes:
        out = []
        for point in points:
            try:
                out.append(run_point(*point))
            except Exception as exc:  # noqa: BLE001 - delivered to the caller, who raises it
                out.append(exc)
        return out
    from ..lanes import run_in_lanes

    results, errors = run_in_lanes([partial(run_point, *point) for point in points])
    return [err if err is not None else res for res, err in zip(results, errors)]


def batch_size(numerics, ready: int, workers: int) -> int:
    """How many ready points go into one submission: up to ``numerics.execution.lanes_per_batch()`` times the lane
    count of this CPU, fewer when there are not enough to give every worker one batch (1 when lanes are off)."""
    lanes_per_batch = numerics.execution.lanes_per_batch()
    if lanes_per_batch == 0:
        return 1
    most = lanes_per_batch * lane_count()
    return max(1, min(most, -(-ready // max(workers, 1))))


def in_lanes(numerics, size: int) -> bool:
    """Whether a batch of ``size`` points runs side by side in lanes: lanes on and at least as many points as this
    CPU has lanes (4 with AVX2, 8 with AVX-512). Fewer would leave lanes empty in every call: the two heads of an up
    and down continuation sweep ran 1.7 to 2x slower in half-filled lanes than one after the other on the scalar
    kernel (the gear, 100 points each way). Its requests ride in the lanes once the system's lane kernel is
    compiled, on the scalar kernel until then (nldyn/_kernels/tiers.py), with the same bits."""
    return numerics.execution.lanes_per_batch() > 0 and size >= lane_count()


def run_jobs(jobs: list[Job], done: list[dict], executor, record=None, progress: bool = True,
             desc: str = "sweep") -> list[dict[int, PointResult]]:
    """Compute every point of every job not already in ``done`` (one dict index -> result per job).

    Ready points (the next point of every chain whose previous one is done: all points of a fixed-seeding sweep,
    the heads of continuation chains) go to the executor in batches (:func:`run_batch`, :func:`batch_size`).
    ``record(job_number, task, result)`` is called for each finished point, in the order points finish.
    Returns one dict index -> result per job.
    """
    results = [dict(d) for d in done]
    next_pos = {(j, c): sum(t.index in done[j] for t in chain) for j, job in enumerate(jobs)
                for c, chain in enumerate(job.chains)}
    ready = deque(key for key, pos in next_pos.items() if pos < len(jobs[key[0]].chains[key[1]]))
    numerics = jobs[0].spec.numerics if jobs else None
    per_worker = numerics.execution.points_in_flight_per_worker if jobs else 1
    limit = 1 if executor.workers == 1 else per_worker * executor.workers
    in_flight: dict = {}
    bar = tqdm(total=sum(j.size for j in jobs), initial=sum(len(d) for d in done), disable=not progress,
               delay=2.0, mininterval=1.0, unit="point", desc=desc)
    try:
        while ready or in_flight:
            while ready and len(in_flight) < limit:
                size = batch_size(numerics, len(ready), executor.workers)
                batch, points = [], []
                while ready and len(batch) < size:
                    j, c = ready.popleft()
                    spec, chain = jobs[j].spec, jobs[j].chains[c]
                    task = chain[next_pos[j, c]]
                    u0, _ = seed_state(spec, chain, next_pos[j, c], results[j])
                    batch.append((j, c, task))
                    points.append((spec.analysis, spec.system, point_params(spec, task), spec.settings.replace(u0=u0)))
                in_flight[executor.submit(run_batch, points, in_lanes(numerics, len(points)))] = batch
            for fut in executor.wait_any(list(in_flight)):
                batch = in_flight.pop(fut)
                for (j, c, task), res in zip(batch, fut.result()):
                    if isinstance(res, BaseException):
                        raise res
                    if record is not None:
                        record(j, task, res)
                    results[j][task.index] = res
                    bar.update(1)
                    next_pos[j, c] += 1
                    if next_pos[j, c] < len(jobs[j].chains[c]):
                        ready.append((j, c))
    finally:
        bar.close()
    return results


WARM_UP_PERIODS = 2
"""The warm-up point of a sweep runs one period of transient and one of measurement."""


def prepare_kernels(job: Job, workers: int = 1) -> None:
    """Before worker processes are forked (they inherit what is loaded): run the analysis once on the job's first
    point with one period of transient and one of measurement, in lanes too if the job's batches for ``workers``
    workers will use them. That loads the system's generic kernel and wrappers (compiled at most once per
    machine) and shows which kernel entries a point uses; from its time, the job's kernel work is estimated and
    announced (tiers.SystemKernels.expect), which starts the compile of the fast kernels in the background when
    it pays. An analysis that refuses these settings is not warmed up (its first real point reports it)."""
    spec = job.spec
    task = job.chains[0][0]
    point = (spec.analysis, spec.system, point_params(spec, task),
             spec.settings.replace(u0=spec.initial_states[0], transient=1, periods=1))
    lanes = in_lanes(spec.numerics, batch_size(spec.numerics, job.size, workers))
    kernels = kernels_for(spec.system)
    spent = kernels.generic_seconds()
    for res in run_batch([point, point] if lanes else [point], lanes):
        if isinstance(res, InputError):
            return  # the real first point reports it, with the user's own settings
        if isinstance(res, BaseException):
            raise res
    per_period = (kernels.generic_seconds() - spent) / (WARM_UP_PERIODS * (2 if lanes else 1))
    numerics = spec.numerics
    periods = numerics.transient_min_periods + numerics.measure_min_periods  # the least a classified point takes
    if numerics.execution.kernels == "auto":
        kernels.expect(per_period * periods * job.size)
