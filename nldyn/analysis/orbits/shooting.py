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
import pandas as pd

from ..._inputs import is_real
from ..._show import number
from ...errors import InputError
from ...integrator import Integrator, plan_steps, positive_int
from ...numerics import Numerics
from ...results import PointResult, column
from ...settings import RunSettings, run_settings
from ...system import ForcedSystem, ParamVector, check_system
from ..running.periodmap import Image, PeriodMap
from ..signals.periodicity import wrap

CONVERGED = "converged"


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


def multipliers_of(monodromy: np.ndarray) -> np.ndarray:
    """The Floquet multipliers (eigenvalues of the monodromy matrix), complex (dim,), largest |mu| first
    (ties: larger real part, then larger imaginary part first)."""
    mu = np.linalg.eigvals(monodromy).astype(complex)
    order = np.lexsort((-mu.imag, -mu.real, -np.abs(mu)))
    return mu[order]


def multiplier_kind(mu: complex, real_tol: float) -> str:
    """"real, positive", "real, negative" or "complex pair" (|Im mu| above real_tol * max(1, |mu|))."""
    if abs(mu.imag) > real_tol * max(1.0, abs(mu)):
        return "complex pair"
    return "real, positive" if mu.real >= 0 else "real, negative"


@dataclass(frozen=True, repr=False)
class PeriodicOrbit(PointResult):
    """A periodic orbit found by Newton shooting on the stroboscopic map, with its Floquet multipliers.

    :func:`nldyn.periodic_orbit` returns it: Newton's method on G(u) = P^p(u) - u = 0, from the state the
    transient settles on, where P^p advances a state by p full excitation periods (from phase 0) and the
    monodromy matrix M = dP^p/du rides along the same RK4 steps. A Newton failure is a result (``status``),
    never an exception. It is a :class:`~nldyn.PointResult`, so ``periodic_orbit`` can be swept
    (``nldyn.sweep(..., analyse=nldyn.periodic_orbit)``); its columns are the scalar fields below and
    ``multiplier_<k>_re``, ``_im``, ``_abs`` (k = 1 .. dim, largest modulus first). ``classify(refine=True)``
    attaches the smaller :class:`~nldyn.analysis.orbits.shooting.Refinement` of one as ``orbit``.

    Attributes
    ----------
    system : str
        The system's name (not a column).
    params : ParamVector
        The parameter point (not a column).
    status : str
        "converged", or why not: "not converged" (``max_iter`` iterations), "diverged" (the transient or an
        image diverged), "singular" (M - I cannot be solved), "no descent" (no step along the Newton direction
        lowered the residual).
    period : int
        p, in full excitation (forcing) periods: ``state`` is a fixed point of P^p.
    period_time : float
        p T, the orbit's period in the system's time unit.
    residual : float
        ``max |P^p(u) - u| / max(1, max |u|)`` at ``state`` (inf if the run diverged); Newton stops at
        ``tol`` (default ``numerics.newton_tol``).
    iterations : int
        Newton iterations taken (0 if the settled state already met the tolerance).
    stable : bool
        Whether ``max_abs_multiplier`` < 1 (False if it is NaN).
    leading_kind : str
        How the leading multiplier would leave the unit circle: "real, positive" (through +1: a fold),
        "real, negative" (through -1: a period doubling) or "complex pair" (a Neimark-Sacker bifurcation);
        "none" if there are no multipliers (diverged).
    max_abs_multiplier : float
        The largest ``|multiplier|``: how close the orbit is to losing stability (1 at a bifurcation). NaN if
        the run diverged.
    amplitude : float
        The range (max - min) of the ``observable`` over the orbit.
    observable : str
        The state component whose range is ``amplitude`` (``periodic_orbit(observable=...)``).
    steps_per_period : int
        RK4 steps per full excitation period of the map (not a column).
    state : ndarray, shape (dim,)
        The fixed point of P^p at phase 0 of the excitation (t = 0 mod T), angles in [-pi, pi): the last Newton
        iterate, whatever the ``status`` (where the transient stopped if it diverged).
    multipliers : ndarray of complex, shape (dim,)
        The Floquet multipliers (eigenvalues of ``monodromy``), largest modulus first (ties: larger real part,
        then larger imaginary part first); NaN if the run diverged.
    monodromy : ndarray, shape (dim, dim)
        M = dP^p/du at ``state``; NaN if the run diverged.
    residual_history : ndarray, shape (iterations + 1,)
        The residual of every Newton iterate, the start first.
    final_state : ndarray, shape (dim,)
        The same as ``state``: a continuation chain of a sweep starts its next point there.
    converged : bool
        Whether ``status`` is "converged" (a property).
    restart : bool
        True if a sweep's continuation chain must restart from its initial condition after this point: Newton
        did not converge or ``final_state`` is not finite (a property).

    Examples
    --------
    Past the period doubling at gamma = 0.2656, Newton from the settled period-2 response still finds Duffing's
    period-1 orbit, now unstable through -1:

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> orb = nldyn.periodic_orbit(duffing(), {"gamma": 0.28}, transient=50)
    >>> orb.status, orb.period, round(orb.period_time, 4)
    ('converged', 1, 5.236)
    >>> bool(orb.stable), orb.leading_kind, round(orb.max_abs_multiplier, 3)
    (False, 'real, negative', 1.343)
    >>> orb.state.shape, orb.multipliers.shape, orb.monodromy.shape
    ((2,), (2,), (2, 2))
    >>> orb.residual_history.shape == (orb.iterations + 1,), bool(orb.residual < 1e-9), orb.restart
    (True, True, False)
    >>> orb
    PeriodicOrbit('duffing': period 1, converged, residual ..., max |mu| 1.343, unstable)
    """

    system: str = column(shown=False)
    params: ParamVector = column(shown=False)
    status: str
    period: int
    period_time: float
    residual: float
    iterations: int
    stable: bool
    leading_kind: str
    max_abs_multiplier: float
    amplitude: float
    observable: str
    steps_per_period: int = column(shown=False)
    state: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    residual_history: np.ndarray
    final_state: np.ndarray

    EXTRA_COLUMNS = ()

    @property
    def converged(self) -> bool:
        return self.status == CONVERGED

    @property
    def restart(self) -> bool:
        return not self.converged or super().restart

    def extra_columns(self, coordinate: int | None = None) -> dict:
        return multiplier_columns(self.multipliers)

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame([self.row()])

    def _short(self) -> str:
        return (f"PeriodicOrbit({self.system!r}: period {self.period}, {self.status}, residual "
                f"{number(self.residual)}, max |mu| {number(self.max_abs_multiplier)}, "
                f"{'stable' if self.stable else 'unstable'})")

    def __str__(self) -> str:
        mu = ", ".join(_fmt_multiplier(m) for m in self.multipliers)
        head = (f"periodic orbit of {self.system!r}, period {self.period} forcing period"
                f"{'s' if self.period != 1 else ''} (time {self.period_time:.6g}): {self.status}")
        lines = [head,
                 f"  state at phase 0  {np.array2string(self.state, precision=10)}",
                 f"  residual          {self.residual:.3g} after {self.iterations} Newton iterations "
                 f"({', '.join(f'{r:.2g}' for r in self.residual_history)})",
                 f"  multipliers       {mu}",
                 f"  stability         {'stable' if self.stable else 'unstable'}: max |mu| = "
                 f"{self.max_abs_multiplier:.8g}, leading multiplier {self.leading_kind}",
                 f"  amplitude of {self.observable}   {self.amplitude:.6g} (range over the orbit)"]
        return "\n".join(lines)



def multiplier_columns(multipliers: np.ndarray) -> dict:
    """multiplier_<k>_re / _im / _abs columns, k = 1 .. dim, largest modulus first."""
    out = {}
    for k, m in enumerate(np.asarray(multipliers, dtype=complex), start=1):
        out[f"multiplier_{k}_re"], out[f"multiplier_{k}_im"], out[f"multiplier_{k}_abs"] = m.real, m.imag, abs(m)
    return out


def _fmt_multiplier(m: complex) -> str:
    if m.imag == 0:
        return f"{m.real:.8g}"
    return f"{m.real:.6g}{m.imag:+.6g}i (|mu| {abs(m):.8g})"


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
        residual_history=np.array(run.history), final_state=wrap(run.u, smap.angles),
    )


@dataclass(frozen=True)
class Refinement:
    """The periodic orbit ``classify`` checked its reading with (``refine=True``, the default): Newton on P^p from
    the window's last section point (``nldyn.analysis.deciding.orbitcheck``).

    ``period`` p, in forcing periods (for a periodic response its period; for a section that does not repeat,
    the orbit found near it, e.g. inside a torus); ``status`` "converged" or why not; ``residual`` and
    ``iterations`` of Newton; ``max_abs_multiplier`` the largest |Floquet multiplier| (1 at a bifurcation: how
    close the response is to losing stability); ``leading_kind`` how the leading multiplier would leave the
    unit circle; ``stable``; ``multipliers`` (dim,) complex, largest modulus first; ``state`` (dim,) the
    refined fixed point at phase 0. Its columns are ``orbit_period``, ``orbit_status``, ``orbit_residual``,
    ``orbit_iterations``, ``max_abs_multiplier``, ``orbit_leading_kind``, ``orbit_stable`` and
    ``multiplier_<k>_re``/``_im``/``_abs``.
    """

    status: str
    residual: float
    iterations: int
    max_abs_multiplier: float
    leading_kind: str
    stable: bool
    multipliers: np.ndarray
    state: np.ndarray
    period: int = 1

    @classmethod
    def of(cls, orbit: PeriodicOrbit) -> Refinement:
        return cls(orbit.status, orbit.residual, orbit.iterations, orbit.max_abs_multiplier, orbit.leading_kind,
                   orbit.stable, orbit.multipliers, orbit.state, orbit.period)

    def row(self) -> dict:
        return {"orbit_period": self.period, "orbit_status": self.status, "orbit_residual": self.residual,
                "orbit_iterations": self.iterations,
                "max_abs_multiplier": self.max_abs_multiplier, "orbit_leading_kind": self.leading_kind,
                "orbit_stable": self.stable, **multiplier_columns(self.multipliers)}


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
    from ..running.engine import Run

    run = Run(system, params, settings)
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
