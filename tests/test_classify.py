"""``nldyn.classify``: the regime of a response with its evidence, on each kind of map (the stroboscopic map of a
forced system, the return map of a flow, a discrete map), its printed form and its failure statuses. Sources and
tolerances are in each test; the regime rules on systems from the literature are in tests/test_reference_set.py and
tests/test_weak_chaos.py, quasi-periodicity in tests/test_quasiperiodicity.py, sweeps of it in tests/test_sweeps.py."""

import math

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn.models import logistic


def test_linear_oscillator_exponent_and_label(linear):
    # Both exponents of x'' + 2 zeta wn x' + wn^2 x = F cos wt equal -zeta wn (zeta < 1). The finite-time
    # estimate oscillates with the tangent's rotation: tolerance 1e-3 relative over 400 periods.
    p = linear.params(zeta=0.05, omega_n=1.0, omega=0.8)
    c = nldyn.classify(linear, p, periods=400)
    assert c.label == "period-1 (1 maximum)" and c.period == 1 and c.cycles == 1
    assert c.lle == pytest.approx(-0.05, rel=1e-3) and c.lle_twin == pytest.approx(-0.05, rel=1e-3)
    spec = nldyn.lyapunov_spectrum(linear, p, periods=400)
    assert spec.exponents == pytest.approx([-0.05, -0.05], rel=1e-3)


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
    """Every printed Classification ended with about 400 characters of thresholds; exponents read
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


@pytest.mark.parametrize("kind, unit", [("forced", "forcing periods"), ("autonomous", "returns to the section"),
                                        ("discrete map", "iterations")])
def test_each_kind_of_map_counts_its_period_in_its_own_unit(kind, unit, duff, lor):
    # Duffing gamma 0.28: period 2 (Jordan & Smith 2007, Sect. 13.3); Lorenz rho 160: a periodic window (Sparrow
    # 1982); the logistic map at r = 3.2: the 2-cycle, its multiplier 4 + 2r - r^2 = 0.16 (exponent ln 0.16 / 2)
    c = {"forced": lambda: nldyn.classify(duff, duff.params(gamma=0.28)),
         "autonomous": lambda: nldyn.classify(lor, {"rho": 160.0}, dt=0.005),
         "discrete map": lambda: nldyn.classify(logistic(), {"r": 3.2})}[kind]()
    assert c.period_unit == unit and c.regime is nldyn.Regime.PERIODIC, c.explain()
    if kind == "discrete map":
        assert c.period == 2 and c.lle == pytest.approx(math.log(0.16) / 2, abs=1e-9)
