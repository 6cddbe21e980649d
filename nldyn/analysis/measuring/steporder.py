"""The observed order of the RK4 step on a system's own trajectory: is its right-hand side as smooth as RK4 needs?

RK4 is 4th order where ``rhs`` is smooth. A kink or a jump that the step crosses without a declared switching
surface (a dead zone or a contact written with ``if``) costs that order: the error of the crossing steps falls as
h^2 or h, and it dominates. Integrating one forcing period from the same state with N, 2N and 4N steps gives the
observed order log2(|u_N - u_2N| / |u_2N - u_4N|): about 4 when smooth, about 2 or less across an undeclared kink.
"""

from __future__ import annotations

import math

import numpy as np

from ..._kernels.notice import say
from ...settings import RunSettings
from ...system import ForcedSystem
from ...trajectory import simulate

_FLAGGED: set[str] = set()
ROUNDING_FLOOR = 1e-11
"""Differences between the three runs below this times max(1, |u|) are rounding, not truncation: no order is read."""


def observed_order(system: ForcedSystem, params, settings: RunSettings, u0: np.ndarray, steps_per_period: int) -> float:
    """The order RK4 shows over one forcing period from ``u0`` (dim,) at ``steps_per_period`` N, 2N and 4N steps
    (max norm over the components). NaN for an autonomous system, a run that does not stay finite, or differences
    at the rounding floor (nothing to read)."""
    if system.autonomous or not np.all(np.isfinite(u0)):
        return math.nan
    ends = []
    for n in (steps_per_period, 2 * steps_per_period, 4 * steps_per_period):
        traj = simulate(system, params, periods=1, steps_per_period=n, u0=u0, record=False,
                        numerics=settings.numerics)
        if traj.status != "ok":
            return math.nan
        ends.append(traj.final_state)
    coarse, fine = np.abs(ends[0] - ends[1]).max(), np.abs(ends[1] - ends[2]).max()
    floor = ROUNDING_FLOOR * max(1.0, float(np.abs(ends[2]).max()))
    if fine <= floor or coarse <= floor:
        return math.nan
    return float(math.log2(coarse / fine))


def flag_undeclared_kink(system: ForcedSystem, order: float, threshold: float) -> bool:
    """Say once per system (``nldyn: ...`` on stderr, the compile notices' channel) that its right-hand side seems to
    have a kink the step crosses, when ``order`` is below ``threshold`` and no switching surface is declared.
    Returns whether it applies."""
    if system.switches is not None or not math.isfinite(order) or order >= threshold:
        return False
    if system.name in _FLAGGED:
        return True
    _FLAGGED.add(system.name)
    say(f"{system.name!r}: RK4 converges at order {order:.1f} on this trajectory, not 4: its right-hand side seems "
        "to have a kink or a jump that the step crosses (a dead zone, a contact, a clearance written with if). "
        "Declare it as switches=nldyn.Switches(...) (README, 'Your own system') so that the step is split there.")
    return True
