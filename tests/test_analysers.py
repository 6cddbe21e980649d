"""Analysers against published values (each test names its source and tolerance)."""

import math

import numpy as np
import pytest
from numba import njit

import nldyn

GOLDEN = (1 + math.sqrt(5)) / 2


@njit(cache=True)
def two_tone_rhs(t, u, p, du):
    # x'' + 2 zeta x' + x = cos(t) + cos(golden t): forced at two incommensurate frequencies.
    du[0] = u[1]
    du[1] = -2.0 * p[0] * u[1] - u[0] + math.cos(t) + math.cos(1.6180339887498949 * t)


def two_tone_period(p):
    return 2 * math.pi  # sectioned at the first frequency


@njit(cache=True)
def two_tone_jac(t, u, p, J):
    J[0, 0], J[0, 1], J[1, 0], J[1, 1] = 0.0, 1.0, -1.0, -2.0 * p[0]


def test_lorenz_largest_exponent_both_methods(lor):
    # Sprott, Chaos and Time-Series Analysis (2003), Table A.3: 0.9056 for (10, 28, 8/3). Within 1 %.
    values = [nldyn.lyapunov(lor, method=m, dt=0.005, duration=1500.0).value for m in ("tangent", "twin")]
    for v in values:
        assert v == pytest.approx(0.9056, rel=0.01)
    assert abs(values[0] - values[1]) <= max(0.01, 0.02 * abs(values[0]))


def test_linear_oscillator_exponent_and_label(linear):
    # Both exponents of x'' + 2 zeta wn x' + wn^2 x = F cos wt equal -zeta wn (zeta < 1). The finite-time
    # estimate oscillates with the tangent's rotation: tolerance 1e-3 relative over 400 periods.
    p = linear.params(zeta=0.05, omega_n=1.0, omega=0.8)
    c = nldyn.classify(linear, p, periods=400)
    assert c.label == "1-cycle" and c.period == 1 and c.cycles == 1
    assert c.lle == pytest.approx(-0.05, rel=1e-3) and c.lle_twin == pytest.approx(-0.05, rel=1e-3)
    spec = nldyn.lyapunov_spectrum(linear, p, periods=400)
    assert spec.exponents == pytest.approx([-0.05, -0.05], rel=1e-3)


@pytest.mark.parametrize("b", [0.0, 1.0, 5.0])
def test_sum_rule_spur_gear(spur, b):
    # Liouville: lambda1 + lambda2 = trace of J = -2 zeta per unit time, whatever the (continuous) backlash.
    spec = nldyn.lyapunov_spectrum(spur, spur.params(b=b, zeta=0.05, e_amp=0.5), periods=100)
    assert spec.total == pytest.approx(-0.1, abs=1e-6)


def test_sum_rule_curve_face_gear(gear):
    spec = nldyn.lyapunov_spectrum(gear, gear.params(Omega=0.8, I2=0.083), periods=30)
    assert spec.total == pytest.approx(-0.12, abs=1e-6)


@pytest.mark.parametrize("gamma, label, period", [(0.20, "1-cycle", 1), (0.28, "2-cycle", 2), (0.29, "4-cycle", 4)])
def test_duffing_periodic_cases(duff, gamma, label, period):
    # Jordan & Smith, Nonlinear Ordinary Differential Equations, 4th ed. (2007), Sect. 13.3: x'' + 0.3 x' - x
    # + x^3 = gamma cos 1.2 t has period 1 at gamma = 0.20, period 2 at 0.28, period 4 at 0.29.
    c = nldyn.classify(duff, duff.params(gamma=gamma))
    assert (c.label, c.period) == (label, period)
    assert c.lle < 0


def test_duffing_chaotic_case(duff):
    # Same source: chaotic at gamma = 0.5 (Ueda-type strange attractor); lambda > 0, K > 0.8.
    c = nldyn.classify(duff, duff.params(gamma=0.5))
    assert c.label == "chaotic"
    assert c.lle > 0 and c.k01 > 0.8
    assert abs(c.lle - c.lle_twin) <= max(0.01, 0.02 * abs(c.lle))


def test_two_frequency_forcing_is_quasi_periodic():
    system = nldyn.ForcedSystem(name="two-tone", rhs=two_tone_rhs, jac=two_tone_jac, dim=2,
                                defaults={"zeta": 0.1}, period=two_tone_period)  # fmt: skip
    c = nldyn.classify(system, periods=400)
    assert c.label == "quasi-periodic", str(c)
    assert c.closed_curve < 1.2 and c.k01 < 0.5


@pytest.mark.parametrize("eps, stable", [(0.22, True), (0.26, False)])
def test_mathieu_threshold(spur, eps, stable):
    # MODEL.md: u'' + 2 zeta u' + (1 + eps cos Omega t) u = 0 first loses stability near Omega = 2 at
    # eps = 0.2399 for zeta = 0.06 (principal parametric resonance, Nayfeh & Mook 1979, Sect. 5.2).
    p = spur.params(Omega=2.0, zeta=0.06, alpha=eps, b=0.0, F_mean=0.0, e_amp=0.0)
    lam = nldyn.lyapunov(spur, p, u0=[1e-3, 0.0], transient=0, periods=300).value
    if stable:
        assert lam < 0
    else:
        assert lam > 0


def test_poincare_sections_land_on_mesh_and_full_periods(gear):
    p = gear.params(Omega=0.8, I2=0.083)
    mesh = nldyn.poincare(gear, p, every=1, points=18, transient=40)
    full = nldyn.poincare(gear, p, every="period", points=4, transient=40)
    T = 2 * math.pi / 0.8
    assert np.allclose(np.diff(mesh.times), T) and np.allclose(np.diff(full.times), 9 * T)
    assert np.allclose(mesh.points[8::9], full.points[:2], rtol=1e-9, atol=1e-9)
    assert full.transient.outcome == "fixed"


def test_event_section_of_lorenz_lies_on_the_plane(lor):
    sec = nldyn.event_section(lor, normal=[0, 0, 1], offset=27.0, direction=-1, dt=0.01, duration=100.0,
                              transient=10.0)  # fmt: skip
    assert sec.points.shape[0] > 50
    assert np.allclose(sec.points[:, 2], 27.0, atol=1e-9)


def test_divergence_is_a_label(duff):
    c = nldyn.classify(duff, duff.params(alpha=1.0, beta=-1.0, gamma=5.0, delta=0.1))
    assert c.label == "diverged" and c.diverged_at > 0


def test_classification_prints_its_evidence(duff):
    c = nldyn.classify(duff, duff.params(gamma=0.28))
    text = str(c)
    assert "decided by" in text and "thresholds" in text and "period_tol" in text
    row = c.to_frame()
    assert row.loc[0, "label"] == "2-cycle" and row.loc[0, "gamma"] == 0.28
