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
    """The section of an autonomous system: the hyperplane ``normal · u = offset``, crossed in ``direction``.

    An autonomous system has no forcing period to sample at, so it is read through its return map: the
    states where the trajectory crosses this plane (located between two RK4 steps on their cubic Hermite
    interpolant). Give it as ``section=`` to :func:`classify`, :func:`poincare`, :func:`sweep` (or
    ``RunSettings(section=...)``); they also accept the tuple ``(normal, offset)`` or ``(normal, offset,
    direction)``, and without one they place a default plane through the mean of the attractor
    (``Section.plane`` says which). A forced system refuses it. A frozen dataclass, validated when made (an
    :class:`InputError` names the field); its size is checked against the system when a run starts.

    Parameters
    ----------
    normal : sequence of float, shape (dim,)
        The plane's normal: finite numbers, not all zero, not necessarily a unit vector; stored as a tuple
        of floats.
    offset : float, default 0.0
        The plane is ``normal . u = offset`` (in the units of the state components).
    direction : {1, -1, 0}, default 1
        Which crossings count: +1 where ``normal . u`` increases, -1 where it decreases, 0 both.

    Examples
    --------
    >>> import numpy as np
    >>> import nldyn
    >>> from nldyn.models import lorenz
    >>> plane = nldyn.Hyperplane((0, 0, 1), 27.0)  # z = 27, crossed upwards
    >>> print(plane)
    [0.0, 0.0, 1.0] . u = 27 (upward)
    >>> sec = nldyn.poincare(lorenz(), points=20, transient=5.0, dt=0.01, section=plane)
    >>> sec.points.shape, bool(np.allclose(sec.points[:, 2], 27.0))
    ((20, 3), True)
    >>> nldyn.RunSettings(section=((0, 0, 1), 27.0, -1)).section
    Hyperplane(normal=(0.0, 0.0, 1.0), offset=27.0, direction=-1)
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
    """One run's set-up: initial state, transient, measuring window, step, section, numerics and observable.

    The one object :func:`classify`, ``study``, :func:`lyapunov`, :func:`lyapunov_spectrum`,
    :func:`poincare`, :func:`simulate` and :func:`sweep` take as ``settings=``; their keyword arguments of
    the same names build one (``nldyn.settings.run_settings``), and giving both is an InputError. The
    parameter point is not part of it: a sweep shares one over all its points and gives each point its own
    initial state.
    Each analyser refuses an entry it would ignore (see ``nldyn.settings``): ``poincare`` counts its
    samples with ``points=`` (``periods`` must be None), ``simulate`` discards nothing (``transient`` must be
    "auto"), ``sweep`` seeds every point itself (``u0`` must be None), ``dt`` and ``section`` are for
    autonomous systems, and the exponents take no ``section`` or ``observable``. A frozen dataclass,
    validated when made (an :class:`InputError` names the entry); ``replace`` gives a validated copy.

    Parameters
    ----------
    u0 : tuple of float or None, default None
        Initial state, shape ``(dim,)``, finite; None: the system's ``initial_state``.
    transient : int, float or "auto", default "auto"
        Forced systems: full excitation periods discarded (a whole number >= 0), or "auto": at least
        ``numerics.transient_min_periods`` periods (and ``transient_decay_multiples`` decay times, if the
        system declares ``decay_time``), then until the full-period section repeats or stops converging, at
        most ``numerics.transient_max_periods`` (see ``Run.settle`` in ``nldyn.analysis.running.engine``).
        Autonomous systems: a time >= 0, or "auto" (``classify``, ``poincare``: until the return map repeats
        or stops converging, see ``FlowRun.settle`` in ``nldyn.analysis.running.flow``; ``lyapunov``:
        ``numerics.autonomous_transient_fraction`` of the measured duration).
    periods : int or None, default None
        Forced systems: full excitation periods measured after the transient. Autonomous systems: returns
        to the section (at least this many: the window ends with the chunk of steps that brings the last).
        None: the analyser's default (``numerics.measure_periods``, adaptive in ``classify``;
        ``numerics.simulate_periods`` in ``simulate``). At least 1.
    steps_per_period : int or None, default None
        RK4 steps per full period, at least ``numerics.min_steps_per_period`` and a multiple of the sections
        per period; None: the step rule of ``nldyn.integrator.plan_steps``. Forced systems only.
    dt : float or None, default None
        Autonomous systems: the RK4 step (time unit of the system), positive and finite; None: the natural
        period over ``numerics.autonomous_steps_per_natural_period`` if the system declares one (else an
        InputError).
    section : Hyperplane, tuple or None, default None
        Autonomous systems: the hyperplane whose crossings are the return map, a :class:`Hyperplane` or
        ``(normal, offset[, direction])`` (stored as a Hyperplane); None: through the mean of the attractor,
        normal along the coordinate crossed most often (see ``nldyn.analysis.running.flow``).
    numerics : Numerics, default DEFAULT_NUMERICS
        Every tolerance and threshold (:data:`nldyn.DEFAULT_NUMERICS`).
    observable : int, str or None, default None
        The state component (index or name) whose waveform gives the cycle count, whose section samples go
        into the 0-1 test and whose range is the amplitude; None: the system's first component that is not
        an angle (``ForcedSystem.observable_index``).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> settings = nldyn.RunSettings(transient=20, periods=40)
    >>> nldyn.classify(duffing(), {"gamma": 0.1}, settings=settings).label
    'period-1 (1 maximum)'
    >>> settings.replace(periods=10).periods, settings.periods
    (10, 40)
    >>> nldyn.classify(duffing(), settings=settings, periods=10)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: give either settings= or periods=, not both
    >>> nldyn.RunSettings(transient=-1)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: transient = -1; allowed: 'auto' or a number >= 0 (full periods for forced ...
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


def check_return_map(settings: RunSettings) -> None:
    """A return map counts the crossings of one direction: a section crossed both ways (``direction`` 0) sees
    every loop twice, and a period-1 orbit would read as period 2 (classify, sweeps, periodic orbits of flows)."""
    if settings.section is not None and settings.section.direction == 0:
        raise InputError(f"section {settings.section} counts crossings both ways, so each loop returns twice and "
                         "periods would double; allowed for classify, sweeps and periodic orbits: direction +1 or -1 "
                         "(poincare takes 0)")
