"""The gear models against docs/gear_model.md's checks (docs/gear_model.md, read from Lin, Liu & Gu 2014)."""

import math

import numpy as np
import pytest

import nldyn
from nldyn.models.curve_face_gear import derived, excite
from nldyn.validation import NO_SEPARATION, steady_range

# --- no-separation band (docs/gear_model.md): kappa = 1, constant load, STE only; the band itself is a validate case
def test_contact_first_lost_near_omega_0_4077():
    # A(Omega) = F_mean first at Omega = 0.4077 (docs/gear_model.md); bisection on min(u) - b.
    lo, hi = 0.40, 0.42
    for _ in range(8):
        mid = 0.5 * (lo + hi)
        if steady_range(mid)[0] > NO_SEPARATION["b"]:
            lo = mid
        else:
            hi = mid
    assert 0.5 * (lo + hi) == pytest.approx(0.4077, abs=1e-3)


# --- curve-face gear geometry and excitation ------------------------------------------------------
def test_geometry_at_k_0_1(gear):
    d = derived(gear.params(k=0.1))
    assert d["a"] * 1e3 == pytest.approx(35.822, abs=1e-3)
    assert d["R"] * 1e3 == pytest.approx(71.285, abs=1e-3)
    assert d["alpha_m_min_deg"] == pytest.approx(8.63, abs=0.01)
    assert d["alpha_m_max_deg"] == pytest.approx(31.37, abs=0.01)


def test_circle_gives_constant_pressure_angle(gear):
    d = derived(gear.params(k=0.0))
    assert d["alpha_m_min_deg"] == pytest.approx(20.0, abs=1e-9)
    assert d["alpha_m_max_deg"] == pytest.approx(20.0, abs=1e-9)


def _excitation(gear, p, t):
    e = np.empty(2)
    excite(t, p.kernel, e)
    return e


def test_excitation_repeats_after_exactly_nine_mesh_periods(gear):
    p = gear.params(Omega=0.8)
    mesh = 2 * math.pi / 0.8
    assert gear.sections(p) == 9 and gear.full_period(p) == pytest.approx(9 * mesh, rel=1e-15)
    for t in (0.3, 1.7, 5.2):
        assert np.allclose(_excitation(gear, p, t + 9 * mesh), _excitation(gear, p, t), rtol=1e-11, atol=1e-9)
        for j in range(1, 9):  # no shorter whole number of mesh periods
            assert not np.allclose(_excitation(gear, p, t + j * mesh), _excitation(gear, p, t), rtol=1e-6)


def test_printed_mu_formula_flips_cos_alpha_m(gear):
    d = derived(gear.params(mu_formula=1.0))
    assert d["kappa_min"] < 0 < d["kappa_max_sampled"]  # cos(alpha_m) < 0 on half the cycle (docs/gear_model.md)


def test_inertial_torque_switch(gear):
    off = derived(gear.params(inertia_sign=0.0))
    on = derived(gear.params(inertia_sign=1.0))
    # without I2 beta2 the load is T2 / R exactly (eq. 16 with r_b1 = r(t), r_b2 = R)
    assert off["force_min"] == pytest.approx(20.0 / (off["R"] * 1.5e8 * 1e-6), rel=1e-9)
    assert off["force_max"] == pytest.approx(off["force_min"], rel=1e-9)
    assert on["force_max"] - on["force_min"] > 100.0


def test_fixed_speed_reading_stays_periodic(gear):
    p = gear.params(speed_coupling=0.0, Omega=2.0, omega1_fixed=104.72)
    n = gear.sections(p)
    T = gear.full_period(p)
    assert n >= 1 and T == pytest.approx(n * 2 * math.pi / 2.0)
    assert np.allclose(_excitation(gear, p, 0.4 + T), _excitation(gear, p, 0.4), rtol=1e-10, atol=1e-9)


def test_gear_simulation_runs_and_counts_contact(gear):
    traj = nldyn.simulate(gear, gear.params(Omega=0.8, I2=0.083), periods=20)
    assert traj.status == "ok"
    assert traj.section.shape == (20 * 9, 2)
    assert sum(traj.region_fractions.values()) == pytest.approx(1.0)


def test_every_parameter_has_provenance(gear):
    allowed = {"paper", "assumed", "swept", "derived"}
    assert all(p.provenance in allowed for p in gear.parameters)


def test_base_radius_reading_gives_the_load_of_the_no_separation_check(gear):
    # docs/gear_model.md's no-separation check uses F = 1.99: T2 / (R cos(alpha_u) km_mean l) with R = 71.285 mm.
    d = derived(gear.params(radius_convention=1.0, inertia_sign=0.0))
    assert d["force_mean"] == pytest.approx(1.990, abs=5e-4)
