"""Forced Duffing oscillator: x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t).

Defaults are the double-well case of Guckenheimer & Holmes (1983), Nonlinear Oscillations, Sect. 2.2,
(delta, alpha, beta, omega) = (0.3, -1, 1, 1.2), with gamma = 0.5 (chaotic).
"""

import math

from numba import njit

from ..system import ForcedSystem, Parameter
from ._doc import factory_doc
from ._layout import KernelLayout

PARAMETERS = (  # in the units of x and t, whatever they are: no unit declared (axes read "gamma", not a formula)
    Parameter("delta", 0.3, 0.0, 100.0, "", "linear damping (per unit time)"),
    Parameter("alpha", -1.0, -1e6, 1e6, "", "linear stiffness (per unit time squared)"),
    Parameter("beta", 1.0, -1e6, 1e6, "", "cubic stiffness (>0 hardening)"),
    Parameter("gamma", 0.5, -1e6, 1e6, "", "forcing amplitude (x per unit time squared)"),
    Parameter("omega", 1.2, 1e-6, 1e6, "", "forcing frequency (radians per unit time)"),
)

LAYOUT = KernelLayout(p.name for p in PARAMETERS)
"""Kernel vector: the parameters (no derived quantities)."""
DELTA = LAYOUT["delta"]
ALPHA = LAYOUT["alpha"]
BETA = LAYOUT["beta"]
GAMMA = LAYOUT["gamma"]
OMEGA = LAYOUT["omega"]


@njit(cache=True)
def rhs(t, u, p, du):
    x = u[0]
    du[0] = u[1]
    du[1] = -p[DELTA] * u[1] - p[ALPHA] * x - p[BETA] * x * x * x + p[GAMMA] * math.cos(p[OMEGA] * t)


@njit(cache=True)
def jac(t, u, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -p[ALPHA] - 3.0 * p[BETA] * u[0] * u[0]
    J[1, 1] = -p[DELTA]


def _period(p):
    return 2.0 * math.pi / p["omega"]


def _decay_time(p):
    return 2.0 / max(p["delta"], 1e-300)


def duffing() -> ForcedSystem:
    # its docstring is written from PARAMETERS, after it (nldyn/models/_doc.py)
    return ForcedSystem(
        name="duffing",
        rhs=rhs,
        jac=jac,
        dim=2,
        defaults={p.name: p for p in PARAMETERS},
        period=_period,
        decay_time=_decay_time,
        state_names=("x", "v"),
        initial_state=(0.1, 0.0),
        description="x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)",
    )


duffing.__doc__ = factory_doc(
    "The forced Duffing oscillator, x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t).",
    PARAMETERS, "x, v = x'",
    ">>> from nldyn.models import duffing\n>>> d = duffing()\n"
    ">>> d.params()['gamma'], d.state_names\n(0.5, ('x', 'v'))",
)
