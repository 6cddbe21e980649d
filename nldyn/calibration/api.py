"""``nldyn.calibrate``: which values of what a model leaves unstated reproduce a published table best?

The generic core of calibration (it never imports a model): a reading is a set of parameter overrides;
each is scored by a fixed-seeding sweep of ``param`` over named grids against a ``target`` callable
(:mod:`nldyn.calibration.evaluate`); the search (``nldyn.calibration.search``) screens the space with
a Sobol design crossed with the choices, then refines the best candidates by pattern search; the best
readings are re-scored on held-out grids the search never saw. Points run through the sweep machinery
(process pool or Dask, one executor for the whole calibration) and are checkpointed point by point
(:mod:`nldyn.calibration.journal`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import time
from collections.abc import Callable, Mapping

import pandas as pd

from .._inputs import flag, is_integer, is_number, positive_int, shown
from .._version import __version__
from ..errors import InputError
from ..numerics import DEFAULT_NUMERICS, Numerics
from ..sweeps.api import check_forced, check_picklable
from ..sweeps.checkpoint import check_resume
from ..sweeps.executors import SerialExecutor, make_executor
from ..system import ForcedSystem
from .evaluate import Evaluator, Probe, make_grids, probe_conflicts
from .journal import Journal
from .result import Calibration
from .search import SEARCH_VERSION, Strategy, search
from .space import make_space

DEFAULT_STRATEGY = Strategy()

CALIBRATION_NUMERICS = DEFAULT_NUMERICS.replace(twin_exponent=False)
"""The default numerics of a calibration: the defaults without the twin exponent. The twin only
cross-checks the tangent exponent (the label is decided on the tangent exponent when the system has a
Jacobian, and on the twin when it has none, which stays on), and without it a point costs about half."""


MAX_BUDGET = 1_000_000
"""The largest budget accepted (a million readings is weeks of computing on a workstation)."""


def _check_common(system, param, target, numerics, options, progress) -> None:
    check_forced(system, numerics, "calibration sweeps a forced system")
    flag("progress", progress)
    if not isinstance(param, str):
        raise InputError(f"param = {param!r}; allowed: the name of the swept parameter")
    system.parameter(param)
    if not callable(target):
        raise InputError(f"target = {target!r}; allowed: a callable that scores a sweep frame")
    unknown = set(options) - {"transient", "periods", "steps_per_period"}
    if unknown:
        raise InputError(f"unknown options {sorted(unknown)}; allowed: transient, periods, steps_per_period")


@contextlib.contextmanager
def _session(system, workers, scheduler, scheduler_timeout, checkpoint, resume, fingerprint):
    """An executor (and a journal if ``checkpoint``), closed on exit whatever happens."""
    check_resume(checkpoint, resume, "calibration")
    executor = make_executor(workers, scheduler, scheduler_timeout)  # bad workers or scheduler: nothing on disk yet
    journal, ok = None, False
    try:
        if not isinstance(executor, SerialExecutor):
            check_picklable(system)
        journal = Journal(checkpoint, fingerprint, resume) if checkpoint is not None else None
        yield executor, journal
        ok = True
    finally:
        executor.close(wait=ok)
        if journal is not None:
            journal.close()


def calibrate(
    system: ForcedSystem,
    space: Mapping,
    target: Callable,
    values,
    *,
    param: str = "Omega",
    params=None,
    budget: int = 200,
    holdout=None,
    holdout_top: int = 5,
    strategy: Strategy = DEFAULT_STRATEGY,
    overfit_margin: float = 0.10,
    numerics: Numerics = CALIBRATION_NUMERICS,
    workers: int | None = None,
    scheduler=None,
    scheduler_timeout: float = 10.0,
    checkpoint=None,
    resume: bool = False,
    seed: int = 0,
    progress: bool = True,
    **options,
) -> Calibration:
    """Search ``space`` for the reading of ``system`` whose sweeps of ``param`` agree best with ``target``.

    Parameters
    ----------
    system : ForcedSystem
        The model; readings override its parameters (on top of ``params``).
    space : mapping
        Parameter name -> :class:`nldyn.Range` ``(low, high, log=False)`` (continuous; ``log=True`` for
        ranges spanning decades) or a sequence of values (a finite set of choices, e.g. reading switches).
    target : callable
        ``target(frame) -> float`` or a mapping with ``"score"`` and other named numbers; ``frame`` is the
        sweep frame of one grid (:meth:`nldyn.Sweep.to_frame`). Higher is better.
    values : array (n,) or mapping name -> array or Probe
        The search grid(s) of ``param``; each grid is scored separately and the score is their mean. A
        :class:`~nldyn.calibration.evaluate.Probe` is a grid of another parameter (at fixed values of others)
        with its own analysis and target: a published figure's claims scored beside a table.
    param : str
        The swept parameter.
    budget : int
        Readings evaluated by the search (screening and refinement); at least the number of combinations of
        the choices.
    holdout : array or mapping name -> array, optional
        Grids the search never sees: the ``holdout_top`` best readings are scored on them, and the best of
        those is ``best``.
    strategy : Strategy
        Screening share, number of refined candidates, pattern-search steps (``nldyn.calibration.search``).
    overfit_margin : float
        ``overfit`` is set when the best held-out score is more than this below its search score on the array
        grids (a probe has no held-out counterpart, so it stays out of the comparison).
    numerics : Numerics
        Default ``CALIBRATION_NUMERICS`` (no twin exponent; labels unchanged).
    workers, scheduler, scheduler_timeout
        As in :func:`nldyn.sweep`: local processes, or a Dask scheduler.
    checkpoint : path, optional
        A folder; every finished point is journalled there at once. ``resume=True`` continues an interrupted
        (or smaller) calibration and recomputes nothing that is there.
    seed : int
        Seed of the scrambled Sobol design. Same inputs and seed, same result, whatever runs it.
    **options
        ``transient``, ``periods``, ``steps_per_period``, passed to :func:`nldyn.classify`.

    Returns
    -------
    Calibration
        Every reading with its scores (:meth:`Calibration.to_frame`), ``best``, its search and held-out
        scores, and the overfitting flag.

    Raises
    ------
    InputError
        For a bad ``space``, ``target``, grid, budget or execution option, naming the input.

    Examples
    --------
    Which damping makes the Duffing oscillator's response period-1 at both forcing amplitudes (a toy target: the
    share of period-1 labels)?

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> fast = nldyn.DEFAULT_NUMERICS.replace(measure_periods=40, transient_max_periods=200, twin_exponent=False)
    >>> cal = nldyn.calibrate(duffing(), {"delta": nldyn.Range(0.1, 0.5)},
    ...                       lambda frame: float((frame["period"].fillna(0) == 1).mean()), [0.1, 0.2], param="gamma",
    ...                       budget=4, workers=1, progress=False, numerics=fast)
    >>> len(cal.records), cal.search_score
    (4, 1.0)
    """
    _check_common(system, param, target, numerics, options, progress)
    sp, grids, held, budget, holdout_top, seed = _checked(system, space, param, values, holdout, budget, holdout_top,
                                                          seed, strategy, overfit_margin)
    base = system.coerce(params)
    fingerprint = calibration_fingerprint(system, base, param, sp.describe(), grids, held, numerics, options, seed,
                                          strategy, target)
    start = time.perf_counter()
    with _session(system, workers, scheduler, scheduler_timeout, checkpoint, resume, fingerprint) as (ex, journal):
        ev = Evaluator(system, param, base, target, grids, numerics, options, ex, journal, progress)
        rounds = {"n": 0}

        def evaluate(readings, stage):
            rounds["n"] += 1
            desc = f"calibrate {stage} batch {rounds['n']} ({len(readings)} readings)"
            return ev.evaluate(readings, desc)[0]

        steps = search(sp, evaluate, budget, seed, strategy)
        records = [{"reading": n, "stage": s.stage, "candidate": s.candidate, "round": s.round, **s.reading,
                    **s.result} for n, s in enumerate(steps)]
        chosen, frames, hold_ev = _holdout(records, sp.names, held, holdout_top, ev)
        where = ex.where
    best = max(chosen, key=lambda r: (_finite(r.get("holdout score", math.nan)), _finite(r["score"]), -r["reading"]))
    hscore = best.get("holdout score", math.nan)
    return Calibration(
        system=system.name, param=param, space=sp, grids=grids, holdout_grids=held, records=tuple(records),
        best={k: best[k] for k in sp.names}, best_reading=best["reading"], search_score=best["score"],
        holdout_score=hscore, holdout={g: best.get(f"score [holdout {g}]", math.nan) for g in held},
        overfit=is_overfit(best, grids, hscore, overfit_margin), overfit_margin=overfit_margin,
        holdout_frames=frames,
        meta={"nldyn_version": __version__, "budget": budget, "seed": seed, "where": where, "evaluated": len(records),
              "wall_time_s": time.perf_counter() - start, "points_computed": ev.computed + hold_ev.computed,
              "points_from_checkpoint": ev.reused + hold_ev.reused, "fingerprint": fingerprint},
    )



def _checked(system, space, param, values, holdout, budget, holdout_top, seed, strategy, overfit_margin):
    """The validated search space, grids, held-out grids, budget, held-out count and seed of a calibration."""
    sp = make_space(system, space, param)
    grids = make_grids(system, param, values, "values")
    held = make_grids(system, param, holdout, "holdout") if holdout is not None else {}
    clash = sorted(g for g in grids if g.startswith("holdout "))
    if clash:
        raise InputError(f"search grid names {clash} start with 'holdout ', which names the held-out grids' columns")
    fixed = probe_conflicts({**grids, **held}, sp.names)
    if fixed:
        raise InputError(f"the space's parameters {fixed} are swept or fixed by a probe grid; a reading may not change "
                         "what a probe holds fixed")
    combos = len(sp.combinations())
    if not is_integer(budget) or not combos <= int(budget) <= MAX_BUDGET:
        raise InputError(f"budget = {shown(budget)}; allowed: an integer in [{combos}, {MAX_BUDGET}] (at least one "
                         f"reading for each of the space's {combos} combinations of discrete choices)")
    budget = int(budget)
    holdout_top = positive_int("holdout_top", holdout_top, 1)
    seed = positive_int("seed", seed, 0)
    if not isinstance(strategy, Strategy):
        raise InputError(f"strategy must be a nldyn.calibration.Strategy, got {type(strategy).__name__}")
    if not is_number(overfit_margin) or not 0 <= overfit_margin <= 1:
        raise InputError(f"overfit_margin = {overfit_margin!r}; allowed: a number in [0, 1]")
    return sp, grids, held, budget, holdout_top, seed

def array_grid_score(row: Mapping, grids: Mapping) -> float:
    """The mean of a reading's scores on the array grids of ``grids`` (its probes left out): what its held-out score
    on other arrays of the same parameter is compared with."""
    scores = [row[f"score [{g}]"] for g, v in grids.items() if not isinstance(v, Probe)]
    return float(sum(scores) / len(scores)) if scores else math.nan


def is_overfit(row: Mapping, grids: Mapping, holdout_score: float, margin: float) -> bool:
    """Whether ``holdout_score`` is finite and more than ``margin`` below the reading's array-grid score."""
    return bool(math.isfinite(holdout_score) and holdout_score < array_grid_score(row, grids) - margin)


def _finite(x: float) -> float:
    return x if math.isfinite(x) else -math.inf


def _holdout(records: list[dict], names, held: dict, top: int, ev: Evaluator) -> tuple[list[dict], dict, Evaluator]:
    """Score the ``top`` best readings of the search on the held-out grids (in place: columns ``holdout
    score`` and ``<entry> [holdout <grid>]``). Returns the readings to choose from, their frames and the
    evaluator used."""
    ranked = sorted((r for r in records if math.isfinite(r["score"])), key=lambda r: (-r["score"], r["reading"]))
    if not ranked:
        invalid = [r["status"] for r in records if r["status"] != "ok"]
        why = (f"every reading is invalid, e.g. {invalid[0]!r}" if len(invalid) == len(records) else
               "the target returned a non-finite score for every reading that could be evaluated")
        raise InputError(f"no reading has a finite score: {why}")
    chosen = ranked[:top] if held else ranked[:1]
    hold = Evaluator(ev.system, ev.param, ev.base, ev.target, held, ev.numerics, ev.options, ev.executor, ev.journal,
                     ev.progress, ev.compiled)
    if not held:
        return chosen, {}, hold
    readings = [{k: r[k] for k in names} for r in chosen]
    results, frames = hold.evaluate(readings, f"calibrate held-out grids ({len(chosen)} readings)")
    out = {}
    for r, res, fr in zip(chosen, results, frames):
        r["holdout score"] = res["score"]
        r.update({k.replace(" [", " [holdout ", 1): v for k, v in res.items() if " [" in k})
        out[r["reading"]] = fr
    return chosen, out, hold


GRID_DIGITS = 9
"""Significant digits of the grid values in a calibration's fingerprint. A grid made by np.geomspace differs in the
last bit between CPUs (numpy's vectorised log and exp for AVX-512 and for AVX2 round differently), so the exact
values would make a stored calibration stale on another machine; 9 digits tell any two grids apart that differ by
more than rounding."""


def calibration_fingerprint(system, base, param, space, grids, held, numerics, options, seed, strategy, target) -> dict:
    """Every input of a calibration that changes its result, but the budget (JSON-able; floats by repr, grid values
    to GRID_DIGITS significant digits)."""
    def grid(values):
        if isinstance(values, Probe):
            return values.describe()
        return [f"{float(x):.{GRID_DIGITS}g}" for x in values]

    return {
        "system": system.name, "system_description": system.description, "param": param,
        "params": {k: repr(float(v)) for k, v in base.items()}, "space": space,
        "grids": {k: grid(v) for k, v in grids.items()},
        "holdout": {k: grid(v) for k, v in held.items()},
        "numerics": numerics.fingerprint(), "options": {k: repr(v) for k, v in options.items()},
        "seed": seed, "strategy": repr(strategy), "search_version": SEARCH_VERSION,
        "target": getattr(target, "__qualname__", repr(target)),
    }


def fingerprint_digest(fingerprint: dict) -> str:
    """A short digest of a calibration's fingerprint (every input but the budget)."""
    return hashlib.sha256(json.dumps(fingerprint, sort_keys=True).encode()).hexdigest()[:20]


def score_readings(system: ForcedSystem, readings: list[Mapping], target: Callable, values, *, param: str = "Omega",
                   params=None, numerics: Numerics = CALIBRATION_NUMERICS, workers=None, scheduler=None,
                   scheduler_timeout: float = 10.0, checkpoint=None, resume: bool = False, progress: bool = True,
                   desc: str = "score readings", **options) -> tuple[pd.DataFrame, list[dict]]:
    """Score given readings on given grids, as :func:`calibrate` scores each of its readings.

    Returns a frame with one row per reading (its values, ``score``, the target's entries per grid,
    ``labels``, ``status``) and, per reading, its sweep frames by grid name. Sensitivity maps are
    :func:`score_readings` over a product of two parameters' values.
    """
    _check_common(system, param, target, numerics, options, progress)
    if not isinstance(readings, (list, tuple)) or not readings or not all(isinstance(r, Mapping) for r in readings):
        raise InputError("readings must be a non-empty list of mappings parameter name -> value")
    for r in readings:
        for k, v in r.items():
            if not isinstance(k, str) or k == param:
                raise InputError(f"reading key {k!r}; allowed: a parameter name of {system.name!r} other than "
                                 f"{param!r}")
            system.parameter(k).check(v)
    grids = make_grids(system, param, values, "values")
    fixed = probe_conflicts(grids, {k for r in readings for k in r})
    if fixed:
        raise InputError(f"readings set {fixed}, which a probe grid sweeps or fixes")
    base = system.coerce(params)
    fingerprint = calibration_fingerprint(system, base, param, "given readings", grids, {}, numerics, options, 0, None,
                                          target)
    with _session(system, workers, scheduler, scheduler_timeout, checkpoint, resume, fingerprint) as (ex, journal):
        ev = Evaluator(system, param, base, target, grids, numerics, options, ex, journal, progress)
        results, frames = ev.evaluate([dict(r) for r in readings], desc)
    return pd.DataFrame([{**dict(r), **res} for r, res in zip(readings, results)]), frames
