"""Classic spur-gear pair with backlash (Kahraman & Singh, J. Sound Vib. 142 (1990) 49-75, style).

Nondimensional: u'' + 2 zeta u' + (1 + alpha cos(Omega t)) f(u) = F_mean + e_amp Omega^2 cos(Omega t + phi_e),
f the dead zone of half width b. With alpha = 0 it is the constant-stiffness backlash oscillator of the
docs/gear_model.md no-separation check; with b = F_mean = e_amp = 0 it is the damped Mathieu equation.
"""

import math

from numba import njit

from ..system import ForcedSystem, Parameter
from . import _backlash
from ._doc import factory_doc

PARAMETERS = (
    Parameter("Omega", 1.0, 1e-4, 100.0, "-", "mesh frequency / natural frequency"),
    Parameter("zeta", 0.05, 0.0, 10.0, "-", "mesh damping ratio"),
    Parameter("alpha", 0.2, 0.0, 0.99, "-", "stiffness variation amplitude"),
    Parameter("b", 1.0, 0.0, 1e6, "-", "half backlash (units of the displacement scale)"),
    Parameter("F_mean", 0.1, -1e9, 1e9, "-", "mean load"),
    Parameter("e_amp", 0.0, -1e9, 1e9, "-", "static transmission error amplitude"),
    Parameter("phi_e", 0.0, -2 * math.pi, 2 * math.pi, "rad", "STE phase"),
)

LAYOUT = _backlash.kernel_layout(PARAMETERS)
"""Kernel vector: the parameters, then the backlash oscillator's slots (zeta, b)."""
OMEGA = LAYOUT["Omega"]
ZETA = LAYOUT["zeta"]
ALPHA = LAYOUT["alpha"]
B = LAYOUT["b"]
F_MEAN = LAYOUT["F_mean"]
E_AMP = LAYOUT["e_amp"]
PHI_E = LAYOUT["phi_e"]


@njit(cache=True)
def excite(t, p, e):
    """e = [kappa(t), F(t)]: stiffness ratio and total forcing."""
    w = p[OMEGA]
    e[0] = 1.0 + p[ALPHA] * math.cos(w * t)
    e[1] = p[F_MEAN] + p[E_AMP] * w * w * math.cos(w * t + p[PHI_E])


def prepare(values):
    """Kernel vector of LAYOUT: the parameters, then the oscillator's slots (zeta, b)."""
    return LAYOUT.vector(values, _backlash.slots(values[ZETA], values[B]))


def _period(p):
    return 2.0 * math.pi / p["Omega"]


def _natural_period(p):
    return 2.0 * math.pi / math.sqrt(1.0 + abs(p["alpha"]))


def spur_gear() -> ForcedSystem:
    # its docstring is written from PARAMETERS, after it (nldyn/models/_doc.py)
    return _backlash.backlash_system(
        "spur-gear", PARAMETERS, _period, excite, prepare, layout=LAYOUT,
        natural_period=_natural_period, description="Kahraman-Singh backlash oscillator",
    )


spur_gear.__doc__ = factory_doc(
    'The Kahraman-Singh spur-gear backlash oscillator (nondimensional time tau = omega_n t).',
    PARAMETERS, "u, v = u'",
    ">>> from nldyn.models import spur_gear\n>>> spur_gear().params()['b']\n1.0",
)
