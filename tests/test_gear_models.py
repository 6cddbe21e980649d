"""The gear models against docs/gear_model.md's checks (docs/gear_model.md, read from Lin, Liu & Gu 2014)."""

import importlib
import math

import numpy as np
import pytest

import nldyn
import nldyn.models
from nldyn.models import _backlash
from nldyn.models import curve_face_equations as eq
from nldyn.models._layout import KernelLayout
from nldyn.models.curve_face_gear import derived, excite
from nldyn.validation import NO_SEPARATION, steady_range

# nldyn.models exports the factories under the modules' names
curve_face_gear_module, spur_gear_module, duffing_module, linear_oscillator_module, lorenz_module = (
    importlib.import_module(f"nldyn.models.{name}")
    for name in ("curve_face_gear", "spur_gear", "duffing", "linear_oscillator", "lorenz")
)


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


# --- kernel layouts: every index constant names its entry of the kernel vector -------------------------
MODULES = {  # module -> (factory, aliases: constant -> entry name where the constant is not NAME.upper())
    curve_face_gear_module: (curve_face_gear_module.curve_face_gear, {"R_CF": "R"}),
    spur_gear_module: (spur_gear_module.spur_gear, {}),
    duffing_module: (duffing_module.duffing, {}),
    linear_oscillator_module: (linear_oscillator_module.linear_oscillator, {"WN": "omega_n", "FORCE": "F"}),
    lorenz_module: (lorenz_module.lorenz, {}),
}


def test_layout_refuses_duplicate_names():
    with pytest.raises(ValueError, match="'zeta' appears twice"):
        KernelLayout(["Omega", "zeta"], ["zeta"])
    with pytest.raises(ValueError, match="'b' appears twice"):
        KernelLayout(["b", "Omega", "b"])
    with pytest.raises(ValueError, match="appears twice"):  # a derived name may not shadow the oscillator slots
        _backlash.kernel_layout(spur_gear_module.PARAMETERS, ["oscillator_b"])


def test_layout_refuses_unknown_names():
    layout = KernelLayout(["Omega", "zeta"], ["q"])
    assert (layout["Omega"], layout["zeta"], layout.index("q"), layout.offset("q"), len(layout)) == (0, 1, 2, -1, 3)
    with pytest.raises(KeyError, match="no entry 'omega'"):
        layout["omega"]
    with pytest.raises(ValueError, match=r"missing \['q'\], unknown \['w'\]"):
        layout.vector(np.array([1.0, 2.0]), {"w": 3.0})
    with pytest.raises(ValueError, match="3 values for 2 parameters"):
        layout.vector(np.array([1.0, 2.0, 3.0]), {"q": 3.0})
    assert layout.vector(np.array([1.0, 2.0]), {"q": 3.0}).tolist() == [1.0, 2.0, 3.0]


def test_backlash_system_refuses_a_layout_of_other_parameters():
    m = spur_gear_module
    swapped = (m.PARAMETERS[1], m.PARAMETERS[0], *m.PARAMETERS[2:])
    with pytest.raises(ValueError, match="does not match the parameters"):
        _backlash.backlash_system("x", swapped, m._period, m.excite, m.prepare, layout=m.LAYOUT, description="")
    no_slots = KernelLayout(p.name for p in m.PARAMETERS)
    with pytest.raises(ValueError, match="oscillator slots"):
        _backlash.backlash_system("x", m.PARAMETERS, m._period, m.excite, m.prepare, layout=no_slots,
                                  description="")


@pytest.mark.parametrize("module", list(MODULES), ids=lambda m: m.__name__.rpartition(".")[2])
def test_index_constants_are_the_positions_of_their_names(module):
    factory, aliases = MODULES[module]
    system = factory()
    layout = module.LAYOUT
    p = system.params()
    # the layout's parameters are the system's, in the system's order, and prepare fills exactly the layout
    assert layout.parameters == system.parameter_names
    assert p.kernel.size == len(layout)
    constants = {k: v for k, v in vars(module).items() if k.isupper() and type(v) is int}
    inverse = {name: const for const, name in aliases.items()}
    expected = {inverse.get(name, name.upper()): name for name in layout.names if name not in _backlash.SLOTS}
    assert set(constants) == set(expected)  # every integer constant is an index, every entry has one
    for const, name in expected.items():
        assert constants[const] == layout.names.index(name), const
        if name in system.parameter_names:
            assert constants[const] == system.parameter_names.index(name), const
            assert p.kernel[constants[const]] == p[name]


def test_curve_face_kernel_entries_hold_the_quantities_they_name():
    m = curve_face_gear_module
    gear = m.curve_face_gear()
    p = gear.params(k=0.13, alpha_u=17.5, radius_convention=1.0, backlash=47.0, e1=3.3, Omega=1.7, I2=0.2,
                    x1=0.1, x2=-0.05, zeta=0.07)
    kv = p.kernel
    k, z1, z2, n1 = p["k"], p["z1"], p["z2"], p["n1"]
    a = m.semi_major_axis(p["module"], z1, k, n1)
    R = z2 / z1 * a * math.sqrt(1 - k * k)
    scale = math.cos(math.radians(17.5))
    m_e = eq.equivalent_mass(p["I1"], p["I2"], scale * a * math.sqrt(1 - k * k), scale * R)
    omega0 = math.sqrt(p["km_mean"] / m_e)
    q = eq.tooth_compliance_q(z1, z2, 0.1, -0.05)
    cos_max = m.pressure_angle_range(a, k, n1, math.radians(17.5), 0.0, 4096)[2]
    expected = {
        "a": a, "R": R, "radius_scale": scale, "m_e": m_e, "omega0": omega0, "q": q, "b_bar": 23.5, "e1_bar": 3.3,
        "force_scale": 1 / (p["km_mean"] * 1e-6), "alpha_u_rad": math.radians(17.5), "w1": 1.7 / 18,
        "omega1": 1.7 / 18 * omega0, "sections": 9.0, "kappa_max": 0.75 * 13.0 * cos_max / q * 1e6 / p["km_mean"],
    }
    assert set(expected) == set(m.DERIVED)
    assert len({round(v, 12) for v in expected.values()}) == len(expected)  # distinct, so a swap would show
    for name, value in expected.items():
        assert kv[m.LAYOUT[name]] == pytest.approx(value, rel=1e-12), name
        assert m.derived(p)[name] == kv[m.LAYOUT[name]]
    assert kv[m.B_BAR] == 23.5 and kv[m.SECTIONS] == 9.0 and kv[m.OMEGA0] == pytest.approx(omega0, rel=1e-12)


# --- the oscillator's slots: zeta and the half backlash, read by the shared right-hand side ----------
@pytest.mark.parametrize("model, b_of", [
    ("spur-gear", lambda p: p["b"]),
    ("curve-face-gear", lambda p: 0.5 * p["backlash"]),  # b_bar = 2b / 2 in um, the length scale
    ("curve-face-gear:paper", lambda p: 0.5 * p["backlash"]),
])
def test_oscillator_slots_hold_zeta_and_b(model, b_of):
    system = nldyn.models.get(model)
    module = spur_gear_module if model == "spur-gear" else curve_face_gear_module
    p = system.params(zeta=0.0731, **({"b": 1.7} if model == "spur-gear" else {"backlash": 33.0}))
    zeta, b = p["zeta"], b_of(p)
    kv = p.kernel
    assert module.LAYOUT.names[-2:] == _backlash.SLOTS
    assert (module.LAYOUT.offset("oscillator_zeta"), module.LAYOUT.offset("oscillator_b")) == (
        _backlash.ZETA_SLOT, _backlash.B_SLOT)
    assert kv[_backlash.ZETA_SLOT] == zeta and kv[_backlash.B_SLOT] == b
    assert kv[module.LAYOUT["oscillator_zeta"]] == zeta and kv[module.LAYOUT["oscillator_b"]] == b
    # the compiled state part reads them: outside the gap f(u) = u - b, inside f = 0; g = (u - b, u + b)
    e, du, g, J = np.array([1.3, 0.4]), np.empty(2), np.empty(2), np.empty((2, 2))
    for u0, f in ((b + 2.0, 2.0), (0.5 * b, 0.0)):
        _backlash.rhs(0.0, np.array([u0, 0.9]), kv, e, du)
        assert du[1] == pytest.approx(-2 * zeta * 0.9 - 1.3 * f + 0.4, rel=1e-14)
        _backlash.jac(0.0, np.array([u0, 0.9]), kv, e, J)
        assert J[1, 1] == -2 * zeta and J[1, 0] == (-1.3 if f else 0.0)
    _backlash.switch(np.array([0.25, 0.0]), kv, g)
    assert g.tolist() == [0.25 - b, 0.25 + b]
    assert system.decay_time(p) == pytest.approx(1 / zeta)
