"""Rössler (1976) system: x' = -y - z, y' = x + a y, z' = b + z (x - c) (autonomous).

Rössler, O. E. (1976), "An equation for continuous chaos", Phys. Lett. A 57, 397-398, with the classic
parameters a = b = 0.2, c = 5.7 (chaotic, a single-band spiral attractor). Lyapunov exponents there
(base e, per unit time): 0.0714, 0, -5.3943 (Sprott, Chaos and Time-Series Analysis, Oxford 2003,
Table A.3). The parameter ranges below cover the usual explorations of the system: the period-doubling
route in c at a = b = 0.2 (Strogatz, Nonlinear Dynamics and Chaos, Sect. 12.3: c from 2.5 to 5) and the
(a, c) planes of the literature; outside a bounded attractor the trajectory escapes, which a run reports
as diverged.
"""

import math

from numba import njit

from ..system import ForcedSystem, Parameter
from ._doc import factory_doc
from ._layout import KernelLayout

PARAMETERS = (
    Parameter("a", 0.2, -1.0, 1.0, "1/time", "feedback of y on itself", "Rössler (1976)"),
    Parameter("b", 0.2, 0.0, 10.0, "1/time", "constant injection into z", "Rössler (1976)"),
    Parameter("c", 5.7, 0.0, 100.0, "-", "threshold of x that switches on z", "Rössler (1976)"),
)

LAYOUT = KernelLayout(p.name for p in PARAMETERS)
"""Kernel vector: the parameters (no derived quantities)."""
A = LAYOUT["a"]
B = LAYOUT["b"]
C = LAYOUT["c"]


@njit(cache=True)
def rhs(t, u, p, du):
    x, y, z = u[0], u[1], u[2]
    du[0] = -y - z
    du[1] = x + p[A] * y
    du[2] = p[B] + z * (x - p[C])


@njit(cache=True)
def jac(t, u, p, J):
    x, z = u[0], u[2]
    J[0, 0] = 0.0
    J[0, 1] = -1.0
    J[0, 2] = -1.0
    J[1, 0] = 1.0
    J[1, 1] = p[A]
    J[1, 2] = 0.0
    J[2, 0] = z
    J[2, 1] = 0.0
    J[2, 2] = x - p[C]


def _natural_period(p) -> float:
    """The spiral x' = -y, y' = x + a y near the origin turns at sqrt(1 - a^2 / 4) rad per unit time; sizes
    the default step of an autonomous run."""
    return 2.0 * math.pi / math.sqrt(max(1.0 - p["a"] ** 2 / 4.0, 1e-12))


def rossler() -> ForcedSystem:
    # its docstring is written from PARAMETERS, after it (nldyn/models/_doc.py)
    return ForcedSystem(
        name="rossler",
        rhs=rhs,
        jac=jac,
        dim=3,
        defaults={p.name: p for p in PARAMETERS},
        period=None,
        natural_period=_natural_period,
        state_names=("x", "y", "z"),
        initial_state=(1.0, 1.0, 1.0),
        description="Rössler (1976): x' = -y - z, y' = x + a y, z' = b + z (x - c)",
    )


rossler.__doc__ = factory_doc(
    "The Rossler (1976) system, x' = -y - z, y' = x + a y, z' = b + z (x - c), autonomous.",
    PARAMETERS, 'x, y, z',
    ">>> from nldyn.models import rossler\n>>> rossler().params()['c']\n5.7",
)
