"""Plain hand-written numba loops of the benchmarked right-hand sides, with no nldyn machinery: the references
``bench_core.py`` measures nldyn's kernel against (what a careful user writes by hand)."""

import numpy as np
from numba import njit

from nldyn.models._backlash import oscillator_rhs
from nldyn.models.curve_face_gear import B_BAR, ZETA
from nldyn.models.curve_face_gear import excite as gear_excite
from nldyn.models.duffing import rhs as duffing_rhs


# --- plain hand-written loops: the same right-hand sides, no nldyn machinery -------------------------
@njit(inline="always")
def plain_gear_step(u, zeta, b, e0, e1, e2, h, k1, k2, k3, k4, us):
    """One RK4 step of the gear oscillator with the excitation (kappa, F) at t, t + h/2, t + h in e0, e1, e2."""
    oscillator_rhs(u, zeta, b, e0[0], e0[1], k1)
    for j in range(2):
        us[j] = u[j] + 0.5 * h * k1[j]
    oscillator_rhs(us, zeta, b, e1[0], e1[1], k2)
    for j in range(2):
        us[j] = u[j] + 0.5 * h * k2[j]
    oscillator_rhs(us, zeta, b, e1[0], e1[1], k3)
    for j in range(2):
        us[j] = u[j] + h * k3[j]
    oscillator_rhs(us, zeta, b, e2[0], e2[1], k4)
    for j in range(2):
        u[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@njit
def plain_gear_tabulated(u, p, table, steps_per_period, h, n):
    k1, k2, k3, k4, us = np.empty(2), np.empty(2), np.empty(2), np.empty(2), np.empty(2)
    e0, e1, e2 = np.empty(2), np.empty(2), np.empty(2)
    zeta, b = p[ZETA], p[B_BAR]
    row = 0
    for _ in range(n):
        r0 = 2 * row
        row = row + 1 if row + 1 < steps_per_period else 0
        r2 = 2 * row
        e0[0], e0[1] = table[r0, 0], table[r0, 1]
        e1[0], e1[1] = table[r0 + 1, 0], table[r0 + 1, 1]
        e2[0], e2[1] = table[r2, 0], table[r2, 1]
        plain_gear_step(u, zeta, b, e0, e1, e2, h, k1, k2, k3, k4, us)


@njit(inline="always")
def _gear_rhs_scalar(u0, u1, zeta, b, kappa, force):
    dz = u0 - b if u0 > b else (u0 + b if u0 < -b else 0.0)
    return u1, -2.0 * zeta * u1 - kappa * dz + force


@njit
def scalar_gear_tabulated(u, p, table, steps_per_period, h, n):
    """The same tabulated RK4 with the stage values in scalar locals instead of scratch arrays."""
    zeta, b = p[ZETA], p[B_BAR]
    x0, x1 = u[0], u[1]
    row = 0
    half = 0.5 * h
    for _ in range(n):
        r0 = 2 * row
        row = row + 1 if row + 1 < steps_per_period else 0
        r2 = 2 * row
        a0, a1 = _gear_rhs_scalar(x0, x1, zeta, b, table[r0, 0], table[r0, 1])
        b0, b1 = _gear_rhs_scalar(x0 + half * a0, x1 + half * a1, zeta, b, table[r0 + 1, 0], table[r0 + 1, 1])
        c0, c1 = _gear_rhs_scalar(x0 + half * b0, x1 + half * b1, zeta, b, table[r0 + 1, 0], table[r0 + 1, 1])
        d0, d1 = _gear_rhs_scalar(x0 + h * c0, x1 + h * c1, zeta, b, table[r2, 0], table[r2, 1])
        x0 += h / 6.0 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
        x1 += h / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
    u[0], u[1] = x0, x1


@njit
def plain_gear_direct(u, p, h, n):
    k1, k2, k3, k4, us = np.empty(2), np.empty(2), np.empty(2), np.empty(2), np.empty(2)
    e0, e1, e2 = np.empty(2), np.empty(2), np.empty(2)
    zeta, b = p[ZETA], p[B_BAR]
    for i in range(n):
        t = i * h
        gear_excite(t, p, e0)
        gear_excite(t + 0.5 * h, p, e1)
        gear_excite(t + h, p, e2)
        plain_gear_step(u, zeta, b, e0, e1, e2, h, k1, k2, k3, k4, us)


@njit
def plain_duffing(u, p, h, n):
    k1, k2, k3, k4, us = np.empty(2), np.empty(2), np.empty(2), np.empty(2), np.empty(2)
    for i in range(n):
        t = i * h
        duffing_rhs(t, u, p, k1)
        for j in range(2):
            us[j] = u[j] + 0.5 * h * k1[j]
        duffing_rhs(t + 0.5 * h, us, p, k2)
        for j in range(2):
            us[j] = u[j] + 0.5 * h * k2[j]
        duffing_rhs(t + 0.5 * h, us, p, k3)
        for j in range(2):
            us[j] = u[j] + h * k3[j]
        duffing_rhs(t + h, us, p, k4)
        for j in range(2):
            u[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
