"""Largest Lyapunov exponent by two independent methods, and the spectrum by QR.

- ``"tangent"``: the variational equation dY/dt = J(t, u) Y rides along the same RK4 steps (same stages,
  same pieces at backlash edges); renormalised every block. For the dead zone the piecewise Jacobian with
  f'(u) in {0, 1} is valid because the force is continuous (no saltation term).
- ``"twin"``: Benettin et al. (1980), a second trajectory at distance d0, rescaled to d0 every block;
  Jacobian-free.
- spectrum: ``dim`` tangent vectors re-orthonormalised by Gram-Schmidt (QR) every block.

Estimates are per unit time (the system's time unit) and per full excitation period; the error is the
standard error of the block-batch means (``numerics.lyapunov_batches`` batches).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import InputError
from ..numerics import Numerics
from ..settings import RunSettings, run_settings
from ..system import ForcedSystem, ParamVector
from .engine import Run, Transient


@dataclass(frozen=True)
class Exponent:
    """One exponent estimate: ``value`` per unit time, ``per_period`` per full excitation period,
    ``error`` (standard error, per unit time), ``history`` (running estimate after each block) at
    ``history_time``, the ``method`` and the ``transient`` used."""

    value: float
    per_period: float | None
    error: float
    history: np.ndarray
    history_time: np.ndarray
    method: str
    transient: Transient | None = None

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame({"time": self.history_time, "estimate": self.history})


def exponent_from_logs(logs: np.ndarray, block_time: float, batches: int, period: float | None, method: str,
                       transient: Transient | None = None) -> Exponent:
    """Exponent estimate from the log growth of each renormalisation block (blocks,)."""
    logs = np.asarray(logs, dtype=float)
    if logs.size == 0:
        return Exponent(np.nan, np.nan, np.nan, np.empty(0), np.empty(0), method, transient)
    times = block_time * np.arange(1, logs.size + 1)
    history = np.cumsum(logs) / times
    value = float(history[-1])
    k = min(batches, logs.size)
    means = np.array([b.sum() / (b.size * block_time) for b in np.array_split(logs, k)])
    error = float(means.std(ddof=1) / np.sqrt(k)) if k > 1 and np.all(np.isfinite(means)) else np.nan
    per_period = None if period is None else value * period
    return Exponent(value, per_period, error, history, times, method, transient)


def _autonomous_exponent(system, params, method, settings: RunSettings, dt, duration) -> Exponent:
    from ..integrator import Integrator

    numerics = settings.numerics
    for name, v in (("dt", dt), ("duration", duration)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise InputError(f"{name} = {v!r}; allowed: a positive number (required for autonomous systems)")
    t_tr = duration * numerics.autonomous_transient_fraction if settings.transient == "auto" else settings.transient
    integ = Integrator(system, system.coerce(params), float(dt), None, numerics=numerics)
    cur = integ.cursor(settings.u0)
    integ.advance(cur, int(round(t_tr / dt)))
    every = max(1, int(numerics.renorm_time / dt))
    d0 = integ.twin_distance(cur)
    integ.attach(cur, 1 if method == "tangent" else 0, 0.0 if method == "tangent" else d0)
    n = max(1, int(round(duration / dt)) // every) * every
    chunk = integ.advance(cur, n, renorm_every=every, twin_d0=d0)
    logs = chunk.tangent_log[:, 0] if method == "tangent" else chunk.twin_log
    tr = Transient(0, float(t_tr), "fixed", "fixed")
    return exponent_from_logs(logs, every * dt, numerics.lyapunov_batches, None, method, tr)


@dataclass(frozen=True)
class Spectrum:
    """All Lyapunov exponents (dim,), per unit time, largest first, with their sum and errors."""

    exponents: np.ndarray
    errors: np.ndarray
    total: float
    transient: Transient | None = None


def lyapunov(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    method: str = "tangent",
    settings: RunSettings | None = None,
    periods: int | None = None,
    transient: int | float | str = "auto",
    u0=None,
    steps_per_period: int | None = None,
    dt: float | None = None,
    duration: float | None = None,
    numerics: Numerics | None = None,
) -> Exponent:
    """Largest Lyapunov exponent by ``method`` ``"tangent"`` or ``"twin"``.

    Forced systems: the transient is discarded first (``"auto"`` or a number of full periods), then
    ``periods`` (default ``numerics.measure_periods``) full periods are measured. Autonomous systems take
    ``dt`` and ``duration`` (measured time) and ``transient`` as a time (``"auto"``: the fraction
    ``numerics.autonomous_transient_fraction`` of the duration). ``settings`` (:class:`~nldyn.RunSettings`)
    replaces ``periods``, ``transient``, ``u0``, ``steps_per_period`` and ``numerics``.
    """
    settings = run_settings(settings, periods=periods, transient=transient, u0=u0, steps_per_period=steps_per_period,
                            numerics=numerics)
    if method not in ("tangent", "twin"):
        raise InputError(f"method = {method!r}; allowed: 'tangent', 'twin'")
    if method == "tangent" and system.jac is None:
        raise InputError(f"system {system.name!r} has no Jacobian: use method='twin'")
    if system.autonomous:
        return _autonomous_exponent(system, params, method, settings, dt, duration)
    run = Run(system, params, settings)
    tr = run.settle()
    win = run.measure(tangents=1 if method == "tangent" else 0, twin=method == "twin")
    logs = win.tangent_log if method == "tangent" else win.twin_log
    return exponent_from_logs(logs, win.block_time, run.numerics.lyapunov_batches, run.plan.period, method, tr)


def lyapunov_spectrum(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    settings: RunSettings | None = None,
    periods: int | None = None,
    transient: int | str = "auto",
    u0=None,
    steps_per_period: int | None = None,
    numerics: Numerics | None = None,
) -> Spectrum:
    """All ``dim`` exponents by QR re-orthonormalisation of ``dim`` tangent vectors (needs a Jacobian).
    ``settings`` or the keywords as in :func:`lyapunov`."""
    settings = run_settings(settings, periods=periods, transient=transient, u0=u0, steps_per_period=steps_per_period,
                            numerics=numerics)
    if system.jac is None:
        raise InputError(f"system {system.name!r} has no Jacobian: the spectrum needs jac=")
    run = Run(system, params, settings)
    numerics = run.numerics
    tr = run.settle()
    d = system.dim
    run.integ.attach(run.cursor, tangents=d)
    chunk = run.advance(settings.periods or numerics.measure_periods, renorm_every=run.renorm_every())
    logs = chunk.tangent_log
    block = run.renorm_every() * run.plan.h
    ests = [exponent_from_logs(logs[:, a], block, numerics.lyapunov_batches, run.plan.period, "qr") for a in range(d)]
    values = np.array([e.value for e in ests])
    errors = np.array([e.error for e in ests])
    order = np.argsort(values)[::-1]
    return Spectrum(values[order], errors[order], float(values.sum()), tr)
