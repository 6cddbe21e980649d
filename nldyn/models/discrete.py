"""Three discrete maps every text on chaos starts from: the logistic, the Hénon and the standard (Chirikov) map.

Each is a :class:`nldyn.ForcedSystem` with ``discrete=True`` (made by :func:`nldyn.discrete_map`), with its
Jacobian, so that classification, exponents, sweeps, periodic orbits and continuation run on it as on a flow.
The closed forms and published values the tests hold them to (tests/test_discrete_maps.py):

- logistic x -> r x (1 - x): fixed point 1 - 1/r with multiplier 2 - r, period doublings at r = 3 and 1 + sqrt 6,
  the period-3 window from r = 1 + sqrt 8, exponent ln 2 at r = 4;
- Hénon (1976) (x, y) -> (1 - a x^2 + y, b x): det J = -b, so the exponents sum to ln |b|; at a = 1.4, b = 0.3
  they are 0.41922 and -1.62319 (Sprott, *Chaos and Time-Series Analysis*, 2003, appendix A.1.2);
- standard map (Chirikov 1979) p -> p + K sin theta, theta -> theta + p (new p), both taken modulo 2 pi (the map on
  the torus): area-preserving (det J = 1, the exponents sum to 0); for K >> 1 the exponent is about ln(K / 2).
"""

import math

from numba import njit

from ..maps import discrete_map
from ..system import ForcedSystem, Parameter
from ._doc import factory_doc

TWO_PI = 2.0 * math.pi

LOGISTIC_PARAMETERS = (Parameter("r", 3.5, 0.0, 4.0, "-", "growth rate"),)
HENON_PARAMETERS = (
    Parameter("a", 1.4, -10.0, 10.0, "-", "the quadratic term's coefficient"),
    Parameter("b", 0.3, -10.0, 10.0, "-", "the contraction (det J = -b)"),
)
STANDARD_PARAMETERS = (Parameter("K", 1.0, 0.0, 1e3, "-", "the kick strength (stochasticity parameter)"),)


@njit(cache=True)
def logistic_step(n, u, p, out):
    out[0] = p[0] * u[0] * (1.0 - u[0])


@njit(cache=True)
def logistic_jac(n, u, p, J):
    J[0, 0] = p[0] * (1.0 - 2.0 * u[0])


@njit(cache=True)
def henon_step(n, u, p, out):
    out[0] = 1.0 - p[0] * u[0] * u[0] + u[1]
    out[1] = p[1] * u[0]


@njit(cache=True)
def henon_jac(n, u, p, J):
    J[0, 0] = -2.0 * p[0] * u[0]
    J[0, 1] = 1.0
    J[1, 0] = p[1]
    J[1, 1] = 0.0


@njit(cache=True)
def standard_step(n, u, p, out):
    kick = p[0] * math.sin(u[0])
    momentum = u[1] + kick
    angle = u[0] + momentum
    out[0] = angle - TWO_PI * math.floor(angle / TWO_PI)  # [0, 2 pi)
    out[1] = momentum - TWO_PI * math.floor((momentum + math.pi) / TWO_PI)  # [-pi, pi)


@njit(cache=True)
def standard_jac(n, u, p, J):
    c = p[0] * math.cos(u[0])
    J[0, 0] = 1.0 + c
    J[0, 1] = 1.0
    J[1, 0] = c
    J[1, 1] = 1.0


def logistic() -> ForcedSystem:
    return discrete_map("logistic", logistic_step, 1, {p.name: p for p in LOGISTIC_PARAMETERS}, jac=logistic_jac,
                        state_names=("x",), initial_state=(0.3,), description="logistic map x -> r x (1 - x)")


def henon() -> ForcedSystem:
    return discrete_map("henon", henon_step, 2, {p.name: p for p in HENON_PARAMETERS}, jac=henon_jac,
                        state_names=("x", "y"), initial_state=(0.1, 0.1),
                        description="Hénon (1976) map (x, y) -> (1 - a x^2 + y, b x)")


def standard_map() -> ForcedSystem:
    return discrete_map("standard-map", standard_step, 2, {p.name: p for p in STANDARD_PARAMETERS},
                        jac=standard_jac, state_names=("theta", "p"), initial_state=(0.5, 0.5),
                        description="standard (Chirikov) map on the torus: p -> p + K sin theta, theta -> theta + p")


_EXAMPLE = ">>> from nldyn.models import {name}\n>>> {name}().discrete, {name}().kind\n(True, 'discrete map')"
logistic.__doc__ = factory_doc("The logistic map x -> r x (1 - x), a discrete map (one step per iteration).",
                               LOGISTIC_PARAMETERS, "x", _EXAMPLE.format(name="logistic"))
henon.__doc__ = factory_doc("The Hénon (1976) map (x, y) -> (1 - a x^2 + y, b x), a discrete map.",
                            HENON_PARAMETERS, "x, y", _EXAMPLE.format(name="henon"))
standard_map.__doc__ = factory_doc(
    "The standard (Chirikov 1979) map on the torus, p -> p + K sin theta, theta -> theta + p (new p), theta taken "
    "into [0, 2 pi) and p into [-pi, pi).", STANDARD_PARAMETERS, "theta, p", _EXAMPLE.format(name="standard_map"))
