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
from ...settings import RunSettings, run_settings
from ...system import ForcedSystem
from ..running.engine import make_run
from ..running.periodmap import PeriodMap
from ..signals.periodicity import difference, wrap
from .branch import Branch
from .orbit import CONVERGED
from .shooting import check_forced, newton, orbit_period, relative_residual, steps_for_range, tolerance
from .tracing import KINDS, Bifurcation, Point, Tracer, norm, trace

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


def _branch(smap: PeriodMap, points: list[Point], found: list[Bifurcation], status: str, observable: int
            ) -> Branch:
    system, d = smap.system, smap.system.dim
    xs = np.array([p.x for p in points]).reshape(-1, d + 1)
    steps = np.linalg.norm(np.diff(xs, axis=0), axis=1)
    return Branch(
        system=system.name, params=smap.params, param=smap.param, period=smap.period,
        steps_per_period=smap.steps_per_period, observable=system.state_names[observable],
        state_names=tuple(system.state_names), status=status, values=xs[:, -1].copy(),
        states=wrap(xs[:, :-1], smap.angles),
        multipliers=np.array([p.multipliers for p in points], dtype=complex).reshape(-1, d),
        amplitude=np.array([p.image.extent[1, observable] - p.image.extent[0, observable] for p in points]),
        sections=wrap(np.array([p.image.orbit for p in points]).reshape(-1, smap.period, d), smap.angles),
        residual=np.array([p.residual for p in points]), arclength=np.concatenate([[0.0], np.cumsum(steps)]),
        bifurcations=tuple(found), period_unit=smap.period_unit,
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
) -> Branch:
    """Continue the period-``period`` orbit from ``param`` = start towards ``stop`` (pseudo-arclength).

    Parameters
    ----------
    system : ForcedSystem
        A forced system (autonomous ones are refused).
    params : ParamVector, mapping or None
        The other parameters (None: the defaults).
    param : str
        The continuation parameter; ``start`` and ``stop`` are its first and target values.
    period : int
        p, in full excitation periods: the branch is of fixed points of P^p.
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
        ``stop``, kept along the branch), ``numerics``, ``observable`` (whose range is the amplitude).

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
    """
    check_forced(system, "continuation")
    param = _checked_param(system, param)
    start, stop = _checked_value(system, param, start, "start"), _checked_value(system, param, stop, "stop")
    if start == stop:
        raise InputError(f"start = stop = {start!r}; allowed: two different values of {param!r}")
    settings = run_settings(settings, u0=u0, transient=transient, steps_per_period=steps_per_period,
                            numerics=numerics, observable=observable)
    num = settings.numerics
    ds, ds_min, ds_max, max_steps = _options(num, ds, ds_min, ds_max, max_steps)
    p = orbit_period(period)
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    base = system.params(system.coerce(params), **{param: start})
    N = steps_for_range(system, base, param, (start, stop), settings.steps_per_period, num)
    smap = PeriodMap(system, base, p, N, num, param)
    tracer = Tracer(smap, num, tol)
    for name, value in (("start", start), ("stop", stop)):
        if not tracer.inside(value):
            raise InputError(f"{name} {param} = {value!r} leaves no room for the parameter derivative's step "
                             f"inside {system.parameter(param).allowed()}; allowed: a {name} at least "
                             f"{num.param_fd_step:g} max(1, |value|) inside")
    run = make_run(system, base, settings.replace(steps_per_period=N))
    run.settle()
    if run.status != "ok":
        return _branch(smap, [], [], f"no orbit at {param} = {start:.9g}: the transient {run.status}", run.observable)
    first_run = newton(smap, run.cursor.u, start, tol=tol, max_iter=num.newton_max_iter)
    if first_run.status != CONVERGED:
        return _branch(smap, [], [], f"no orbit at {param} = {start:.9g}: Newton {first_run.status} (residual "
                                     f"{first_run.residual:.3g})", run.observable)
    first = Point.of_newton(first_run, start)
    toward = np.eye(system.dim + 1)[-1] * (1.0 if stop >= start else -1.0)
    tangent = tracer.null_tangent(first, toward)
    if tangent is None:
        return _branch(smap, [], [], f"no tangent at {param} = {start:.9g} (the parameter derivative diverged)",
                       run.observable)
    lo, hi = sorted((start, stop))
    points, found, status = trace(tracer, first, tangent, lo, hi, stop, ds, ds_min, ds_max, max_steps)
    return _branch(smap, points, found, status, run.observable)


def _on_single(single: PeriodMap, point, tol: float) -> bool:
    """Whether ``point`` of a period-2p branch is (to 100 times the Newton tolerance) a fixed point of the period-p
    map ``single``: the period-p orbit, taken twice."""
    same = single.image(point.x[:-1], point.x[-1], tangents=False)
    return same.status == "ok" and relative_residual(difference(same.state, point.x[:-1], single.angles),
                                                     point.x[:-1]) <= 100 * tol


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
    check_forced(system, "switch_branch")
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
    single = PeriodMap(system, base, branch.period, branch.steps_per_period, num, branch.param)
    double = PeriodMap(system, base, 2 * branch.period, branch.steps_per_period, num, branch.param)
    tracer = Tracer(double, num, tol)
    img = single.image(at.state, at.value)
    if img.status != "ok":
        return _branch(double, [], [], f"the period-{branch.period} orbit at the bifurcation diverged", obs)
    mu, vectors = np.linalg.eig(img.monodromy)
    k = int(np.argmin(np.abs(mu + 1.0)))
    v = np.real(vectors[:, k])
    v /= np.linalg.norm(v)
    origin = np.append(at.state, at.value)
    eps = num.switch_amplitude * norm(at.state)
    for sign in (1.0, -1.0):
        direction = np.append(sign * v, 0.0)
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
        return _branch(double, points, found, status, obs)
    return _branch(double, [], [], f"no period-{2 * branch.period} orbit found {eps:.3g} from the period-"
                                   f"{branch.period} orbit at {branch.param} = {at.value:.9g}", obs)
