"""Pseudo-arclength continuation of periodic orbits in one parameter (:func:`continuation`), branch switching
at a period doubling (:func:`switch_branch`), and the :class:`Branch` they return.

The predictor-corrector and the location of the bifurcations (fold SN, branch point BP, period doubling PD,
Neimark-Sacker NS, with their test functions) are in ``nldyn.analysis.orbits.tracing``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..._inputs import shown
from ...errors import InputError
from ...integrator import positive_int
from ...numerics import Numerics
from ...params import ParamVector
from ...settings import RunSettings, check_return_map, run_settings
from ...system import ForcedSystem, check_system
from ..running.engine import make_run
from ..running.flowmap import FlowPeriodMap
from ..running.periodmap import PeriodMap
from ..signals.periodicity import difference, wrap
from .branch import Branch
from .orbit import CONVERGED
from .shooting import orbit_period, relative_residual, solve_orbit, steps_for_range, tolerance
from .tracing import KINDS, Bifurcation, Point, Tracer, has_room, norm, trace

__all__ = ["KINDS", "Bifurcation", "Branch", "continuation", "switch_branch"]


def _options(num: Numerics, ds, ds_min, ds_max, max_steps) -> tuple[float, float, float, int]:
    """The step options, each given or from ``num`` (the message says which)."""
    given = {"ds": ds, "ds_min": ds_min, "ds_max": ds_max}
    ds = tolerance("ds", ds, num.continuation_ds)
    ds_min = tolerance("ds_min", ds_min, num.continuation_ds_min)
    ds_max = tolerance("ds_max", ds_max, num.continuation_ds_max)
    if not ds_min <= ds <= ds_max:
        def name(key):
            return key if given[key] is not None else f"numerics continuation_{key}"

        raise InputError(f"{name('ds')} = {ds!r}; allowed: between {name('ds_min')} = {ds_min!r} and "
                         f"{name('ds_max')} = {ds_max!r}")
    return ds, ds_min, ds_max, positive_int("max_steps", max_steps)


def branch_result(smap, points: list[Point], found: list[Bifurcation], status: str, observable: int) -> Branch:
    system, d = smap.system, smap.system.dim
    xs = np.array([p.x for p in points]).reshape(-1, smap.size + 1)
    steps = np.linalg.norm(np.diff(xs, axis=0), axis=1)
    n_mu = d - (smap.size - d)
    if smap.size > d:  # a flow: the returns to its section (a forced orbit's image holds its section points)
        sections = [smap.section_points(p.x[:-1], p.x[-1]) for p in points]
    else:
        sections = [p.image.orbit for p in points]
    return Branch(
        system=system.name, params=smap.params, param=smap.param, period=smap.period,
        steps_per_period=smap.steps_per_period, observable=system.state_names[observable],
        state_names=tuple(system.state_names), status=status, values=xs[:, -1].copy(),
        states=wrap(xs[:, :d], smap.angles),
        multipliers=np.array([p.multipliers for p in points], dtype=complex).reshape(-1, n_mu),
        amplitude=np.array([p.image.extent[1, observable] - p.image.extent[0, observable] for p in points]),
        sections=wrap(np.array(sections).reshape(-1, smap.period, d), smap.angles),
        residual=np.array([p.residual for p in points]), arclength=np.concatenate([[0.0], np.cumsum(steps)]),
        bifurcations=tuple(found), period_unit=smap.period_unit,
        period_time=np.array([smap.time_of(p.x[:-1], p.x[-1]) for p in points]), section=smap.plane,
    )


def _checked_param(system: ForcedSystem, param) -> str:
    if not isinstance(param, str) or param not in system.parameter_names:
        raise InputError(f"param = {param!r}; allowed: one of {', '.join(system.parameter_names)}")
    spec = system.parameter(param)
    if spec.choices is not None or spec.integer:
        raise InputError(f"param = {param!r} takes {spec.allowed()}; continuation needs a parameter that varies "
                         "continuously")
    return param


def _checked_value(system: ForcedSystem, param: str, value, what: str) -> float:
    """``value`` of ``param`` validated against its range (an InputError naming ``what`` and the parameter)."""
    spec = system.parameter(param)
    try:
        return float(spec.check(value))
    except InputError as exc:
        raise InputError(f"{what} = {shown(value)}: {exc}") from None


def continuation(
    system: ForcedSystem,
    params: ParamVector | Mapping | None,
    param: str,
    start: float,
    stop: float,
    *,
    period: int = 1,
    u0=None,
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    max_steps: int = 500,
    tol: float | None = None,
    settings: RunSettings | None = None,
    transient: int | str = "auto",
    steps_per_period: int | None = None,
    numerics: Numerics | None = None,
    observable: int | str | None = None,
    dt: float | None = None,
    section=None,
) -> Branch:
    """Continue the period-``period`` orbit from ``param`` = start towards ``stop`` (pseudo-arclength).

    A forced system's orbits are fixed points of P^p; an autonomous flow's are solutions of its shooting function
    with the period an unknown and the Poincare phase condition through the previous point of the branch
    (``nldyn.analysis.running.flowmap``), so the branch follows the period too (``Branch.period_time``) and its
    bifurcations are read from the multipliers other than the trivial 1.

    Parameters
    ----------
    system : ForcedSystem
        A forced system, a discrete map or an autonomous flow.
    params : ParamVector, mapping or None
        The other parameters (None: the defaults).
    param : str
        The continuation parameter; ``start`` and ``stop`` are its first and target values.
    period : int
        p, in full excitation periods: the branch is of fixed points of P^p (a flow: orbits that return p times
        to the section the first one is found through).
    u0 : array_like (dim,), optional
        Where the first orbit is sought from: the settings' ``transient`` is integrated from it at ``start``
        (default "auto": until the response settles), then Newton runs.
    ds, ds_min, ds_max : float, optional
        First, smallest and largest arclength step in the norm of (state, parameter) (defaults: ``numerics``
        ``continuation_ds``, ``continuation_ds_min``, ``continuation_ds_max``).
    max_steps : int
        Most points on the branch.
    tol : float, optional
        Corrector tolerance on the relative residual (default ``numerics.newton_tol``).
    settings : RunSettings, optional
        Or ``transient``, ``steps_per_period`` (default: the largest the step rule asks for at ``start`` and
        ``stop``, kept along the branch), ``numerics``, ``observable`` (whose range is the amplitude), and for a
        flow ``dt`` (its RK4 step at the start; the steps per period are then kept along the branch, so the step
        follows the period) and ``section`` (default: the one ``classify`` places).

    Returns
    -------
    Branch
        With its bifurcations (fold SN, branch point BP, period doubling PD, Neimark-Sacker NS) located.
        A branch that cannot start (no converged orbit at ``start``) has no points and says why in ``status``.

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it), ``start`` = ``stop``, or a range without
        room for the parameter derivative.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> br = nldyn.continuation(duffing(), {"gamma": 0.1}, "gamma", 0.1, 0.2, transient=50)
    >>> float(br.values[-1]), bool(br.stable.all())
    (0.2, True)

    Rossler's limit cycle doubles its period at c = 2.83:

    >>> from nldyn.models import rossler
    >>> cyc = nldyn.continuation(rossler(), {"c": 2.5}, "c", 2.5, 3.0, transient=200.0)
    >>> [(b.kind, round(b.value, 3)) for b in cyc.bifurcations]
    [('PD', 2.832)]
    """
    check_system(system)
    param = _checked_param(system, param)
    start, stop = _checked_value(system, param, start, "start"), _checked_value(system, param, stop, "stop")
    if start == stop:
        raise InputError(f"start = stop = {start!r}; allowed: two different values of {param!r}")
    settings = run_settings(settings, u0=u0, transient=transient, steps_per_period=steps_per_period,
                            numerics=numerics, observable=observable, dt=dt, section=section)
    check_return_map(settings)
    num = settings.numerics
    ds, ds_min, ds_max, max_steps = _options(num, ds, ds_min, ds_max, max_steps)
    p = orbit_period(period)
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    for name, value in (("start", start), ("stop", stop)):
        if not has_room(system, param, value, num):
            raise InputError(f"{name} {param} = {value!r} leaves no room for the parameter derivative's step "
                             f"inside {system.parameter(param).allowed()}; allowed: a {name} at least "
                             f"{num.param_fd_step:g} max(1, |value|) inside")
    base = system.params(system.coerce(params), **{param: start})
    if system.autonomous:
        run = make_run(system, base, settings)
    else:
        N = steps_for_range(system, base, param, (start, stop), settings.steps_per_period, num)
        run = make_run(system, base, settings.replace(steps_per_period=N))
    run.settle()
    smap = _branch_map(run, p, param)
    if run.status != "ok":
        return branch_result(smap, [], [], f"no orbit at {param} = {start:.9g}: the transient {run.status}",
                             run.observable)
    y0 = smap.start(run.cursor.u, start)
    if y0 is None:
        return branch_result(smap, [], [], f"no orbit at {param} = {start:.9g}: the trajectory does not return to the "
                                     "section", run.observable)
    smap, first_run = solve_orbit(smap, y0, start, tol, num.newton_max_iter)
    tracer = Tracer(smap, num, tol)
    if first_run.status != CONVERGED:
        return branch_result(smap, [], [], f"no orbit at {param} = {start:.9g}: Newton {first_run.status} (residual "
                                     f"{first_run.residual:.3g})", run.observable)
    first = tracer.of_newton(first_run, start)
    toward = np.eye(smap.size + 1)[-1] * (1.0 if stop >= start else -1.0)
    tangent = tracer.null_tangent(first, toward)
    if tangent is None:
        return branch_result(smap, [], [], f"no tangent at {param} = {start:.9g} (the parameter derivative diverged)",
                       run.observable)
    lo, hi = sorted((start, stop))
    points, found, status = trace(tracer, first, tangent, lo, hi, stop, ds, ds_min, ds_max, max_steps)
    return branch_result(smap, points, found, status, run.observable)


def _branch_map(run, period: int, param: str):
    """The map a branch from ``run`` (settled at the start value) is continued on: P^p on the run's step grid, or
    a flow's shooting function with about the run's step per return and its section."""
    if run.system.autonomous:
        first = run.period_map(period)
        return FlowPeriodMap(run.system, run.params, period, first.steps_per_period, run.numerics, param,
                             plane=first.plane, run_step=first.run_step)
    return PeriodMap(run.system, run.params, period, run.steps_per_period, run.numerics, param)


def _on_single(single, point, tol: float) -> bool:
    """Whether ``point`` of a period-2p branch is (to 100 times the Newton tolerance) a fixed point of the period-p
    map ``single``: the period-p orbit, taken twice."""
    y = single.scaled(point.x[:-1], 2)
    same = single.image(y, point.x[-1], tangents=False)
    return same.status == "ok" and relative_residual(difference(same.state, single.state_of(y), single.angles),
                                                     y) <= 100 * tol


def _doubling_maps(system: ForcedSystem, base: ParamVector, branch: Branch, num: Numerics):
    """The maps of the period-p orbits of ``branch`` and of the period-2p orbits born at its period doubling,
    on the branch's step grid (a flow: its steps per return, and the section its sections were read on)."""
    if system.autonomous:
        plane = branch.section

        def make(p):
            return FlowPeriodMap(system, base, p, branch.steps_per_period, num, branch.param, plane=plane)
    else:
        def make(p):
            return PeriodMap(system, base, p, branch.steps_per_period, num, branch.param)
    return make(branch.period), make(2 * branch.period)


def switch_branch(
    system: ForcedSystem,
    branch: Branch,
    at: Bifurcation,
    stop: float | None = None,
    *,
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    max_steps: int = 500,
    tol: float | None = None,
    numerics: Numerics | None = None,
    observable: int | str | None = None,
) -> Branch:
    """The period-2p branch born at the period doubling ``at`` of the period-p ``branch``.

    The first orbit is sought ``numerics.switch_amplitude`` times max(1, |u|) from the period-p orbit along
    the eigenvector of the multiplier -1 (where the new branch leaves it, to first order), with the
    arclength constraint along that eigenvector; the branch is then continued away from the bifurcation
    until the parameter passes ``stop`` (default: the end of ``branch`` on that side) or leaves the range of
    ``branch``. Returns a branch with no points, saying why, if no period-2p orbit distinct from the
    period-p one is found.

    Parameters
    ----------
    system : ForcedSystem
        The system ``branch`` belongs to.
    branch : Branch
        A branch from :func:`continuation` (or from this function: a cascade is switched level by level).
    at : Bifurcation
        One of ``branch.bifurcations`` of kind "PD".
    stop : float, optional
        Where the new branch ends (default: the end of ``branch`` on that side).
    ds, ds_min, ds_max, max_steps, tol, numerics, observable
        As in :func:`continuation`.

    Returns
    -------
    Branch
        The period-2p branch, with its own bifurcations located; no points (and why, in ``status``) if none
        is found.

    Raises
    ------
    InputError
        If ``at`` is not a period doubling of ``branch``, or for another input outside what is allowed.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> d = duffing()
    >>> br = nldyn.continuation(d, {"gamma": 0.25}, "gamma", 0.25, 0.3, transient=50)
    >>> pd = next(b for b in br.bifurcations if b.kind == "PD")   # at gamma = 0.2656
    >>> nldyn.switch_branch(d, br, pd, max_steps=5).period
    2
    """
    check_system(system)
    if not isinstance(branch, Branch) or not isinstance(at, Bifurcation):
        raise InputError("switch_branch needs a Branch and one of its Bifurcation points (branch.bifurcations)")
    if at.kind != "PD" or at not in branch.bifurcations:
        raise InputError(f"switch_branch at {at}: allowed: a period doubling (kind 'PD') of this branch")
    if system.name != branch.system:
        raise InputError(f"branch of {branch.system!r} given with system {system.name!r}")
    settings = run_settings(None, numerics=numerics,
                            observable=branch.observable if observable is None else observable)
    num = settings.numerics
    ds, ds_min, ds_max, max_steps = _options(num, ds, ds_min, ds_max, max_steps)
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    lo, hi = float(branch.values.min()), float(branch.values.max())
    if stop is None:
        stop = hi if branch.values[-1] >= at.value else lo
    stop = _checked_value(system, branch.param, stop, "stop")
    lo, hi = min(lo, stop), max(hi, stop)
    obs = system.observable_index(settings.observable)
    base = system.params(branch.params, **{branch.param: at.value})
    single, double = (_doubling_maps(system, base, branch, num))
    tracer = Tracer(double, num, tol)
    y_single = single.unknowns(at.state, at.period_time)
    img = single.image(y_single, at.value)
    if img.status != "ok":
        return branch_result(double, [], [], f"the period-{branch.period} orbit at the bifurcation diverged", obs)
    A, basis = single.reduced(y_single, img, at.value)
    mu, vectors = np.linalg.eig(A)
    k = int(np.argmin(np.abs(mu + 1.0)))
    v = basis @ np.real(vectors[:, k])
    v /= np.linalg.norm(v)
    origin = np.append(double.unknowns(at.state, 2 * at.period_time), at.value)
    eps = num.switch_amplitude * norm(at.state)
    for sign in (1.0, -1.0):
        direction = np.append(sign * v, np.zeros(double.size - system.dim + 1))
        pt = tracer.correct(origin + eps * direction, direction, origin, eps)
        if pt is None:
            continue
        if _on_single(single, pt, tol):
            continue  # converged back onto the period-p orbit
        away = pt.x - origin
        tangent = tracer.null_tangent(pt, away)
        if tangent is None:
            continue
        side = stop if (stop - at.value) * away[-1] > 0 else (lo if away[-1] < 0 else hi)
        def rejoined(point):
            return (f"rejoined the period-{branch.period} orbit at {branch.param} = {point.x[-1]:.9g} (its other "
                    "period doubling)") if _on_single(single, point, tol) else None

        points, found, status = trace(tracer, pt, tangent, lo, hi, side, ds, ds_min, ds_max, max_steps, rejoined)
        return branch_result(double, points, found, status, obs)
    return branch_result(double, [], [], f"no period-{2 * branch.period} orbit found {eps:.3g} from the period-"
                                   f"{branch.period} orbit at {branch.param} = {at.value:.9g}", obs)
