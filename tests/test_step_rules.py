"""The numerical step rules: the tabulated excitation equals direct evaluation to round-off, and at low
Omega (where the natural period, not the mesh period, sets the step) labels and exponents do not change
when the step is halved."""

import math

import numpy as np
import pytest

import nldyn


@pytest.mark.parametrize("omega", [0.1, 0.8, 3.0])
def test_tabulated_excitation_equals_direct_to_round_off(gear, omega):
    # Not bit for bit: the table holds the excitation at t0 + j h/2 and is reused every period, while direct
    # evaluation rounds t0 + i h + h/2 and the growing phase W1 t differently (1 ulp in the excitation, measured
    # 4e-16 after one period, 4e-14 after 30). Stated tolerance: 1e-12 relative over 30 periods.
    runs = []
    for tabulated in (True, False):
        num = nldyn.DEFAULT_NUMERICS.replace(tabulate_excitation=tabulated)
        runs.append(nldyn.simulate(gear, {"Omega": omega}, periods=30, numerics=num, record=False).section)
    tab, direct = runs
    assert np.abs(tab - direct).max() <= 1e-12 * np.abs(direct).max()
    assert np.abs(tab[:9] - direct[:9]).max() <= 4e-15 * np.abs(direct).max()


@pytest.mark.parametrize("omega", [0.01, 0.03])
def test_low_omega_labels_and_exponents_do_not_change_when_h_is_halved(gear, omega):
    p = gear.params(Omega=omega)
    plan = nldyn.integrator.plan_steps(gear, p)
    assert plan.rule == "natural period"  # 256 steps per mesh period would be too few here
    base = nldyn.classify(gear, p)
    half = nldyn.classify(gear, p, steps_per_period=2 * base.steps_per_period)
    assert half.label == base.label
    assert half.lle == pytest.approx(base.lle, abs=2e-4)  # the zero band's floor (lle_zero_floor)
    assert half.lle_twin == pytest.approx(base.lle_twin, abs=2e-4)


def test_adaptive_window_ends_early_only_for_settled_periodic_responses(gear, duff):
    fixed_window = nldyn.DEFAULT_NUMERICS.replace(measure_min_periods=200)
    for omega in (0.3, 1.0, 5.0):
        quick = nldyn.classify(gear, {"Omega": omega})
        full = nldyn.classify(gear, {"Omega": omega}, numerics=fixed_window)
        assert quick.sections.shape[0] == 40 and full.sections.shape[0] == 200
        assert quick.label == full.label
        # the window's estimates within their errors, or the same orbit's Floquet value to rounding
        assert abs(quick.lle - full.lle) <= max(4 * max(quick.lle_error, full.lle_error), 1e-12)
    chaotic = nldyn.classify(duff, duff.params(gamma=0.5))  # Jordan & Smith's chaotic case: the whole window
    assert chaotic.label == "chaotic" and chaotic.sections.shape[0] == 200
    assert nldyn.classify(gear, {"Omega": 1.0}, periods=60).sections.shape[0] == 60  # explicit: fixed


@pytest.mark.parametrize("omega", [1e-3, 1e-2])
def test_without_a_natural_period_the_step_follows_the_jacobian(duff, omega):
    """Classify(duffing(), {"omega": 0.01}) gave "diverged" (h = 2.45 at 256 steps per
    period, no natural period declared), while 8x the steps gave a periodic orbit. The step rule now bounds h
    by the fastest linearised time scale, 2 pi / max |eigenvalue of df/du| over a probe period (the rule is
    "linearised time scale"): the label is the converged one, the same with twice the steps (measured
    period-1 (11 maxima) at 57769 and 6752 steps per period)."""
    from nldyn.integrator import Integrator, plan_steps

    p = duff.params(omega=omega)
    plan = plan_steps(duff, p)
    start = Integrator(duff, p, 1.0).jacobian(0.0, np.array(duff.initial_state))
    fastest_at_start = 2 * math.pi / np.abs(np.linalg.eigvals(start)).max()
    per_time_scale = nldyn.DEFAULT_NUMERICS.min_steps_per_natural_period
    assert plan.rule == "linearised time scale" and plan.h <= fastest_at_start / per_time_scale
    c = nldyn.classify(duff, {"omega": omega}, evidence=False)
    finer = nldyn.classify(duff, {"omega": omega}, evidence=False, steps_per_period=2 * c.steps_per_period)
    assert c.status == "ok" and c.regime is nldyn.Regime.PERIODIC and c.label == finer.label
    assert plan_steps(duff, duff.params(omega=1.2)).rule == "section"  # where 256 per period already resolve it
