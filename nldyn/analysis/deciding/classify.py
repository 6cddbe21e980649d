"""``nldyn.classify``: the regime of a forced response, with the evidence and the decision trail.

One integration pass after the transient carries the trajectory, the base-section samples, a tangent
vector (if the system has a Jacobian) and a twin trajectory; a periodic response is then followed for
one more response period, recorded densely, to count its cycles. The measured :class:`~.regimes.Facts`
go through the regime rules of ``nldyn.analysis.deciding.regimes`` (the extension point). A run that diverges
or whose tangent overflows is a result with that status, never an exception.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from ..._inputs import flag
from ...errors import InputError
from ...numerics import Numerics
from ...params import ParamVector
from ...results import column_names
from ...settings import RunSettings, check_return_map, run_settings
from ...system import ForcedSystem
from ...trajectory import region_fractions
from ..measuring.steporder import flag_undeclared_kink, observed_order
from ..running.engine import Run, Transient, make_run, verification_settings
from ..signals.periodicity import (
    cycles_per_period,
    distinct_loops,
    dominant_frequencies,
    rotations,
    wrap,
)
from .classification import FLOQUET, Classification, Evidence
from .convergence import extend_while_converging
from .regimes import DEFAULT_RULES, Regime, Rule, decide
from .verify import verification
from .windowfacts import WindowFacts, orbit_facts, settled, settling_facts

THRESHOLD_NAMES = ("period_tol", "max_period", "prominence", "loop_separation", "lle_zero_sigmas", "lle_zero_floor",
                   "k01_threshold", "closed_curve_ratio", "measure_periods", "measure_min_periods",
                   "transient_min_periods", "transient_max_periods", "converging_spread_ratio", "divergence_floor",
                   "lle_undecided_sigmas", "extend_max_periods", "period_repeats", "k01_max_samples", "newton_tol")
STATUS_REASONS = {
    "diverged": "the state left |u| <= runaway_bound = {bound:g} at t = {t:.6g}",
    "non-finite": ("the state became non-finite (NaN or inf) at t = {t:.6g}: the right-hand side returned NaN or "
                   "inf (e.g. sqrt or log of a negative number, a division by zero) or overflowed"),
    "tangent overflow": ("the tangent vector's growth over one renormalisation block was not finite at t = {t:.6g} "
                         "while the state stayed finite: the Jacobian returned NaN or inf, or the growth within "
                         "numerics.renorm_time = {renorm:g} exceeded the floating-point range; no exponent"),
}


def classify(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    settings: RunSettings | None = None,
    transient: int | str = "auto",
    periods: int | None = None,
    u0=None,
    steps_per_period: int | None = None,
    dt: float | None = None,
    section=None,
    numerics: Numerics | None = None,
    observable: int | str | None = None,
    verify: bool = False,
    refine: bool = True,
    rules: tuple[Rule, ...] = DEFAULT_RULES,
    evidence: bool = True,
) -> Classification:
    """Classify the response of a forced system at one parameter point.

    Parameters
    ----------
    system : ForcedSystem
    params : ParamVector, mapping or None
        Parameter values (None: the defaults).
    settings : RunSettings, optional
        The run's set-up; or give ``transient``, ``periods`` (None: the adaptive window of at most
        ``numerics.measure_periods``), ``u0``, ``steps_per_period``, ``numerics`` and ``observable`` (the
        state component, index or name, whose maxima are counted, whose section samples enter the 0-1 test and
        whose range is the amplitude; None: the first component that is not an angle), see
        :class:`RunSettings`. An autonomous system is read through its return map (``nldyn.analysis.running.flow``):
        ``dt`` its RK4 step, ``section`` the hyperplane (None: through the mean of the attractor), ``periods``
        returns to it, ``transient`` a time or "auto"; ``period`` in the result counts returns.
    verify : bool
        Classify twice more, with half the step and with twice the transient (fixed), and attach a
        ``nldyn.analysis.deciding.verify.Verification`` (``.verification.stable``).
    refine : bool
        Check a periodic reading by Newton shooting from the window's last section point
        (``nldyn.analysis.deciding.orbitcheck``): on P^p for a forced system or a map, on the flow's shooting
        function with the period an unknown for an autonomous system. It is periodic only if Newton converges to
        an orbit whose Floquet multipliers lie inside the unit circle (a flow's trivial multiplier 1 excluded), and
        the orbit is attached as ``orbit`` (a :class:`~nldyn.analysis.orbits.orbit.Refinement`;
        ``max_abs_multiplier`` is the distance to the nearest bifurcation). A section that does not repeat but
        approaches an attracting orbit Newton finds (slow convergence near a bifurcation) is that orbit. The
        default; False reads the label from the section and the exponent alone (``orbit`` None).
    rules : tuple of rules
        The regime rules, applied in order (``nldyn.analysis.deciding.regimes``).
    evidence : bool
        Keep the ``Evidence`` (exponent histories, waveform, its frequencies) for figures. It can be
        megabytes per point (one history entry per renormalisation block), so sweeps leave it out.

    Returns
    -------
    Classification
        The label, the period and maxima count, the exponents with their errors, the 0-1 test, the transient
        and the decision trail; ``print`` it to read them.

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it). A run that diverges is a result
        (label "diverged"), never an exception.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> c = nldyn.classify(duffing(), {"gamma": 0.1}, transient=20, periods=40)
    >>> c.label, c.period
    ('period-1 (1 maximum)', 1)
    """
    settings = run_settings(settings, transient=transient, periods=periods, u0=u0, steps_per_period=steps_per_period,
                            dt=dt, section=section, numerics=numerics, observable=observable)
    verify, refine, evidence = flag("verify", verify), flag("refine", refine), flag("evidence", evidence)
    if not isinstance(rules, tuple) or not all(callable(r) for r in rules):
        raise InputError(f"rules = {rules!r}; allowed: a tuple of rule functions (nldyn.analysis.deciding.regimes)")
    check_return_map(settings)
    base = _classify(make_run(system, params, settings), rules, evidence, refine)
    return verified(system, params, settings, rules, base, refine) if verify else base


def verified(system: ForcedSystem, params, settings: RunSettings, rules: tuple[Rule, ...],
             base: Classification, refine: bool = True) -> Classification:
    """``base`` with its ``nldyn.analysis.deciding.verify.Verification``: the point classified again with half
    the step and with twice the transient base discarded (fixed), without evidence."""
    half_step, double_transient = verification_settings(system, params, settings, base)
    half = _classify(make_run(system, params, half_step), rules, False, refine)
    longer = _classify(make_run(system, params, double_transient), rules, False, refine)
    order = observed_order(system, params, settings, base.final_state, base.steps_per_period) \
        if base.status == "ok" else np.nan
    flag_undeclared_kink(system, order, settings.numerics.kink_order)
    return dataclasses.replace(base, verification=verification(base, half, longer, order))


def _classify(run: Run, rules: tuple[Rule, ...], keep_evidence: bool = True, check_orbit: bool = True
              ) -> Classification:
    system, num = run.system, run.numerics
    tr = run.settle()
    use_twin = num.twin_exponent or system.jac is None  # without a Jacobian the twin is the only method
    T, angles, k = run.plan.period, run.angles, run.observable
    adaptive = run.settings.periods is None
    stop = (lambda w: settled(w, num, T, angles)) if adaptive else None
    facts_of = WindowFacts(run, use_twin)
    extend = facts_of.more_periods if adaptive else None
    win = run.measure(tangents=1, twin=use_twin, stop=stop, extend=extend) if run.status == "ok" else None
    if win is not None and win.status == "ok":  # a response still converging gets more transient
        win, tr, trend = extend_while_converging(run, win, tr, lambda: run.measure(1, use_twin, stop, extend))
    if win is None or win.status != "ok":
        return _stopped(run, tr, keep_evidence)
    facts, tangent, twin, scale = facts_of(win)
    main = tangent or twin
    facts = dataclasses.replace(facts, **settling_facts(run, win, facts.period, trend))
    facts, orbit = orbit_facts(run, win, facts, scale) if check_orbit else (facts, None)
    p = facts.period
    reasons: list[str] = []
    cycles = loops = turns = None
    loop_spread = np.nan
    wave_t, wave = np.empty(0), np.empty((0, system.dim))
    if p:
        if facts.orbit is None or facts.orbit.approached is None:
            reasons.append(f"full-period section repeats with period {p} (within {num.period_tol:g} of size "
                           f"{scale:.4g})")
        wave_t, wave = run.waveform(win, p)  # one response period after the window, every step
        if run.continuous:  # a map's iterates have no maxima or loops between them
            cycles = cycles_per_period(wave[:, k], num.prominence)
            loops, loop_spread = distinct_loops(wave[:, k], run.plan.h, num.prominence, num.loop_separation)
        turns = rotations(wave[0], run.cursor.u, angles)
        facts = dataclasses.replace(facts, cycles=cycles, loops=loops)
    regime, reason = decide(facts, rules)
    if system.autonomous and win.full.shape[0] < 2:  # a flow that (almost) never crossed its section
        regime, reason = Regime.UNRESOLVED, (
            f"{win.full.shape[0]} returns to the section {run.plan.plane} in the window (transient: "
            f"{tr.outcome}): the trajectory does not cross it (it settled on an equilibrium, or the plane misses "
            "the attractor); give section= a plane the attractor crosses")
    reasons.append(reason)
    lle, lle_method, lle_error = _exponent(main, regime, orbit, T)
    fractions = region_fractions(system, win.region_counts)
    frequencies = dominant_frequencies(wave[:, k], run.plan.h) if wave.size and run.continuous else []
    evidence = Evidence(tangent, twin, wave_t, wave, frequencies) if keep_evidence else None
    return Classification(
        system=system.name, params=run.params, regime=regime, period=p, cycles=cycles, loops=loops,
        loop_spread=loop_spread, rotations=turns, observable=system.state_names[k], lle=lle,
        lle_method=lle_method, lle_twin=twin.value if twin else np.nan, lle_error=lle_error,
        lle_per_period=lle * T, k01=facts.k01, section_spread=facts.spread, closed_curve=facts.closed_curve,
        diagnostics=_diagnostics(system, fractions), status="ok", diverged_at=None, reasons=tuple(reasons),
        transient=tr, region_fractions=fractions, steps_per_period=run.steps_per_period, thresholds=_thresholds(num),
        extent=win.extent.copy(), sections=np.ascontiguousarray(wrap(win.full, angles)),
        final_state=run.cursor.u.copy(), base_sections=np.ascontiguousarray(wrap(win.sections, angles)),
        period_unit=run.period_unit, observable_index=k, angles=angles, orbit=orbit,
        evidence=evidence,
    )


def _exponent(main, regime: Regime, orbit, T: float) -> tuple[float, str, float]:
    """(lle, method, error): the window's estimate ``main``, or for a periodic response whose orbit Newton
    confirmed stable, its Floquet value ln max|mu| / (p T), exact for the map integrated (error 0); for a flow's
    limit cycle that of the trivial multiplier along the orbit (0 for the flow, about 1e-10 for the RK4 map)."""
    if regime is Regime.PERIODIC and orbit is not None and orbit.stable and orbit.status == "converged":
        time = orbit.period_time if math.isfinite(orbit.period_time) else orbit.period * T
        top = orbit.max_abs_multiplier
        if math.isfinite(orbit.trivial_multiplier):  # a flow: the largest exponent is that along the orbit, 0
            top = max(top, abs(orbit.trivial_multiplier))
        exact = math.log(top) / time if top > 0 else -math.inf
        if math.isfinite(exact):
            return exact, FLOQUET, 0.0
    return main.value, main.method, main.error


def _thresholds(num: Numerics) -> dict[str, float]:
    return {k: getattr(num, k) for k in THRESHOLD_NAMES}


def _diagnostics(system: ForcedSystem, fractions: Mapping[str, float]) -> dict[str, object]:
    """The system's own reading of its switching regions (``Switches.describe``), as named scalars."""
    describe = system.switches.describe if system.switches else None
    if describe is None:
        return {}
    said = describe(fractions)
    ok = isinstance(said, Mapping) and all(isinstance(k, str) and isinstance(v, (str, int, float)) for k, v in
                                           said.items())
    clash = sorted(set(said) & column_names(Classification)) if ok else []
    if not ok or clash:
        raise InputError(f"system {system.name!r}: Switches.describe returned {said!r}; allowed: a mapping of "
                         "names to numbers or strings" + (f", none named like a classification column ({clash})"
                                                           if clash else ""))
    return dict(said)


def _stopped(run: Run, tr: Transient, keep_evidence: bool) -> Classification:
    """The result of a run that ended early: diverged (the state) or tangent overflow (its tangent)."""
    nan, dim, system = float("nan"), run.system.dim, run.system
    u = run.cursor.u
    if run.status == "diverged":
        key, regime = ("diverged" if np.all(np.isfinite(u)) else "non-finite"), Regime.DIVERGED
    else:
        key, regime = run.status, Regime.UNRESOLVED
    reason = STATUS_REASONS[key].format(t=run.stopped_at, bound=run.numerics.runaway_bound,
                                        renorm=run.numerics.renorm_time)
    empty = np.empty((0, dim))
    return Classification(
        system=system.name, params=run.params, regime=regime, period=None, cycles=None, loops=None,
        loop_spread=nan, rotations=None,
        observable=system.state_names[run.observable], lle=nan,
        lle_method="none", lle_twin=nan, lle_error=nan, lle_per_period=nan, k01=nan, section_spread=nan,
        closed_curve=nan,
        diagnostics={}, status=run.status, diverged_at=run.stopped_at if regime is Regime.DIVERGED else None,
        reasons=(reason,), transient=tr, region_fractions={}, steps_per_period=run.steps_per_period,
        thresholds=_thresholds(run.numerics), extent=np.full((2, dim), nan), sections=empty, final_state=u.copy(),
        base_sections=empty, period_unit=run.period_unit, observable_index=run.observable, angles=run.angles,
        evidence=Evidence(None, None, np.empty(0), empty, []) if keep_evidence else None,
    )
