"""Periodic orbits of forced systems: Newton shooting on the stroboscopic map and Floquet multipliers.

A p-periodic response is a fixed point of P^p, the map that advances a state by p full excitation periods
(from phase 0). :func:`periodic_orbit` solves G(u) = P^p(u) - u = 0 by Newton's method. Its Jacobian is
M - I, where M, the monodromy matrix, is integrated alongside the state: ``dim`` tangent vectors ride along
the same RK4 steps, split at the switching surfaces like the state (docs/numerics.md, "Periodic orbits":
for a vector field continuous across its switching surfaces, such as the dead zone of backlash, the saltation
matrix is the identity, so no jump correction is needed). Systems without ``jac`` get the kernel's
central-difference Jacobian of ``rhs``. The eigenvalues of M are the Floquet multipliers of the orbit.

The map and its derivatives are those of the discrete RK4 map with the run's fixed step: the orbit found is
the one every other analyser integrates, to the last bit of the residual.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..._inputs import is_real
from ...errors import InputError
from ...integrator import Integrator, plan_steps, positive_int
from ...numerics import Numerics
from ...params import ParamVector
from ...settings import RunSettings, run_settings
from ...system import ForcedSystem, check_system
from ..running.engine import make_run
from ..running.periodmap import Image, PeriodMap
from ..signals.periodicity import wrap
from .orbit import (
    CONVERGED,
    PeriodicOrbit,
    multiplier_kind,
    multipliers_of,
)


def relative_residual(G: np.ndarray, u: np.ndarray) -> float:
    """max |G| / max(1, max |u|): the residual the Newton tolerance applies to."""
    return float(np.max(np.abs(G)) / max(1.0, float(np.max(np.abs(u)))))


@dataclass(frozen=True)
class NewtonRun:
    """What :func:`newton` ends with: the last iterate ``u``, its image, its residual, the residual of every
    iterate (the start first), and ``status`` ("converged", "not converged", "diverged", "singular" when
    M - I cannot be solved, "no descent" when no step along the Newton direction lowered the residual)."""

    u: np.ndarray
    image: Image
    residual: float
    history: tuple[float, ...]
    status: str


def newton(smap: PeriodMap, u0: np.ndarray, value: float | None = None, *, tol: float, max_iter: int
           ) -> NewtonRun:
    """Newton's method on P^p(u) - u = 0 from ``u0`` at parameter ``value``, with backtracking: a step that
    does not lower the residual is halved up to ``numerics.newton_backtracks`` times."""
    u = np.array(u0, dtype=float)
    img = smap.image(u, value)
    if img.status != "ok":
        return NewtonRun(u, img, math.inf, (math.inf,), "diverged")
    G = smap.residual(u, img)
    r = relative_residual(G, u)
    history = [r]
    for _ in range(max_iter):
        if r <= tol:
            return NewtonRun(u, img, r, tuple(history), CONVERGED)
        step = solve(img.monodromy - np.eye(u.size), -G)
        if step is None:
            return NewtonRun(u, img, r, tuple(history), "singular")
        for _ in range(smap.numerics.newton_backtracks + 1):
            trial = u + step
            trial_img = smap.image(trial, value)
            if trial_img.status == "ok":
                trial_G = smap.residual(trial, trial_img)
                trial_r = relative_residual(trial_G, trial)
                if trial_r < r:
                    break
            step = 0.5 * step
        else:
            return NewtonRun(u, img, r, tuple(history), "no descent")
        u, img, G, r = trial, trial_img, trial_G, trial_r
        history.append(r)
    status = CONVERGED if r <= tol else "not converged"
    return NewtonRun(u, img, r, tuple(history), status)


def solve(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """A^-1 b, or None if A is singular to working precision (condition number above 1/eps)."""
    if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1.0 / np.finfo(float).eps:
        return None
    return np.linalg.solve(A, b)


def orbit_result(smap: PeriodMap, run: NewtonRun, value: float | None, observable: int) -> PeriodicOrbit:
    """The :class:`PeriodicOrbit` of a Newton run (its last iterate, whatever the status)."""
    system, num = smap.system, smap.numerics
    d = system.dim
    params = smap.at(value)
    usable = run.image.monodromy is not None and run.image.status == "ok" and run.status != "diverged"
    M = run.image.monodromy if usable else np.full((d, d), np.nan)  # a diverged run's tangents mean nothing
    mu = multipliers_of(M) if np.all(np.isfinite(M)) else np.full(d, np.nan, dtype=complex)
    lead = mu[0]
    top = float(np.abs(lead)) if np.isfinite(lead) else math.nan
    ext = run.image.extent
    return PeriodicOrbit(
        system=system.name, params=params, status=run.status, period=smap.period,
        period_time=smap.period * system.full_period(params), residual=run.residual,
        iterations=len(run.history) - 1, stable=bool(top < 1.0),
        leading_kind=multiplier_kind(complex(lead), num.multiplier_real_tol) if np.isfinite(lead) else "none",
        max_abs_multiplier=top, amplitude=float(ext[1, observable] - ext[0, observable]),
        observable=system.state_names[observable], steps_per_period=smap.steps_per_period,
        state=wrap(run.u, smap.angles), multipliers=mu, monodromy=M,
        residual_history=np.array(run.history), final_state=wrap(run.u, smap.angles), period_unit=smap.period_unit,
    )


def refine(system: ForcedSystem, params: ParamVector, state: np.ndarray, period: int, steps_per_period: int,
           numerics: Numerics, observable: int, tol: float | None = None, max_iter: int | None = None,
           integrator: Integrator | None = None) -> PeriodicOrbit:
    """Newton from ``state`` (at phase 0) for the period-``period`` orbit, on the step grid of the run (``tol``,
    ``max_iter``: default ``numerics.newton_tol``, ``newton_max_iter``; ``integrator``: the run's, to reuse)."""
    smap = PeriodMap(system, params, period, steps_per_period, numerics, integrator=integrator)
    run = newton(smap, state, tol=numerics.newton_tol if tol is None else tol,
                 max_iter=numerics.newton_max_iter if max_iter is None else max_iter)
    return orbit_result(smap, run, None, observable)


def check_forced(system: ForcedSystem, what: str) -> None:
    check_system(system)
    if system.autonomous:
        raise InputError(f"{what}: system {system.name!r} is autonomous; shooting on the stroboscopic map needs "
                         "a forced system (a period() to return to). The periodic orbits of a flow, with the "
                         "period as an unknown, are not built yet: read a flow through classify's return map")


def tolerance(name: str, value, default: float, below: float = math.inf) -> float:
    """``value`` as a float in (0, below) (a positive finite number if ``below`` is inf), ``default`` for None."""
    if value is None:
        return default
    if not (is_real(value) and 0 < value < below):
        allowed = "a positive finite number" if below == math.inf else f"a number in (0, {below:g})"
        raise InputError(f"{name} = {repr(value):.40}; allowed: {allowed}")
    return float(value)


MAX_ORBIT_PERIOD = 100_000
"""The longest period (in forcing periods) periodic_orbit and continuation accept."""


def orbit_period(value) -> int:
    """``period`` as an integer in [1, MAX_ORBIT_PERIOD], or an InputError naming it."""
    p = positive_int("period", value)
    if p > MAX_ORBIT_PERIOD:
        raise InputError(f"period = {p}; allowed: an integer in [1, {MAX_ORBIT_PERIOD}] (forcing periods)")
    return p


def periodic_orbit(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    period: int = 1,
    u0=None,
    tol: float | None = None,
    max_iter: int | None = None,
    settings: RunSettings | None = None,
    transient: int | str = "auto",
    steps_per_period: int | None = None,
    numerics: Numerics | None = None,
    observable: int | str | None = None,
) -> PeriodicOrbit:
    """The periodic orbit of period ``period`` (full excitation periods) near the settled response.

    Parameters
    ----------
    system : ForcedSystem
        A forced (periodic) system; autonomous ones are refused.
    params : ParamVector, mapping or None
        The parameter point (None: the defaults).
    period : int
        p: the orbit is a fixed point of P^p.
    u0 : array_like (dim,), optional
        Where the run starts (None: the system's initial state).
    tol, max_iter : optional
        Newton stops at a residual max |P^p(u) - u| / max(1, |u|) <= tol (default ``numerics.newton_tol``),
        or after ``max_iter`` iterations (default ``numerics.newton_max_iter``).
    settings : RunSettings, optional
        Or ``transient`` (full periods integrated from ``u0`` before Newton starts; "auto": until the response
        settles, as in ``classify``; 0: Newton starts at ``u0``), ``steps_per_period``, ``numerics`` and
        ``observable`` (whose range over the orbit is the ``amplitude``).

    Returns
    -------
    PeriodicOrbit
        Its ``status`` says whether Newton converged; a failure is a result, not an exception.

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it), or an autonomous system.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> orb = nldyn.periodic_orbit(duffing(), {"gamma": 0.1}, transient=20)
    >>> orb.status, bool(orb.stable), bool(orb.residual < 1e-9)
    ('converged', True, True)
    """
    check_forced(system, "periodic_orbit")
    settings = run_settings(settings, u0=u0, transient=transient, steps_per_period=steps_per_period,
                            numerics=numerics, observable=observable)
    if settings.periods is not None:
        raise InputError("periodic_orbit integrates `period` periods per Newton iteration; settings.periods must "
                         "be None")
    p = orbit_period(period)
    num = settings.numerics
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    max_iter = num.newton_max_iter if max_iter is None else positive_int("max_iter", max_iter)
    run = make_run(system, params, settings)
    run.settle()
    start = run.cursor.u.copy()
    if run.status != "ok" or not np.all(np.isfinite(start)):
        smap = PeriodMap(system, run.params, p, run.steps_per_period, num)
        img = Image(start, None, run.status, np.full((2, system.dim), np.nan), start[None, :])
        return orbit_result(smap, NewtonRun(start, img, math.inf, (math.inf,), "diverged"), None, run.observable)
    return refine(system, run.params, start, p, run.steps_per_period, num, run.observable, tol, max_iter)


def steps_for_range(system: ForcedSystem, params: ParamVector, param: str, values, steps_per_period: int | None,
                    numerics: Numerics) -> int:
    """Steps per period for a branch over parameter ``values``: the user's, or the largest the step rule
    asks for at any of them (one fixed N keeps the map smooth in the parameter)."""
    if steps_per_period is not None:
        return plan_steps(system, params, steps_per_period, numerics).steps_per_period
    plans = [plan_steps(system, system.params(params, **{param: float(v)}), None, numerics) for v in values]
    sections = {pl.sections for pl in plans}
    if len(sections) > 1:
        raise InputError(f"system {system.name!r}: the sections per period change over the range of {param!r} "
                         f"({sorted(sections)}); a branch needs one step grid, give steps_per_period (a multiple "
                         "of each)")
    return max(pl.steps_per_period for pl in plans)
