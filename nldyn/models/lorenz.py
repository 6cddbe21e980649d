"""Lorenz (1963) system: x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z (autonomous)."""

from numba import njit

from ..system import ForcedSystem, Parameter
from ._doc import factory_doc
from ._layout import KernelLayout

PARAMETERS = (
    Parameter("sigma", 10.0, 0.0, 1e4, "-", "Prandtl number"),
    Parameter("rho", 28.0, 0.0, 1e4, "-", "reduced Rayleigh number"),
    Parameter("beta", 8.0 / 3.0, 0.0, 1e4, "-", "geometric factor"),
)

LAYOUT = KernelLayout(p.name for p in PARAMETERS)
"""Kernel vector: the parameters (no derived quantities)."""
SIGMA = LAYOUT["sigma"]
RHO = LAYOUT["rho"]
BETA = LAYOUT["beta"]


@njit(cache=True)
def rhs(t, u, p, du):
    x, y, z = u[0], u[1], u[2]
    du[0] = p[SIGMA] * (y - x)
    du[1] = x * (p[RHO] - z) - y
    du[2] = x * y - p[BETA] * z


@njit(cache=True)
def jac(t, u, p, J):
    x, y, z = u[0], u[1], u[2]
    J[0, 0] = -p[SIGMA]
    J[0, 1] = p[SIGMA]
    J[0, 2] = 0.0
    J[1, 0] = p[RHO] - z
    J[1, 1] = -1.0
    J[1, 2] = -x
    J[2, 0] = y
    J[2, 1] = x
    J[2, 2] = -p[BETA]


def lorenz() -> ForcedSystem:
    # its docstring is written from PARAMETERS, after it (nldyn/models/_doc.py)
    return ForcedSystem(
        name="lorenz",
        rhs=rhs,
        jac=jac,
        dim=3,
        defaults={p.name: p for p in PARAMETERS},
        period=None,
        state_names=("x", "y", "z"),
        initial_state=(1.0, 1.0, 1.0),
        description="Lorenz (1963)",
    )


lorenz.__doc__ = factory_doc(
    'The Lorenz (1963) system, autonomous (period None): read through its return map to a plane.',
    PARAMETERS, 'x, y, z',
    '>>> from nldyn.models import lorenz\n>>> lorenz().autonomous\nTrue',
)
