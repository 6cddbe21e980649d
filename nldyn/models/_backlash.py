"""The backlash (dead-zone) oscillator shared by the gear models.

State part, nondimensional: u'' + 2 zeta u' + kappa(t) f(u) = F(t), with the dead zone f of MODEL.md eq. (6):
f(u) = u - b (u > b), 0 (|u| <= b), u + b (u < -b); b is half the total backlash. The time-only part
(kappa, F) is each model's own excitation, passed in ``e = [kappa, F]``.
"""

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
