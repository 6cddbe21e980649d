"""Exponents you can trust: the standard error against independent windows and a
closed form, rtol windows that grow on the same trajectory, autonomous spectra, the finite-difference
Jacobian of systems without ``jac``, and the convergence check's sensitivity in the error bar.

References (values per unit time, natural logarithms):
- Lorenz (10, 28, 8/3): 0.9056, 0, -14.5723; Rössler (0.2, 0.2, 5.7): 0.0714, 0, -5.3943. Sprott, Chaos and
  Time-Series Analysis (Oxford 2003), Table A.3; the Rössler triple is also quoted as "Prof. Sprott's known
  values" in answers found with the library's search (pages corpus: "Lyapunov Exponent for the Rössler
  System", a Mathematica Stack Exchange thread mirrored in nvidia/Nemotron-CC-Math-v1).
- Forced van der Pol x'' - d (1 - x^2) x' + x = a cos(w t), d = a = 5, w = 2.466: Parlitz & Lauterborn,
  Phys. Rev. A 36, 1428 (1987), Fig. 10a, and Geist, Parlitz & Lauterborn, Prog. Theor. Phys. 83, 875
  (1990), Fig. 6. The search found no table of these values, only a reading of Geist et al.'s Fig. 6,
  lambda = (0.085, -6.7), that tkf/LyapunovExponents.jl (src/examples/van_der_pol.jl) tests with a 20 %
  tolerance; that is the published number this file can check against (see the test).
- The sum of the exponents is the mean trace of the Jacobian (Liouville): -(sigma + 1 + beta) for Lorenz.
"""

import dataclasses
import math

import numpy as np
import pytest
from _reference_systems import van_der_pol, vdp_period

import nldyn
from nldyn import InputError
from nldyn.analysis.deciding.verify import Verification
from nldyn.analysis.measuring.exponents import exponent_from_logs, standard_error
from nldyn.analysis.running.engine import Run
from nldyn.integrator import Integrator
from nldyn.models import duffing, lorenz, rossler, spur_gear

LORENZ = (0.9056, 0.0, -14.5723)  # Sprott (2003), Table A.3
ROSSLER = 0.0714  # Sprott (2003), Table A.3


@pytest.fixture(scope="module")
def vdp():
    """The forced van der Pol oscillator of Parlitz & Lauterborn (1987), chaotic at d = a = 5, w = 2.466."""
    return van_der_pol()


def without_jac(system):
    """The same system without its Jacobian: tangent vectors then follow central differences of rhs."""
    return dataclasses.replace(system, jac=None, name=f"{system.name}-without-jac")


# --- the standard error ------------------------------------------------------------------------------
def test_standard_error_of_a_random_walk_with_a_bounded_part_matches_the_closed_form():
    """Synthetic block growths g_i = m + eta_i + b_(i+1) - b_i (eta, b independent normal, sd s and c): the
    mean over n blocks has variance (n s^2 + 2 c^2) / n^2 exactly. Over 400 windows the mean squared
    estimate must be within 10 % of it (measured 1.02; the estimated error scatters by 20 % per window, so the
    mean over 400 is known to about 2 %); batch means of the same windows see the bounded part once per
    batch and come out 2.4 times too large (squared) here."""
    rng = np.random.default_rng(5)
    n, s, c, windows = 400, 0.3, 2.0, 400
    est, batch = [], []
    for _ in range(windows):
        b = rng.normal(0.0, c, n + 1)
        g = 0.1 + rng.normal(0.0, s, n) + np.diff(b)
        est.append(standard_error(g, 1.0, 8) ** 2)
        means = np.array([x.mean() for x in np.array_split(g, 8)])
        batch.append(means.var(ddof=1) / 8)
    exact = (n * s**2 + 2 * c**2) / n**2
    assert np.mean(est) == pytest.approx(exact, rel=0.10)
    assert np.mean(batch) > 2 * exact  # what the estimator replaces


def test_the_error_of_a_window_is_the_scatter_of_independent_windows(vdp):
    """16 consecutive 200-period windows of the chaotic van der Pol oscillator: the scatter of their
    exponents against the mean of their standard errors. With 16 windows the scatter is known to about 18 %
    (1 / sqrt(2 x 15)) and the mean error to about 7 %, so an honest error gives a ratio in [0.55, 1.6]
    (three times that). Measured 0.89; the former 8 batch means give 0.38 (errors 2.7 times too large)."""
    run = Run(vdp, None, nldyn.RunSettings(periods=200))
    run.settle()
    values, errors = [], []
    for _ in range(16):
        w = run.measure(tangents=1, twin=False)
        e = exponent_from_logs(w.tangent_log, w.block_time, run.numerics.lyapunov_batches, run.plan.period, "t")
        values.append(e.value)
        errors.append(e.error)
    ratio = np.std(values, ddof=1) / np.mean(errors)
    assert 0.55 <= ratio <= 1.6, f"scatter {np.std(values, ddof=1):.4g}, mean error {np.mean(errors):.4g}"


# --- rtol -----------------------------------------------------------------------------------------------
def test_van_der_pol_with_rtol(vdp):
    """rtol = 0.01: the window doubles from 100 periods until the error is at most 1 % of the exponent.
    Measured 0.0977 +- 0.0009 per unit time (25,600 periods, 0.3 s); 0.0968 +- 0.0008 with half the step;
    100,000 periods give 0.0979 +- 0.0004. The one published number found, 0.085 read off Geist et al. (1990)
    Fig. 6, is checked with the 20 % its reader (LyapunovExponents.jl) allows: a figure reading cannot support
    the 1.5 % asked for. What can be checked is that the error bar covers what longer and finer runs give."""
    e = nldyn.lyapunov(vdp, periods=100, rtol=0.01)
    assert e.rtol_met is True and e.rtol == 0.01
    assert e.error <= 0.01 * e.value
    assert e.measured_time > 100 * vdp_period(vdp.params())  # it did grow
    assert e.value == pytest.approx(0.085, rel=0.20)
    half = nldyn.lyapunov(vdp, periods=100, rtol=0.01, steps_per_period=512)
    # h and h/2 are different stretches of a chaotic trajectory: they agree within 3 combined errors
    assert abs(half.value - e.value) <= 3 * math.hypot(half.error, e.error)
    long = nldyn.lyapunov(vdp, periods=100_000)
    assert abs(long.value - e.value) <= 3 * math.hypot(long.error, e.error)


def test_rtol_windows_continue_the_same_trajectory(vdp):
    """Growing in chunks changes nothing but the length: the rtol result equals, to the bit, one fixed window
    of the same number of periods (the kernel state carries on, step i at t0 + i h)."""
    grown = nldyn.lyapunov(vdp, periods=50, rtol=0.05)
    periods = round(grown.measured_time / vdp_period(vdp.params()))
    assert periods % 50 == 0 and periods > 50
    fixed = nldyn.lyapunov(vdp, periods=periods)
    assert (grown.value, grown.error) == (fixed.value, fixed.error)
    assert np.array_equal(grown.history, fixed.history)


def test_rtol_not_met_is_a_result(vdp):
    num = nldyn.DEFAULT_NUMERICS.replace(lyapunov_max_windows=3)
    e = nldyn.lyapunov(vdp, periods=20, rtol=1e-4, numerics=num)
    assert e.rtol_met is False and math.isfinite(e.value) and e.error > 1e-4 * e.value
    assert round(e.measured_time / vdp_period(vdp.params())) == 3 * 20  # the cap: 3 windows
    assert nldyn.lyapunov(vdp, periods=20).rtol_met is None


def test_rossler_largest_exponent_with_rtol():
    """The shipped model with its default step (natural period / 256). rtol = 0.01 stops at an error of
    1 %, so Sprott's 0.0714 must lie within 3 of its errors (measured 0.0702 +- 0.0005, -2.4 errors, 32,000
    time units); 1.5 % is 3 errors at rtol = 0.005 (measured 0.0711 +- 0.0003, -0.4 %). A 10^6-unit run gives
    0.07133 +- 0.0001 at this step, 0.07137 at dt = 0.01 and 0.07139 at 0.005: no step effect."""
    e = nldyn.lyapunov(rossler(), duration=1000.0, rtol=0.01)
    assert e.rtol_met is True and e.error <= 0.01 * e.value
    assert abs(e.value - ROSSLER) <= 3 * e.error
    fine = nldyn.lyapunov(rossler(), duration=1000.0, rtol=0.005)
    assert fine.rtol_met is True and fine.value == pytest.approx(ROSSLER, rel=0.015)


def test_autonomous_spectrum_with_rtol(lor):
    """rtol applies to the largest exponent of the spectrum: from 100 time units until its error is 1 %
    (measured 0.9006 +- 0.0065 after 400 time units)."""
    s = nldyn.lyapunov_spectrum(lor, dt=0.005, duration=100.0, rtol=0.01)
    assert s.rtol_met is True and s.method == "qr" and s.measured_time > 100.0
    assert s.errors[0] <= 0.01 * s.exponents[0]
    assert s.exponents[0] == pytest.approx(LORENZ[0], rel=0.03)  # three times the 1 % asked for


# --- Lorenz spectrum: analytic and finite-difference Jacobian --------------------------------------------
@pytest.mark.parametrize("jacobian", ["analytic", "finite differences"])
def test_lorenz_spectrum(lor, jacobian):
    """Sprott's (0.9056, 0, -14.5723) within 1 % (the zero within 1 % of the largest exponent) over 6000 time
    units, where 1 % of the largest is 4 standard errors (measured +0.27 %, both Jacobians); their sum is
    the trace -(sigma + 1 + beta) = -13.6667 within 1e-3 relative (Gram-Schmidt over a renormalisation
    block of 2 time units, where the third vector shrinks by e^-29 against the first, loses about 1e-4;
    measured 1.2e-4 analytic, 3.7e-4 finite differences)."""
    system = lor if jacobian == "analytic" else without_jac(lor)
    s = nldyn.lyapunov_spectrum(system, dt=0.005, duration=6000.0)
    assert s.method == ("qr" if jacobian == "analytic" else "qr (finite-difference Jacobian)")
    assert s.exponents[0] == pytest.approx(LORENZ[0], rel=0.01)
    assert abs(s.exponents[1]) <= 0.01 * LORENZ[0]
    assert s.exponents[2] == pytest.approx(LORENZ[2], rel=0.01)
    assert s.total == pytest.approx(-(10.0 + 1.0 + 8.0 / 3.0), rel=1e-3)


def test_tangent_exponent_without_a_jacobian_is_named_so(lor):
    free = without_jac(lor)
    e = nldyn.lyapunov(free, dt=0.005, duration=300.0)
    assert e.method == "tangent (finite-difference Jacobian)"
    exact = nldyn.lyapunov(lor, dt=0.005, duration=300.0)
    # the same trajectory; the Jacobians differ by rounding (1e-11), which chaos amplifies only slowly here
    assert e.value == pytest.approx(exact.value, rel=1e-6)
    assert exact.method == "tangent"


@pytest.mark.parametrize("factory", [lorenz, rossler, duffing, spur_gear])
def test_finite_difference_jacobian_against_the_analytic_one(factory):
    """Central differences with the step eps^(1/3) max(1, |u_j|): truncation h^2 f'''/6 and rounding eps f / h
    balance at about eps^(2/3) = 4e-11 relative. Measured at 6 visited states (away from switching
    surfaces): Lorenz 1.1e-11, Rössler 2e-12, Duffing 3.7e-11, spur gear (tabulated excitation, backlash)
    6.5e-12, curve-face gear 2.3e-10 (its stiffness terms are 1e3 times its state scale). Required: 1e-9 of
    the largest entry; forward differences (sqrt(eps) = 1.5e-8) would fail it."""
    system = factory()
    p = system.params()
    traj = nldyn.simulate(system, dt=0.01, duration=5.0) if system.autonomous else nldyn.simulate(system, p, periods=2)
    free_system = without_jac(system)
    exact, free = Integrator(system, p, 0.01), Integrator(free_system, free_system.coerce(dict(p)), 0.01)
    g = np.empty(system.switches.size) if system.switches else None
    checked = 0
    for k in np.linspace(traj.u.shape[0] // 3, traj.u.shape[0] - 1, 12).astype(int):
        u = traj.u[k]
        if g is not None:
            system.switches.function(u, p.kernel, g)
            if np.any(np.abs(g) < 1e-3):  # f is not differentiable on a switching surface
                continue
        J, Jfd = exact.jacobian(traj.t[k], u), free.jacobian(traj.t[k], u)
        assert np.abs(Jfd - J).max() <= 1e-9 * np.abs(J).max()
        checked += 1
    assert checked >= 6


# --- inputs ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw", [{"rtol": 0}, {"rtol": -0.1}, {"rtol": float("nan")}, {"rtol": True}, {"rtol": "1%"}])
def test_bad_rtol_is_an_input_error(lor, kw):
    with pytest.raises(InputError, match="rtol"):
        nldyn.lyapunov(lor, dt=0.01, duration=10.0, **kw)


@pytest.mark.parametrize("call", [nldyn.lyapunov, nldyn.lyapunov_spectrum])
@pytest.mark.parametrize("kw, word", [({"dt": 0.0, "duration": 10.0}, "dt"), ({"dt": -1.0, "duration": 10.0}, "dt"),
                                      ({"dt": float("inf"), "duration": 10.0}, "dt"),
                                      ({"dt": "0.01", "duration": 10.0}, "dt"), ({"dt": 0.01}, "duration"),
                                      ({"dt": 0.01, "duration": 0.0}, "duration"),
                                      ({"dt": 0.01, "duration": float("inf")}, "duration"),
                                      ({"dt": 0.1, "duration": 0.01}, "duration"),
                                      ({"dt": 0.01, "duration": 10.0, "periods": 5}, "periods")])
def test_bad_autonomous_windows_are_input_errors(lor, call, kw, word):
    with pytest.raises(InputError, match=word):
        call(lor, **kw)


@pytest.mark.parametrize("kw", [{"dt": 0.01}, {"duration": 10.0}])
def test_a_forced_system_refuses_dt_and_duration(vdp, kw):
    with pytest.raises(InputError, match="forced"):
        nldyn.lyapunov(vdp, **kw)


# --- the convergence check in the error bar ------------------------------------------------------------------
def test_verification_reports_the_sensitivity_and_the_combined_error():
    v = Verification("chaotic", "chaotic", "chaotic", 0.0988, 0.1069, 0.1203, 256, 0.0093)
    assert v.lle_sensitivity == pytest.approx(0.1203 - 0.0988)
    assert v.lle_total_error == pytest.approx(math.hypot(0.0093, 0.1203 - 0.0988))
    assert {"lle_sensitivity", "lle_total_error"} <= set(v.row())


def test_classification_prints_the_sensitivity_next_to_the_standard_error(linear):
    num = nldyn.DEFAULT_NUMERICS.replace(measure_periods=40)
    c = nldyn.classify(linear, transient=20, numerics=num, verify=True, refine=False)  # the window's estimate
    text = " ".join(c.explain().split())  # explain(): the long form, its lines joined
    line = text[text.index("largest exponent"):]
    v = c.verification
    assert "(standard error)" in line and f"up to {v.lle_sensitivity:.2g}" in line
    assert f"+- {v.lle_total_error:.2g}" in line
    # the linear oscillator's exponent is -zeta omega_n for every step and transient: nothing moves it
    assert v.lle_sensitivity < 1e-6 and v.lle_total_error >= c.lle_error
    row = c.row()
    assert row["lle_total_error"] == v.lle_total_error


@pytest.mark.parametrize("b", [0.0, 1.0, 5.0])
def test_sum_rule_spur_gear(spur, b):
    # Liouville: lambda1 + lambda2 = trace of J = -2 zeta per unit time, whatever the (continuous) backlash.
    spec = nldyn.lyapunov_spectrum(spur, spur.params(b=b, zeta=0.05, e_amp=0.5), periods=100)
    assert spec.total == pytest.approx(-0.1, abs=1e-6)


def test_sum_rule_curve_face_gear(gear):
    spec = nldyn.lyapunov_spectrum(gear, gear.params(Omega=0.8, I2=0.083), periods=30)
    assert spec.total == pytest.approx(-0.12, abs=1e-6)
