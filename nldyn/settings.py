"""How a run is set up: what every analyser repeats (initial state, transient, window, step, section, numerics).

:class:`RunSettings` is the one object ``classify``, ``lyapunov``, ``lyapunov_spectrum``, ``poincare``,
``simulate`` and ``sweep`` take (``settings=``); their keyword arguments of the same names build one
through :func:`run_settings`, so every option is spelled, defaulted and validated once, here. The
parameter point is not part of it: a sweep shares one ``RunSettings`` over all its points and changes only
the initial state from point to point (continuation).

Who reads what: ``classify``, ``study``, ``lyapunov`` and ``lyapunov_spectrum`` read every entry;
``poincare`` counts its samples with ``points=``, so ``periods`` must be None there; ``simulate`` integrates
from ``u0`` and discards nothing, so ``transient`` must be "auto" there; ``sweep`` seeds every point itself
(``initial_conditions=``), so ``u0`` must be None there. ``dt`` and ``section`` belong to autonomous systems
(``classify``, ``poincare`` and ``sweep`` read them; a forced system refuses them). Each refuses, with an
InputError, an entry it would otherwise ignore.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ._inputs import is_auto, is_integer, is_real, shown, state
from .errors import InputError
from .numerics import DEFAULT_NUMERICS, Numerics, checked_replace

AUTO = "auto"


@dataclass(frozen=True)
class Hyperplane:
    """The section of an autonomous system: the hyperplane ``normal . u = offset``, counted where the
    trajectory crosses it in ``direction`` (+1: normal . u increasing, -1: decreasing, 0: both).

    ``normal`` (dim,) need not be a unit vector; its size is checked against the system when a run starts.
    """

    normal: tuple[float, ...]
    offset: float = 0.0
    direction: int = 1

    def __post_init__(self):
        n = np.array(state("section normal", self.normal))
        if not np.any(n):
            raise InputError(f"section normal = {shown(self.normal)}; allowed: finite numbers, not all zero")
        o = self.offset
        if not is_real(o):
            raise InputError(f"section offset = {shown(o)}; allowed: a finite number")
        if not is_integer(self.direction) or self.direction not in (-1, 0, 1):
            raise InputError(f"section direction = {shown(self.direction)}; allowed: -1, 0, 1")
        object.__setattr__(self, "normal", tuple(float(x) for x in n))
        object.__setattr__(self, "offset", float(o))
        object.__setattr__(self, "direction", int(self.direction))

    def __str__(self) -> str:
        way = {1: "upward", -1: "downward", 0: "both ways"}[self.direction]
        return f"{list(self.normal)} . u = {self.offset:.6g} ({way})"


def hyperplane(section) -> Hyperplane | None:
    """``section`` as a :class:`Hyperplane`: None, a Hyperplane, or a tuple ``(normal, offset)`` or
    ``(normal, offset, direction)``."""
    if section is None or isinstance(section, Hyperplane):
        return section
    if isinstance(section, (tuple, list)) and len(section) in (2, 3):
        return Hyperplane(*section)
    raise InputError(f"section = {section!r}; allowed: None (the default section through the mean of the "
                     "attractor), a Hyperplane, or (normal, offset[, direction])")


@dataclass(frozen=True)
class RunSettings:
    """One run's set-up.

    Attributes
    ----------
    u0 : tuple of float or None
        Initial state (dim,); None: the system's ``initial_state``.
    transient : int, float or "auto"
        Forced systems: full excitation periods discarded, or "auto" (until the full-period section
        repeats or stops converging, see ``Run.settle``). Autonomous systems: a time, or "auto" (``classify``,
        ``poincare``: until the return map repeats or stops converging, see ``FlowRun.settle``; ``lyapunov``:
        ``numerics.autonomous_transient_fraction`` of the measured duration).
    periods : int or None
        Forced systems: full excitation periods measured after the transient. Autonomous systems: returns
        to the section (at least this many: the window ends with the chunk of steps that brings the last).
        None: the analyser's default (``numerics.measure_periods``, adaptive in ``classify``;
        ``numerics.simulate_periods`` in ``simulate``).
    steps_per_period : int or None
        RK4 steps per full period (a multiple of the sections per period); None: the step rule of
        ``nldyn.integrator.plan_steps``. Forced systems only.
    dt : float or None
        Autonomous systems: the RK4 step (time unit of the system); None: the natural period over
        ``numerics.autonomous_steps_per_natural_period`` if the system declares one (else an InputError).
    section : Hyperplane or None
        Autonomous systems: the hyperplane whose crossings are the return map; None: through the mean of the
        attractor, normal along the coordinate crossed most often (see ``nldyn.analysis.flow``).
    numerics : Numerics
        Every tolerance and threshold.
    observable : int, str or None
        The state component (index or name) whose waveform gives the cycle count, whose section samples go
        into the 0-1 test and whose range is the amplitude; None: the system's first component that is not
        an angle (``ForcedSystem.observable_index``).
    """

    u0: tuple[float, ...] | None = None
    transient: int | float | str = AUTO
    periods: int | None = None
    steps_per_period: int | None = None
    dt: float | None = None
    section: Hyperplane | None = None
    numerics: Numerics = DEFAULT_NUMERICS
    observable: int | str | None = None

    def __post_init__(self):
        if self.u0 is not None:
            object.__setattr__(self, "u0", state("initial state u0", self.u0))
        t = self.transient
        if not is_auto(t) and (not is_real(t) or t < 0):
            raise InputError(f"transient = {shown(t)}; allowed: 'auto' or a number >= 0 (full periods for forced "
                             "systems, a time for autonomous ones)")
        for name in ("periods", "steps_per_period"):
            v = getattr(self, name)
            if v is not None and (not is_integer(v) or v < 1):
                raise InputError(f"{name} = {shown(v)}; allowed: None or an integer >= 1")
            if v is not None:
                object.__setattr__(self, name, int(v))
        dt = self.dt
        if dt is not None and (not is_real(dt) or dt <= 0):
            raise InputError(f"dt = {shown(dt)}; allowed: None or a positive finite number (the RK4 step of an "
                             "autonomous system)")
        if dt is not None:
            object.__setattr__(self, "dt", float(dt))
        object.__setattr__(self, "section", hyperplane(self.section))
        if not isinstance(self.numerics, Numerics):
            raise InputError(f"numerics must be a Numerics, got {type(self.numerics).__name__}")
        obs = self.observable
        if obs is not None and not (is_integer(obs) or isinstance(obs, str)):
            raise InputError(f"observable = {shown(obs)}; allowed: None, a state index or a state name")
        if isinstance(obs, np.integer):
            object.__setattr__(self, "observable", int(obs))

    def replace(self, **changes) -> RunSettings:
        """A copy with some settings changed (validated)."""
        return checked_replace(self, "run", changes)

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    def forced_transient(self) -> int | str:
        """The transient of a forced system: "auto" or an integer number of full periods."""
        t = self.transient
        if is_auto(t):
            return AUTO
        if float(t) != int(t):
            raise InputError(f"transient = {t!r}; allowed for a forced system: 'auto' or an integer >= 0 (periods)")
        return int(t)

    def fingerprint(self, autonomous: bool = False) -> dict:
        """Every entry as an exact string (floats by repr), for checkpoint and journal digests. ``dt``,
        ``section`` and the numerics only autonomous systems read enter only with ``autonomous=True`` (so the
        digests of forced runs are what they were before autonomous systems had settings)."""
        out = {"u0": None if self.u0 is None else [repr(x) for x in self.u0], "transient": repr(self.transient),
               "periods": repr(self.periods), "steps_per_period": repr(self.steps_per_period),
               "numerics": self.numerics.fingerprint(autonomous), "observable": repr(self.observable)}
        if autonomous:
            plane = self.section
            out["dt"] = repr(self.dt)
            out["section"] = None if plane is None else [[repr(x) for x in plane.normal], repr(plane.offset),
                                                         repr(plane.direction)]
        return out


def run_settings(settings: RunSettings | None = None, **keywords) -> RunSettings:
    """``settings``, or one built from the keywords a caller gave (None or the default: not given).

    An analyser's ``u0=``, ``transient=``, ``periods=``, ``steps_per_period=``, ``numerics=`` and
    ``observable=`` keywords
    go through here; giving both ``settings`` and one of them is an error (which would win is not obvious).
    """
    given = {k: v for k, v in keywords.items() if not _is_default(k, v)}
    if settings is None:
        return RunSettings(**given)
    if not isinstance(settings, RunSettings):
        raise InputError(f"settings must be a RunSettings, got {type(settings).__name__}")
    if given:
        raise InputError(f"give either settings= or {', '.join(sorted(given))}=, not both")
    return settings


_DEFAULTS = {f.name: f.default for f in dataclasses.fields(RunSettings)}


def _is_default(name: str, value) -> bool:
    if name not in _DEFAULTS:
        raise InputError(f"unknown run setting {name!r}; known: {', '.join(_DEFAULTS)}")
    default = _DEFAULTS[name]
    return value is None or value is default or (isinstance(value, str) and value == default)
