"""Several branches of periodic orbits at once: one continuation per starting state, on the sweep executors.

:func:`continue_branches` runs :func:`nldyn.continuation` from each of ``starts`` in this process, a local
process pool or a Dask cluster, and can save every finished branch in a checkpoint folder (one file per
branch, the sweep's format), so that an interrupted run resumes with the branches already done. A branch
depends only on its inputs, so the branches are bit-identical however they ran.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping

import numpy as np

from .._inputs import flag, real_array
from .._progress import tqdm
from ..analysis.orbits.branch import Branch
from ..analysis.orbits.continuation import continuation
from ..errors import InputError
from ..numerics import Numerics
from ..params import ParamVector
from ..protocol import _core_digest
from ..settings import RunSettings, run_settings
from ..system import ForcedSystem, check_system
from .api import check_picklable
from .checkpoint import Checkpoint, check_resume
from .executors import SerialExecutor, make_executor

_OPTIONS = ("period", "ds", "ds_min", "ds_max", "max_steps", "tol")


def run_branch(system: ForcedSystem, params: ParamVector, param: str, start: float, stop: float, u0: tuple,
               settings: RunSettings, options: dict) -> Branch:
    """One branch (a module-level function, so worker processes and Dask can import it)."""
    return continuation(system, params, param, start, stop, settings=settings.replace(u0=u0), **options)


def continue_branches(
    system: ForcedSystem,
    params: ParamVector | Mapping | None,
    param: str,
    start: float,
    stop: float,
    *,
    starts,
    settings: RunSettings | None = None,
    transient: int | str = "auto",
    steps_per_period: int | None = None,
    numerics: Numerics | None = None,
    observable: int | str | None = None,
    dt: float | None = None,
    section=None,
    workers: int | None = None,
    scheduler=None,
    scheduler_timeout: float = 10.0,
    checkpoint=None,
    resume: bool = False,
    progress: bool = True,
    **options,
) -> tuple[Branch, ...]:
    """Continue a branch from each state of ``starts`` (k, dim), in parallel; returns k branches in order.

    ``param``, ``start``, ``stop`` and ``options`` (``period``, ``ds``, ``ds_min``, ``ds_max``, ``max_steps``,
    ``tol``) are those of :func:`nldyn.continuation`; each branch integrates the settings' ``transient`` from its
    start state at ``start`` and continues the orbit it settles on. ``workers``, ``scheduler``, ``checkpoint`` and
    ``resume`` are those of :func:`nldyn.sweep` (one checkpoint file per branch).

    Parameters
    ----------
    system : ForcedSystem
        A forced system, a discrete map or an autonomous flow.
    params : ParamVector or mapping, optional
        The other parameters (default: the system's defaults).
    param : str
        The continuation parameter; ``start`` and ``stop`` (float) are its first and target values.
    starts : array, shape (k, dim)
        The states each branch's transient starts from (e.g. several initial conditions, to find coexisting
        orbits).
    settings, transient, steps_per_period, numerics, observable, dt, section
        As in :func:`nldyn.continuation`.
    workers, scheduler, scheduler_timeout, checkpoint, resume, progress
        As in :func:`nldyn.sweep`.
    **options
        ``period``, ``ds``, ``ds_min``, ``ds_max``, ``max_steps``, ``tol`` of :func:`nldyn.continuation`.

    Returns
    -------
    tuple of Branch
        k branches, in the order of ``starts``, bit-identical however they ran.

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it), or a checkpoint of another run.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> branches = nldyn.continue_branches(duffing(), {"gamma": 0.1}, "gamma", 0.1, 0.12, starts=[[1.0, 0.0],
    ...                                    [-1.0, 0.0]], transient=50, workers=1, progress=False, max_steps=3)
    >>> [b.period for b in branches]
    [1, 1]
    """
    unknown = set(options) - set(_OPTIONS)
    if unknown:
        raise InputError(f"unknown continuation option(s) {sorted(unknown)}; known: {', '.join(_OPTIONS)}")
    settings = run_settings(settings, transient=transient, steps_per_period=steps_per_period, numerics=numerics,
                            observable=observable, dt=dt, section=section)
    progress = flag("progress", progress)
    if settings.u0 is not None:
        raise InputError("continue_branches starts from each row of starts=; settings.u0 must be None")
    check_system(system)
    states = real_array("starts", starts, f"an array (k, {system.dim}) of finite states, k >= 1")
    if states.ndim != 2 or states.shape[0] < 1 or states.shape[1] != system.dim or not np.all(np.isfinite(states)):
        raise InputError(f"starts = {starts!r:.80}; allowed: an array (k, {system.dim}) of finite states, k >= 1")
    base = system.coerce(params)
    # one quick call validates every option before anything forks
    continuation(system, base, param, start, stop, settings=settings.replace(u0=tuple(states[0]), transient=0),
                 **{**options, "max_steps": 1})
    store, done = _open(system, base, param, start, stop, states, settings, options, checkpoint, resume)
    calls = {i: (run_branch, system, base, param, start, stop, tuple(states[i]), settings, options)
             for i in range(len(states)) if i not in done}
    results = run_saved(system, calls, done, store, lambda i: {"start": [repr(float(x)) for x in states[i]]},
                        (workers, scheduler, scheduler_timeout), progress, "branch", f"continuation {system.name}")
    return tuple(results[i] for i in range(len(states)))


def run_saved(system: ForcedSystem, calls: dict, done: dict, store, inputs_of, executor_options: tuple,
              progress: bool, unit: str, desc: str) -> dict:
    """Run ``calls`` (index -> (function, *arguments)) on the executor ``executor_options`` = (workers, scheduler,
    timeout) makes, each result saved in the checkpoint ``store`` (or None) with ``inputs_of(index)`` as it
    finishes, beside those ``done`` (index -> result, from the checkpoint); a progress bar counts them. The store,
    the bar and the executor are closed however it ends. Returns index -> result for every index."""
    try:
        executor = make_executor(*executor_options, tasks=len(calls))
    except BaseException:
        if store is not None:
            store.close(unused=True)  # nothing computed: the next run starts afresh
        raise
    results = dict(done)
    bar = tqdm(total=len(calls) + len(done), initial=len(done), disable=not progress, delay=2.0, mininterval=1.0,
               unit=unit, desc=desc)
    try:
        if not isinstance(executor, SerialExecutor):
            check_picklable(system)
        futures = {executor.submit(*call): i for i, call in calls.items()}
        while futures:
            for fut in executor.wait_any(list(futures)):
                i = futures.pop(fut)
                results[i] = fut.result()
                if store is not None:
                    store.save(i, results[i], inputs_of(i))
                bar.update(1)
    except BaseException:
        executor.close(wait=False)
        raise
    finally:
        bar.close()
        if store is not None:
            store.close()
    executor.close()
    return results


def _open(system, base, param, start, stop, states, settings, options, checkpoint, resume):
    check_resume(checkpoint, resume, "run")
    if checkpoint is None:
        return None, {}
    fingerprint = {
        "kind": "continuation", "system": system.name, "system_description": system.description,
        "params": {k: repr(float(v)) for k, v in base.items()}, "param": param, "start": repr(float(start)),
        "stop": repr(float(stop)), "starts": [[repr(float(x)) for x in row] for row in states],
        "settings": settings.fingerprint(system.autonomous),
        "options": {k: repr(v) for k, v in sorted(options.items())},
        "core": _core_digest(),
    }
    digest = hashlib.sha256(json.dumps(fingerprint, sort_keys=True).encode()).hexdigest()[:20]
    store = Checkpoint(checkpoint, fingerprint, digest, resume, Branch, system)
    return store, store.load(len(states), lambda i: {"start": [repr(float(x)) for x in states[i]]})
