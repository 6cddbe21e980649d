"""Damped linear oscillator with harmonic forcing: x'' + 2 zeta wn x' + wn^2 x = F cos(w t).

Closed-form steady state (any vibrations text, e.g. Rao, Mechanical Vibrations, 6th ed., eq. 3.29):
x(t) = X cos(w t - phase), X = F / sqrt((wn^2 - w^2)^2 + (2 zeta wn w)^2),
phase = atan2(2 zeta wn w, wn^2 - w^2). Both Lyapunov exponents equal -zeta wn for zeta < 1.
"""

import math

import numpy as np
from numba import njit

from ..system import ForcedSystem, Parameter
from ._doc import factory_doc
from ._layout import KernelLayout

PARAMETERS = (
    Parameter("zeta", 0.05, 0.0, 10.0, "-", "damping ratio"),
    Parameter("omega_n", 1.0, 1e-6, 1e6, "rad/time", "natural frequency"),
    Parameter("F", 1.0, -1e12, 1e12, "force/mass", "forcing amplitude"),
    Parameter("omega", 0.8, 1e-6, 1e6, "rad/time", "forcing frequency"),
)

LAYOUT = KernelLayout(p.name for p in PARAMETERS)
"""Kernel vector: the parameters (no derived quantities)."""
ZETA = LAYOUT["zeta"]
WN = LAYOUT["omega_n"]
FORCE = LAYOUT["F"]
OMEGA = LAYOUT["omega"]


@njit(cache=True)
def rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = -2.0 * p[ZETA] * p[WN] * u[1] - p[WN] * p[WN] * u[0] + p[FORCE] * math.cos(p[OMEGA] * t)


@njit(cache=True)
def jac(t, u, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -p[WN] * p[WN]
    J[1, 1] = -2.0 * p[ZETA] * p[WN]


def _period(p):
    return 2.0 * math.pi / p["omega"]


def _natural_period(p):
    return 2.0 * math.pi / p["omega_n"]


def _decay_time(p):
    return 1.0 / max(p["zeta"] * p["omega_n"], 1e-300)


def steady_state(params, t):
    """Closed-form steady state (x, x') at times t (array), for the parameters of linear_oscillator()."""
    z, wn, F, w = params["zeta"], params["omega_n"], params["F"], params["omega"]
    amp = F / math.hypot(wn * wn - w * w, 2.0 * z * wn * w)
    phase = math.atan2(2.0 * z * wn * w, wn * wn - w * w)
    t = np.asarray(t, dtype=float)
    return np.stack([amp * np.cos(w * t - phase), -amp * w * np.sin(w * t - phase)], axis=-1)


def linear_oscillator() -> ForcedSystem:
    # its docstring is written from PARAMETERS, after it (nldyn/models/_doc.py)
    return ForcedSystem(
        name="linear-oscillator",
        rhs=rhs,
        jac=jac,
        dim=2,
        defaults={p.name: p for p in PARAMETERS},
        period=_period,
        natural_period=_natural_period,
        decay_time=_decay_time,
        state_names=("x", "v"),
        description="x'' + 2 zeta wn x' + wn^2 x = F cos(omega t)",
    )


linear_oscillator.__doc__ = factory_doc(
    "The damped, harmonically forced linear oscillator, x'' + 2 zeta omega_n x' + omega_n^2 x = F cos(omega t): "
    "the closed-form check of the core.",
    PARAMETERS, "x, v = x'",
    ">>> from nldyn.models import linear_oscillator\n>>> linear_oscillator().params()['zeta']\n0.05",
)
