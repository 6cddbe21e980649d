"""Weak chaos, long periods and slow convergence on systems nobody here wrote.

The decision rules of ``nldyn.analysis.deciding.regimes``: an undecided response gets a longer window
(``numerics.extend_max_periods``); an exponent positive beyond its zero band by both methods outweighs a 0-1
test still below its threshold; a periodic reading is confirmed by Newton on P^p; a section approaching an
attracting orbit is that orbit; a torus shows the unstable orbit inside it.
"""

import math

import numpy as np
import pytest
from _plain_rk4 import largest_exponent
from _reference_systems import brusselator_jac, brusselator_rhs, forced_brusselator, gear_pair

import nldyn
from nldyn import Regime
from nldyn.analysis.deciding.regimes import Facts, OrbitCheck, chaotic_by_exponent, decide, undecided

NUM = nldyn.DEFAULT_NUMERICS


def facts(**changes):
    base = dict(period=None, cycles=None, loops=None, lle=0.0, zero_band=1e-3, k01=0.0, spread=0.1,
                closed_curve=1.1, coordinate="x", numerics=NUM, lle_error=2.5e-4)
    return Facts(**{**base, **changes})


def test_the_exponent_decides_against_a_slow_k_only_when_both_methods_agree():
    """Synthetic facts: lambda = 0.012 +- 0.001 (12 sigma), K = 0.3. Chaotic when the twin agrees (or did not
    run), not when the twin's estimate is inside its own band."""
    weak = facts(lle=0.012, zero_band=0.004, lle_error=0.001, k01=0.3, closed_curve=5.0, window_periods=1600,
                 k01_samples=1600, sample_time=7.76)
    regime, reason = decide(weak)
    assert regime is Regime.CHAOTIC and "the exponent decides" in reason and "12.0 standard errors" in reason
    assert decide(facts(**{**weak.__dict__, "lle_twin": 0.011, "twin_band": 0.005}))[0] is Regime.CHAOTIC
    assert chaotic_by_exponent(facts(**{**weak.__dict__, "lle_twin": 0.003, "twin_band": 0.005})) is None
    assert decide(facts(**{**weak.__dict__, "period": 3}))[0] is Regime.UNRESOLVED


@pytest.mark.parametrize("changes, extend", [
    ({"lle": 0.01, "zero_band": 0.004, "k01": 0.3}, True),                  # exponent says chaos, K does not
    ({"lle": 0.0, "k01": 0.9}, True),                                       # K says chaos, the exponent does not
    ({"lle": 0.0007, "lle_error": 2.5e-4}, True),                          # 2.8 sigma, inside the 4-sigma band
    ({"lle": 0.0001, "lle_error": 2.5e-4, "closed_curve": 9.0}, True),     # neither a torus nor chaos
    ({"lle": 0.0001, "lle_error": 2.5e-4}, False),                         # a torus: closed curve, K low
    ({"lle": 0.05, "zero_band": 0.004, "k01": 0.95}, False),                # chaos: both agree
    ({"period": 2, "window_periods": 40, "lle": -0.1}, False),              # a settled period, seen 20 times
    ({"period": 2, "window_periods": 40, "lle": 0.01}, True),               # a period with a positive exponent
    ({"period": 30, "window_periods": 90, "lle": -0.1}, True),              # a period seen 3 < 4 times
])
def test_undecided_is_what_a_longer_window_could_settle(changes, extend):
    assert undecided(facts(**changes)) is extend


def test_an_unconfirmed_or_rarely_repeated_period_is_not_periodic():
    settled = dict(period=14, window_periods=196, lle=-0.01, cycles=3, loops=3, spread=0.0)  # seen 14 times
    assert decide(facts(**settled, orbit=OrbitCheck(14, "converged", 0.8, "real, positive")))[0] is Regime.PERIODIC
    for orbit in (OrbitCheck(14, "not converged", math.nan, "none"), OrbitCheck(14, "converged", 1.3, "complex pair")):
        regime, reason = decide(facts(**settled, orbit=orbit))
        assert regime is Regime.UNRESOLVED and "not confirmed" in reason
    regime, reason = decide(facts(**{**settled, "window_periods": 42}))  # seen 3 times
    assert regime is Regime.UNRESOLVED and "period_repeats = 4" in reason


@pytest.fixture(scope="module")
def brusselator():
    return forced_brusselator()


def test_weak_chaos_of_the_forced_brusselator_is_chaotic_from_ten_starts_at_six_phases(brusselator):
    """Kai & Tomita's forced Brusselator at A = 0.05, w = 0.81: one attractor, entered from 10 initial states and
    sampled at 6 phases of the forcing. Every classification is chaotic (before the longer windows and the
    exponent's rule: 1 of 6 phases from the first state). The plain RK4's exponent over 16,000 periods is
    0.01502 +- 0.00024; at least 95 % of the 60 estimates agree with it within 3 combined standard errors (3 do
    not, at 3.7-5.6 sigma: on this attractor the batch error of a 400-1600-period window is at times too small,
    docs/numerics.md), and their mean within 3 standard errors of the mean."""
    rng = np.random.default_rng(29)
    starts = [(0.4, 3.0), *(tuple(rng.uniform((0.2, 1.0), (2.0, 5.0))) for _ in range(9))]
    p = brusselator.params()
    reference, ref_error = largest_exponent(brusselator_rhs, brusselator_jac, (0.4, 3.0), p.values,
                                            2 * math.pi / p["w"], periods=16000, batches=16)
    assert 0.010 < reference < 0.020  # weak: about 0.12 per forcing period
    labels, far, estimates = [], [], []
    for phase in np.arange(6) * np.pi / 3:
        for u0 in starts:
            c = nldyn.classify(brusselator, brusselator.params(phase=phase), u0=u0, evidence=False)
            labels.append(c.label)
            estimates.append(c.lle)
            if abs(c.lle - reference) > 3 * math.hypot(c.lle_error, ref_error):
                far.append((phase, u0, c.lle, c.lle_error))
    assert labels == ["chaotic"] * 60, sorted(set(labels))
    assert len(far) <= 3, (reference, ref_error, far)
    mean_error = np.std(estimates, ddof=1) / math.sqrt(len(estimates))
    assert abs(np.mean(estimates) - reference) < 3 * math.hypot(mean_error, ref_error)


def test_a_fixed_window_is_the_callers_and_is_not_extended(brusselator):
    c = nldyn.classify(brusselator, transient=100, periods=200, evidence=False)
    assert c.sections.shape[0] == 200


@pytest.fixture(scope="module")
def gear_band():
    pair = gear_pair()
    return nldyn.sweep(pair, "Omega", np.linspace(1.18, 1.45, 28), direction="both", workers=1)


def test_the_gear_pair_band_chaotic_where_the_exponent_is_positive_and_every_period_confirmed(gear_band):
    """The issue's 2-degree-of-freedom gear pair over Omega = 1.18-1.45 from the sweep's own starts: before,
    6 points with an exponent more than 4 standard errors above zero were unresolved (K 0.08-0.36) and long
    periods flickered (period-24 and period-12 between period-5 points)."""
    positive = [c for c in gear_band.results if c.status == "ok" and c.lle > max(4 * c.lle_error, NUM.lle_zero_floor)]
    assert len(positive) >= 8
    assert all(c.regime is Regime.CHAOTIC for c in positive), [(c.params["Omega"], c.label) for c in positive]
    periodic = [c for c in gear_band.results if c.regime is Regime.PERIODIC]
    assert len(periodic) >= 20
    for c in periodic:
        assert c.orbit is not None and c.orbit.status == "converged" and c.orbit.stable, c.reasons
        assert c.orbit.period == c.period
        assert c.lle < 0  # the multipliers say so too: ln max|mu| / (p T) < 0
    for c in gear_band.results:
        if c.regime is Regime.QUASI_PERIODIC:  # a torus: the unstable orbit inside it has a complex pair
            assert c.orbit is not None and c.orbit.leading_kind == "complex pair" and c.orbit.max_abs_multiplier > 1


def test_a_periodic_reading_newton_cannot_confirm_is_unresolved_and_says_why():
    """End to end: Duffing's period-2 orbit at gamma = 0.28 with a Newton tolerance no residual reaches (1e-30,
    below rounding): the reading is not confirmed, the label is unresolved, the window's exponent is kept. With
    the default tolerance the same window is periodic with the orbit's exact exponent, -delta / 2 (complex pair)."""
    from nldyn.models import duffing

    strict = NUM.replace(newton_tol=1e-30, newton_max_iter=2)
    c = nldyn.classify(duffing(), {"gamma": 0.28}, transient=50, periods=40, numerics=strict, evidence=False)
    assert c.regime is Regime.UNRESOLVED and c.period == 2
    assert "did not converge (no descent): the periodic reading is not confirmed" in c.reasons[-1]
    assert c.orbit.status == "no descent" and c.lle_method == "tangent"  # rounding: no step lowers the residual
    ok = nldyn.classify(duffing(), {"gamma": 0.28}, transient=50, periods=40, evidence=False)
    delta = duffing().params()["delta"]
    assert ok.label == "period-2 (2 maxima)" and ok.lle_method == "floquet"
    assert ok.lle == pytest.approx(-delta / 2, rel=1e-6)  # the RK4 map: -0.14999999569 at 256 steps per period
