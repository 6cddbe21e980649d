"""Quasi-periodic only when it is.

A periodic response approached slowly gets more transient instead of a label (nldyn/analysis/deciding/convergence.py),
a forced oscillator in the plane whose period map shrinks every area is never called quasi-periodic
(nldyn/analysis/measuring/contraction.py, rule ``area_contracting``), and genuine tori still are: a damped oscillator
driven at two incommensurate frequencies, and a forced self-excited oscillator below its torus breakdown.

One system serves both oscillators, the family x'' - mu (1 - gamma x^2) x' + x^3 = B cos(nu t) of Ueda &
Akamatsu, "Chaotically transitional phenomena in the forced negative-resistance oscillator", IEEE Trans.
Circuits Syst. 28 (1981) 217-224, so that its kernels compile once:

- mu = -k, gamma = 0, nu = 1 is Ueda's oscillator x'' + k x' + x^3 = B cos t of docs/tutorial.md, with the same
  arithmetic term by term (mu (1 - 0 x^2) v = -k v exactly);
- mu = 0.2, gamma = 8, nu = 1.02 is the forced negative-resistance oscillator on which Ueda saw his "broken
  egg", a torus section torn into chaos, on an analog computer in 1961: chaotic at B = 0.35 (Ueda 1981 and
  Y. Ueda, "At the very instant when the author came across an inexperienced behavior", lecture, Kharkov
  2010).
"""

import math

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn import Regime
from nldyn.analysis.deciding.convergence import converging, periods_to_repeat
from nldyn.analysis.deciding.regimes import DEFAULT_RULES, Converging, Facts, area_contracting, decide
from nldyn.analysis.measuring.contraction import plane_contraction
from nldyn.analysis.running.engine import Run
from nldyn.integrator import Integrator, plan_steps
from nldyn.settings import run_settings
from nldyn.validation import two_tone

MU, GAMMA, B, NU = 0, 1, 2, 3


@njit(cache=True)
def family_rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = p[MU] * (1.0 - p[GAMMA] * u[0] * u[0]) * u[1] - u[0] ** 3 + p[B] * math.cos(p[NU] * t)


@njit(cache=True)
def family_jac(t, u, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -2.0 * p[MU] * p[GAMMA] * u[0] * u[1] - 3.0 * u[0] ** 2
    J[1, 1] = p[MU] * (1.0 - p[GAMMA] * u[0] * u[0])


def family_period(p):
    return 2 * math.pi / p["nu"]


def family_decay_time(p):
    return 2.0 / max(abs(p["mu"]), 1e-12)  # Ueda: 2 / k, as in docs/tutorial.md


def family(angles=()) -> nldyn.ForcedSystem:
    return nldyn.ForcedSystem(name="ueda-akamatsu", rhs=family_rhs, jac=family_jac, dim=2, period=family_period,
                              decay_time=family_decay_time, state_names=("x", "v"), initial_state=(1.0, 0.0),
                              defaults={"mu": -0.05, "gamma": 0.0, "B": 7.5, "nu": 1.0}, angles=angles)


SYSTEM = family()
UEDA = {"mu": -0.05, "gamma": 0.0, "nu": 1.0}  # k = 0.05
NEGATIVE_RESISTANCE = {"mu": 0.2, "gamma": 8.0, "nu": 1.02}

UP_ARRIVAL = (2.05596578, 1.27195469)
"""The state the tutorial's up sweep (np.linspace(5, 12, 36), direction "up") arrives at B = 8.0 with, to 8
digits: the last state at B = 7.8, on the chaotic attractor."""


def period_map(system, p):
    plan = plan_steps(system, p, None, nldyn.DEFAULT_NUMERICS)
    integ = Integrator(system, p, plan.h, plan.steps_per_period, 0.0, nldyn.DEFAULT_NUMERICS)

    def P(u):
        cur = integ.cursor(np.asarray(u, dtype=float))
        integ.advance_steps(cur, plan.steps_per_period)
        return cur.u.copy()

    return P


def fixed_point(system, p, guess):
    """A fixed point of the RK4 period map by Newton (central differences, 1e-7) and its multipliers."""
    P, u = period_map(system, p), np.asarray(guess, dtype=float)

    def jacobian(u):
        return np.column_stack([(P(u + d) - P(u - d)) / 2e-7 for d in 1e-7 * np.eye(2)])

    for _ in range(30):
        step = np.linalg.solve(jacobian(u) - np.eye(2), u - P(u))
        u = u + step
        if np.abs(step).max() < 1e-12:
            break
    return u, np.linalg.eigvals(jacobian(u))


def ueda_cycles():
    """Ueda's oscillator at k = 0.05, B = 8 has two period-1 orbits, mirror images under (x, v, t) -> (-x, -v, t + pi);
    their section points at t = 0 (mod 2 pi), as (point, multipliers) pairs."""
    p = SYSTEM.params(B=8.0, **UEDA)
    return [fixed_point(SYSTEM, p, guess) for guess in ((3.25, 0.17), (2.38, -0.31))]


def test_ueda_b8_from_the_down_sweep_is_its_1_cycle():
    # Ueda's chart of steady motions (Y. Ueda, "Steady motions exhibited by Duffing's equation: a picture book
    # of regular and chaotic motions", in P. Holmes (ed.), New Approaches to Nonlinear Problems in Dynamics,
    # SIAM 1980; survey in Chaos Solitons Fractals 1 (1991) 199) has k = 0.05 periodic just above the chaotic
    # band around his attractor (B = 7.5). Checked here against our own period map: the down sweep arrives
    # from the B = 8.2 period-1 orbit (its fixed point) on the period-1 orbit whose multiplier is -0.986, just past a
    # period doubling near B = 7.98, so the section alternates about the fixed point and closes in by 1.4 %
    # per period: after the automatic transient (232 periods) it is 1.6e-5 from repeating (period_tol 1e-6).
    p = SYSTEM.params(B=8.0, **UEDA)
    arrival, _ = fixed_point(SYSTEM, SYSTEM.params(B=8.2, **UEDA), (3.29, 0.11))
    (cycle, mult), _ = ueda_cycles()
    slow = mult[np.argmax(np.abs(mult))].real
    assert -1.0 < slow < -0.98 and np.prod(np.abs(mult)) == pytest.approx(math.exp(-0.05 * 2 * math.pi), rel=1e-5)

    c = nldyn.classify(SYSTEM, p, u0=arrival)
    assert c.label == "period-1 (1 maximum)" and c.period == 1
    assert c.transient.outcome == "extended" and 232 + 200 < c.transient.periods < 3000
    size = float(np.ptp(c.extent, axis=0).max())
    assert np.abs(c.final_state - cycle).max() <= 1e-6 * size  # period_tol of the attractor size
    floquet = math.log(abs(slow)) / (2 * math.pi)  # the largest exponent of a stable cycle
    assert c.lle_method == "floquet" and c.lle == pytest.approx(floquet, rel=1e-5)  # from the orbit Newton found

    # the same point before this change: the automatic transient and the old rules call it quasi-periodic
    no_step = nldyn.DEFAULT_NUMERICS.replace(converging_spread_ratio=0)
    old = nldyn.classify(SYSTEM, p, u0=arrival, numerics=no_step, refine=False,
                         rules=tuple(r for r in DEFAULT_RULES if r is not area_contracting))
    assert old.label == "quasi-periodic" and old.transient.periods == 232
    assert 1e-6 < old.section_spread < 1e-4
    # without the convergence step, Newton reads the same window as the period-1 orbit it approaches, with the
    # multiplier of the period map computed above
    near = nldyn.classify(SYSTEM, p, u0=arrival, numerics=no_step, rules=old_rules())
    assert near.label == "period-1 (1 maximum)" and near.transient.periods == 232
    assert "section approaching the orbit of period 1 that Newton found" in near.reasons[-1]
    assert near.orbit.max_abs_multiplier == pytest.approx(abs(slow), rel=1e-6)
    assert np.abs(near.orbit.state - cycle).max() <= 1e-8 * size


def old_rules():
    return tuple(r for r in DEFAULT_RULES if r is not area_contracting)


def test_ueda_b8_from_the_up_sweep_is_never_quasi_periodic():
    # The up sweep arrives from the chaotic band (below B = 7.98 the period-1 orbits are unstable): this state starts
    # on a chaotic transient, so its last bits decide whether the transient ends before the automatic one
    # does (then the response settles slowly onto one of the two period-1 orbits) or later (then it is still chaotic
    # when measured). Either is a correct reading; quasi-periodic is not, and is what it was before this
    # change where the chaos ends early (as on the machine this test was written on: section 1.2e-4 from
    # repeating after 232 periods).
    p = SYSTEM.params(B=8.0, **UEDA)
    c = nldyn.classify(SYSTEM, p, u0=UP_ARRIVAL)
    assert c.regime in (Regime.PERIODIC, Regime.CHAOTIC)
    if c.regime is Regime.PERIODIC:
        size = float(np.ptp(c.extent, axis=0).max())
        assert c.label == "period-1 (1 maximum)"
        assert min(np.abs(c.final_state - u).max() for u, _ in ueda_cycles()) <= 1e-6 * size


def test_the_mismatch_shrinks_at_the_rate_of_the_slow_multiplier():
    # A section approaching a fixed point with multiplier m closes its period-1 gap by |m| per period, so
    # over the 100 periods between the halves of a 200-period window the mismatch falls by |m|^100.
    p = SYSTEM.params(B=8.0, **UEDA)
    arrival, _ = fixed_point(SYSTEM, SYSTEM.params(B=8.2, **UEDA), (3.29, 0.11))
    slow = max(abs(m) for m in ueda_cycles()[0][1])
    run = Run(SYSTEM, p, run_settings(u0=arrival, periods=200))
    run.settle()
    win = run.measure()
    trend = converging(win.full, None, run.numerics, float(np.ptp(win.extent, axis=0).max()))
    assert trend is not None and trend.period == 1
    # the map is linear about the fixed point up to terms of the order of the distance, 1e-3 of the size
    assert (trend.second / trend.first) ** (1 / 100) == pytest.approx(slow, rel=1e-3)


def test_a_response_still_converging_at_the_cap_is_unresolved():
    p = SYSTEM.params(B=8.0, **UEDA)
    arrival, _ = fixed_point(SYSTEM, SYSTEM.params(B=8.2, **UEDA), (3.29, 0.11))
    capped = nldyn.DEFAULT_NUMERICS.replace(transient_max_periods=300)  # no room after 232 + a 200-period window
    c = nldyn.classify(SYSTEM, p, u0=arrival, numerics=capped, refine=False)
    assert c.regime is Regime.UNRESOLVED and c.transient.outcome == "stationary"
    assert "still converging (spread for period 1 fell from" in c.reasons[-1]
    # Newton on the period map finds the attracting orbit the section approaches: that orbit is the response
    found = nldyn.classify(SYSTEM, p, u0=arrival, numerics=capped)
    assert found.label == "period-1 (1 maximum)" and found.transient.outcome == "stationary"
    assert "slow convergence near a bifurcation" in found.reasons[-1]
    # with the convergence step and the Newton check off, the area argument still refuses a torus
    off = nldyn.classify(SYSTEM, p, u0=arrival, numerics=nldyn.DEFAULT_NUMERICS.replace(converging_spread_ratio=0),
                         refine=False)
    assert off.regime is Regime.UNRESOLVED and "cannot be quasi-periodic" in off.reasons[-1]


def test_ueda_divergence_is_minus_k_and_an_angle_voids_the_argument():
    # div f = -k everywhere for Ueda's oscillator (closed form); the central differences have a rounding
    # error of about 1e-10. A declared angle coordinate (a cylinder) voids the premise.
    p = SYSTEM.params(B=7.5, **UEDA)
    run = Run(SYSTEM, p, run_settings(periods=40))
    run.settle()
    win = run.measure()
    plane = plane_contraction(run, win)
    assert plane.contracting and plane.max_divergence == pytest.approx(-0.05, abs=1e-8)
    run.system = family(angles=("x",))
    plane = plane_contraction(run, win)
    assert not plane.contracting and "angles" in plane.reason


def test_two_incommensurate_tones_stay_quasi_periodic():
    # x'' + 2 zeta x' + x = cos t + cos(golden t), sectioned every 2 pi: a torus although div f = -2 zeta < 0,
    # because f(t + 2 pi, u) != f(t, u): the period map is not the same map from one period to the next.
    system = two_tone()
    c = nldyn.classify(system, periods=400)
    assert c.label == "quasi-periodic"
    run = Run(system, system.params(), run_settings(periods=40))
    run.settle()
    plane = plane_contraction(run, run.measure())
    assert not plane.contracting and "not periodic with the declared period" in plane.reason


def test_the_forced_negative_resistance_oscillator_keeps_its_torus_and_breaks_it():
    # Below the breakdown (B = 0.05, weak forcing off resonance) the self-excited oscillation survives as a
    # torus: a closed-curve section, exponent zero within its band, K ~ 0. At Ueda's B = 0.35 the torus is
    # broken: chaotic, exponent positive, K near 1. Its divergence mu (1 - gamma x^2) is positive inside the
    # limit cycle (up to mu = 0.2 at x = 0), so the area argument must not apply.
    torus = nldyn.classify(SYSTEM, SYSTEM.params(B=0.05, **NEGATIVE_RESISTANCE))
    assert torus.label == "quasi-periodic" and torus.closed_curve <= 1.6 and abs(torus.k01) < 0.2
    broken = nldyn.classify(SYSTEM, SYSTEM.params(B=0.35, **NEGATIVE_RESISTANCE))
    assert broken.label == "chaotic" and broken.lle > 4 * broken.lle_error and broken.k01 > 0.9
    run = Run(SYSTEM, SYSTEM.params(B=0.05, **NEGATIVE_RESISTANCE), run_settings(periods=200))
    run.settle()
    plane = plane_contraction(run, run.measure())
    assert not plane.contracting and 0 < plane.max_divergence <= 0.2 + 1e-8


def _facts(**kw):
    """A section 1.6e-5 from repeating, exponent in its zero band, a closed curve, K low: quasi-periodic
    evidence, as Ueda B = 8 had after the automatic transient."""
    base = dict(period=None, cycles=None, loops=None, lle=-0.003, zero_band=0.0044, k01=0.11, spread=1.6e-5,
                closed_curve=1.0, coordinate="x", numerics=nldyn.DEFAULT_NUMERICS)
    return Facts(**{**base, **kw})


def test_the_area_rule_both_ways():
    regime, reason = decide(_facts(contracting_plane=True, max_divergence=-0.05))
    assert regime is Regime.UNRESOLVED and "cannot be quasi-periodic" in reason and "-0.05" in reason
    assert decide(_facts(contracting_plane=False, max_divergence=0.2))[0] is Regime.QUASI_PERIODIC
    # a significantly positive exponent with a high K is chaos, contracting or not (rule order)
    assert decide(_facts(contracting_plane=True, lle=0.1, k01=0.99))[0] is Regime.CHAOTIC


def test_the_still_converging_rule():
    trend = Converging(1, 1.11e-3, 2.76e-4)
    regime, reason = decide(_facts(converging=trend))
    assert regime is Regime.UNRESOLVED and "spread for period 1 fell from 0.00111 to 0.000276" in reason
    # a period-2 repeat still closing in on period 1 is not a 2-cycle yet
    assert decide(_facts(period=2, cycles=2, loops=1, spread=0.0, converging=trend))[0] is Regime.UNRESOLVED
    # chaos evidence (a significantly positive exponent, K high) outranks a shrinking spread
    assert decide(_facts(converging=trend, lle=0.1, k01=0.99))[0] is Regime.CHAOTIC


def test_converging_on_synthetic_sections():
    # P_i = x* + d m^i: period-1 mismatch d |m|^i |m - 1|, the max over a half at its start, so the halves of
    # n = 200 points give second / first = |m|^100 exactly (up to rounding).
    num, m, i = nldyn.DEFAULT_NUMERICS, -0.95, np.arange(200)[:, None]
    P = np.array([1.0, 2.0]) + 0.1 * m ** i * np.array([1.0, 0.5])
    trend = converging(P, None, num, 1.0)
    assert trend.period == 1 and trend.second / trend.first == pytest.approx(abs(m) ** 100, rel=1e-12)
    # extrapolated to the end of the window and on to period_tol: log(tol / at_end) / log|m| periods
    at_end = trend.second * abs(m) ** 100
    assert periods_to_repeat(trend, 200, 1e-6) == math.ceil(math.log(1e-6 / at_end) / math.log(abs(m)))
    # a rigid rotation by the golden angle (a torus section) and an exact period 2 do not converge
    theta = 2 * math.pi * 0.6180339887498949 * np.arange(200)
    assert converging(np.column_stack([np.cos(theta), np.sin(theta)]), None, num, 2.0) is None
    two = np.tile([[1.0, 0.0], [-1.0, 0.0]], (100, 1))
    assert converging(two, 2, num, 2.0) is None
    # a period-2 repeat that is a period-1 orbit approached with a multiplier near -1 does
    near = np.array([1.0, 2.0]) + 0.1 * (-0.98) ** i * np.array([1.0, 0.5])
    assert converging(near, 2, num, 1.0).period == 1


def test_a_settled_periodic_response_is_not_extended(duff):
    # Jordan & Smith (2007), Sect. 13.3: Duffing at gamma = 0.2 is period-1; nothing changes for it.
    c = nldyn.classify(duff, duff.params(gamma=0.20))
    assert c.label == "period-1 (1 maximum)" and c.transient.outcome == "periodic"
