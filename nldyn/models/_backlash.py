"""The backlash (dead-zone) oscillator shared by the gear models, and the factory that wires it into one.

State part, nondimensional: u'' + 2 zeta u' + kappa(t) f(u) = F(t), with the dead zone f of docs/gear_model.md eq. (6):
f(u) = u - b (u > b), 0 (|u| <= b), u + b (u < -b); b is half the total backlash. The time-only part
(kappa, F) is each model's own excitation, passed in ``e = [kappa, F]``.

A gear model is built by :func:`backlash_system`: it brings its parameters, excitation and ``prepare``; the
state part is :func:`rhs`, :func:`jac` and :func:`switch`. These read zeta and b from the kernel slots
named in :data:`SLOTS`, the last entries of every gear model's kernel vector (so that one compiled function
serves models of any vector length): lay the vector out with :func:`kernel_layout` and fill the slots with
:func:`slots`.
"""

from collections.abc import Callable, Iterable

from numba import njit

from ..params import ParamVector
from ..system import Excitation, ForcedSystem, Parameter, Switches
from ._layout import KernelLayout

# Regions of the two switching surfaces g0 = u - b, g1 = u + b, coded sum_k [g_k > 0] 2**k.
REGION_NAMES = {0: "back contact", 1: "back contact", 2: "separated", 3: "contact"}

SLOTS = ("oscillator_zeta", "oscillator_b")
"""The oscillator's kernel entries (damping ratio zeta, half backlash b), last in a gear model's vector."""
ZETA_SLOT = SLOTS.index("oscillator_zeta") - len(SLOTS)  # counted from the end of the kernel vector
B_SLOT = SLOTS.index("oscillator_b") - len(SLOTS)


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


def kernel_layout(parameters: Iterable[Parameter], derived: Iterable[str] = ()) -> KernelLayout:
    """Layout of a gear model's kernel vector: its parameters, its ``derived`` quantities, then :data:`SLOTS`."""
    return KernelLayout((p.name for p in parameters), (*derived, *SLOTS))


def slots(zeta: float, b: float) -> dict[str, float]:
    """The values of the oscillator's slots, for :meth:`KernelLayout.vector`."""
    return {"oscillator_zeta": zeta, "oscillator_b": b}


@njit(cache=True)
def rhs(t, u, p, e, du):
    """Right-hand side of a gear model with excitation e = [kappa, F] and slots (zeta, b)."""
    oscillator_rhs(u, p[ZETA_SLOT], p[B_SLOT], e[0], e[1], du)


@njit(cache=True)
def jac(t, u, p, e, J):
    oscillator_jac(u, p[ZETA_SLOT], p[B_SLOT], e[0], J)


@njit(cache=True)
def switch(u, p, g):
    gap_edges(u, p[B_SLOT], g)


def decay_time(p: ParamVector) -> float:
    """Free-decay time constant of the oscillator, 1 / zeta in the model's time unit (u ~ exp(-zeta t))."""
    return 1.0 / max(p["zeta"], 1e-300)


def backlash_system(name: str, parameters: Iterable[Parameter], period: Callable[[ParamVector], float],
                    excitation: Callable, prepare: Callable, *, layout: KernelLayout, description: str,
                    **options) -> ForcedSystem:
    """A gear model: the backlash oscillator (state u, u'; zeta from the parameter ``zeta``) driven by
    ``excitation(t, p, e)``, which fills e = [kappa, F].

    ``prepare(values)`` returns the kernel vector laid out as ``layout`` (made by :func:`kernel_layout`);
    ``parameters`` are the model's parameters with their defaults, in ``layout``'s order. ``options`` go to
    :class:`ForcedSystem` unchanged (``natural_period``, ``sections_per_period``, ``state_units``, ...).
    """
    parameters = tuple(parameters)
    names = tuple(p.name for p in parameters)
    if names != layout.parameters or layout.names[-len(SLOTS):] != SLOTS or "zeta" not in names:
        raise ValueError(f"{name}: the kernel layout {layout!r} does not match the parameters {names} "
                         f"followed by the oscillator slots {SLOTS}")
    return ForcedSystem(
        name=name,
        rhs=rhs,
        jac=jac,
        dim=2,
        defaults={p.name: p for p in parameters},
        period=period,
        excitation=Excitation(excitation, 2, ("kappa", "force")),
        switches=Switches(switch, 2, REGION_NAMES, contact_state),
        prepare=prepare,
        decay_time=decay_time,
        state_names=("u", "v"),
        description=description,
        **options,
    )
