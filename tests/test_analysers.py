"""Analysers against published values (each test names its source and tolerance). The reference cases
of `nldyn validate` (Lorenz, Duffing, two-tone, Mathieu, no-separation band) run in tests/test_validate.py."""

import math

import numpy as np
import pytest
from numba import njit

import nldyn


def test_linear_oscillator_exponent_and_label(linear):
    # Both exponents of x'' + 2 zeta wn x' + wn^2 x = F cos wt equal -zeta wn (zeta < 1). The finite-time
    # estimate oscillates with the tangent's rotation: tolerance 1e-3 relative over 400 periods.
    p = linear.params(zeta=0.05, omega_n=1.0, omega=0.8)
    c = nldyn.classify(linear, p, periods=400)
    assert c.label == "period-1 (1 maximum)" and c.period == 1 and c.cycles == 1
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
                              transient=10.0)
    assert sec.points.shape[0] > 50
    assert np.allclose(sec.points[:, 2], 27.0, atol=1e-9)


def test_divergence_is_a_label(duff):
    c = nldyn.classify(duff, duff.params(alpha=1.0, beta=-1.0, gamma=5.0, delta=0.1))
    assert c.label == "diverged" and c.diverged_at > 0


def test_classification_prints_its_evidence(duff):
    c = nldyn.classify(duff, duff.params(gamma=0.28))
    text = str(c)
    assert "decided by" in text and "c.explain()" in text and "period_tol" not in text
    assert "thresholds: period_tol=" in c.explain()
    row = c.to_frame()
    assert row.loc[0, "label"] == "period-2 (2 maxima)" and row.loc[0, "gamma"] == 0.28


def test_a_printed_classification_is_short_and_says_only_what_applies(duff, gear):
    """Issue 34: every printed Classification ended with about 400 characters of thresholds; exponents read
    "(twin; twin -0.01745)"; a period-1 orbit printed "closed-curve ratio 7.2". Now at most 12 lines of at most
    100 columns (numerics and the full trail in explain()), and the torus test only for responses without a
    period."""
    from nldyn.analysis.deciding.printout import PRINT_LINES, PRINT_WIDTH

    cases = [nldyn.classify(duff, duff.params(gamma=0.3)),  # chaotic
             nldyn.classify(duff, duff.params(gamma=0.28), verify=True, refine=True),  # period-2, everything on
             nldyn.classify(gear, gear.params(Omega=0.8), verify=True, refine=True)]  # switching regions too
    for c in cases:
        lines = str(c).splitlines()
        assert len(lines) <= PRINT_LINES and max(map(len, lines)) <= PRINT_WIDTH, str(c)
        assert "thresholds: " not in str(c) and "thresholds: " in c.explain()
        assert ("closed-curve ratio" in str(c)) == (c.period is None), str(c)
        assert "twin; twin" not in str(c) and "twin; twin" not in c.explain()
        words = " ".join(lines).split()
        assert not [a for a, b in zip(words, words[1:]) if a == b and a.isalpha()], str(c)
    # without a Jacobian the window's exponent is the twin's (with refine, a periodic one is its orbit's Floquet value)
    twin = nldyn.classify(_NO_JACOBIAN, {}, refine=False)
    assert twin.lle_method == "twin" and "(twin method)" in str(twin)


@njit(cache=True)
def _pendulum_rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = -p[0] * u[1] - np.sin(u[0]) + p[1] * np.cos(p[2] * t)


_NO_JACOBIAN = nldyn.ForcedSystem(name="printout-pendulum", rhs=_pendulum_rhs, dim=2,
                                  period=lambda p: 2 * np.pi / p["w"], defaults={"c": 0.5, "F": 0.5, "w": 0.8},
                                  angles=(0,))
