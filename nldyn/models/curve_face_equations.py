"""Equations (1)-(18) of Lin, Liu & Gu (2014), the orthogonal curve-face gear drive, one function each.

Numbers in the names refer to the paper's equations as read in ``docs/gear_model.md``. All functions are
scalar numba functions, callable from Python too. SI units unless a name says otherwise. Functions of the
pitch angle theta1 take its two terms (c, s) from :func:`angle_terms`.
"""

import math

from numba import njit

MU_ATAN2, MU_PRINTED = 0.0, 1.0


@njit(cache=True, inline="always")
def angle_terms(theta1, k, n1):
    """(c, s) = (1 - k cos(n1 theta1), sin(n1 theta1)): the two terms of the pitch angle theta1 [rad] that
    eqs. (1), (3), (5) and (11) share. The functions below take them instead of theta1, so that one
    evaluation of the excitation computes each cosine and sine once (half its cost)."""
    return 1.0 - k * math.cos(n1 * theta1), math.sin(n1 * theta1)


@njit(cache=True, inline="always")
def pitch_radius(c, a, k):
    """Eq. (1): r(theta1) = a (1 - k^2) / (1 - k cos(n1 theta1)) [m]; c from :func:`angle_terms`."""
    return a * (1.0 - k * k) / c


@njit(cache=True, inline="always")
def pitch_radius_slope(c, s, a, k, n1):
    """dr/dtheta1 = -a (1 - k^2) n1 k sin(n1 theta1) / (1 - k cos(n1 theta1))^2 [m/rad]."""
    return -a * (1.0 - k * k) * n1 * k * s / (c * c)


@njit(cache=True, inline="always")
def transmission_ratio(c, a, k, R):
    """Eq. (3): i12 = R (1 - k cos(n1 theta1)) / (a (1 - k^2)) = R / r(theta1)."""
    return R * c / (a * (1.0 - k * k))


@njit(cache=True, inline="always")
def driven_acceleration(c, s, omega1, a, k, n1, R):
    """Eq. (5) as printed: beta2 = n1 a omega1^2 k (1 - k^2) sin(n1 theta1) / (R (1 - k cos(n1 theta1))^2).

    theta1 = omega1 t. Differentiating omega1 / i12 gives the opposite sign; the model's
    ``inertia_sign`` switch chooses (+1 as printed, -1 kinematic, 0 no inertial term).
    """
    return n1 * a * omega1 * omega1 * k * (1.0 - k * k) * s / (R * c * c)


@njit(cache=True, inline="always")
def input_torque(T2, inertial_torque, i12):
    """Eq. (4): T1 = (T2 - I2 beta2) / i12 [N m]; ``inertial_torque`` = sign * I2 * beta2."""
    return (T2 - inertial_torque) / i12


@njit(cache=True, inline="always")
def ste_term(tau, e1_over_l, Omega, phi1):
    """Eq. (7) entering eq. (18): -e''(t) / (l omega0^2) = (e1 / l) Omega^2 cos(Omega tau + phi1).

    e0 drops out (only the second derivative of e enters)."""
    return e1_over_l * Omega * Omega * math.cos(Omega * tau + phi1)


@njit(cache=True, inline="always")
def tooth_compliance_q(zv1, zv2, x1, x2):
    """Eq. (9): ISO draft compliance factor q [mm um / N] for virtual tooth numbers and profile shifts."""
    return (
        0.04723 + 0.15551 / zv1 + 0.25791 / zv2 - 0.00635 * x1 - 0.11654 * x1 / zv1
        - 0.00193 * x2 - 0.24188 * x2 / zv2 + 0.00529 * x1 * x1 + 0.00182 * x2 * x2
    )


@njit(cache=True, inline="always")
def radius_tangent_angle(c, s, a, k, n1, mu_formula):
    """Eq. (11): mu, the angle from the radius vector to the pitch-curve tangent [rad].

    ``mu_formula`` 0: atan2(r, r') in (0, pi), pi/2 on a circle (docs/gear_model.md's reading). 1: the printed
    arctan(r / r') in (-pi/2, pi/2), which jumps by pi where r' changes sign.
    """
    r = pitch_radius(c, a, k)
    dr = pitch_radius_slope(c, s, a, k, n1)
    if mu_formula == MU_ATAN2:
        return math.atan2(r, dr)
    if dr == 0.0:
        return 0.5 * math.pi
    return math.atan(r / dr)


@njit(cache=True, inline="always")
def pressure_angle(c, s, a, k, n1, alpha_u, mu_formula):
    """Eq. (10): alpha_m = alpha_u + pi/2 - mu [rad]."""
    return alpha_u + 0.5 * math.pi - radius_tangent_angle(c, s, a, k, n1, mu_formula)


@njit(cache=True, inline="always")
def tooth_stiffness(face_width_mm, alpha_m, q):
    """Eq. (8) with beta_g = 0, times the face width, eq. (12): k2 = B cos(alpha_m) / q [N/m]."""
    return face_width_mm * math.cos(alpha_m) / q * 1e6


@njit(cache=True, inline="always")
def mesh_stiffness(k1, k2):
    """Eq. (13): k_m = 1.5 k1 k2 / (k1 + k2) [N/m] (double-tooth zone = 1.5 x single-tooth)."""
    return 1.5 * k1 * k2 / (k1 + k2)


@njit(cache=True, inline="always")
def equivalent_mass(I1, I2, rb1, rb2):
    """Eq. (16): m_e = I1 I2 / (I1 rb2^2 + I2 rb1^2) [kg]."""
    return I1 * I2 / (I1 * rb2 * rb2 + I2 * rb1 * rb1)


@njit(cache=True, inline="always")
def equivalent_force(T1, T2, inertial_torque, I1, I2, rb1, rb2):
    """Eq. (16): F_m = (T1 I2 rb1 + I1 rb2 (T2 - I2 beta2)) / (I1 rb2^2 + I2 rb1^2) [N]."""
    return (T1 * I2 * rb1 + I1 * rb2 * (T2 - inertial_torque)) / (I1 * rb2 * rb2 + I2 * rb1 * rb1)
