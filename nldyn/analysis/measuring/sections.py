"""Poincare sections: stroboscopic for forced systems, hyperplane crossings (the return map) for autonomous ones.

Crossings are found by streaming the trajectory through the hyperplane in chunks (``nldyn.analysis.running.flow``):
memory stays O(chunk + crossings) however long the run."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..._inputs import is_integer, is_real, positive_int, shown, state
from ...errors import InputError
from ...integrator import Integrator
from ...numerics import DEFAULT_NUMERICS, Numerics
from ...params import ParamVector
from ...results import PointResult, column
from ...settings import Hyperplane, RunSettings, run_settings
from ...system import ForcedSystem, check_system
from ..running.crossings import Crossings
from ..running.engine import Transient, make_run


@dataclass(frozen=True, repr=False)
class Section(PointResult):
    """Poincare section points: stroboscopic samples of a forced system, or crossings of a hyperplane.

    :func:`nldyn.poincare` returns it: for a forced system one sample every ``every`` base sections, exactly
    on RK4 steps; for an autonomous system the returns to a hyperplane (its return map). :func:`nldyn.event_section`
    returns every crossing of a given hyperplane, located on the cubic Hermite interpolant of the step that
    brackets it. ``to_frame`` gives a table with a ``t`` column and one column per state component; its
    ``repr`` is one line. It is a :class:`~nldyn.PointResult`: ``nldyn.sweep(..., analyse=nldyn.poincare)``
    sweeps it as it is, and the sweep's bifurcation diagram plots its points (``sections``).

    Attributes
    ----------
    points : ndarray, shape (n, dim)
        The section points, in order (n the ``points`` asked of :func:`~nldyn.poincare`, fewer if the run
        diverged or an autonomous one stopped returning; every crossing found by :func:`~nldyn.event_section`),
        as integrated: angle components are not wrapped.
    times : ndarray, shape (n,)
        The time of each point, in the system's time unit, counted from the start of the run (the transient
        included).
    interval : float or None
        The time between two samples of a stroboscopic section (``every`` base section periods: one forcing
        period for ``every="period"``); None for a hyperplane section.
    every : int or None
        Stroboscopic: base sections between samples (``every="period"`` gives the sections per full period:
        1 for most systems, 9 mesh periods for the curve-face gear). Return map of :func:`~nldyn.poincare`:
        returns between samples (1: each). None for :func:`~nldyn.event_section` (every crossing).
    transient : Transient
        How the transient was discarded (``nldyn.analysis.running.engine.Transient``; for an autonomous system
        ``periods`` counts returns to the section, for :func:`~nldyn.event_section` it is the fixed
        ``transient`` time).
    state_names : tuple of str
        The names of the state components (the columns of ``to_frame``).
    plane : Hyperplane or None
        The hyperplane crossed (:class:`~nldyn.Hyperplane`: ``normal . u = offset`` in ``direction``); None for
        a stroboscopic section.
    final_state : ndarray, shape (dim,)
        The state where the run ended (a continued sweep starts its next point there).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing, lorenz
    >>> sec = nldyn.poincare(duffing(), {"gamma": 0.1}, points=5, transient=2)
    >>> sec.points.shape, sec.times.shape, sec.every, sec.plane
    ((5, 2), (5,), 1, None)
    >>> round(sec.interval, 4)   # one forcing period, 2 pi / omega
    5.236
    >>> sec.to_frame().columns.tolist()
    ['t', 'x', 'v']
    >>> sec
    Section(5 points of x, v, every 1)
    >>> ev = nldyn.event_section(lorenz(), normal=(0, 0, 1), offset=27.0, direction=-1, dt=0.01,
    ...                          duration=50.0, transient=10.0)
    >>> ev.interval, ev.every, str(ev.plane)
    (None, None, '[0.0, 0.0, 1.0] . u = 27 (downward)')
    >>> bool(ev.times.min() > 10.0), ev.points.shape[1]
    (True, 3)
    """

    points: np.ndarray
    times: np.ndarray
    interval: float | None
    every: int | None
    transient: Transient
    state_names: tuple[str, ...] = column(shown=False)
    plane: Hyperplane | None = column(group=True, default=None)
    final_state: np.ndarray | None = field(default=None, repr=False)

    @property
    def sections(self) -> np.ndarray:
        """The points (n, dim): what a sweep's bifurcation diagram plots (the PointResult hook)."""
        return self.points

    def to_frame(self) -> pd.DataFrame:
        df = pd.DataFrame(self.points, columns=list(self.state_names))
        df.insert(0, "t", self.times)
        return df

    def _short(self) -> str:
        every = "event section" if self.plane is not None and self.every is None else f"every {self.every}"
        return f"Section({self.points.shape[0]} points of {', '.join(self.state_names)}, {every})"


def poincare(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    points: int = 200,
    every: int | str = "period",
    settings: RunSettings | None = None,
    transient: int | str = "auto",
    u0=None,
    steps_per_period: int | None = None,
    dt: float | None = None,
    section=None,
    numerics: Numerics | None = None,
) -> Section:
    """Stroboscopic section of a forced system, or the return map of an autonomous one: ``points`` samples.

    Forced: one sample every ``every`` base sections. ``every="period"`` samples once per full excitation
    period (9 mesh periods for the curve-face gear), ``every=1`` once per base section (its mesh period), any
    integer multiple otherwise. Samples land exactly on RK4 steps. ``transient`` as in
    ``nldyn.analysis.running.engine.Run.settle``.

    Autonomous: the crossings of the hyperplane ``section`` (a :class:`~nldyn.settings.Hyperplane` or
    ``(normal, offset[, direction])``; None: through the mean of the attractor, see
    ``nldyn.analysis.running.flow``), every ``every``-th one ("period": each), after the transient (a time or
    "auto"), with RK4 step ``dt``; ``Section.plane`` says which plane.

    ``settings`` (:class:`~nldyn.RunSettings`) replaces ``transient``, ``u0``, ``steps_per_period``, ``dt``,
    ``section`` and ``numerics``.

    Parameters
    ----------
    system : ForcedSystem
        The system, forced or autonomous.
    params : ParamVector or mapping, optional
        Parameter values (default: the system's defaults).
    points : int
        How many samples to return (after the transient).
    every : "period" or int
        Forced: base sections between samples ("period": one full excitation period). Autonomous: crossings
        between samples ("period": every crossing).
    settings, transient, u0, steps_per_period, dt, section, numerics
        As in :class:`~nldyn.RunSettings`.

    Returns
    -------
    Section
        ``points`` (points, dim), their ``times``, the sampling ``interval`` (forced) or ``plane``
        (autonomous) and the ``transient`` used.

    Raises
    ------
    InputError
        For an input outside what is allowed above (the message names it).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> nldyn.poincare(duffing(), points=5, transient=2).points.shape
    (5, 2)
    """
    settings = run_settings(settings, transient=transient, u0=u0, steps_per_period=steps_per_period, dt=dt,
                            section=section, numerics=numerics)
    if settings.periods is not None:
        raise InputError(f"poincare counts its samples with points=, not settings.periods = {settings.periods}; "
                         "allowed: settings with periods=None")
    run = make_run(system, params, settings)
    if isinstance(every, str) and every == "period":
        every = run.plan.sections
    if not is_integer(every) or every < 1:
        raise InputError(f"every = {shown(every)}; allowed: 'period' or an integer >= 1 (base sections, or returns)")
    points = positive_int("points", points)
    tr = run.settle()
    if system.autonomous:
        pts, times = run.returns(int(points) * int(every))
        if pts.shape[0] == 0:
            raise InputError(f"{system.name!r} did not return to the section {run.plan.plane} (transient: "
                             f"{tr.outcome}): it settled on an equilibrium or the plane misses the attractor; "
                             "give section= a plane the trajectory crosses")
        k = int(every)
        return Section(pts[k - 1 :: k], times[k - 1 :: k], None, k, tr, system.state_names, run.plan.plane, run.state)
    stride = int(every) * run.plan.steps_per_section
    chunk = run.integ.advance_steps(run.cursor, int(points) * stride, sample_every=stride)
    return Section(chunk.samples, run.integ.time(chunk.sample_steps), stride * run.plan.h, int(every), tr,
                   system.state_names, final_state=run.state)


def event_section(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    normal,
    offset: float = 0.0,
    direction: int = 1,
    dt: float,
    duration: float,
    transient: float = 0.0,
    u0=None,
    numerics: Numerics = DEFAULT_NUMERICS,
) -> Section:
    """Crossings of the hyperplane normal . u = offset (``direction`` +1 upward, -1 downward, 0 both) in
    ``duration`` after a ``transient`` (times; step ``dt``), from ``u0``.

    Each crossing is bracketed by two RK4 steps and located on their cubic Hermite interpolant (values and
    derivatives at both ends) by bisection to round-off; the crossing point is the interpolant there. The
    trajectory streams through the plane in chunks of ``numerics.section_chunk_steps`` steps, so memory is
    O(chunk + crossings). :func:`poincare` does the same with an automatic transient and a default plane.

    Parameters
    ----------
    system : ForcedSystem
        The system (forced or autonomous).
    params : ParamVector or mapping, optional
        Parameter values (default: the system's defaults).
    normal : sequence of float, shape (dim,)
        The plane's normal (not all zero; need not be a unit vector).
    offset : float
        The plane is normal . u = offset.
    direction : {1, -1, 0}
        Count crossings with normal . u increasing, decreasing, or both.
    dt, duration, transient : float
        The RK4 step, the time measured and the time discarded first, in the system's time unit.
    u0 : sequence of float, shape (dim,), optional
        The initial state (default: the system's ``initial_state``).
    numerics : Numerics
        Every tolerance and threshold.

    Returns
    -------
    Section
        The crossing ``points`` (k, dim), their ``times`` and the ``plane``.

    Raises
    ------
    InputError
        For an input outside what is allowed above (the message names it).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import lorenz
    >>> sec = nldyn.event_section(lorenz(), normal=(0, 0, 1), offset=27.0, direction=-1, dt=0.01,
    ...                           duration=50.0, transient=10.0)
    >>> bool(abs(sec.points[:, 2] - 27.0).max() < 1e-9)
    True
    """
    check_system(system, numerics)
    n = state("normal", normal, system.dim)
    if not any(n):
        raise InputError(f"normal = {shown(normal)}; allowed: {system.dim} numbers, not all zero")
    for name, value, low in (("dt", dt, 0.0), ("duration", duration, 0.0), ("transient", transient, -1.0)):
        if not is_real(value) or not value > low:
            raise InputError(f"{name} = {shown(value)}; allowed: a finite number " + (">= 0" if low < 0 else "> 0"))
    if not is_integer(direction) or direction not in (-1, 0, 1):
        raise InputError(f"direction = {shown(direction)}; allowed: -1, 0, 1")
    plane = Hyperplane(n, offset, direction)
    integ = Integrator(system, system.coerce(params), float(dt), None, numerics=numerics)
    cur = integ.cursor(None if u0 is None else state("u0", u0, system.dim))
    if transient:
        integ.advance_steps(cur, int(round(transient / dt)))
    crossings = Crossings(integ, plane, cur.u, cur.i)
    left = int(round(duration / dt))
    while left > 0:
        chunk = integ.advance_steps(cur, min(left, numerics.section_chunk_steps), record_every=1)
        crossings.take(chunk)
        left = 0 if chunk.status != "ok" else left - chunk.steps
    tr = Transient(0, float(transient), "fixed", "fixed")
    return Section(crossings.points, crossings.times, None, None, tr, system.state_names, plane, cur.u.copy())
