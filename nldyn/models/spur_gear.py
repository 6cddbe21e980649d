"""Classic spur-gear pair with backlash (Kahraman & Singh, J. Sound Vib. 142 (1990) 49-75, style).

Nondimensional: u'' + 2 zeta u' + (1 + alpha cos(Omega t)) f(u) = F_mean + e_amp Omega^2 cos(Omega t + phi_e),
f the dead zone of half width b. With alpha = 0 it is the constant-stiffness backlash oscillator of the
docs/gear_model.md no-separation check; with b = F_mean = e_amp = 0 it is the damped Mathieu equation.
"""

import math

import numpy as np
from numba import njit

from ..system import Excitation, ForcedSystem, Parameter, Switches
from . import _backlash

OMEGA, ZETA, ALPHA, B, F_MEAN, E_AMP, PHI_E = range(7)


@njit(cache=True)
def excite(t, p, e):
    """e = [kappa(t), F(t)]: stiffness ratio and total forcing."""
    w = p[OMEGA]
    e[0] = 1.0 + p[ALPHA] * math.cos(w * t)
    e[1] = p[F_MEAN] + p[E_AMP] * w * w * math.cos(w * t + p[PHI_E])


def prepare(values):
    """Kernel vector: the parameters, then the backlash oscillator's tail (zeta, b)."""
    return np.concatenate([values, _backlash.kernel_tail(values[ZETA], values[B])])


def _period(p):
    return 2.0 * math.pi / p["Omega"]


def _natural_period(p):
    return 2.0 * math.pi / math.sqrt(1.0 + abs(p["alpha"]))


def _decay_time(p):
    return 1.0 / max(p["zeta"], 1e-300)


def spur_gear() -> ForcedSystem:
    """Spur-gear backlash oscillator (state: u, u'), time tau = omega_n t."""
    return ForcedSystem(
        name="spur-gear",
        rhs=_backlash.rhs,
        jac=_backlash.jac,
        dim=2,
        defaults={
            "Omega": Parameter("Omega", 1.0, 1e-4, 100.0, "-", "mesh frequency / natural frequency"),
            "zeta": Parameter("zeta", 0.05, 0.0, 10.0, "-", "mesh damping ratio"),
            "alpha": Parameter("alpha", 0.2, 0.0, 0.99, "-", "stiffness variation amplitude"),
            "b": Parameter("b", 1.0, 0.0, 1e6, "-", "half backlash (units of the displacement scale)"),
            "F_mean": Parameter("F_mean", 0.1, -1e9, 1e9, "-", "mean load"),
            "e_amp": Parameter("e_amp", 0.0, -1e9, 1e9, "-", "static transmission error amplitude"),
            "phi_e": Parameter("phi_e", 0.0, -2 * math.pi, 2 * math.pi, "rad", "STE phase"),
        },
        period=_period,
        excitation=Excitation(excite, 2, ("kappa", "force")),
        switches=Switches(_backlash.switch, 2, _backlash.REGION_NAMES, _backlash.contact_state),
        prepare=prepare,
        natural_period=_natural_period,
        decay_time=_decay_time,
        state_names=("u", "v"),
        description="Kahraman-Singh backlash oscillator",
    )
