"""Autonomous systems through their return map: classify, poincare and sweep.

References:
- Rossler family, a = b = 0.2: a limit cycle of period 1 at c = 2.5, period 2 at c = 3.5, period 4 at c = 4
  (returns to a section through the spiral) and a chaotic attractor beyond the period-doubling cascade:
  Strogatz, Nonlinear Dynamics and Chaos (2nd ed., 2015), Sect. 12.3 (Rossler system), Fig. 12.3.2 and
  the bifurcation diagram after it;
- largest exponents: Lorenz (10, 28, 8/3) 0.9056 and Rossler (0.2, 0.2, 5.7) 0.0714 per unit time,
  Sprott, Chaos and Time-Series Analysis (2003), Appendix A;
- the largest exponent of a limit cycle of an autonomous flow is 0 (the direction along the flow);
- x' = y, y' = -x from (1, 0): x = cos t, so x = 0 is crossed upward at t = 3 pi / 2 + 2 pi k at (0, 1).
"""

import math

import numpy as np
import pandas as pd
import pytest
from numba import njit

import nldyn
from nldyn import Hyperplane, InputError, Regime
from nldyn.integrator import Integrator


@njit(cache=True)
def _rotation_rhs(t, u, p, du):
    du[0] = p[0] * u[1]
    du[1] = -p[0] * u[0]


def rotation():
    return nldyn.ForcedSystem(name="rotation-test", rhs=_rotation_rhs, dim=2, defaults={"w": 1.0},
                              state_names=("x", "y"), initial_state=(1.0, 0.0))


@pytest.fixture(scope="module")
def ross():
    return nldyn.models.rossler()  # the shipped model (nldyn/models/rossler.py)


# --- classify ------------------------------------------------------------------------------------
def test_lorenz_is_chaotic_in_its_return_map(lor):
    c = nldyn.classify(lor, dt=0.01)
    assert c.regime is Regime.CHAOTIC and c.period is None
    # Sprott (2003): 0.9056; tolerance three standard errors of the estimate, which must itself be < 5 %
    assert c.lle_error < 0.05 * 0.9056 and c.lle == pytest.approx(0.9056, abs=3 * c.lle_error)
    assert c.k01 > 0.9  # Gottwald & Melbourne: K -> 1 for chaos
    assert c.sections.shape[0] >= nldyn.DEFAULT_NUMERICS.measure_periods  # returns, not excitation periods
    assert c.observable == "x"  # the default section fixes z; x varies from return to return


@pytest.mark.parametrize("c_value, period", [(2.5, 1), (3.5, 2), (4.0, 4)])
def test_rossler_period_doubling_counts_returns(ross, c_value, period):
    c = nldyn.classify(ross, ross.params(c=c_value))  # dt from the natural period (2 pi / 256 per turn)
    assert c.regime is Regime.PERIODIC and c.period == period  # Strogatz Sect. 12.3
    assert c.cycles == period  # one maximum of the observable per turn of the spiral
    # a limit cycle of a flow: largest exponent 0; four standard errors, or the zero floor
    assert abs(c.lle) <= max(4 * c.lle_error, nldyn.DEFAULT_NUMERICS.lle_zero_floor)
    T = np.diff(nldyn.poincare(ross, ross.params(c=c_value), points=2 * period + 1).times)
    assert T == pytest.approx(np.roll(T, -period), rel=1e-6)  # return times repeat with the period too


def test_rossler_at_c_57_is_chaotic_with_sprotts_exponent(ross):
    c = nldyn.classify(ross, ross.params(c=5.7))
    assert c.regime is Regime.CHAOTIC and c.k01 > 0.9
    # Sprott (2003): 0.0714; three standard errors, which must be < 10 %
    assert c.lle_error < 0.1 * 0.0714 and c.lle == pytest.approx(0.0714, abs=3 * c.lle_error)


def test_convergence_check_halves_dt_and_doubles_the_transient_time(ross):
    c = nldyn.classify(ross, ross.params(c=3.5), dt=0.02, verify=True)
    assert c.verification.stable and c.verification.half_step == c.label
    assert c.transient.mode == "auto" and c.transient.time > 0


# --- sections -------------------------------------------------------------------------------------
def test_crossings_of_a_rotation_land_on_the_closed_form():
    h = 0.01
    sec = nldyn.poincare(rotation(), dt=h, section=([1.0, 0.0], 0.0, 1), transient=0, points=10)
    k = np.arange(10)
    # RK4 turns x' = y, y' = -x by phi = arg R(i h) per step, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (Hairer,
    # Norsett & Wanner, Solving ODEs I, Sect. II.1), so x = 0 is crossed upward at t = (3 pi/2 + 2 pi k) h / phi;
    # between steps the cubic Hermite interpolant is within h^4 / 384 = 3e-11 of that rotation: tolerance 1e-10
    z = -1j * h
    phi = -np.angle(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)
    assert sec.times == pytest.approx((1.5 * math.pi + 2 * math.pi * k) * h / phi, abs=1e-10)
    assert abs(sec.times[-1] - (1.5 * math.pi + 18 * math.pi)) > 1e-9  # the scheme's phase error is visible
    assert np.abs(sec.points - [0.0, 1.0]).max() < 1e-9  # |R(i h)| = 1 - h^6 / 72 per step
    assert sec.plane == Hyperplane((1.0, 0.0), 0.0, 1) and sec.interval is None


def test_default_section_of_a_rotation_is_through_its_mean():
    sec = nldyn.poincare(rotation(), dt=0.01, points=5)
    # the mean is (0, 0) up to a part of a turn in about 20 turns; x and y are crossed equally often (a tie)
    assert sec.plane.normal in ((1.0, 0.0), (0.0, 1.0)) and abs(sec.plane.offset) < 0.05
    assert np.allclose(np.diff(sec.times), 2 * math.pi, rtol=1e-9)


def test_lorenz_textbook_section_z_27_downward(lor):
    sec = nldyn.poincare(lor, dt=0.01, section=([0, 0, 1], 27.0, -1), points=100)
    assert np.abs(sec.points[:, 2] - 27.0).max() < 1e-9  # on the plane to round-off
    x, y, z = sec.points.T
    assert np.all(x * y - 8.0 / 3.0 * z < 0)  # z' = x y - beta z < 0: every crossing is downward
    assert np.any(x > 0) and np.any(x < 0)  # the chaotic map visits both wings


def test_default_lorenz_section_is_z_through_its_mean(lor):
    sec = nldyn.poincare(lor, dt=0.01, points=50)
    assert sec.plane.normal == (0.0, 0.0, 1.0) and sec.plane.direction == 1
    assert 20.0 < sec.plane.offset < 27.0  # the mean of z lies below the fixed points' z = rho - 1 = 27
    assert np.abs(sec.points[:, 2] - sec.plane.offset).max() < 1e-9


def test_event_section_does_not_depend_on_the_chunk_size(lor):
    small = nldyn.DEFAULT_NUMERICS.replace(section_chunk_steps=64)
    a = nldyn.event_section(lor, normal=[0, 0, 1], offset=27.0, direction=0, dt=0.01, duration=60.0)
    b = nldyn.event_section(lor, normal=[0, 0, 1], offset=27.0, direction=0, dt=0.01, duration=60.0, numerics=small)
    assert a.points.shape[0] > 100 and np.array_equal(a.points, b.points) and np.array_equal(a.times, b.times)


def test_memory_does_not_grow_with_the_number_of_returns(lor, monkeypatch):
    rows = []
    advance = Integrator.advance_steps

    def counting(self, cur, n_steps, **kw):
        chunk = advance(self, cur, n_steps, **kw)
        rows.append(chunk.records.shape[0])
        return chunk

    monkeypatch.setattr(Integrator, "advance_steps", counting)
    peaks, totals = [], []
    for points in (50, 4000):
        rows.clear()
        sec = nldyn.poincare(lor, dt=0.01, points=points)
        assert sec.points.shape[0] == points
        peaks.append(max(rows))
        totals.append(sum(rows))
    assert totals[1] > 10 * totals[0]  # 80 times the returns (after the same transient) integrated ...
    assert peaks[0] == peaks[1] <= nldyn.DEFAULT_NUMERICS.section_chunk_steps  # ... in chunks of the same size


# --- sweeps ---------------------------------------------------------------------------------------
def test_rossler_sweep_is_the_cascade_and_bit_identical_on_two_workers(ross, tmp_path):
    kw = dict(dt=0.02, coordinate="y", progress=False)
    serial = nldyn.sweep(ross, "c", [2.5, 3.5, 4.0, 5.7], workers=1, checkpoint=tmp_path / "cp", **kw)
    df = serial.to_frame()
    assert list(df["period"].iloc[:3]) == [1, 2, 4] and pd.isna(df["period"].iloc[3])
    assert list(df["seeded_from"]) == ["initial condition"] + ["previous point"] * 3
    assert df["label"].iloc[3] == "chaotic"
    pooled = nldyn.sweep(ross, "c", [2.5, 3.5, 4.0, 5.7], workers=2, **kw)
    pd.testing.assert_frame_equal(df, pooled.to_frame(), check_exact=True)
    resumed = nldyn.sweep(ross, "c", [2.5, 3.5, 4.0, 5.7], workers=1, checkpoint=tmp_path / "cp", resume=True, **kw)
    assert resumed.meta["points_from_checkpoint"] == 4
    pd.testing.assert_frame_equal(df, resumed.to_frame(), check_exact=True)


# --- inputs ---------------------------------------------------------------------------------------
def test_autonomous_inputs_are_named(lor, linear):
    with pytest.raises(InputError, match="dt="):
        nldyn.classify(lor)  # Lorenz declares no natural period
    with pytest.raises(InputError, match="section normal.*3 numbers"):
        nldyn.classify(lor, dt=0.01, section=([0, 1], 0.0))
    with pytest.raises(InputError, match="steps_per_period"):
        nldyn.classify(lor, dt=0.01, steps_per_period=100)
    with pytest.raises(InputError, match="forced.*dt and section"):
        nldyn.classify(linear, dt=0.01)
    with pytest.raises(InputError, match="forced.*dt and section"):
        nldyn.poincare(linear, section=([1, 0], 0.0))
    with pytest.raises(InputError, match="dt = -1"):
        nldyn.RunSettings(dt=-1)
    with pytest.raises(InputError, match="section direction"):
        Hyperplane((0, 0, 1), 27.0, 2)
    with pytest.raises(InputError, match="section normal"):
        Hyperplane((0, 0, 0), 1.0)
    with pytest.raises(InputError, match="allowed: None .* Hyperplane"):
        nldyn.RunSettings(section="z=27")


def test_a_flow_that_settles_on_an_equilibrium_is_a_result_not_a_hang(lor):
    c = nldyn.classify(lor, lor.params(rho=0.5), dt=0.01)  # the origin is a stable node for rho < 1
    assert c.transient.outcome == "no returns" and c.period is None and c.lle < 0


def test_sections_that_cannot_be_read_are_refused_or_said(ross):
    p = {"c": 5.7}
    with pytest.raises(InputError, match="observable = 'x' is constant on the section"):
        nldyn.classify(ross, p, dt=0.02, section=([1.0, 0.0, 0.0], 0.0, 1), observable="x")
    with pytest.raises(InputError, match="counts crossings both ways"):
        nldyn.classify(ross, p, dt=0.02, section=([1.0, 0.0, 0.0], 0.0, 0))
    # a plane above the attractor (z stays below about 25 at c = 5.7): no return, and the result says so
    c = nldyn.classify(ross, p, dt=0.02, section=([0.0, 0.0, 1.0], 100.0, 1))
    assert c.regime is Regime.UNRESOLVED and c.reasons[-1].startswith("0 returns to the section")
    with pytest.raises(InputError, match="did not return to the section"):
        nldyn.poincare(ross, p, dt=0.02, points=5, section=([0.0, 0.0, 1.0], 100.0, 1))
    with pytest.raises(InputError, match="system must be a ForcedSystem, got str"):
        nldyn.classify("rossler")
    with pytest.raises(InputError, match="need more than"):
        nldyn.lyapunov(ross, p, dt=1e-300, duration=10.0)
    with pytest.raises(InputError, match="dt = 1000000"):
        nldyn.classify(ross, p, dt=10**400)
