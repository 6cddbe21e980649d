"""Poincare sections: stroboscopic for forced systems, hyperplane crossings for autonomous ones."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._kernels.rk4 import hermite
from ..errors import InputError
from ..integrator import Integrator
from ..numerics import DEFAULT_NUMERICS, Numerics
from ..settings import RunSettings, run_settings
from ..system import ForcedSystem, ParamVector
from .engine import Run, Transient


@dataclass(frozen=True)
class Section:
    """Section points ``points`` (n, dim) at times ``times`` (n,); ``every`` base sections apart for a
    stroboscopic section (``interval`` in time units), or crossings of a hyperplane; ``transient`` says
    how the transient was discarded."""

    points: np.ndarray
    times: np.ndarray
    interval: float | None
    every: int | None
    transient: Transient
    state_names: tuple[str, ...]

    def to_frame(self) -> pd.DataFrame:
        df = pd.DataFrame(self.points, columns=list(self.state_names))
        df.insert(0, "t", self.times)
        return df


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
    numerics: Numerics | None = None,
) -> Section:
    """Stroboscopic section of a forced system: ``points`` samples, one every ``every`` base sections.

    ``every="period"`` samples once per full excitation period (9 mesh periods for the curve-face gear),
    ``every=1`` once per base section (its mesh period), any integer multiple otherwise. Samples land
    exactly on RK4 steps. ``transient`` as in :meth:`nldyn.analysis.engine.Run.settle`; ``settings``
    (:class:`~nldyn.RunSettings`) replaces ``transient``, ``u0``, ``steps_per_period`` and ``numerics``.
    """
    settings = run_settings(settings, transient=transient, u0=u0, steps_per_period=steps_per_period,
                            numerics=numerics)
    if settings.periods is not None:
        raise InputError(f"poincare counts its samples with points=, not settings.periods = {settings.periods}; "
                         "allowed: settings with periods=None")
    run = Run(system, params, settings)
    if every == "period":
        every = run.plan.sections
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise InputError(f"every = {every!r}; allowed: 'period' or an integer >= 1 (base sections)")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 1:
        raise InputError(f"points = {points!r}; allowed: an integer >= 1")
    tr = run.settle()
    stride = int(every) * run.plan.steps_per_section
    chunk = run.integ.advance(run.cursor, int(points) * stride, sample_every=stride)
    return Section(chunk.samples, run.integ.time(chunk.sample_steps), stride * run.plan.h, int(every), tr,
                   system.state_names)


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
    """Crossings of the hyperplane normal . u = offset (``direction`` +1 upward, -1 downward, 0 both).

    Each crossing is bracketed by two RK4 steps and located on their cubic Hermite interpolant (values and
    derivatives at both ends) by bisection to round-off; the crossing point is the interpolant there.
    """
    n = np.asarray(normal, dtype=float).reshape(-1)
    if n.shape != (system.dim,) or not np.any(n):
        raise InputError(f"normal = {normal!r}; allowed: {system.dim} numbers, not all zero")
    if direction not in (-1, 0, 1):
        raise InputError(f"direction = {direction!r}; allowed: -1, 0, 1")
    integ = Integrator(system, system.coerce(params), float(dt), None, numerics=numerics)
    cur = integ.cursor(u0)
    if transient:
        integ.advance(cur, int(round(transient / dt)))
    first = cur.i
    start = cur.u.copy()
    chunk = integ.advance(cur, int(round(duration / dt)), record_every=1)
    U = np.vstack([start[None, :], chunk.records])
    steps = np.concatenate([[first], chunk.record_steps])
    g = U @ n - offset
    lo = np.nonzero((g[:-1] < 0) & (g[1:] >= 0) if direction > 0 else
                    (g[:-1] > 0) & (g[1:] <= 0) if direction < 0 else (g[:-1] * g[1:] < 0))[0]
    pts, times = [], []
    for k in lo:
        ta, tb = integ.time(steps[k]), integ.time(steps[k + 1])
        ua, ub = U[k], U[k + 1]
        fa, fb = integ.derivative(ta, ua), integ.derivative(tb, ub)
        a, b = 0.0, 1.0
        ga = g[k]
        for _ in range(60):
            m = 0.5 * (a + b)
            um = _hermite(m, tb - ta, ua, fa, ub, fb)
            gm = um @ n - offset
            if (gm > 0) == (ga > 0):
                a, ga = m, gm
            else:
                b = m
        pts.append(_hermite(b, tb - ta, ua, fa, ub, fb))
        times.append(ta + b * (tb - ta))
    points = np.array(pts).reshape(-1, system.dim)
    tr = Transient(0, float(transient), "fixed", "fixed")
    return Section(points, np.array(times), None, None, tr, system.state_names)


def _hermite(theta, length, ua, fa, ub, fb):
    out = np.empty(ua.shape[0])
    hermite(theta, length, ua, fa, ub, fb, out)
    return out
