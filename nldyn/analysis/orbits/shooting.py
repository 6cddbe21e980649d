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

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..._inputs import is_real
from ...errors import InputError
from ...integrator import Integrator, plan_steps, positive_int
from ...numerics import Numerics
from ...params import ParamVector
from ...settings import RunSettings, check_return_map, run_settings
from ...system import ForcedSystem, check_system
from ..running.engine import make_run
from ..running.flowmap import FlowPeriodMap
from ..running.periodmap import Image, PeriodMap
from ..signals.periodicity import difference, wrap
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


def newton(smap, y0: np.ndarray, value: float | None = None, *, tol: float, max_iter: int) -> NewtonRun:
    """Newton's method on the shooting function of ``smap`` (a PeriodMap: P^p(u) - u = 0; a FlowPeriodMap:
    phi_T(u) - u = 0 with its phase condition, the unknowns (u, T)) from ``y0`` at parameter ``value``, with
    backtracking: a step that does not lower the residual is halved up to ``numerics.newton_backtracks`` times. The
    phase condition's plane is put through ``y0``."""
    y = np.array(y0, dtype=float)
    smap.anchor(y, value)
    img = smap.image(y, value)
    if img.status != "ok":
        return NewtonRun(y, img, math.inf, (math.inf,), "diverged")
    G = smap.residual(y, img, value)
    r = relative_residual(G, y)
    history = [r]
    for _ in range(max_iter):
        if r <= tol:
            return NewtonRun(y, img, r, tuple(history), CONVERGED)
        J = smap.jacobian(y, img, value)
        step = None if J is None else solve(J, -G)
        if step is None:
            return NewtonRun(y, img, r, tuple(history), "singular")
        for _ in range(smap.numerics.newton_backtracks + 1):
            trial = y + step
            trial_img = smap.image(trial, value)
            if trial_img.status == "ok":
                trial_G = smap.residual(trial, trial_img, value)
                trial_r = relative_residual(trial_G, trial)
                if trial_r < r:
                    break
            step = 0.5 * step
        else:
            return NewtonRun(y, img, r, tuple(history), "no descent")
        y, img, G, r = trial, trial_img, trial_G, trial_r
        history.append(r)
    status = CONVERGED if r <= tol else "not converged"
    return NewtonRun(y, img, r, tuple(history), status)


def solve(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """A^-1 b, or None if A is singular to working precision (condition number above 1/eps). A with more rows than
    columns (an overdetermined but consistent system, as an NS curve's): the least-squares solution (Gauss-Newton),
    None if A has not full column rank."""
    if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1.0 / np.finfo(float).eps:
        return None
    if A.shape[0] == A.shape[1]:
        return np.linalg.solve(A, b)
    return np.linalg.lstsq(A, b, rcond=None)[0]


def orbit_result(smap, run: NewtonRun, value: float | None, observable: int) -> PeriodicOrbit:
    """The :class:`PeriodicOrbit` of a Newton run (its last iterate, whatever the status)."""
    system, num = smap.system, smap.numerics
    d = system.dim
    params = smap.at(value)
    usable = (run.image.monodromy is not None and run.image.status == "ok"
              and run.status not in ("diverged", EQUILIBRIUM, ZERO_PERIOD))  # no orbit: its multipliers mean nothing
    M = run.image.monodromy if usable else np.full((d, d), np.nan)  # a diverged run's tangents mean nothing
    n_mu = d - (smap.size - d)  # a flow's trivial multiplier is not among them
    trivial = math.nan
    if np.all(np.isfinite(M)):
        mu = multipliers_of(smap.reduced(run.u, run.image, value)[0])
        trivial = smap.trivial_multiplier(run.u, run.image, value)
    else:
        mu = np.full(n_mu, np.nan, dtype=complex)
    lead = mu[0] if mu.size else complex(0.0)
    top = float(np.abs(lead)) if np.isfinite(lead) else math.nan
    ext = run.image.extent
    u = wrap(smap.state_of(run.u), smap.angles)
    period = smap.period
    if run.status == CONVERGED and smap.size > d:  # a flow's orbit may return more often than it was sought with
        period = smap.returns_in_period(run.u, value) or period
    return PeriodicOrbit(
        system=system.name, params=params, status=run.status, period=period,
        period_time=smap.time_of(run.u, value), residual=run.residual,
        iterations=len(run.history) - 1, stable=bool(top < 1.0),
        leading_kind=multiplier_kind(complex(lead), num.multiplier_real_tol) if np.isfinite(lead) else "none",
        max_abs_multiplier=top, amplitude=float(ext[1, observable] - ext[0, observable]),
        observable=system.state_names[observable], steps_per_period=smap.steps_per_period,
        state=u, multipliers=mu, monodromy=M, residual_history=np.array(run.history), final_state=u.copy(),
        period_unit=smap.period_unit, trivial_multiplier=trivial,
    )


def refine(system: ForcedSystem, params: ParamVector, state: np.ndarray, period: int, steps_per_period: int,
           numerics: Numerics, observable: int, tol: float | None = None, max_iter: int | None = None,
           integrator: Integrator | None = None) -> PeriodicOrbit:
    """Newton from ``state`` (at phase 0) for the period-``period`` orbit, on the step grid of the run (``tol``,
    ``max_iter``: default ``numerics.newton_tol``, ``newton_max_iter``; ``integrator``: the run's, to reuse)."""
    smap = PeriodMap(system, params, period, steps_per_period, numerics, integrator=integrator)
    return refine_on(smap, state, observable, tol, max_iter)


def refine_on(smap, state: np.ndarray, observable: int, tol: float | None = None, max_iter: int | None = None
              ) -> PeriodicOrbit:
    """Newton on ``smap`` (a PeriodMap or a FlowPeriodMap) from ``state`` (dim,): for a flow, from its first return
    to the map's section, the period that of ``smap.period`` returns (status "no return" if they do not come)."""
    num = smap.numerics
    y0 = smap.start(state)
    if y0 is None:
        d = smap.system.dim
        img = Image(np.asarray(state, dtype=float), None, "no return", np.full((2, d), np.nan),
                    np.full((smap.period, d), np.nan))
        return orbit_result(smap, NewtonRun(np.append(state, math.nan), img, math.inf, (math.inf,), "no return"),
                            None, observable)
    smap, run = solve_orbit(smap, y0, None, num.newton_tol if tol is None else tol,
                            num.newton_max_iter if max_iter is None else max_iter)
    return orbit_result(smap, run, None, observable)


def solve_orbit(smap, y0: np.ndarray, value: float | None, tol: float, max_iter: int) -> tuple[object, NewtonRun]:
    """Newton on ``smap`` from ``y0``; for a flow, then on the map of the orbit it converged onto. Newton may
    converge onto an orbit that returns n times to the section where T was guessed from p returns (or onto an orbit
    taken several times): the orbit's own count of returns is read, Newton runs again on the map of n returns at
    about the run's step, and the least d dividing n after which the orbit closes (:func:`least_returns`) is its
    period. Returns the map and the run."""
    run = newton(smap, y0, value, tol=tol, max_iter=max_iter)
    if run.status != CONVERGED or smap.size == smap.system.dim:
        return smap, run
    u = smap.state_of(run.u)
    resolution = smap.numerics.size_resolution * max(1.0, float(np.max(np.abs(u))))
    if float(np.max(run.image.extent[1] - run.image.extent[0])) <= resolution:
        # phi_T(u) = u for every T at an equilibrium, and for T = 0 anywhere: neither is a periodic orbit (a decaying
        # spiral still returns); the flow at u tells them apart (it would move u further than that in the guessed T)
        speed = float(np.max(np.abs(smap.integrator(value, max(smap.time_of(run.u), 1e-300)).derivative(0.0, u))))
        collapsed = speed * smap.time_of(y0) > resolution
        return smap, dataclasses.replace(run, status=ZERO_PERIOD if collapsed else EQUILIBRIUM)
    returns = smap.returns_in_period(run.u, value)
    if not returns:
        return smap, run
    if returns != smap.period:
        smap = smap.with_period(returns, smap.time_of(run.u))
        run = newton(smap, run.u, value, tol=tol, max_iter=max_iter)
        if run.status != CONVERGED:
            return smap, run
    least = least_returns(smap, run.u, value, tol)
    if least < smap.period:
        T = smap.time_of(run.u) * least / smap.period
        smap = smap.with_period(least, T)
        run = newton(smap, smap.unknowns(smap.state_of(run.u), T), value, tol=tol, max_iter=max_iter)
    return smap, run


EQUILIBRIUM = "equilibrium"
"""The status of a flow's Newton run that converged onto an equilibrium: the orbit's extent is below
``numerics.size_resolution`` times max(1, max |u|), and so is the flow's motion over the guessed period."""
ZERO_PERIOD = "zero period"
"""The status of a flow's Newton run whose period collapsed to 0 (phi_0(u) = u holds anywhere): the orbit's extent
is below that resolution, but the flow at u is not at rest."""


def least_returns(smap, y: np.ndarray, value: float | None, tol: float) -> int:
    """The least d dividing p = ``smap.period`` for which a flow's orbit through y = (u, T) closes after d of its p
    returns, the time T d / p on the same step (to ORBIT_REPEAT_TOL times ``tol``): the orbit itself when Newton
    converged onto it taken several times."""
    u, T, p = smap.state_of(y), smap.time_of(y), smap.period
    for d in range(1, p):
        if p % d:
            continue
        part = FlowPeriodMap(smap.system, smap.params, d, smap.steps_per_period, smap.numerics, smap.param)
        trial = part.unknowns(u, T * d / p)
        img = part.image(trial, value, tangents=False)
        if img.status == "ok" and relative_residual(difference(img.state, u, smap.angles), trial) <= \
                ORBIT_REPEAT_TOL * tol:
            return d
    return p


def tolerance(name: str, value, default: float, below: float = math.inf) -> float:
    """``value`` as a float in (0, below) (a positive finite number if ``below`` is inf), ``default`` for None."""
    if value is None:
        return default
    if not (is_real(value) and 0 < value < below):
        allowed = "a positive finite number" if below == math.inf else f"a number in (0, {below:g})"
        raise InputError(f"{name} = {repr(value):.40}; allowed: {allowed}")
    return float(value)


ORBIT_REPEAT_TOL = 100.0
"""A converged orbit is one of a shorter period when it closes there within this many Newton tolerances (it is known
to about the tolerance; a part of it then closes to a small multiple of that)."""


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
    dt: float | None = None,
    section=None,
) -> PeriodicOrbit:
    """The periodic orbit of period ``period`` near the settled response: Newton shooting.

    For a forced system (or a discrete map) the orbit is a fixed point of P^p, the map that advances a state by p
    full excitation periods from phase 0. For an autonomous flow the period T is an unknown: Newton solves
    phi_T(u) = u with the Poincare phase condition f(u_0) . (u - u_0) = 0 (``nldyn.analysis.running.flowmap``),
    from the settled state's first return to the section (``section``, or the default one ``classify`` places),
    with T first read from ``period`` = p more returns; the result's ``period`` is the orbit's own least count of
    returns to that section (an orbit sought over p returns that closes after fewer is that orbit: a period-1
    limit cycle asked for with period 2 is returned with period 1).

    Parameters
    ----------
    system : ForcedSystem
        A forced system, a discrete map, or an autonomous flow.
    params : ParamVector, mapping or None
        The parameter point (None: the defaults).
    period : int
        p: the orbit is a fixed point of P^p (a flow: it returns p times to the section in one period).
    u0 : array_like (dim,), optional
        Where the run starts (None: the system's initial state).
    tol, max_iter : optional
        Newton stops at a residual max |G| / max(1, max |unknowns|) <= tol (default ``numerics.newton_tol``),
        or after ``max_iter`` iterations (default ``numerics.newton_max_iter``).
    settings : RunSettings, optional
        Or ``transient`` (full periods integrated from ``u0`` before Newton starts; "auto": until the response
        settles, as in ``classify``; 0: Newton starts at ``u0``; a flow: a time, or "auto"), ``steps_per_period``
        (forced), ``dt`` and ``section`` (a flow: its RK4 step and its section, as in ``classify``), ``numerics``
        and ``observable`` (whose range over the orbit is the ``amplitude``).

    Returns
    -------
    PeriodicOrbit
        Its ``status`` says whether Newton converged; a failure is a result, not an exception.

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing, rossler
    >>> orb = nldyn.periodic_orbit(duffing(), {"gamma": 0.1}, transient=20)
    >>> orb.status, bool(orb.stable), bool(orb.residual < 1e-9)
    ('converged', True, True)

    Rossler's limit cycle at c = 2.5, its period an unknown:

    >>> cyc = nldyn.periodic_orbit(rossler(), {"c": 2.5}, transient=200.0)
    >>> cyc.status, cyc.period, round(cyc.period_time, 4), cyc.multipliers.shape, round(cyc.trivial_multiplier, 6)
    ('converged', 1, 5.749, (2,), 1.0)
    """
    check_system(system)
    settings = run_settings(settings, u0=u0, transient=transient, steps_per_period=steps_per_period,
                            numerics=numerics, observable=observable, dt=dt, section=section)
    if settings.periods is not None:
        raise InputError("periodic_orbit integrates `period` periods per Newton iteration; settings.periods must "
                         "be None")
    p = orbit_period(period)
    check_return_map(settings)
    num = settings.numerics
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    max_iter = num.newton_max_iter if max_iter is None else positive_int("max_iter", max_iter)
    run = make_run(system, params, settings)
    run.settle()
    start = run.cursor.u.copy()
    if run.status != "ok" or not np.all(np.isfinite(start)):
        smap = run.period_map(p) if system.autonomous else PeriodMap(system, run.params, p, run.steps_per_period,
                                                                      num)
        img = Image(start, None, run.status, np.full((2, system.dim), np.nan), start[None, :])
        y = np.append(start, math.nan) if system.autonomous else start
        why = "no return" if system.autonomous and run.status != "diverged" else "diverged"
        return orbit_result(smap, NewtonRun(y, img, math.inf, (math.inf,), why), None, run.observable)
    if system.autonomous:
        return refine_on(run.period_map(p), start, run.observable, tol, max_iter)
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
