"""The search space of a calibration: continuous ranges and finite sets of choices.

A point of the space (a *reading*) is a dict parameter name -> value. The continuous dimensions are
searched in the unit cube: coordinate x in [0, 1] maps to ``low + x (high - low)``, or to
``low (high / low)^x`` for a :class:`Range` with ``log=True``. Every decoded value is rounded to
:data:`SIGNIFICANT_DIGITS` significant digits (whole numbers for integer parameters), so a reading can be
typed back exactly and two coordinates that round alike are one reading.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .._inputs import is_real, shown
from ..errors import InputError
from ..system import ForcedSystem

SIGNIFICANT_DIGITS = 4


@dataclass(frozen=True)
class Range:
    """A continuous interval [low, high] of a parameter, the search range of a calibration.

    The values of ``space=`` in :func:`nldyn.calibrate` are Ranges (continuous dimensions) or sequences of
    choices (finite sets, e.g. reading switches, which must be given so). The search runs in the unit cube:
    coordinate x in [0, 1] maps to ``low + x (high - low)``, or to ``low (high / low)^x`` with ``log=True``
    (for ranges that span decades), and every decoded value is rounded to 4 significant digits (whole
    numbers for integer parameters). ``calibrate`` checks that both ends are allowed values of the
    parameter. A frozen dataclass, validated when made (an :class:`InputError` otherwise).

    Parameters
    ----------
    low : float
        The lower end (inclusive), in the parameter's unit, finite and below ``high``; above 0 with ``log``.
    high : float
        The upper end (inclusive), finite.
    log : bool, default False
        Search on a log scale (needs low > 0).

    Examples
    --------
    >>> import nldyn
    >>> k = nldyn.Range(1e-4, 0.3, log=True)
    >>> k.describe(), round(k.decode(0.5), 6), round(k.encode(0.3), 12)
    ('[0.0001, 0.3] (log)', 0.005477, 1.0)
    >>> nldyn.Range(0, 0.3, log=True)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: Range(0, 0.3, log=True): low must be > 0

    A calibration with a Range is in :class:`Calibration`.
    """

    low: float
    high: float
    log: bool = False

    def __post_init__(self):
        for name in ("low", "high"):
            v = getattr(self, name)
            if not is_real(v):
                raise InputError(f"Range {name} = {shown(v)}; allowed: a finite real number")
        if not isinstance(self.log, (bool, np.bool_)):
            raise InputError(f"Range log = {self.log!r}; allowed: True or False")
        if not float(self.low) < float(self.high):
            raise InputError(f"Range({self.low!r}, {self.high!r}): low must be below high")
        if self.log and not float(self.low) > 0:
            raise InputError(f"Range({self.low!r}, {self.high!r}, log=True): low must be > 0")

    def decode(self, x: float) -> float:
        """The value at unit coordinate ``x`` in [0, 1] (not yet rounded)."""
        lo, hi = float(self.low), float(self.high)
        if self.log:
            return math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo)))
        return lo + x * (hi - lo)

    def encode(self, value: float) -> float:
        """The unit coordinate of ``value``."""
        lo, hi = float(self.low), float(self.high)
        if self.log:
            return (math.log(value) - math.log(lo)) / (math.log(hi) - math.log(lo))
        return (value - lo) / (hi - lo)

    def describe(self) -> str:
        return f"[{self.low:g}, {self.high:g}]" + (" (log)" if self.log else "")


def round_value(value: float, integer: bool = False) -> float:
    """``value`` to :data:`SIGNIFICANT_DIGITS` significant digits (a whole number if ``integer``)."""
    if integer:
        return float(round(value))
    if value == 0:
        return 0.0
    return float(f"{value:.{SIGNIFICANT_DIGITS - 1}e}")


@dataclass(frozen=True)
class Space:
    """The validated search space of one system: ``ranges`` (name -> Range) and ``choices``
    (name -> tuple of values), each in the order given."""

    ranges: tuple[tuple[str, Range], ...]
    choices: tuple[tuple[str, tuple[float, ...]], ...]
    integer: tuple[str, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(n for n, _ in self.ranges) + tuple(n for n, _ in self.choices)

    @property
    def dim(self) -> int:
        """Number of continuous dimensions."""
        return len(self.ranges)

    def combinations(self) -> list[dict[str, float]]:
        """Every combination of the choices (one empty dict if there are none), in a fixed order."""
        names = [n for n, _ in self.choices]
        return [dict(zip(names, combo)) for combo in itertools.product(*(v for _, v in self.choices))]

    def decode(self, x, combo: Mapping[str, float]) -> dict[str, float]:
        """The reading at unit coordinates ``x`` (dim,) with the choices ``combo``."""
        reading = {name: round_value(r.decode(float(xi)), name in self.integer)
                   for (name, r), xi in zip(self.ranges, x)}
        reading.update({name: float(combo[name]) for name, _ in self.choices})
        return reading

    def encode(self, reading: Mapping[str, float]) -> np.ndarray:
        """The unit coordinates (dim,) of a reading's continuous values, clipped to [0, 1]."""
        return np.clip(np.array([r.encode(reading[n]) for n, r in self.ranges], dtype=float), 0.0, 1.0)

    def describe(self) -> list[str]:
        return ([f"{n} in {r.describe()}" for n, r in self.ranges]
                + [f"{n} in {{{', '.join(f'{v:g}' for v in vals)}}}" for n, vals in self.choices])


def make_space(system: ForcedSystem, space, swept: str) -> Space:
    """Validate ``space`` (a mapping name -> :class:`Range` or a sequence of choices) for ``system``:
    every name a parameter of the system other than the swept one, every range inside the parameter's
    allowed values, every choice allowed. Raises InputError naming the entry."""
    if not isinstance(space, Mapping) or not space:
        raise InputError(f"space = {space!r}; allowed: a non-empty mapping parameter name -> nldyn.Range(low, "
                         "high[, log=True]) or a sequence of choices")
    ranges, choices, integer = [], [], []
    for name, entry in space.items():
        if not isinstance(name, str):
            raise InputError(f"space key {name!r}; allowed: a parameter name of {system.name!r}")
        param = system.parameter(name)
        if name == swept:
            raise InputError(f"space entry {name!r} is the swept parameter; calibrate the others")
        if isinstance(entry, Range):
            if param.choices is not None:
                raise InputError(f"space entry {name!r} is a reading switch ({param.allowed()}); give its choices "
                                 "as a tuple, not a Range")
            for v in (entry.low, entry.high):
                try:
                    param.check(float(v))
                except InputError as exc:
                    raise InputError(f"space entry {name!r} = {entry.describe()} leaves the parameter's range: "
                                     f"{exc}") from None
            ranges.append((name, entry))
            if param.integer:
                integer.append(name)
        elif isinstance(entry, (list, tuple, np.ndarray)) and not isinstance(entry, str):
            values = list(np.asarray(entry, dtype=object).ravel()) if isinstance(entry, np.ndarray) else list(entry)
            if not values:
                raise InputError(f"space entry {name!r} has no choices; allowed: at least one value")
            checked = []
            for v in values:
                try:
                    checked.append(param.check(v.item() if isinstance(v, np.generic) else v))
                except InputError as exc:
                    raise InputError(f"space entry {name!r}: {exc}") from None
            if len(set(checked)) != len(checked):
                raise InputError(f"space entry {name!r} repeats a choice: {values!r}")
            choices.append((name, tuple(checked)))
        else:
            raise InputError(f"space entry {name!r} = {entry!r}; allowed: nldyn.Range(low, high[, log=True]) or a "
                             "sequence of choices")
    return Space(tuple(ranges), tuple(choices), tuple(integer))
