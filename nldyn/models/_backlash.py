"""The backlash (dead-zone) oscillator shared by the gear models.

State part, nondimensional: u'' + 2 zeta u' + kappa(t) f(u) = F(t), with the dead zone f of docs/gear_model.md eq. (6):
f(u) = u - b (u > b), 0 (|u| <= b), u + b (u < -b); b is half the total backlash. The time-only part
(kappa, F) is each model's own excitation, passed in ``e = [kappa, F]``.

A gear model uses :func:`rhs`, :func:`jac` and :func:`switch` as its own; they read zeta and b from the
last two entries of the kernel vector, which the model's ``prepare`` appends with :func:`kernel_tail`.
"""

import numpy as np
from numba import njit

# Regions of the two switching surfaces g0 = u - b, g1 = u + b, coded sum_k [g_k > 0] 2**k.
REGION_NAMES = {0: "back contact", 1: "back contact", 2: "separated", 3: "contact"}


@njit(cache=True)
def dead_zone(u, b):
    """Eq. (6): the backlash function f(u) for half backlash b >= 0."""
    if u > b:
        return u - b
    if u < -b:
        return u + b
    return 0.0


@njit(cache=True)
def dead_zone_slope(u, b):
    """df/du: 1 outside the gap, 0 inside (the force is continuous, so no saltation term)."""
    return 1.0 if (u > b or u < -b) else 0.0


@njit(cache=True)
def oscillator_rhs(u, zeta, b, kappa, force, du):
    """du = (u', -2 zeta u' - kappa f(u) + F) for the state u = (u, u')."""
    du[0] = u[1]
    du[1] = -2.0 * zeta * u[1] - kappa * dead_zone(u[0], b) + force


@njit(cache=True)
def oscillator_jac(u, zeta, b, kappa, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -kappa * dead_zone_slope(u[0], b)
    J[1, 1] = -2.0 * zeta


@njit(cache=True)
def gap_edges(u, b, g):
    """Switching functions of the dead zone: g0 = u - b, g1 = u + b."""
    g[0] = u[0] - b
    g[1] = u[0] + b


def contact_state(fractions) -> dict[str, str]:
    """The gear's diagnostic ``contact``: 'no impact' (always in contact), 'single-sided impact' (contact is
    lost but the back flank is never hit) or 'double-sided impact' (the back flank is hit), from the region
    fractions."""
    if fractions.get("back contact", 0.0) > 0.0:
        return {"contact": "double-sided impact"}
    if fractions.get("separated", 0.0) > 0.0:
        return {"contact": "single-sided impact"}
    return {"contact": "no impact"}


def kernel_tail(zeta: float, b: float) -> np.ndarray:
    """The two entries a gear model appends last to its kernel vector: (zeta, half backlash b)."""
    return np.array([zeta, b], dtype=np.float64)


@njit(cache=True)
def rhs(t, u, p, e, du):
    """Right-hand side of a gear model with excitation e = [kappa, F] and tail (zeta, b)."""
    oscillator_rhs(u, p[-2], p[-1], e[0], e[1], du)


@njit(cache=True)
def jac(t, u, p, e, J):
    oscillator_jac(u, p[-2], p[-1], e[0], J)


@njit(cache=True)
def switch(u, p, g):
    gap_edges(u, p[-1], g)
