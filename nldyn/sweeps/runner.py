"""Running the points of one or many sweeps through one executor.

A *job* is one sweep's work: its :class:`SweepSpec`, its chains and the function that computes a point.
:func:`run_jobs` keeps every executor slot busy with points of any job, starts each continuation chain's
next point from the previous point's final state, and hands every finished point to ``record`` at once
(a checkpoint). Several jobs share one pool, so a calibration that scores hundreds of readings forks and
compiles once. A point's result depends only on its inputs, never on where or in which order it ran.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from .plan import PointOptions, PointTask, SweepSpec, point_params, run_point


@dataclass(frozen=True)
class Job:
    """One sweep's work: ``chains`` of ``spec`` computed by ``work(system, params, u0, options, numerics)``."""

    spec: SweepSpec
    chains: list[list[PointTask]]
    work: Callable = run_point

    @property
    def size(self) -> int:
        return sum(len(c) for c in self.chains)


def seed_state(spec: SweepSpec, chain: list[PointTask], position: int, results: dict) -> tuple[np.ndarray, str]:
    """The initial state of ``chain[position]`` and where it comes from."""
    ic = spec.initial_states[chain[position].ic]
    if position == 0:
        return ic, "initial condition"
    prev = results[chain[position - 1].index]
    final = np.asarray(prev["final_state"], dtype=float)
    if prev["row"]["label"] == "diverged" or not np.all(np.isfinite(final)):
        return ic, "initial condition (previous point diverged)"
    return final, "previous point"


def run_jobs(jobs: list[Job], done: list[dict], executor, record=None, progress: bool = True,
             desc: str = "sweep") -> list[dict]:  # fmt: skip
    """Compute every point of every job not already in ``done`` (one dict index -> result per job).

    ``record(job_number, task, result)`` is called for each finished point, in the order points finish.
    Returns one dict index -> result per job.
    """
    results = [dict(d) for d in done]
    next_pos = {(j, c): sum(t.index in done[j] for t in chain) for j, job in enumerate(jobs)
                for c, chain in enumerate(job.chains)}  # fmt: skip
    ready = deque(key for key, pos in next_pos.items() if pos < len(jobs[key[0]].chains[key[1]]))
    limit = 1 if executor.workers == 1 else 2 * executor.workers
    in_flight: dict = {}
    bar = tqdm(total=sum(j.size for j in jobs), initial=sum(len(d) for d in done), disable=not progress,
               delay=2.0, unit="point", desc=desc)  # fmt: skip
    try:
        while ready or in_flight:
            while ready and len(in_flight) < limit:
                j, c = ready.popleft()
                job, chain = jobs[j], jobs[j].chains[c]
                task = chain[next_pos[j, c]]
                u0, seeded = seed_state(job.spec, chain, next_pos[j, c], results[j])
                fut = executor.submit(job.work, job.spec.system, point_params(job.spec, task), u0, job.spec.options,
                                      job.spec.numerics)  # fmt: skip
                in_flight[fut] = (j, c, task, u0, seeded)
            for fut in executor.wait_any(list(in_flight)):
                j, c, task, u0, seeded = in_flight.pop(fut)
                res = fut.result()
                res["row"]["seeded_from"] = seeded
                res["row"].update({f"initial_{s}": float(x) for s, x in zip(jobs[j].spec.system.state_names, u0)})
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


def compile_kernels(job: Job) -> None:
    """Compile the kernels a point needs (one period of transient, one of measurement: the two kernel
    specialisations a point uses) before worker processes are forked."""
    spec = job.spec
    task = job.chains[0][0]
    job.work(spec.system, point_params(spec, task), spec.initial_states[0],
             PointOptions(transient=1, periods=1, steps_per_period=spec.options.steps_per_period), spec.numerics)
