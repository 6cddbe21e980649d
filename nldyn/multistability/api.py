"""``nldyn.basins`` and ``nldyn.basin_fractions``: which start ends on which attractor, on a grid or from random
starts, with the attractors found on the way (docs/basins.md).

How (one computation serves both): the starts at the centres of equal blocks of the region are classified in full
(:func:`nldyn.classify`, with Newton refinement); their attractors, grouped with ``same_attractor``, are the
catalogue. Every other start is then iterated on the map and stopped as soon as its section points stay inside
one attractor's capture radius (nldyn/multistability/tracking.py). Starts no attractor captured within
``numerics.basin_max_periods`` map steps go to another round: a few of them are classified in full, new
attractors join the catalogue, and the rest are tracked again from where they stopped. After the last round, or
a round that found nothing new, each start still undecided is classified in full. Each stage's tasks are
independent of one another, so the labels are the same to the bit serially, on a pool, on Dask and resumed.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping

import numpy as np

from .._inputs import component, flag, positive_int, real_array
from .._version import __version__
from ..analysis.deciding.regimes import Regime
from ..analysis.running.engine import make_run
from ..errors import InputError
from ..numerics import Numerics
from ..params import ParamVector
from ..settings import RunSettings, run_settings
from ..sweeps.api import check_picklable
from ..sweeps.checkpoint import check_resume
from ..sweeps.executors import SerialExecutor, make_executor
from ..sweeps.result import system_units
from ..sweeps.runner import in_lanes
from ..system import ForcedSystem, check_system
from .catalogue import DIVERGED, UNDECIDED, Catalogue, attractor_points
from .result import Basins, Fractions, grid_starts
from .stages import STAGE_TYPES, Stages, claim_folder, classify_start, states_fingerprint
from .tracking import track_block

MAX_STARTS = 4_000_000
"""The most starts one basin computation takes (each keeps a label, a step count and a state in memory)."""
MAX_BLOCK = 128
"""Most starts in one tracking task (fewer for small grids, so that every worker gets work)."""
BASIN_FIELDS = ("basin_discovery_per_axis", "basin_capture_tol", "basin_confirm_cycles", "basin_cloud_tol",
                "basin_cloud_hits", "basin_max_periods", "basin_rounds")
"""The numerics a basin computation reads beyond those of classify (they enter every stage's checkpoint digest)."""


def basins(system: ForcedSystem, params: ParamVector | Mapping | None = None, grid=None, *,
           base_state=None, settings: RunSettings | None = None, transient: int | str = "auto",
           periods: int | None = None, steps_per_period: int | None = None, dt: float | None = None, section=None,
           numerics: Numerics | None = None, workers: int | None = None, scheduler=None,
           scheduler_timeout: float = 10.0, checkpoint=None, resume: bool = False, progress: bool = True) -> Basins:
    """The basins of attraction of ``system`` at one parameter point on a grid of starts.

    Parameters
    ----------
    system : ForcedSystem
        Forced (its stroboscopic map, one step per forcing period), autonomous (its return map to ``section``,
        which must then be given: every start must be read on the same plane) or a discrete map.
    params : ParamVector or mapping, optional
        The parameter point (default: the system's defaults).
    grid : mapping or sequence of (component, values)
        The grid: for each of 1 to dim state components (a name or an index), its values, a 1-D sequence of at
        least 2 strictly increasing finite numbers in the component's unit, e.g. ``{"u": np.linspace(-1, 1, 200),
        "v": np.linspace(-1, 1, 200)}``.
    base_state : sequence of float, shape (dim,), optional
        The other components of every start (default: the system's initial state).
    settings : RunSettings, optional
        Or the keywords ``transient``, ``periods``, ``steps_per_period``, ``dt``, ``section`` and ``numerics``
        (see :class:`~nldyn.RunSettings`): how starts are classified in full, and the step of the map. The
        ``basin_*`` numerics set the tracking (``print(nldyn.DEFAULT_NUMERICS)``; docs/basins.md).
    workers, scheduler, scheduler_timeout : as for :func:`nldyn.sweep`
        Local worker processes (None: all cores, 1: this process) or a Dask client or address.
    checkpoint : str or path, optional
        A folder: every finished task of every stage is saved there at once (one sub-folder per stage).
    resume : bool
        Go on with the interrupted computation in ``checkpoint`` (the same inputs are required and checked).
    progress : bool
        Progress bars for stages longer than 2 s.

    Returns
    -------
    Basins
        ``labels`` (an attractor id per start, -1 diverged, -2 undecided), the attractors with their
        classifications, ``fractions``, ``entropy()``, ``uncertainty_exponent()``, ``to_frame()``.

    Raises
    ------
    InputError
        For any input outside what is allowed above (the message names it).

    Examples
    --------
    The symmetric double well x'' + 0.3 x' - x + x^3 = 0 (Duffing with gamma = 0) has two attractors, x = -1 and
    x = 1, with basins that are mirror images of each other:

    >>> import numpy as np, nldyn
    >>> from nldyn.models import duffing
    >>> axis = np.linspace(-2, 2, 8)
    >>> b = nldyn.basins(duffing(), {"gamma": 0.0}, {"x": axis, "v": axis}, workers=1, progress=False)
    >>> len(b.attractors), sorted(round(float(a.points[0, 0]), 6) for a in b.attractors)
    (2, [-1.0, 1.0])
    >>> bool(np.array_equal(b.labels == 0, (b.labels == 1)[::-1, ::-1]))  # mirror images
    True
    """
    settings, params = _setup(system, params, settings, transient, periods, steps_per_period, dt, section, numerics)
    names, axes = _grid(system, grid)
    base = _base_state(system, base_state)
    grid_of_starts = grid_starts(axes, names, base, system.state_names)
    shape = grid_of_starts.shape[:-1]
    starts = grid_of_starts.reshape(-1, system.dim)
    seeds = _block_centres(shape, settings.numerics.basin_discovery_per_axis)
    fingerprint = {"kind": "basins grid", "components": list(names), "base_state": [repr(float(x)) for x in base],
                   "axes": [[repr(float(v)) for v in a] for a in axes]}
    out = _compute(system, params, settings, starts, seeds, fingerprint, workers, scheduler, scheduler_timeout,
                   checkpoint, resume, progress)
    return Basins(system.name, params, names, system.state_names, out["attractors"], out["labels"].reshape(shape),
                  out["steps"].reshape(shape), out["classified"].reshape(shape), out["period_unit"], out["meta"],
                  system_units(system), axes=axes, base_state=base)


def basin_fractions(system: ForcedSystem, params: ParamVector | Mapping | None = None, box=None, n: int = 1000, *,
                    base_state=None, settings: RunSettings | None = None, transient: int | str = "auto",
                    periods: int | None = None, steps_per_period: int | None = None, dt: float | None = None,
                    section=None, numerics: Numerics | None = None, workers: int | None = None, scheduler=None,
                    scheduler_timeout: float = 10.0, checkpoint=None, resume: bool = False,
                    progress: bool = True) -> Fractions:
    """The fraction of starts that end on each attractor, from ``n`` starts drawn uniformly in ``box``.

    Cheaper than a grid in more than two dimensions: the error of a fraction f is sqrt(f (1 - f) / n) whatever the
    dimension (the result gives it, and a Wilson 95 % interval).

    Parameters
    ----------
    system, params, base_state, settings, ... : as for :func:`basins`
    box : mapping
        Component (name or index) -> (low, high), finite, low < high: the region the starts are drawn from (the
        other components are those of ``base_state``).
    n : int
        Number of starts (at least 2), drawn with ``numerics.seed``.

    Returns
    -------
    Fractions
        ``fractions``, ``to_frame()`` (one row per outcome, with the error and the interval), the attractors and
        every start's label (``samples_frame()``).

    Raises
    ------
    InputError
        For any input outside what is allowed above (the message names it).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> f = nldyn.basin_fractions(duffing(), {"gamma": 0.0}, {"x": (-2, 2), "v": (-2, 2)}, n=40, workers=1,
    ...                           progress=False)
    >>> round(float(f.to_frame()["fraction"].sum()), 12)
    1.0
    """
    settings, params = _setup(system, params, settings, transient, periods, steps_per_period, dt, section, numerics)
    n = positive_int("n", n, 2)
    if n > MAX_STARTS:
        raise InputError(f"n = {n}; allowed: at most {MAX_STARTS} starts")
    if not isinstance(box, Mapping) or not box:
        raise InputError(f"box = {box!r:.60}; allowed: a mapping component -> (low, high), e.g. {{'x': (-1, 1)}}")
    base = _base_state(system, base_state)
    bounds: dict[str, tuple[float, float]] = {}
    for which, interval in box.items():
        name = system.state_names[component("box component", which, system.state_names, f"of {system.name!r}")]
        lo_hi = _numbers(f"box[{which!r}]", interval, "(low, high), two finite numbers, low < high")
        if lo_hi.shape != (2,) or not np.all(np.isfinite(lo_hi)) or not lo_hi[0] < lo_hi[1] or name in bounds \
                or not math.isfinite(float(lo_hi[1]) - float(lo_hi[0])):
            raise InputError(f"box[{which!r}] = {interval!r:.60}; allowed: (low, high), two finite numbers, "
                             "low < high, each component once")
        bounds[name] = (float(lo_hi[0]), float(lo_hi[1]))
    rng = np.random.default_rng(settings.numerics.seed)
    starts = np.broadcast_to(base, (n, system.dim)).copy()
    for name, (lo, hi) in bounds.items():
        starts[:, system.state_names.index(name)] = rng.uniform(lo, hi, n)
    seeds = np.arange(min(n, settings.numerics.basin_discovery_per_axis ** len(bounds)))
    fingerprint = {"kind": "basin fractions", "box": {k: [repr(lo), repr(hi)] for k, (lo, hi) in bounds.items()},
                   "n": n, "base_state": [repr(float(x)) for x in base]}
    out = _compute(system, params, settings, starts, seeds, fingerprint, workers, scheduler, scheduler_timeout,
                   checkpoint, resume, progress)
    return Fractions(system.name, params, tuple(bounds), system.state_names, out["attractors"], out["labels"],
                     out["steps"], out["classified"], out["period_unit"], out["meta"], system_units(system),
                     starts=starts, box=bounds)


def _setup(system, params, settings, transient, periods, steps_per_period, dt, section, numerics):
    settings = run_settings(settings, transient=transient, periods=periods, steps_per_period=steps_per_period, dt=dt,
                            section=section, numerics=numerics)
    check_system(system, settings.numerics)
    if settings.u0 is not None:
        raise InputError("settings.u0 is every start's own state in a basin computation; give grid= (or box=) and "
                         "base_state= instead")
    if system.autonomous and settings.section is None:
        raise InputError(f"system {system.name!r} is autonomous: its basins are read on one return map, so give "
                         "section= (a Hyperplane or (normal, offset)); every start is then read on that plane")
    return settings, system.coerce(params)


def _grid(system: ForcedSystem, grid) -> tuple[tuple[str, ...], tuple[np.ndarray, ...]]:
    """The grid's component names and their values, validated."""
    allowed = ("a mapping (or a sequence of pairs) state component -> values, 1 to dim components, each at least 2 "
               "strictly increasing finite numbers")
    try:
        pairs = list(grid.items()) if isinstance(grid, Mapping) else [tuple(p) for p in grid]
        if not pairs or any(len(p) != 2 for p in pairs):
            raise TypeError
    except TypeError:
        raise InputError(f"grid = {grid!r:.80}; allowed: {allowed}") from None
    names, axes = [], []
    for which, values in pairs:
        name = system.state_names[component("grid component", which, system.state_names, f"of {system.name!r}")]
        if name in names:
            raise InputError(f"grid names component {name!r} twice; allowed: each component once")
        v = _numbers(f"grid[{which!r}]", values, allowed)
        with np.errstate(over="ignore", invalid="ignore"):
            steps = np.diff(v) if v.ndim == 1 else np.empty(0)
        fault = ("not a 1-D sequence" if v.ndim != 1 else "fewer than 2 values" if v.size < 2 else
                 "NaN or infinite values" if not np.all(np.isfinite(v)) else
                 "values not strictly increasing" if not np.all(steps > 0) else
                 "values too far apart (their differences overflow)" if not np.all(np.isfinite(steps)) else "")
        if fault:
            raise InputError(f"grid[{which!r}] (shape {v.shape}) has {fault}; allowed: at least 2 strictly increasing "
                             "finite numbers")
        names.append(name)
        axes.append(v)
    total = math.prod(a.size for a in axes)
    if total > MAX_STARTS:
        raise InputError(f"the grid has {total} starts; allowed: at most {MAX_STARTS}")
    return tuple(names), tuple(axes)


def _numbers(name: str, values, allowed: str) -> np.ndarray:
    """``values`` as a float array, refusing strings and booleans (which numpy would read as numbers)."""
    flat = values if isinstance(values, (str, bytes)) else np.ravel(np.asarray(values, dtype=object))
    if isinstance(flat, (str, bytes)) or any(isinstance(x, (bool, np.bool_, str, bytes)) for x in flat):
        raise InputError(f"{name} = {values!r:.60}; allowed: {allowed} (not strings or booleans)")
    try:
        return real_array(name, values, allowed)
    except InputError:
        raise
    except ValueError:
        raise InputError(f"{name} = {values!r:.60}; allowed: {allowed}") from None


def _base_state(system: ForcedSystem, base_state) -> np.ndarray:
    value = system.initial_state if base_state is None else base_state
    arr = real_array("base_state", value, f"{system.dim} finite numbers")
    if arr.shape != (system.dim,) or not np.all(np.isfinite(arr)):
        raise InputError(f"base_state = {base_state!r:.60}; allowed: {system.dim} finite numbers (the state "
                         f"{', '.join(system.state_names)})")
    return arr


def _block_centres(shape: tuple[int, ...], per_axis: int) -> np.ndarray:
    """Flat indices of the starts at the centres of per_axis equal blocks along each axis (fewer on short axes)."""
    picks = [np.unique(((np.arange(min(per_axis, n)) + 0.5) * n / min(per_axis, n)).astype(int)) for n in shape]
    mesh = np.meshgrid(*picks, indexing="ij")
    return np.ravel_multi_index([m.reshape(-1) for m in mesh], shape)


def _spread(indices: np.ndarray, most: int) -> np.ndarray:
    """At most ``most`` entries of ``indices``, evenly spaced (all of them if there are few)."""
    if indices.size <= most:
        return indices
    return indices[np.linspace(0, indices.size - 1, most).round().astype(int)]


def _tracks_in_lanes(numerics, block: int) -> bool:
    """Whether tracking runs its starts side by side in lanes: only when ``numerics.execution.lane_batch_lanes`` is
    set (not the CPU's default). Tracking advances each start a few map steps per kernel call, and the lane
    scheduler's cost per call outweighs the lanes' gain: 36 s against 15 s on the gear's 200 x 200 grid on an AVX2
    CPU (benchmarks/bench_basins.py, docs/performance.md "Basins of attraction")."""
    return bool(numerics.execution.lane_batch_lanes) and in_lanes(numerics, block)


def _label(c, catalogue: Catalogue, numerics) -> int:
    """The label a full classification gives its start: the attractor it is, or diverged / undecided."""
    if c.regime is Regime.DIVERGED:
        return DIVERGED
    found = catalogue.match(c, numerics)
    return UNDECIDED if found is None else found


def _compute(system, params, settings, starts, seeds, fingerprint, workers, scheduler, scheduler_timeout,
             checkpoint, resume, progress) -> dict:
    """The labels of ``starts`` (N, dim), discovery at the flat indices ``seeds``; see the module docstring."""
    numerics = settings.numerics
    check_resume(checkpoint, resume, "basin computation")
    flag("progress", progress)
    begin = time.perf_counter()
    n = starts.shape[0]
    block = min(MAX_BLOCK, max(8, -(-n // 64)))
    base_fp = {"nldyn_version": __version__, "system": system.name, "system_description": system.description,
               "params": {k: repr(float(v)) for k, v in params.items()},
               "settings": settings.fingerprint(system.autonomous),
               "basin_numerics": {f: repr(getattr(numerics, f)) for f in BASIN_FIELDS}, "block": block, **fingerprint}
    folder = claim_folder(checkpoint, base_fp, resume, "basins")
    period_unit = _warm_up(system, params, settings, starts[0])
    executor = make_executor(workers, scheduler, scheduler_timeout)
    try:
        if not isinstance(executor, SerialExecutor):
            check_picklable(system)
        stages = Stages(executor, folder, resume, base_fp, system, progress, numerics.execution.memory_budget_mb,
                        numerics.execution.points_in_flight_per_worker)
        out = _rounds(system, params, settings, starts, seeds, block, stages, executor.workers)
    except BaseException:
        executor.close(wait=False)
        raise
    executor.close()
    out["period_unit"] = period_unit
    defaults = system.coerce(None)
    out["meta"] = {"changed_params": [k for k in params if float(params[k]) != float(defaults[k])],
                   "nldyn_version": __version__, "where": executor.where, "wall_time_s": time.perf_counter() - begin,
                   "tasks_computed": stages.computed, "tasks_from_checkpoint": stages.reused,
                   "starts_classified": int(out["classified"].sum()), "rounds": out.pop("rounds")}
    return out


def _rounds(system, params, settings, starts, seeds, block, stages: Stages, workers: int) -> dict:
    numerics = settings.numerics
    n = starts.shape[0]
    labels = np.full(n, UNDECIDED, dtype=np.int64)
    steps = np.zeros(n, dtype=np.int64)
    classified = np.zeros(n, dtype=bool)
    position = starts.copy()  # where an undecided start goes on from
    ranges = np.ptp(starts, axis=0)
    if system.angles:
        ranges[list(system.angles)] = np.minimum(ranges[list(system.angles)], 2 * np.pi)
    catalogue = Catalogue((), system.angles, float(ranges.max()))
    pending = np.setdiff1d(np.arange(n), seeds)
    probe = np.asarray(seeds, dtype=np.int64)
    lanes = _tracks_in_lanes(numerics, block)
    rounds = 0
    for r in range(numerics.basin_rounds):
        rounds = r + 1
        found = _classify(system, params, settings, starts, probe, stages, f"round-{r}-classify")
        before = len(catalogue)
        catalogue = catalogue.extended([(c, starts[i], attractor_points(system, params, settings, c))
                                        for i, c in zip(probe, found)], r, numerics)
        for i, c in zip(probe, found):
            labels[i], classified[i] = _label(c, catalogue, numerics), True
        pending = np.setdiff1d(pending, probe)
        if pending.size == 0 or (r > 0 and len(catalogue) == before):
            break
        chunks = [pending[k:k + block] for k in range(0, pending.size, block)]
        tasks = [(system, params, settings, catalogue, position[c], lanes) for c in chunks]
        stage_fp = {"catalogue": _catalogue_fingerprint(catalogue), "starts": states_fingerprint(position[pending])}
        tracked = stages.run(f"round-{r}-track", track_block, tasks, stage_fp, STAGE_TYPES["track"],
                             weights=[c.size for c in chunks])
        for c, t in zip(chunks, tracked):
            labels[c] = t.labels
            steps[c] += t.steps
            position[c] = t.final
        pending = pending[labels[pending] == UNDECIDED]
        if pending.size == 0:
            break
        probe = _spread(pending, max(1, len(seeds)))
    if pending.size:
        found = _classify(system, params, settings, starts, pending, stages, "fallback-classify")
        catalogue = catalogue.extended([(c, starts[i], attractor_points(system, params, settings, c))
                                        for i, c in zip(pending, found)], rounds, numerics)
        for i, c in zip(pending, found):
            labels[i], classified[i] = _label(c, catalogue, numerics), True
    return {"attractors": catalogue.attractors, "labels": labels, "steps": steps, "classified": classified,
            "rounds": rounds}


def _classify(system, params, settings, starts, indices, stages: Stages, name: str) -> list:
    tasks = [(system, params, settings, starts[i]) for i in indices]
    return stages.run(name, classify_start, tasks, {"starts": states_fingerprint(starts[indices])},
                      STAGE_TYPES["classify"])


def _catalogue_fingerprint(catalogue: Catalogue) -> str:
    parts = [np.array([a.radius, a.needed], dtype=float) for a in catalogue.attractors]
    parts += [a.points.reshape(-1) for a in catalogue.attractors]
    return states_fingerprint(np.concatenate(parts) if parts else np.empty(0))


def _warm_up(system, params, settings, start) -> str:
    """Load the system's kernel in this process before workers are forked (they inherit it) and run one map step;
    returns what a step of the map is (its ``period_unit``)."""
    run = make_run(system, params, settings.replace(u0=start))
    run.advance_periods(1)
    return run.period_unit
