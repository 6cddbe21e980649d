"""Largest Lyapunov exponent by two independent methods, and the spectrum by QR.

- ``"tangent"``: the variational equation dY/dt = J(t, u) Y rides along the same RK4 steps (same stages,
  same pieces at backlash edges); renormalised every block. For the dead zone the piecewise Jacobian with
  f'(u) in {0, 1} is valid because the force is continuous (no saltation term). A system without ``jac``
  gets J by central differences of its ``rhs``, computed in the kernel (method name
  ``"tangent (finite-difference Jacobian)"``).
- ``"twin"``: Benettin et al. (1980), a second trajectory at distance d0, rescaled to d0 every block;
  Jacobian-free.
- spectrum: ``dim`` tangent vectors re-orthonormalised by Gram-Schmidt (QR) every block.

Estimates are per unit time (the system's time unit) and per full excitation period. The error is the
standard error of the mean growth rate from the variance of the log growth summed over stretches of
consecutive blocks (:func:`standard_error`); with ``rtol`` the window grows until that error is below
``rtol`` times the exponent. Forced systems measure full periods, autonomous ones a duration at step ``dt``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..._inputs import choice, is_real
from ...errors import InputError
from ...integrator import Chunk
from ...numerics import Numerics
from ...params import ParamVector
from ...settings import RunSettings, run_settings
from ...system import ForcedSystem, check_system
from ..running.engine import Transient, make_run
from ..running.flow import step_size
from .exponents import (
    Exponent,
    Spectrum,
    exponent_from_logs,
    standard_error,
    tangent_method,
)


class _Window:
    """The exponents' window on the run of a parameter point (:func:`~nldyn.analysis.running.engine.make_run`):
    after its transient, with ``tangents`` tangent vectors and optionally a twin, measured in chunks of
    ``chunk_steps`` integration steps (``periods`` steps of the map of a forced system or a discrete map, the
    ``duration`` of a flow: an exponent of a flow is per unit time of the flow, not per return). Every chunk
    continues the same trajectory (step i at t0 + i h)."""

    def __init__(self, system: ForcedSystem, params, settings: RunSettings, duration, tangents: int, twin: bool):
        numerics = settings.numerics
        if settings.section is not None or settings.observable is not None:
            raise InputError(f"section = {settings.section}, observable = {settings.observable!r}: exponents use "
                             "neither; allowed: None")
        check_system(system)
        if system.autonomous:
            h = step_size(system, system.coerce(params), settings)[0]
            duration = _duration(settings, duration, h)
            t_tr = duration * numerics.autonomous_transient_fraction if settings.transient == "auto" \
                else float(settings.transient)
            self.run = make_run(system, params, settings)
            self.run.advance_steps(int(round(t_tr / h)))
            self.every = max(1, int(numerics.renorm_time / h))
            self.chunk_steps = max(1, int(round(duration / h)) // self.every) * self.every
            self.period = None
            self.transient = Transient(0, float(t_tr), "fixed", "fixed")
        else:
            if settings.dt is not None or duration is not None:
                raise InputError(f"dt = {settings.dt!r}, duration = {duration!r}: system {system.name!r} is "
                                 f"{system.kind}; allowed: None (it measures steps of its map: periods=, "
                                 "steps_per_period=)")
            self.run = make_run(system, params, settings)
            self.transient = self.run.settle()
            self.every = self.run.renorm_every()
            self.chunk_steps = (settings.periods or numerics.measure_periods) * self.run.steps_per_period
            self.period = self.run.plan.period
        self.block_time = self.every * self.run.plan.h
        self.d0 = self.run.attach(tangents, twin)

    def advance(self) -> Chunk:
        return self.run.advance_steps(self.chunk_steps, renorm_every=self.every, twin_d0=self.d0)


MAX_STEPS = 2.0**62
"""Most RK4 steps one time span may ask for (the step counter is a 64-bit integer)."""


def _duration(settings: RunSettings, duration, h: float) -> float:
    """The measured time of an autonomous system's exponent, checked against its step ``h``."""
    if not (is_real(duration) and duration > 0):
        raise InputError(f"duration = {repr(duration):.40}; allowed: a positive finite time (required for "
                         "autonomous systems: the measured time, in the system's time unit)")
    if duration < h:
        raise InputError(f"duration = {duration!r} is shorter than the step dt = {h!r}; allowed: duration >= dt")
    transient = 0.0 if settings.transient == "auto" else float(settings.transient)
    if max(duration, transient) / h > MAX_STEPS:
        raise InputError(f"duration = {duration!r} and transient = {settings.transient!r} at dt = {h!r} need more "
                         f"than {MAX_STEPS:.3g} RK4 steps; allowed: at most that many (a larger dt or a shorter time)")
    if settings.periods is not None or settings.steps_per_period is not None:
        raise InputError(f"periods = {settings.periods!r}, steps_per_period = {settings.steps_per_period!r}: the "
                         "system is autonomous, its exponents measure a duration; allowed: None (give duration=)")
    return float(duration)


def _rtol(rtol) -> float | None:
    if rtol is None:
        return None
    number = isinstance(rtol, (int, float, np.integer, np.floating)) and not isinstance(rtol, (bool, np.bool_))
    if not (number and math.isfinite(rtol) and rtol > 0):
        raise InputError(f"rtol = {rtol!r}; allowed: None or a positive finite number (e.g. 0.01)")
    return float(rtol)


def _measure(win: _Window, rtol: float | None, numerics: Numerics, main) -> tuple[list[Chunk], bool | None]:
    """The window's chunks: one, or with ``rtol`` more until the standard error of the exponent from
    ``main(chunks) -> logs`` is at most max(rtol |lambda|, numerics.lle_zero_floor) (an exponent within the
    floor of zero cannot be resolved relative to itself), judged once there are 16 lyapunov_batches blocks
    (every stretch length of the error fit at least one block: a shorter window's error is too uncertain to
    stop on). The window doubles between checks (1, 2, 4, ... chunks), up to ``numerics.lyapunov_max_windows``
    chunks or until the run stops (diverged, tangent overflow): checking after every chunk stops on the first
    low fluctuation of the estimated error, which understated the final error by 1.2 to 1.5 times (Lorenz,
    Rössler). Returns the chunks and whether rtol was met."""
    chunks = [win.advance()]
    if rtol is None:
        return chunks, None
    while True:
        logs = main(chunks)
        error = standard_error(logs, win.block_time, numerics.lyapunov_batches)
        value = logs.sum() / (logs.size * win.block_time) if logs.size else np.nan
        resolved = logs.size >= 16 * numerics.lyapunov_batches  # all five stretch lengths of the error fit
        if resolved and error <= max(rtol * abs(value), numerics.lle_zero_floor):
            return chunks, True
        stuck = chunks[-1].status != "ok" or not np.all(np.isfinite(logs))  # more periods cannot help
        if stuck or len(chunks) >= numerics.lyapunov_max_windows:
            return chunks, False
        for _ in range(min(len(chunks), numerics.lyapunov_max_windows - len(chunks))):  # double the window
            chunks.append(win.advance())
            if chunks[-1].status != "ok":
                break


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
    rtol: float | None = None,
) -> Exponent:
    """Largest Lyapunov exponent by ``method`` ``"tangent"`` or ``"twin"``.

    Parameters
    ----------
    system, params : the system and its parameters (None: the defaults).
    method : {"tangent", "twin"}
        Tangent vector (the system's ``jac``, or a finite-difference Jacobian of ``rhs`` without one) or twin
        trajectory.
    periods, transient, u0, steps_per_period, numerics, settings
        Forced systems: the transient is discarded first (``"auto"`` or a number of full periods), then
        ``periods`` (default ``numerics.measure_periods``) full periods are measured. ``settings``
        (:class:`~nldyn.RunSettings`) replaces these keywords.
    dt, duration : float
        Autonomous systems only: the RK4 step (None: the system's natural period over
        ``numerics.autonomous_steps_per_natural_period``) and the measured time (required), in the system's
        time unit; ``transient`` is then a time (``"auto"``: ``numerics.autonomous_transient_fraction`` of the
        duration).
    rtol : float, optional
        Measure until the standard error is at most ``rtol`` times |exponent| (or ``numerics.lle_zero_floor``):
        the window (``periods`` or ``duration``) is then the minimum and doubles, the trajectory continuing,
        up to ``numerics.lyapunov_max_windows`` windows; ``rtol_met`` says whether it was reached (never an
        error).

    Returns
    -------
    Exponent
        ``value`` per unit time with its standard ``error``, ``per_period``, the running ``history``.

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> lam = nldyn.lyapunov(duffing(), {"gamma": 0.1}, periods=100, transient=20)
    >>> bool(lam.value < 0)
    True
    """
    settings = run_settings(settings, periods=periods, transient=transient, u0=u0, steps_per_period=steps_per_period,
                            dt=dt, numerics=numerics)
    choice("method", method, ("tangent", "twin"))
    rtol = _rtol(rtol)
    tangent = method == "tangent"
    win = _Window(system, params, settings, duration, 1 if tangent else 0, not tangent)
    num = settings.numerics

    def main(chunks):
        return np.concatenate([c.tangent_log[:, 0] if tangent else c.twin_log for c in chunks])

    chunks, met = _measure(win, rtol, num, main)
    name = tangent_method(system) if tangent else "twin"
    est = exponent_from_logs(main(chunks), win.block_time, num.lyapunov_batches, win.period, name, win.transient)
    return Exponent(est.value, est.per_period, est.error, est.history, est.history_time, name, win.transient, rtol,
                    met, win.run.state)


def lyapunov_spectrum(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    settings: RunSettings | None = None,
    periods: int | None = None,
    transient: int | float | str = "auto",
    u0=None,
    steps_per_period: int | None = None,
    dt: float | None = None,
    duration: float | None = None,
    numerics: Numerics | None = None,
    rtol: float | None = None,
) -> Spectrum:
    """All ``dim`` exponents by QR re-orthonormalisation of ``dim`` tangent vectors, following the system's
    ``jac`` or, without one, a finite-difference Jacobian of ``rhs`` (``method`` says which). Forced systems
    take ``periods`` etc., autonomous ones ``dt`` and ``duration``, and ``rtol`` applies to the largest
    exponent, all as in :func:`lyapunov`.

    Parameters
    ----------
    system : ForcedSystem
        The system.
    params : ParamVector or mapping, optional
        Parameter values (default: the system's defaults).
    settings, periods, transient, u0, steps_per_period, dt, numerics
        As in :class:`~nldyn.RunSettings`.
    duration : float, optional
        Autonomous systems: the measuring window, in the system's time unit.
    rtol : float, optional
        The relative standard error asked of the largest exponent: the window grows until it is met (or
        ``numerics.lyapunov_max_windows``).

    Returns
    -------
    Spectrum
        ``exponents`` (dim,) per unit time, largest first, their standard ``errors`` and their sum ``total``
        (for a forced system the mean divergence of the flow: -2 zeta for the gear).

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> spec = nldyn.lyapunov_spectrum(duffing(), {"gamma": 0.1}, periods=100, transient=20)
    >>> round(spec.total, 6)   # the sum is the divergence of the flow, -delta
    -0.3
    """
    settings = run_settings(settings, periods=periods, transient=transient, u0=u0, steps_per_period=steps_per_period,
                            dt=dt, numerics=numerics)
    rtol = _rtol(rtol)
    num = settings.numerics
    win = _Window(system, params, settings, duration, system.dim, False)

    def logs(chunks):
        return np.concatenate([c.tangent_log for c in chunks])

    chunks, met = _measure(win, rtol, num, lambda c: logs(c)[:, 0])
    all_logs = logs(chunks)
    ests = [exponent_from_logs(all_logs[:, a], win.block_time, num.lyapunov_batches, win.period, "qr")
            for a in range(system.dim)]
    values = np.array([e.value for e in ests])
    errors = np.array([e.error for e in ests])
    order = np.argsort(values)[::-1]
    return Spectrum(values[order], errors[order], float(values.sum()), win.transient, tangent_method(system, "qr"),
                    ests[0].measured_time, rtol, met, win.run.state)
