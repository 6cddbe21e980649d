"""The regimes a response can be in, and the rules that decide between them.

A rule reads the measured :class:`Facts` of a response and either decides (returns its
:class:`Regime` and the reason, in words) or passes (returns None). :func:`nldyn.classify` applies its
``rules`` in order; the first that decides wins, and a response no rule decides is ``UNRESOLVED``.
This is the extension point: a new rule is one function, put where it should act in the tuple passed as
``classify(..., rules=(my_rule, *DEFAULT_RULES))`` (or, for a sweep,
``analyse=functools.partial(classify, rules=...)``). Divergence is decided before any rule (a diverged
run has no facts).

The default rules, in order (docs/numerics.md, "How a label is decided"):

1. periodic section, exponent significantly positive        -> UNRESOLVED (the evidence conflicts)
2. no period, exponent significantly positive, 0-1 K high    -> CHAOTIC
3. no period, exponent significantly positive by both methods (tangent and twin), K still low
                                                             -> CHAOTIC (the exponent decides: K converges
                                                                slowly when the exponent per sample is small)
4. periodic section seen fewer than ``period_repeats`` times  -> UNRESOLVED (a period must repeat)
5. periodic section whose orbit Newton did not confirm (no convergence, or |mu| >= 1)
                                                             -> UNRESOLVED
6. section still approaching a period (the transient at its cap, or fixed) and no stable orbit found there
                                                             -> UNRESOLVED (a slow transient)
7. periodic section (or a section approaching the stable orbit Newton found: slow convergence near a
   bifurcation is that orbit)                                -> PERIODIC
8. no period, exponent not significantly positive, but the period map contracts area in the plane
                                                             -> UNRESOLVED (no invariant circle can
                                                                bound a disc, so it is not a torus)
9. no period, exponent not significantly positive, the section a closed curve and K low
                                                             -> QUASI_PERIODIC
   (not "indistinguishable from 0": a damped system driven at two incommensurate frequencies has a
   negative largest exponent, its second phase not being a state variable)

Before any rule decides, :func:`undecided` says whether a longer window could settle the evidence (the tests
disagree, or the exponent sits in its zero band with neither a torus nor chaos shown, or a period is seen too
few times); ``classify`` then doubles its measuring window, up to ``numerics.extend_max_periods``.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

from ...errors import InputError
from ...numerics import Numerics


class Regime(enum.Enum):
    """What a response is: the verdict of :func:`nldyn.classify`, ``Classification.regime``.

    The regime rules of ``nldyn.analysis.deciding.regimes`` read the measured facts of a response and the first
    that decides gives the regime; a response no rule decides is UNRESOLVED, and divergence is decided before
    any rule. The descriptions below are those of the default rules (``DEFAULT_RULES``; a rule of one's own,
    passed as ``classify(..., rules=(my_rule, *DEFAULT_RULES))``, may decide otherwise). ``str`` of a member
    is its value, which is the ``regime`` column of a sweep's table. The display label
    (``Classification.label``) adds the period and the maxima count of a periodic response
    ("period-1 (9 maxima)"); any other regime is labelled by its value.

    Attributes
    ----------
    PERIODIC : Regime
        Value "periodic": the full-period section repeats (after ``Classification.period`` forcing periods, or
        returns to the section of an autonomous system) at least ``numerics.period_repeats`` times in the window,
        the largest exponent is not significantly positive, and for a forced system Newton on P^p confirms an
        attracting orbit; or the section approaches the attracting orbit Newton finds (slow convergence near a
        bifurcation).
    QUASI_PERIODIC : Regime
        Value "quasi-periodic": the section does not repeat, the largest exponent is not significantly
        positive (not necessarily indistinguishable from 0: a damped system driven at two incommensurate
        frequencies has a negative one), the section is a closed curve (closed-curve ratio at most
        ``numerics.closed_curve_ratio``) and the 0-1 test's K is below ``numerics.k01_threshold``.
    CHAOTIC : Regime
        Value "chaotic": the section does not repeat, the largest exponent is significantly positive and K is
        above ``numerics.k01_threshold``; or, K still below it after the longer window, the exponent is positive
        beyond its band by the tangent method and by the twin (the exponent decides).
    UNRESOLVED : Regime
        Value "unresolved": the evidence does not settle it (``Classification.reasons`` says why): a
        repeating section with a positive exponent, seen too few times, or whose orbit Newton does not confirm,
        a section still converging to a period (a slow transient), a non-repeating section of an
        area-contracting planar map (which cannot be a torus), no rule deciding, an autonomous trajectory that
        does not cross its section, or a run whose tangent overflowed.
    DIVERGED : Regime
        Value "diverged": the run's status, not a rule's verdict (a rule may not return it): the state left
        ``|u| <= numerics.runaway_bound`` or became non-finite.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn import Regime
    >>> from nldyn.models import duffing
    >>> c = nldyn.classify(duffing(), {"gamma": 0.5}, transient=20, periods=200)
    >>> c.regime, str(c.regime), c.label
    (<Regime.CHAOTIC: 'chaotic'>, 'chaotic', 'chaotic')
    >>> nldyn.classify(duffing(), {"gamma": 0.1}, transient=20, periods=40).regime is Regime.PERIODIC
    True
    >>> Regime("quasi-periodic")
    <Regime.QUASI_PERIODIC: 'quasi-periodic'>
    >>> [str(r) for r in Regime]
    ['periodic', 'quasi-periodic', 'chaotic', 'unresolved', 'diverged']
    """

    PERIODIC = "periodic"
    QUASI_PERIODIC = "quasi-periodic"
    CHAOTIC = "chaotic"
    UNRESOLVED = "unresolved"
    DIVERGED = "diverged"

    def __str__(self) -> str:
        return self.value


class Converging(NamedTuple):
    """A section still approaching period ``period`` (full periods): its mismatch for that period (fraction
    of the attractor size) was ``first`` over the first half of the measuring window and ``second`` over
    the second half (``nldyn.analysis.deciding.convergence``)."""

    period: int
    first: float
    second: float


class OrbitCheck(NamedTuple):
    """What Newton on the period-``period`` map P^p said about a periodic reading of the section
    (``nldyn.analysis.deciding.orbitcheck``): ``status`` ("converged" or why not), ``max_abs_multiplier`` and
    ``leading_kind`` of its Floquet multipliers; ``approached`` the largest distance of the window's section points
    from the orbit (fraction of the attractor size) over the first and the second half of the window when the
    section was not repeating yet but approaching it (None when the section repeats already)."""

    period: int
    status: str
    max_abs_multiplier: float
    leading_kind: str
    approached: tuple[float, float] | None = None

    @property
    def confirmed(self) -> bool:
        """Newton converged and every multiplier is inside the unit circle (an attracting orbit)."""
        return self.status == "converged" and self.max_abs_multiplier < 1.0

    def said(self) -> str:
        if self.status != "converged":
            return f"Newton on P^{self.period} from the section point did not converge ({self.status})"
        return (f"Newton on P^{self.period} converged: max |mu| = {self.max_abs_multiplier:.4g} "
                f"({self.leading_kind})")


@dataclass(frozen=True)
class Facts:
    """What was measured on a response, as the rules read it.

    ``period`` full excitation periods after which the full-period section repeats (None: it does not,
    up to ``numerics.max_period``); ``cycles`` prominent maxima of the observable per response
    period and ``loops`` how many of those loops differ visibly (None if not periodic); ``lle`` the largest
    exponent (per unit time) and ``zero_band`` the band around 0 within which it counts as not positive;
    ``k01`` the 0-1 test's K; ``spread`` how far the section is from repeating (fraction of the attractor
    size); ``closed_curve`` the closed-curve ratio of the section; ``coordinate`` the name of the observable;
    ``converging`` the period the section is still approaching when the measuring window ends
    (:class:`Converging`; None if it is not approaching one); ``contracting_plane`` True if the state is 2-D
    with no angle coordinate, f(t + T, u) = f(t, u) for the declared period T and the divergence (trace of
    df/du) is negative at every sampled state (checked only for a section that does not repeat),
    ``max_divergence`` the largest sampled divergence (per unit time; NaN if not sampled); ``lle_error`` the
    exponent's standard error, ``lle_twin`` and ``twin_band`` the twin trajectory's estimate and its own zero band
    (NaN when no twin ran); ``repeats`` (a property) how many times the period fits in the window (None without
    a period or a window length);
    ``window_periods`` the window's length in full periods (returns, for a flow); ``k01_samples`` the samples
    the 0-1 test read and ``sample_time`` their spacing (time unit); ``orbit`` what Newton said about the
    periodic reading (:class:`OrbitCheck`; None if not checked: an autonomous system, or ``refine=False``).
    """

    period: int | None
    cycles: int | None
    loops: int | None
    lle: float
    zero_band: float
    k01: float
    spread: float
    closed_curve: float
    coordinate: str
    numerics: Numerics
    converging: Converging | None = None
    contracting_plane: bool = False
    max_divergence: float = math.nan
    lle_error: float = math.nan
    lle_twin: float = math.nan
    twin_band: float = math.nan
    window_periods: int = 0
    k01_samples: int = 0
    sample_time: float = math.nan
    orbit: OrbitCheck | None = None

    @property
    def repeats(self) -> int | None:
        return self.window_periods // self.period if self.period and self.window_periods else None


Rule = Callable[[Facts], "tuple[Regime, str] | None"]


def still_converging(f: Facts):
    if f.converging is not None:
        c = f.converging
        return Regime.UNRESOLVED, (f"still converging (spread for period {c.period} fell from {c.first:.3g} to "
                                   f"{c.second:.3g} between the halves of the window): it needs a longer transient "
                                   f"(an automatic one stops at transient_max_periods = "
                                   f"{f.numerics.transient_max_periods})")
    return None


def periodic_but_positive(f: Facts):
    if f.period and f.lle > f.zero_band:
        return Regime.UNRESOLVED, f"but the largest exponent {f.lle:.3g} > {f.zero_band:.3g} is positive"
    return None


def too_few_repeats(f: Facts):
    n = f.numerics
    if f.period and f.repeats is not None and f.repeats < n.period_repeats:
        return Regime.UNRESOLVED, (f"but period {f.period} fits only {f.repeats} times in the window of "
                                   f"{f.window_periods} periods; a period counts once it repeats period_repeats = "
                                   f"{n.period_repeats} times")
    return None


def unconfirmed_period(f: Facts):
    o = f.orbit
    if f.period and o is not None and not o.confirmed:
        why = "" if o.status != "converged" else ", an orbit that is not attracting"
        return Regime.UNRESOLVED, f"but {o.said()}{why}: the periodic reading is not confirmed"
    return None


def periodic(f: Facts):
    if f.period:
        reason = (f"{f.cycles} prominent {'maximum' if f.cycles == 1 else 'maxima'} of {f.coordinate} per response "
                  "period")
        o = f.orbit
        if o is not None and o.approached is not None:
            a, b = o.approached
            reason = (f"section approaching the orbit of period {o.period} that Newton found (distance {a:.3g} -> "
                      f"{b:.3g} over the halves of the window; max |mu| = {o.max_abs_multiplier:.4g}, "
                      f"{o.leading_kind}): slow convergence near a bifurcation; {reason}")
        elif o is not None:
            reason = f"{o.said()}; {reason}"
        return Regime.PERIODIC, reason
    return None


def chaotic(f: Facts):
    n = f.numerics
    if not f.period and f.lle > f.zero_band and f.k01 > n.k01_threshold:
        return Regime.CHAOTIC, (f"section does not repeat (spread {f.spread:.3g}); exponent {f.lle:.3g} > "
                                f"{f.zero_band:.3g}; K = {f.k01:.2f} > {n.k01_threshold}")
    return None


def chaotic_by_exponent(f: Facts):
    """The exponent outweighs a 0-1 test still below its threshold: positive beyond its zero band by the tangent
    method and, when a twin ran, by the twin too (two independent estimates). K converges slowly when the
    exponent per sample is small (Gottwald & Melbourne 2009: the test needs series much longer than the time the
    dynamics takes to decorrelate), while the exponent's error is measured and shrinks as the window grows."""
    n = f.numerics
    twin_agrees = math.isnan(f.lle_twin) or f.lle_twin > f.twin_band
    if f.period or not f.lle > f.zero_band or not twin_agrees:
        return None
    sigmas = f"{f.lle / f.lle_error:.1f} standard errors" if f.lle_error > 0 else "beyond its floor"
    twin = "" if math.isnan(f.lle_twin) else f", the twin's {f.lle_twin:.3g} > {f.twin_band:.3g} agrees"
    k = "K not measured" if math.isnan(f.k01) else f"K = {f.k01:.2f} <= {n.k01_threshold}"
    per_sample = f.lle * f.sample_time
    return Regime.CHAOTIC, (f"section does not repeat (spread {f.spread:.3g}); exponent {f.lle:.3g} > "
                            f"{f.zero_band:.3g} ({sigmas} above 0){twin}; {k} over {f.k01_samples} samples, "
                            f"but the exponent decides: {per_sample:.3g} per sample, so K converges slowly "
                            f"(window {f.window_periods} periods)")


def area_contracting(f: Facts):
    if not f.period and f.contracting_plane and f.lle <= f.zero_band:
        return Regime.UNRESOLVED, (f"section does not repeat (spread {f.spread:.3g}), but it cannot be quasi-periodic: "
                                   "the state is 2-D, f is periodic with the declared period and its divergence is "
                                   f"negative at every sampled state (at most {f.max_divergence:.3g}), so the period "
                                   "map shrinks every area, and an invariant closed curve would bound a disc that "
                                   "the map sends onto itself; a slow transient")
    return None


def quasi_periodic(f: Facts):
    n = f.numerics
    if not f.period and f.lle <= f.zero_band and f.closed_curve <= n.closed_curve_ratio and f.k01 < n.k01_threshold:
        inside = "" if f.orbit is None else f"; inside it, {f.orbit.said()}"
        return Regime.QUASI_PERIODIC, (f"section does not repeat (spread {f.spread:.3g}); exponent {f.lle:.3g} <= "
                                       f"{f.zero_band:.3g}; closed-curve ratio {f.closed_curve:.3g} <= "
                                       f"{n.closed_curve_ratio}, K = {f.k01:.2f}{inside}")
    return None


DEFAULT_RULES: tuple[Rule, ...] = (periodic_but_positive, chaotic, chaotic_by_exponent, too_few_repeats,
                                   unconfirmed_period, still_converging, periodic, area_contracting, quasi_periodic)


def undecided(f: Facts) -> bool:
    """Whether a longer measuring window could settle the evidence, so that ``classify`` extends it: a repeating
    section with a positive exponent, or seen fewer than ``numerics.period_repeats`` times; a section that does
    not repeat where the exponent and the 0-1 test disagree (one says chaos, the other not), where the exponent is
    inside its zero band but above ``numerics.lle_undecided_sigmas`` standard errors (more window may show it
    positive), or where it is not positive but the section is no closed curve either (neither a torus nor chaos
    is shown yet)."""
    n = f.numerics
    positive = f.lle > f.zero_band
    if f.period:
        return positive or (f.repeats is not None and f.repeats < n.period_repeats)
    if positive != (f.k01 > n.k01_threshold):
        return True
    if not positive and f.lle > n.lle_undecided_sigmas * f.lle_error:
        return True
    return not positive and not f.closed_curve <= n.closed_curve_ratio


def decide(facts: Facts, rules: tuple[Rule, ...] = DEFAULT_RULES) -> tuple[Regime, str]:
    """The first rule's decision, or UNRESOLVED with the facts that no rule settled."""
    for rule in rules:
        name = getattr(rule, "__name__", repr(rule))
        try:
            verdict = rule(facts)
        except Exception as exc:  # noqa: BLE001 - a user's rule: name it and what it raised
            raise InputError(f"rule {name!r} raised {type(exc).__name__}: {exc}") from None
        if verdict is not None:
            if not (isinstance(verdict, tuple) and len(verdict) == 2 and isinstance(verdict[0], Regime)
                    and isinstance(verdict[1], str)):
                raise InputError(f"rule {name!r} returned {verdict!r}; a rule returns None or (Regime, reason string)")
            if verdict[0] is Regime.DIVERGED:
                raise InputError(f"rule {name!r} returned Regime.DIVERGED; divergence is the run's status, decided "
                                 "before any rule")
            if verdict[0] is Regime.PERIODIC and not facts.period:
                raise InputError(f"rule {name!r} returned Regime.PERIODIC for a response whose section does not "
                                 "repeat (facts.period is None)")
            return verdict
    if facts.period:
        return Regime.UNRESOLVED, "periodic, but no rule applies"
    return Regime.UNRESOLVED, (f"section does not repeat (spread {facts.spread:.3g}); exponent {facts.lle:.3g} "
                               f"(zero band {facts.zero_band:.3g}), K = {facts.k01:.2f}, closed-curve ratio "
                               f"{facts.closed_curve:.3g}: no rule applies")


def display_label(regime: Regime, period: int | None, cycles: int | None) -> str:
    """The label printed and plotted. A periodic response leads with its period, in forcing periods as the
    field reads "period-n", and gives its maxima per response period second: "period-2 (3 maxima)",
    "period-1 (1 maximum)". Anything else is the regime's name ("chaotic", "quasi-periodic", ...)."""
    if regime is Regime.PERIODIC and period is not None:
        if cycles is None:
            return f"period-{period}"
        return f"period-{period} ({maxima(cycles)})"
    return regime.value


def maxima(n: int) -> str:
    """"1 maximum", "n maxima": the count of a periodic response's maxima in words."""
    return f"{n} {'maximum' if n == 1 else 'maxima'}"
