"""``nldyn.sweep``: analyse a system over a 1-D or 2-D parameter grid (classify by default), with continuation
up and down, on local cores or a Dask cluster, checkpointed point by point. Forced systems are read through
their stroboscopic sections, autonomous ones through their return map to a hyperplane."""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from collections.abc import Callable, Mapping

from .._inputs import choice, flag
from .._version import __version__
from ..analysis.deciding.classify import classify
from ..errors import InputError
from ..numerics import Numerics
from ..params import ParamVector
from ..protocol import analysis_name, check_analysis, result_type
from ..results import column_names
from ..settings import RunSettings, check_return_map, run_settings
from ..system import ForcedSystem, check_system
from .axes import make_axis
from .checkpoint import Checkpoint, check_resume
from .executors import SerialExecutor, make_executor
from .plan import DIRECTIONS, SEEDINGS, SweepSpec, initial_states
from .result import Sweep, build_sweep
from .runner import Job, prepare_kernels, run_jobs


def sweep(
    system: ForcedSystem,
    param: str,
    values,
    *,
    param2: str | None = None,
    values2=None,
    params: ParamVector | Mapping | None = None,
    direction: str = "up",
    seeding: str = "continue",
    initial_conditions=None,
    ic_box=None,
    analyse: Callable | None = None,
    settings: RunSettings | None = None,
    transient: int | str = "auto",
    periods: int | None = None,
    steps_per_period: int | None = None,
    dt: float | None = None,
    section=None,
    observable: int | str | None = None,
    coordinate: int | str | None = None,
    verify: bool = False,
    refine: bool = True,
    numerics: Numerics | None = None,
    workers: int | None = None,
    scheduler=None,
    scheduler_timeout: float = 10.0,
    checkpoint=None,
    resume: bool = False,
    progress: bool = True,
) -> Sweep:
    """Analyse ``system`` at every value of ``param`` (and of ``param2`` for a 2-D regime map).

    Parameters
    ----------
    system : ForcedSystem
        The system, forced or autonomous.
    param : str
        The swept parameter (the first, horizontal axis).
    values : sequence of float, shape (n,)
        Its values, strictly increasing, in the parameter's unit.
    param2, values2 : str and sequence of float, optional
        A second swept parameter and its values (m,): a 2-D regime map of n x m points.
    params : ParamVector or mapping, optional
        The other parameters (default: the system's defaults).
    direction : {"up", "down", "both"}
        The order of the continuation chains; "both" runs an up and a down sweep to expose hysteresis.
    seeding : {"continue", "fixed"}
        "continue": each point starts from the previous point's final state along the first axis (after a
        diverged point the chain restarts from its initial state); "fixed": every point starts from the
        initial condition (direction must be "up").
    initial_conditions : None, int or array (k, dim)
        None: the system's initial state; an integer k: k - 1 more states drawn uniformly from ``ic_box`` with
        ``numerics.seed``; an array: these k states. Each gives its own chains; coexisting attractors are
        reported.
    ic_box : (low, high), optional
        The box the drawn initial conditions come from, each bound a number or dim numbers (default: each
        component within max(1, |u0|) of the initial state).
    analyse : callable, optional
        The analysis run at every point (default: :func:`nldyn.classify` without its figure evidence); any
        function following ``nldyn.protocol``, e.g. a ``functools.partial`` of one.
    settings : RunSettings, optional
        Or the keywords ``transient``, ``periods``, ``steps_per_period``, ``dt``, ``section``, ``numerics``
        and ``observable`` (see :class:`~nldyn.RunSettings`; for an autonomous system ``dt`` is its step,
        ``section`` the hyperplane of its return map and ``periods`` counts returns).
    coordinate : int or str, optional
        The state component whose range is the row's amplitude and whose section points the bifurcation
        diagram shows (default: the observable).
    verify : bool
        Re-classify every point with half the step and twice the transient (columns ``label_half_step``,
        ``label_double_transient``, ``stable``, and ``step_order``: RK4's observed order over one period).
    refine : bool
        Check every periodic reading by Newton on the period map and keep its orbit (columns ``orbit_status``,
        ``orbit_residual``, ``max_abs_multiplier``, ``multiplier_<k>_re`` / ``_im`` / ``_abs``, ...; see
        :func:`nldyn.classify`); the default. False skips the check (labels then rest on the section alone).
    workers : int, optional
        Local worker processes: None all cores, 1 this process (at most 4 per core).
    scheduler : dask.distributed.Client or str, optional
        A Dask client or scheduler address; then ``workers`` is ignored. An address that does not answer
        within ``scheduler_timeout`` seconds is an error.
    scheduler_timeout : float
        Seconds to wait for the scheduler.
    checkpoint : str or path, optional
        A folder; every finished point is saved there at once.
    resume : bool
        Continue the interrupted sweep in ``checkpoint`` (the same inputs are required and checked).
    progress : bool
        Show a progress bar for a sweep longer than 2 s.

    Returns
    -------
    Sweep
        One result per (grid point, direction, initial condition); ``to_frame()`` gives the table. Results are
        bit-identical however the sweep ran (serial, pool, Dask, resumed). A diverging point is labelled
        "diverged", never raised.

    Raises
    ------
    InputError
        For any input outside what is allowed above (the message names it), a sweep above 1e7 points or a
        checkpoint of another sweep.

    Examples
    --------
    >>> import numpy as np, nldyn
    >>> from nldyn.models import duffing
    >>> sw = nldyn.sweep(duffing(), "gamma", np.linspace(0.2, 0.4, 3), transient=5, periods=10,
    ...                  workers=1, progress=False)
    >>> sw.to_frame()[["gamma", "label"]].shape
    (3, 2)
    """
    settings = run_settings(settings, transient=transient, periods=periods, steps_per_period=steps_per_period,
                            dt=dt, section=section, numerics=numerics, observable=observable)
    progress = flag("progress", progress)
    spec = make_spec(system, param, values, param2, values2, params, direction, seeding, initial_conditions, ic_box,
                     settings, _analysis(analyse, verify, refine), coordinate)
    chains = spec.chains()
    tasks = [t for chain in chains for t in chain]
    store, done = _open_checkpoint(spec, chains, checkpoint, resume)
    start = time.perf_counter()
    try:
        executor = make_executor(workers, scheduler, scheduler_timeout, tasks=len(chains) - _finished(chains, done))
    except BaseException:
        if store is not None:
            store.close(unused=True)  # nothing computed: the next run starts afresh
        raise
    try:
        job = Job(spec, chains)
        if not isinstance(executor, SerialExecutor):
            check_picklable(system, spec.analysis)
        if len(done) < len(tasks):
            prepare_kernels(job, executor.workers)  # once here: forked workers inherit it, Dask's load it
        record = (lambda _, task, res: store.save(task.index, res, point_inputs(task))) if store is not None else None
        results = run_jobs([job], [done], executor, record, progress, desc=f"sweep {system.name}")[0]
    except BaseException:  # Ctrl-C included: finished points are already in the checkpoint
        executor.close(wait=False)
        raise
    finally:
        if store is not None:
            store.close()
    executor.close()
    meta = {"nldyn_version": __version__, "seed": spec.numerics.seed, "where": executor.where,
            "wall_time_s": time.perf_counter() - start, "points_computed": len(tasks) - len(done),
            "points_from_checkpoint": len(done)}
    return build_sweep(spec, tasks, results, meta)


def point_inputs(task) -> dict:
    """What identifies a sweep point in its checkpoint file: chain, position, direction, initial condition and
    the parameter values (floats by repr)."""
    return {"chain": task.chain, "step": task.position, "direction": task.direction, "ic": task.ic,
            "values": {k: repr(float(v)) for k, v in task.values}}


def _finished(chains, done: dict) -> int:
    """Chains whose every point is already in the checkpoint."""
    return sum(all(t.index in done for t in chain) for chain in chains)


def _analysis(analyse: Callable | None, verify: bool, refine: bool = True) -> Callable:
    """The analysis a sweep runs: ``analyse``, or classify (verified with ``verify=True``, without the Newton
    check of its periodic readings with ``refine=False``)."""
    verify, refine = flag("verify", verify), flag("refine", refine)
    for name, changed in (("verify=True", verify), ("refine=False", not refine)):
        if changed and analyse is not None:
            raise InputError(f"{name} is an option of the default classification; with another analysis bind "
                             "its own options with functools.partial")
    if analyse is None:
        if not verify and refine:
            return SWEEP_CLASSIFY
        return functools.partial(classify, evidence=False, verify=verify, refine=refine)
    return analyse


def _open_checkpoint(spec: SweepSpec, chains, checkpoint, resume) -> tuple[Checkpoint | None, dict]:
    """The checkpoint store (or None) and the points it already holds."""
    check_resume(checkpoint, resume, "sweep")
    if checkpoint is None:
        return None, {}
    store = Checkpoint(checkpoint, spec.fingerprint(), spec.digest(), resume, spec.result_type, spec.system,
                       spec.numerics.execution.memory_budget_mb)
    by_index = {t.index: t for chain in chains for t in chain}
    done = store.load(len(by_index), lambda i: point_inputs(by_index[i]))  # releases the lock if it raises
    try:
        _check_prefixes(chains, done, checkpoint)
    except BaseException:
        store.close()
        raise
    return store, done


SWEEP_CLASSIFY = functools.partial(classify, evidence=False)
"""The default analysis of a sweep: :func:`nldyn.classify` without its figure evidence."""


def make_spec(system, param, values, param2, values2, params, direction, seeding, initial_conditions, ic_box,
              settings: RunSettings, analyse: Callable, coordinate: int | str | None = None) -> SweepSpec:
    """The validated :class:`SweepSpec` of a sweep (every argument as :func:`sweep` takes it)."""
    check_system(system, settings.numerics)
    check_analysis(analyse)  # the rules that can be checked before any work
    _check_column_names(system, analyse)
    choice("direction", direction, DIRECTIONS)
    choice("seeding", seeding, SEEDINGS)
    if seeding == "fixed" and direction != "up":
        raise InputError(f"direction = {direction!r} needs seeding='continue' (with a fixed initial condition "
                         "the order of the points does not matter)")
    if seeding == "continue" and "final_state" not in {f.name for f in dataclasses.fields(result_type(analyse))}:
        raise InputError(f"analysis {analysis_name(analyse)}: its result type {result_type(analyse).__name__} has no "
                         "final_state, the state a continued sweep starts each point from; allowed: "
                         "seeding='fixed', or a final_state field in the result")
    _check_swept_names(system, (param, param2))
    axes = [make_axis(system, param, values)]
    if (param2 is None) != (values2 is None):
        raise InputError("a 2-D map needs both param2 and values2")
    if param2 is not None:
        if param2 == param:
            raise InputError(f"param2 = {param2!r} is the same parameter as param")
        axes.append(make_axis(system, param2, values2))
    states = initial_states(system, initial_conditions, ic_box, settings.numerics.seed)
    points = math.prod(a.size for a in axes) * (2 if direction == "both" else 1) * states.shape[0]
    if points > MAX_SWEEP_POINTS:
        raise InputError(f"the sweep has {points} points (grid x directions x initial conditions); allowed: at most "
                         f"{MAX_SWEEP_POINTS} (split it into several sweeps)")
    observed = system.observable_index(settings.observable)
    coordinate = observed if coordinate is None else system.state_index(coordinate, "coordinate")
    check_return_map(settings)
    if settings.u0 is not None:
        raise InputError("settings.u0 is each point's seed in a sweep; give initial_conditions= instead")
    base = system.coerce(params)
    for a in axes:  # every grid corner is valid with the base parameters (derived quantities included)
        for v in (a.values[0], a.values[-1]):
            system.params(base, **{a.name: v})
    return SweepSpec(system, base, tuple(axes), direction, seeding, states, settings, analyse, coordinate)


MAX_SWEEP_POINTS = 10_000_000
"""The most points one sweep takes (each keeps a result in memory)."""

BOOKKEEPING = ("index", "direction", "ic", "chain", "step", "seeded_from", "attractor", "coexisting", "hysteresis")
"""The columns a sweep adds to every result row (and ``initial_<state>``, ``final_<state>``)."""


def _reserved(system: ForcedSystem) -> set[str]:
    """The sweep's own column names for ``system``: BOOKKEEPING, ``initial_<state>`` and ``final_<state>``."""
    return set(BOOKKEEPING) | {f"{w}_{s}" for w in ("initial", "final") for s in system.state_names}


def _check_swept_names(system: ForcedSystem, names) -> None:
    """A swept parameter is a column of the frame: it must not be named like one of the sweep's own columns
    (``index``, ``final_x``, ...), which would overwrite its values (or they its)."""
    own = _reserved(system)
    clash = sorted(n for n in names if isinstance(n, str) and n in own)
    if clash:
        raise InputError(f"parameter(s) {clash} of {system.name!r} cannot be swept: the sweep's frame has columns of "
                         f"that name (reserved: {', '.join(BOOKKEEPING)}, initial_<state>, final_<state>); rename the "
                         "parameter")


def _check_column_names(system: ForcedSystem, analyse: Callable) -> None:
    """A result column must not share its name with a parameter (the swept values would be overwritten)
    or with the sweep's own columns."""
    taken = _reserved(system) | set(system.defaults)
    clash = sorted(column_names(result_type(analyse)) & taken)
    if clash:
        raise InputError(f"the columns {clash} of the analysis' result have the names of parameters of "
                         f"{system.name!r} or of the sweep's own columns; rename them (reserved: "
                         f"{', '.join(BOOKKEEPING)}, initial_<state>, final_<state>, the parameter names)")


def check_forced(system, numerics, why: str) -> None:
    """``system`` a forced (not autonomous) ForcedSystem and ``numerics`` a Numerics, or InputError."""
    check_system(system, numerics)
    if system.autonomous:
        raise InputError(f"system {system.name!r} is autonomous; {why}")


def check_picklable(system: ForcedSystem, analysis: Callable | None = None) -> None:
    """InputError unless ``system`` (and ``analysis``) can be sent to worker processes. A system's lambdas,
    closures and script functions travel by value (cloudpickle, nldyn/_importable.py); what they refer to
    must be picklable too. The analysis travels by name (protocol rule 7)."""
    import pickle

    remedies = {"system": "everything its functions refer to must be picklable (lambdas, closures and functions "
                          "of a script travel by value; open files, locks or connections cannot)",
                "analysis": "define it at module level of an importable module (no lambdas or closures), or a "
                            "functools.partial of such a function"}
    for kind, what, obj in (("system", f"system {system.name!r}", system), ("analysis", f"analysis {analysis!r}",
                                                                           analysis)):
        if obj is None:
            continue
        try:
            pickle.dumps(obj)
        except Exception as exc:  # noqa: BLE001 - any pickling failure has the same remedy
            raise InputError(f"{what} cannot be sent to worker processes ({type(exc).__name__}: {exc}); "
                             f"{remedies[kind]}; or run with workers=1") from None


def _check_prefixes(chains, done: dict, folder) -> None:
    """Finished points of a continuation chain must be its first ones (one point in flight per chain)."""
    for chain in chains:
        flags = [t.index in done for t in chain]
        if any(flags[k] and not flags[k - 1] for k in range(1, len(flags))):
            raise InputError(f"checkpoint {str(folder)!r} has a gap inside continuation chain {chain[0].chain} (a "
                             "point file missing before finished ones: deleted, or not written by this sweep); "
                             "delete the chain's later point files to recompute them, or the folder")
