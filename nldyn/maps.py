"""The map, the one interface every analyser is written against, and the records its runs return.

A :class:`Map` is a system at one parameter point seen from one section to the next: the stroboscopic map of a
forced system (one step of the map is one full excitation period), the return map of an autonomous flow to a
hyperplane (one step is one return), or a discrete map u[n+1] = f(n, u[n], p) (one step is one iteration). The
analysers (``classify``, ``lyapunov``, ``lyapunov_spectrum``, ``poincare``, ``periodic_orbit``, ``continuation``,
``sweep``) take a system and build its map with :func:`nldyn.analysis.running.engine.make_run`; every one of them
then reads only this interface. The three implementations are in :mod:`nldyn.analysis.running`:

=================  ===============================================  ===================  ==================
implementation     map                                              a step of the map    ``period_unit``
=================  ===============================================  ===================  ==================
``Run``            stroboscopic map of a forced system              a full period        forcing periods
``FlowRun``        return map of an autonomous flow to a section    a return             returns to the section
``IteratedMap``    a discrete map given by the user                 an iteration         iterations
=================  ===============================================  ===================  ==================

:class:`Transient` and :class:`Window` are what its phases return; :func:`discrete_map` makes the system of a
discrete map.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .system import ForcedSystem, Parameter


@dataclass(frozen=True)
class Transient:
    """How the transient was handled: ``periods`` full periods discarded (``time`` in the system's unit);
    ``mode`` ``"fixed"`` or ``"auto"``; ``outcome`` one of ``"fixed"``, ``"periodic"`` (the section
    repeats), ``"stationary"`` (stopped approaching a periodic orbit), ``"cap reached"``, ``"diverged"``, or
    ``"extended"`` (classify found the measured section still converging and continued the transient:
    ``nldyn.analysis.deciding.convergence``)."""

    periods: int
    time: float
    mode: str
    outcome: str


@dataclass(frozen=True)
class Window:
    """The measuring window.

    ``sections`` (n_base, dim): one sample per base section (``sections_per_period`` per full period);
    ``full`` (n_full, dim): one per full period; ``tangent_log`` (blocks,) and ``twin_log`` (blocks,): log
    growth per renormalisation block of ``block_time``; ``region_counts``: steps per switch sign pattern;
    ``extent`` (2, dim): minimum and maximum of each state component over every step of the window.
    """

    sections: np.ndarray
    section_t: np.ndarray
    full: np.ndarray
    tangent_log: np.ndarray
    twin_log: np.ndarray
    block_time: float
    region_counts: np.ndarray
    extent: np.ndarray
    status: str
    stopped_at: float | None
    final_state: np.ndarray
    final_time: float


@runtime_checkable
class Map(Protocol):
    """A system at one parameter point, advanced from one section to the next (see the module docstring).

    Attributes
    ----------
    system : ForcedSystem
        The system; ``params`` (ParamVector) its parameter point, ``settings`` (RunSettings) and ``numerics``
        (Numerics) what the run was asked for.
    plan
        The step grid: ``h`` (integration step, time unit of the system; 1 for a discrete map), ``period`` (time of
        one step of the map: the excitation period, the mean return time, 1) and ``sections`` (base sections per
        step of the map).
    integ, cursor
        The integrator behind the map (RK4, or the iteration of a discrete map) and its trajectory in progress.
    angles : tuple of int
        State components on a circle (compared modulo 2 pi).
    observable : int
        The state component read for cycles, the 0-1 test and amplitudes.
    status : str
        "ok" until an advance ends early ("diverged", "tangent overflow"); ``stopped_at`` the time it did.
    period_unit : str
        What a period of this map counts: "forcing periods", "returns to the section" or "iterations".
    continuous : bool
        Whether the states between two sections are a continuous trajectory (maxima, loops and frequencies of the
        waveform mean something).
    """

    system: object
    params: object
    settings: object
    numerics: object
    plan: object
    integ: object
    cursor: object
    angles: tuple[int, ...]
    status: str
    stopped_at: float | None
    period_unit: str
    continuous: bool

    @property
    def observable(self) -> int: ...

    @property
    def steps_per_period(self) -> int:
        """Integration steps per step of the map (per mean return for a flow; 1 for a discrete map)."""

    @property
    def state(self) -> np.ndarray:
        """The current state (dim,), a copy."""

    def settle(self) -> Transient:
        """Discard the settings' transient (a number of map steps, a time for a flow, or "auto")."""

    def measure(self, tangents: int = 1, twin: bool = True, stop=None, extend=None) -> Window:
        """The measuring window: the settings' ``periods`` steps of the map with tangents and a twin; ``stop``
        (window -> bool) may end it early, ``extend`` (window -> int) continue it."""

    def advance_periods(self, periods: int) -> np.ndarray:
        """Apply the map ``periods`` times: the section points after each, (periods, dim)."""

    def advance_steps(self, n_steps: int, **options):
        """Advance ``n_steps`` integration steps (options of ``Integrator.advance_steps``): a Chunk."""

    def attach(self, tangents: int, twin: bool) -> float:
        """Give the state tangent vectors and a twin; the twin's distance (0.0 without one)."""

    def renorm_every(self) -> int:
        """Integration steps per renormalisation block of the tangents and the twin."""

    def waveform(self, win: Window, periods: int) -> tuple[np.ndarray, np.ndarray]:
        """The states over ``periods`` steps of the map after the window: times (n,), states (n, dim)."""

    def period_map(self, periods: int):
        """P^``periods`` as a function of the state with its monodromy (a PeriodMap), for Newton shooting."""


def discrete_map(name: str, step: Callable, dim: int, defaults: Mapping[str, float | Parameter], *,
                 jac: Callable | None = None, **fields) -> ForcedSystem:
    """A discrete map u[n+1] = f(n, u[n], p) as the one system type (a :class:`ForcedSystem` with
    ``discrete=True``).

    Parameters
    ----------
    name : str
        As for :class:`ForcedSystem`.
    step : numba dispatcher
        ``step(n, u, p, out)``: writes u[n+1], shape ``(dim,)``, into ``out`` from ``u`` (dim,), the step index
        ``n`` (a float) and the kernel vector ``p``; allocates nothing.
    dim : int
        State dimension.
    defaults : mapping
        Parameter name -> default value or :class:`Parameter`.
    jac : numba dispatcher, optional
        ``jac(n, u, p, J)``: df/du, shape ``(dim, dim)``, in place (central differences of ``step`` without it,
        about 4e-11 relative).
    **fields
        Any other field of :class:`ForcedSystem` a map may have: ``bounds``, ``state_names``, ``initial_state``,
        ``description``, ``state_units``, ``angles``, ``prepare``, ``time_scale``, ``time_unit``.

    Returns
    -------
    ForcedSystem
        With ``discrete=True``: ``kind`` "discrete map", ``full_period`` 1 (one step per period).

    Raises
    ------
    InputError
        For a field a map cannot have (``period``, ``excitation``, ...) or any input a ForcedSystem refuses.

    Examples
    --------
    The logistic map x -> r x (1 - x), whose exponent at r = 4 is ln 2:

    >>> import nldyn
    >>> from numba import njit
    >>> @njit
    ... def logistic(n, u, p, out):
    ...     out[0] = p[0] * u[0] * (1.0 - u[0])
    >>> m = nldyn.discrete_map("doc-logistic", logistic, 1, {"r": 4.0}, initial_state=(0.3,))
    >>> m
    ForcedSystem('doc-logistic': dim 1 (u0), 1 parameters, discrete map)
    >>> round(nldyn.lyapunov(m, periods=20000, transient=100).value, 2)
    0.69
    """
    return ForcedSystem(name=name, rhs=step, dim=dim, defaults=defaults, jac=jac, discrete=True, **fields)
