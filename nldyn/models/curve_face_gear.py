"""Curve-face gear drive of Lin, Liu & Gu (2014), eq. (18), as read in ``docs/gear_model.md``.

Nondimensional (tau = omega0 t, u = x / l with l = 1 um, so u is in micrometres):

    u'' + 2 zeta u' + kappa(tau) f(u) = F_m(tau) / (km_mean l) + (e1 / l) Omega^2 cos(Omega tau + phi1)

kappa = k_m(t) / km_mean from eqs. (8)-(13); F_m from eqs. (3)-(5), (16); f the dead zone (6). The
time-only part (kappa, total forcing) is declared as the excitation so the core can tabulate it.

Every value of Table 1 and every quantity the paper leaves unstated is a named parameter with its
provenance; the reading switches of docs/gear_model.md are parameters with a finite set of values. See
``docs/gear_model.md``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings

import numpy as np
from numba import njit

from ..errors import InputError
from ..params import ParamVector
from ..system import ForcedSystem, Parameter
from . import _backlash
from . import curve_face_equations as eq

LENGTH_SCALE = 1e-6  # l of eq. (18) [m]: u is in micrometres

PARAMETERS = (
    Parameter("Omega", 0.8, 1e-3, 20.0, "-", "mesh frequency ratio omega_e / omega0 (swept)", "swept"),
    Parameter("zeta", 0.06, 0.0, 1.0, "-", "mesh damping ratio", "paper"),
    Parameter("n1", 2, 1, 6, "-", "order of the noncircular gear", "paper", integer=True),
    Parameter("n2", 2, 1, 6, "-", "order of the curve-face gear (not in eq. 18)", "paper", integer=True),
    Parameter("z1", 18, 4, 400, "-", "teeth of the noncircular gear", "paper", integer=True),
    Parameter("z2", 36, 4, 400, "-", "teeth of the curve-face gear", "paper", integer=True),
    Parameter("m1", 3.16, 0.0, 1e4, "kg", "mass of the noncircular gear (not in the torsional model)", "paper"),
    Parameter("m2", 16.73, 0.0, 1e4, "kg", "mass of the curve-face gear (not in the torsional model)", "paper"),
    Parameter("I1", 1.3e-3, 1e-9, 1e3, "kg m^2", "inertia of the noncircular gear", "paper"),
    Parameter("I2", 0.83, 1e-9, 1e3, "kg m^2", "inertia of the curve-face gear (0.083 may be meant)", "paper"),
    Parameter("module", 4.0, 0.1, 100.0, "mm", "module", "paper"),
    Parameter("face_width", 13.0, 0.1, 1000.0, "mm", "tooth width B", "paper"),
    Parameter("km_mean", 1.5e8, 1e3, 1e13, "N/m", "average mesh stiffness (normalises kappa)", "paper"),
    Parameter("backlash", 40.0, 0.0, 1e4, "um", "total backlash 2b", "paper"),
    Parameter("T2", 20.0, -1e6, 1e6, "N m", "load torque on the curve-face gear", "paper"),
    Parameter("k", 0.1, 0.0, 0.9, "-", "eccentricity of the pitch curve", "assumed"),
    Parameter("alpha_u", 20.0, 0.0, 45.0, "deg", "pressure angle of the tool", "assumed"),
    Parameter("e1", 10.0, 0.0, 1e4, "um", "STE amplitude", "assumed"),
    Parameter("phi1", 0.0, -2 * math.pi, 2 * math.pi, "rad", "STE phase", "assumed"),
    Parameter("e0", 0.0, -1e4, 1e4, "um", "STE mean (drops out of eq. 18)", "assumed"),
    Parameter("x1", 0.0, -1.0, 1.0, "-", "profile shift of the noncircular gear", "paper"),
    Parameter("x2", 0.0, -1.0, 1.0, "-", "profile shift of the curve-face gear", "paper"),
    Parameter("speed_coupling", 1.0, description="1: omega_e = z1 omega1 (coupled); 0: omega1 fixed",
              provenance="assumed", choices=(0.0, 1.0)),
    Parameter("omega1_fixed", 104.72, 1e-3, 1e5, "rad/s", "input speed when speed_coupling = 0", "assumed"),
    Parameter("mu_formula", 0.0, description="0: mu = atan2(r, r'); 1: printed arctan(r / r')",
              provenance="assumed", choices=(0.0, 1.0)),
    Parameter("inertia_sign", 1.0, description="sign of I2 beta2: 1 as printed, -1 kinematic, 0 omitted",
              provenance="assumed", choices=(1.0, -1.0, 0.0)),
    Parameter("radius_convention", 0.0, description="0: r_b = pitch radii r(t), R; 1: base radii (x cos alpha_u)",
              provenance="assumed", choices=(0.0, 1.0)),
)

DERIVED = ("a", "R", "radius_scale", "m_e", "omega0", "q", "b_bar", "e1_bar", "force_scale", "alpha_u_rad",
           "w1", "omega1", "sections", "kappa_max")
"""Quantities ``prepare`` derives once per parameter point (SI unless noted); see ``derived()``."""

LAYOUT = _backlash.kernel_layout(PARAMETERS, DERIVED)
"""Kernel vector: PARAMETERS, then DERIVED, then the backlash oscillator's slots (zeta, b_bar)."""
OMEGA = LAYOUT["Omega"]
ZETA = LAYOUT["zeta"]
N1 = LAYOUT["n1"]
N2 = LAYOUT["n2"]
Z1 = LAYOUT["z1"]
Z2 = LAYOUT["z2"]
M1 = LAYOUT["m1"]
M2 = LAYOUT["m2"]
I1 = LAYOUT["I1"]
I2 = LAYOUT["I2"]
MODULE = LAYOUT["module"]
FACE_WIDTH = LAYOUT["face_width"]
KM_MEAN = LAYOUT["km_mean"]
BACKLASH = LAYOUT["backlash"]
T2 = LAYOUT["T2"]
K = LAYOUT["k"]
ALPHA_U = LAYOUT["alpha_u"]
E1 = LAYOUT["e1"]
PHI1 = LAYOUT["phi1"]
E0 = LAYOUT["e0"]
X1 = LAYOUT["x1"]
X2 = LAYOUT["x2"]
SPEED_COUPLING = LAYOUT["speed_coupling"]
OMEGA1_FIXED = LAYOUT["omega1_fixed"]
MU_FORMULA = LAYOUT["mu_formula"]
INERTIA_SIGN = LAYOUT["inertia_sign"]
RADIUS_CONVENTION = LAYOUT["radius_convention"]
A = LAYOUT["a"]
R_CF = LAYOUT["R"]
RADIUS_SCALE = LAYOUT["radius_scale"]
M_E = LAYOUT["m_e"]
OMEGA0 = LAYOUT["omega0"]
Q = LAYOUT["q"]
B_BAR = LAYOUT["b_bar"]
E1_BAR = LAYOUT["e1_bar"]
FORCE_SCALE = LAYOUT["force_scale"]
ALPHA_U_RAD = LAYOUT["alpha_u_rad"]
W1 = LAYOUT["w1"]
OMEGA1 = LAYOUT["omega1"]
SECTIONS = LAYOUT["sections"]
KAPPA_MAX = LAYOUT["kappa_max"]


# --- time-only part: eqs. (1)-(5), (8)-(13), (16), (7) -----------------------------------------------
@njit(cache=True, inline="always")
def stiffness_ratio(c, s, p):
    """kappa = k_m(theta1) / km_mean, eqs. (10)-(13) with k1 = k2; (c, s) = eq.angle_terms(theta1)."""
    alpha_m = eq.pressure_angle(c, s, p[A], p[K], p[N1], p[ALPHA_U_RAD], p[MU_FORMULA])
    k2 = eq.tooth_stiffness(p[FACE_WIDTH], alpha_m, p[Q])
    return eq.mesh_stiffness(k2, k2) / p[KM_MEAN]


@njit(cache=True, inline="always")
def mesh_force(c, s, p):
    """F_m of eq. (16) [N] with T1 from eqs. (3)-(5); (c, s) = eq.angle_terms(theta1)."""
    a, k, n1, R = p[A], p[K], p[N1], p[R_CF]
    beta2 = eq.driven_acceleration(c, s, p[OMEGA1], a, k, n1, R)
    inertial = p[INERTIA_SIGN] * p[I2] * beta2
    T1 = eq.input_torque(p[T2], inertial, eq.transmission_ratio(c, a, k, R))
    rb1 = p[RADIUS_SCALE] * eq.pitch_radius(c, a, k)
    rb2 = p[RADIUS_SCALE] * R
    return eq.equivalent_force(T1, p[T2], inertial, p[I1], p[I2], rb1, rb2)


@njit(cache=True)
def excite(t, p, e):
    """e = [kappa(tau), total right-hand side of eq. (18)] at tau = t."""
    c, s = eq.angle_terms(p[W1] * t, p[K], p[N1])
    e[0] = stiffness_ratio(c, s, p)
    e[1] = mesh_force(c, s, p) * p[FORCE_SCALE] + eq.ste_term(t, p[E1_BAR], p[OMEGA], p[PHI1])


# The state part of eq. (18) is the shared backlash oscillator (_backlash.rhs, .jac, .switch), which reads
# zeta and b_bar from the oscillator's slots at the end of the kernel vector.


@njit(cache=True)
def pressure_angle_range(a, k, n1, alpha_u, mu_formula, n):
    """(min, max) of alpha_m [rad] and max |cos alpha_m| over one revolution sampled at n points."""
    lo, hi, cmax = np.inf, -np.inf, 0.0
    for j in range(n):
        c, s = eq.angle_terms(2.0 * math.pi * j / n, k, n1)
        am = eq.pressure_angle(c, s, a, k, n1, alpha_u, mu_formula)
        lo, hi, cmax = min(lo, am), max(hi, am), max(cmax, abs(math.cos(am)))
    return lo, hi, cmax


# --- derived quantities (Python, once per parameter point) -----------------------------------------
@functools.lru_cache(maxsize=4096)  # pure, and a sweep over Omega asks for the same geometry at every point
def semi_major_axis(module_mm: float, z1: float, k: float, n1: float, n: int = 4096) -> float:
    """a [m] closing the noncircular pitch curve: its length equals pi * module * z1.

    The length a * integral of sqrt(rho^2 + rho'^2) over one turn (rho = r / a) is evaluated with the
    trapezoidal rule, spectrally accurate for this smooth periodic integrand.
    """
    th = 2.0 * np.pi * np.arange(n) / n
    c = 1.0 - k * np.cos(n1 * th)
    rho = (1.0 - k * k) / c
    drho = -(1.0 - k * k) * n1 * k * np.sin(n1 * th) / (c * c)
    length_per_a = np.mean(np.hypot(rho, drho)) * 2.0 * np.pi
    return math.pi * module_mm * 1e-3 * z1 / length_per_a


@functools.lru_cache(maxsize=4096)
def _max_cos_pressure_angle(a: float, k: float, n1: float, alpha_u: float, mu_formula: float) -> float:
    return pressure_angle_range(a, k, n1, alpha_u, mu_formula, 4096)[2]


def prepare(values: np.ndarray) -> np.ndarray:
    """Kernel vector of LAYOUT: the parameter values, the DERIVED quantities (SI unless noted), the
    oscillator's slots."""
    v = values
    k, n1, z1, z2 = v[K], v[N1], v[Z1], v[Z2]
    a = semi_major_axis(v[MODULE], z1, k, n1)
    R = (z2 / z1) * a * math.sqrt(1.0 - k * k)
    scale = math.cos(math.radians(v[ALPHA_U])) if v[RADIUS_CONVENTION] else 1.0
    m_e = eq.equivalent_mass(v[I1], v[I2], scale * a * math.sqrt(1.0 - k * k), scale * R)
    omega0 = math.sqrt(v[KM_MEAN] / m_e)
    if v[SPEED_COUPLING]:
        sections = z1 / math.gcd(int(z1), int(n1))
        w1 = v[OMEGA] / z1
    else:  # shaft half-period rounded to a whole number of mesh periods, so the excitation stays periodic
        sections = max(1, round(v[OMEGA] * omega0 / (n1 * v[OMEGA1_FIXED])))
        w1 = v[OMEGA] / (sections * n1)
    alpha_u = math.radians(v[ALPHA_U])
    q = eq.tooth_compliance_q(z1, z2, v[X1], v[X2])
    cos_max = _max_cos_pressure_angle(a, k, n1, alpha_u, v[MU_FORMULA])
    kappa_max = 0.75 * v[FACE_WIDTH] * cos_max / q * 1e6 / v[KM_MEAN]
    derived = {
        "a": a, "R": R, "radius_scale": scale, "m_e": m_e, "omega0": omega0, "q": q,
        "b_bar": 0.5 * v[BACKLASH] * 1e-6 / LENGTH_SCALE, "e1_bar": v[E1] * 1e-6 / LENGTH_SCALE,
        "force_scale": 1.0 / (v[KM_MEAN] * LENGTH_SCALE), "alpha_u_rad": alpha_u, "w1": w1,
        "omega1": w1 * omega0, "sections": float(sections), "kappa_max": kappa_max,
    }
    return LAYOUT.vector(v, {**derived, **_backlash.slots(v[ZETA], derived["b_bar"])})


def derived(params: ParamVector) -> dict[str, float]:
    """Derived quantities of a parameter point, by name (see DERIVED), plus kappa, alpha_m and forcing ranges."""
    kv = params.kernel
    out = LAYOUT.read(kv, DERIVED)
    lo, hi, _ = pressure_angle_range(kv[A], kv[K], kv[N1], kv[ALPHA_U_RAD], kv[MU_FORMULA], 4096)
    th = 2.0 * np.pi * np.arange(2048) / 2048 / kv[N1]
    terms = [eq.angle_terms(x, kv[K], kv[N1]) for x in th]
    kappa = np.array([stiffness_ratio(c, s, kv) for c, s in terms])
    force = np.array([mesh_force(c, s, kv) for c, s in terms]) * kv[FORCE_SCALE]
    out.update(
        alpha_m_min_deg=math.degrees(lo), alpha_m_max_deg=math.degrees(hi),
        kappa_min=float(kappa.min()), kappa_max_sampled=float(kappa.max()), kappa_mean=float(kappa.mean()),
        force_mean=float(force.mean()), force_min=float(force.min()), force_max=float(force.max()),
        time_unit_s=1.0 / out["omega0"],
    )
    return out


PRESETS: dict[str, dict[str, float]] = {
    "table-1": {},
    "paper": {"k": 0.1016, "e1": 69.9, "I2": 0.01822, "alpha_u": 24.51, "inertia_sign": 0.0,
              "speed_coupling": 1.0, "radius_convention": 0.0},
}
"""Parameter defaults per preset (only the values that differ from PARAMETERS)."""
RENAMED_PRESETS = {"model-md": "table-1"}
"""Earlier names of presets (version 0.1), still accepted with a DeprecationWarning."""
PRESET_NOTES = {
    "table-1": "Table 1 with docs/gear_model.md's suggested values for what the paper does not state.",
    "paper": ("Calibrated: of the 500 + 120 readings of nldyn calibrate --model curve-face-gear (Sobol screen and "
              "pattern search over k, e1, I2, alpha_u and the three reading switches, each reading scored on the Omega "
              "table and on Figs. 4-8; docs/reproduction.md), the reading that holds Figs. 5-7, a larger amplitude and "
              "chaos at large backlash with the best held-out table agreement: k = 0.1016 (a visibly non-circular "
              "pitch curve, radius +-10 %), e1 = 69.9 um, I2 = 0.01822 kg m^2, alpha_u = 24.51 deg, the inertial "
              "torque omitted, coupled input speed, pitch radii. Held-out agreement 87.75 % on a 400-point linear "
              "Omega grid and 44.25 % on a 400-point log grid (chaotic on 15 % of those grids' 0.01-0.38 points); it "
              "holds 8 of the paper's 9 figure claims (not Fig. 4's chaos at Omega = 0.1)."),
}


def _period(p: ParamVector) -> float:
    return p.kernel[SECTIONS] * 2.0 * math.pi / p["Omega"]


def _sections(p: ParamVector) -> int:
    return int(p.kernel[SECTIONS])


def _natural_period(p: ParamVector) -> float:
    return 2.0 * math.pi / math.sqrt(max(p.kernel[KAPPA_MAX], 1e-12))


def _time_scale(p: ParamVector) -> float:
    return 1.0 / p.kernel[OMEGA0]


def curve_face_gear(preset: str = "table-1") -> ForcedSystem:
    """The orthogonal curve-face gear drive of Lin, Liu & Gu (2014), eq. (18): torsional vibration with backlash.

    The state is u [µm], the relative displacement along the line of action, and u' [µm per unit τ], its
    rate, in the dimensionless time τ = ω0 t. The swept parameter is ``Omega``. One full excitation period is
    ``sections`` mesh periods, 9 for Table 1. The model, equation by equation, is in docs/gear_model.md.

    Parameters
    ----------
    preset : {"table-1", "paper"}
        "table-1": Table 1 with the suggested values of docs/gear_model.md for what the paper leaves unstated
        (called "model-md" in version 0.1; that name still works, with a DeprecationWarning). "paper": the
        reading that reproduces the paper's regime table best (``PRESETS``, docs/reproduction.md). A preset
        only changes parameter defaults; every value stays overridable.

    Returns
    -------
    ForcedSystem
        With an excitation (the time-only part, tabulated by the core), switches at the backlash edges (the
        contact state) and every parameter's unit and provenance (``describe()``).

    Raises
    ------
    InputError
        For an unknown preset.

    Examples
    --------
    >>> from nldyn.models import curve_face_gear
    >>> gear = curve_face_gear(preset="paper")
    >>> gear.state_names, gear.state_units, gear.time_unit
    (('u', 'v'), ('um', 'um per unit tau'), 'tau')
    >>> gear.sections(gear.params(Omega=0.8))
    9
    """
    if isinstance(preset, str) and preset in RENAMED_PRESETS:
        warnings.warn(f"preset {preset!r} is now called {RENAMED_PRESETS[preset]!r}", DeprecationWarning,
                      stacklevel=2)
        preset = RENAMED_PRESETS[preset]
    if preset not in PRESETS:
        raise InputError(f"preset = {preset!r}; allowed: {', '.join(map(repr, PRESETS))}")
    changes = PRESETS[preset]
    params = [dataclasses.replace(p, default=changes[p.name], provenance=f"preset {preset!r} (calibrated)")
              if p.name in changes else p for p in PARAMETERS]
    return _backlash.backlash_system(
        "curve-face-gear", params, _period, excite, prepare, layout=LAYOUT,
        sections_per_period=_sections,
        natural_period=_natural_period,
        state_units=("um", "um per unit tau"),
        time_unit="tau",
        time_scale=_time_scale,
        description="Lin, Liu & Gu (2014) orthogonal curve-face gear drive, eq. (18)"
        + ("" if preset == "table-1" else f", preset {preset!r}"),
    )
