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
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..._inputs import choice, is_real
from ..._show import number
from ...errors import InputError
from ...integrator import Chunk
from ...numerics import Numerics
from ...results import PointResult, column
from ...settings import RunSettings, run_settings
from ...system import ForcedSystem, ParamVector, check_system
from ..running.engine import Transient, make_run
from ..running.flow import step_size

FD_JACOBIAN = "finite-difference Jacobian"


def tangent_method(system: ForcedSystem, base: str = "tangent") -> str:
    """The name of a tangent-space estimate of ``system``: ``base`` ("tangent", "qr"), with
    " (finite-difference Jacobian)" appended when the system has no ``jac`` and the kernel differentiates
    its ``rhs`` instead."""
    return base if system.jac is not None else f"{base} ({FD_JACOBIAN})"


@dataclass(frozen=True, repr=False)
class Exponent(PointResult):
    """One Lyapunov exponent estimate, with its standard error and its convergence history.

    :func:`nldyn.lyapunov` returns it (the largest exponent, by the tangent method or the twin trajectory);
    :func:`nldyn.classify` keeps its two estimates as ``evidence.tangent`` and ``evidence.twin``. The estimate
    is the mean log growth of the tangent vector (or of the twin's distance) per unit time over the measuring
    window, renormalised every block of at most ``numerics.renorm_time``. ``to_frame`` gives the history
    as a table (``time``, ``estimate``); its ``repr`` is one line. It is a :class:`~nldyn.PointResult`, so
    ``nldyn.sweep(..., analyse=nldyn.lyapunov)`` sweeps it as it is (columns ``lle``, ``lle_error``,
    ``lle_per_period``, ``lle_method``, the transient's and ``rtol``/``rtol_met``; a flow's needs its
    ``duration`` bound: ``functools.partial(nldyn.lyapunov, duration=...)``).

    Attributes
    ----------
    value : float
        The exponent, per unit time of the system (the last entry of ``history``); NaN if no block was
        measured.
    per_period : float or None
        The exponent per full excitation (forcing) period, ``value`` x T. None for an autonomous system
        measured by :func:`~nldyn.lyapunov` (it has no period; in ``classify``'s evidence, per mean return
        time to the section); NaN if no block was measured.
    error : float
        The standard error of ``value``, per unit time (``nldyn.analysis.measuring.lyapunov.standard_error``:
        from the variance of the log growth summed over stretches of consecutive blocks); NaN for fewer than
        two blocks or a non-finite growth.
    history : ndarray, shape (blocks,)
        The running estimate after each renormalisation block, per unit time.
    history_time : ndarray, shape (blocks,)
        When each ``history`` entry was reached: the time since the end of the transient, in the system's
        time unit.
    method : str
        "tangent", "tangent (finite-difference Jacobian)" (a system without ``jac``: the kernel differentiates
        its ``rhs``) or "twin".
    transient : Transient or None
        How the transient was discarded (``nldyn.analysis.running.engine.Transient``); None in ``classify``'s
        evidence.
    rtol : float or None
        The relative standard error asked for (``lyapunov(rtol=...)``); None for a fixed window.
    rtol_met : bool or None
        Whether the window, doubling from ``periods`` (or ``duration``), reached ``rtol`` before
        ``numerics.lyapunov_max_windows`` windows or the end of the run; None without ``rtol``.
    final_state : ndarray, shape (dim,), or None
        The state at the end of the measuring window (where a continued sweep starts its next point); None in
        ``classify``'s evidence.
    measured_time : float
        The length of the measuring window, in the system's time unit (a property; 0 if no block was measured).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> lam = nldyn.lyapunov(duffing(), {"gamma": 0.1}, periods=100, transient=20)
    >>> lam.method, bool(lam.value < 0), bool(lam.error < 0.01), lam.rtol, lam.rtol_met
    ('tangent', True, True, None, None)
    >>> round(lam.per_period / lam.value, 4)   # one forcing period, 2 pi / omega
    5.236
    >>> lam.history.shape == lam.history_time.shape, round(lam.measured_time, 4), lam.transient.periods
    (True, 523.5988, 20)
    >>> lam
    Exponent(-0.149... +- ... per unit time, tangent)
    """

    value: float = column(name="lle")
    per_period: float | None = column(name="lle_per_period")
    error: float = column(name="lle_error")
    history: np.ndarray = field(repr=False)
    history_time: np.ndarray = field(repr=False)
    method: str = column(name="lle_method")
    transient: Transient | None = None
    rtol: float | None = None
    rtol_met: bool | None = None
    final_state: np.ndarray | None = field(default=None, repr=False)

    @property
    def measured_time(self) -> float:
        """Length of the measuring window (time unit of the system)."""
        return float(self.history_time[-1]) if self.history_time.size else 0.0

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame({"time": self.history_time, "estimate": self.history})

    def _short(self) -> str:
        return f"Exponent({number(self.value)} +- {number(self.error)} per unit time, {self.method})"


def standard_error(logs: np.ndarray, block_time: float, batches: int) -> float:
    """Standard error of the mean growth rate sum(logs) / (n block_time), per unit time.

    With S the cumulative sum of the centred log growths (n,), the variance of S over L consecutive blocks
    is fitted as V(L) = a + s L (1 - L/n) at the five stretch lengths L = n/b, n/2b, ..., n/16b
    (b = ``batches``): the slope s is the long-run variance of the growth, the intercept a the part that
    does not grow with L, from the tangent vector's norm depending on where on the attractor it is (which
    shifts the growth between neighbouring blocks and batches without changing its sum); the factor
    (1 - L/n) corrects for S being centred on the window's own mean. The error of the window is then
    sqrt(a + s n) / (n block_time), with a, s >= 0 (a negative slope fitted to a short, noisy window would
    otherwise cancel the intercept). Plain batch means over the same window see a once per batch: on a
    forced van der Pol oscillator their error was 2.7 times the scatter of independent windows (see
    docs/numerics.md). Fewer than two stretch lengths (n < 2 b): the blocks are taken as independent.
    """
    logs = np.asarray(logs, dtype=float)
    n = logs.size
    if n < 2 or not np.all(np.isfinite(logs)):
        return float("nan")
    S = np.concatenate([[0.0], np.cumsum(logs - logs.mean())])
    lags = np.unique(np.round(np.geomspace(n / (16 * batches), n / batches, 5)).astype(int))
    lags = lags[lags >= 1]
    if lags.size < 2:
        return float(logs.std(ddof=1) / math.sqrt(n) / block_time)
    V = np.array([np.mean((S[L:] - S[:-L]) ** 2) for L in lags])
    a, s = _fit_nonnegative(lags * (1.0 - lags / n), V)
    return float(math.sqrt(a + s * n) / (n * block_time))


def _fit_nonnegative(x: np.ndarray, V: np.ndarray) -> tuple[float, float]:
    """Least-squares V = a + s x with a, s >= 0 (both are variances): the unconstrained line, else the best
    line with one of them zero."""
    design = np.vstack([np.ones(x.size), x]).T
    (a, s), *_ = np.linalg.lstsq(design, V, rcond=None)
    if a >= 0 and s >= 0:
        return float(a), float(s)
    flat = (float(V.mean()), 0.0)
    through_zero = (0.0, float(max(x @ V, 0.0) / (x @ x)))
    return min(flat, through_zero, key=lambda f: float(np.sum((f[0] + f[1] * x - V) ** 2)))


def exponent_from_logs(logs: np.ndarray, block_time: float, batches: int, period: float | None, method: str,
                       transient: Transient | None = None) -> Exponent:
    """Exponent estimate from the log growth of each renormalisation block (blocks,)."""
    logs = np.asarray(logs, dtype=float)
    if logs.size == 0:
        return Exponent(np.nan, np.nan, np.nan, np.empty(0), np.empty(0), method, transient)
    times = block_time * np.arange(1, logs.size + 1)
    history = np.cumsum(logs) / times
    value = float(history[-1])
    error = standard_error(logs, block_time, batches)
    per_period = None if period is None else value * period
    return Exponent(value, per_period, error, history, times, method, transient)


@dataclass(frozen=True, repr=False)
class Spectrum(PointResult):
    """All Lyapunov exponents of a system, by QR re-orthonormalisation of ``dim`` tangent vectors.

    :func:`nldyn.lyapunov_spectrum` returns it: ``dim`` tangent vectors follow the system's ``jac`` (or,
    without one, a finite-difference Jacobian of its ``rhs``) along the same RK4 steps and are
    re-orthonormalised by Gram-Schmidt (QR) every renormalisation block. Its ``repr`` is one line. It is a
    :class:`~nldyn.PointResult`: ``nldyn.sweep(..., analyse=nldyn.lyapunov_spectrum)`` gives the columns
    ``lambda_1``, ``lambda_1_error``, ..., ``lyapunov_sum``, ``spectrum_method``, ``measured_time``.

    Attributes
    ----------
    exponents : ndarray, shape (dim,)
        The exponents, per unit time of the system, largest first.
    errors : ndarray, shape (dim,)
        Their standard errors, per unit time, in the same order
        (``nldyn.analysis.measuring.lyapunov.standard_error``).
    total : float
        Their sum, per unit time: for a forced system the mean divergence (trace of df/du) of the flow, e.g.
        -delta for Duffing's oscillator, -2 zeta for the gear.
    transient : Transient or None
        How the transient was discarded (``nldyn.analysis.running.engine.Transient``; ``lyapunov_spectrum``
        always gives it).
    method : str
        "qr", or "qr (finite-difference Jacobian)" for a system without ``jac``.
    measured_time : float
        The length of the measuring window, in the system's time unit.
    rtol : float or None
        As in :class:`Exponent`, for the largest exponent: the relative standard error asked for (None: a fixed
        window).
    rtol_met : bool or None
        As in :class:`Exponent`: whether the window reached ``rtol`` (None without ``rtol``).
    final_state : ndarray, shape (dim,)
        The state at the end of the measuring window.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> spec = nldyn.lyapunov_spectrum(duffing(), {"gamma": 0.1}, periods=100, transient=20)
    >>> spec.exponents.shape, spec.errors.shape, spec.method
    ((2,), (2,), 'qr')
    >>> bool(spec.exponents[0] >= spec.exponents[1]), round(spec.total, 6)   # the sum is -delta
    (True, -0.3)
    >>> round(spec.measured_time, 4), spec.rtol, spec.rtol_met
    (523.5988, None, None)
    >>> spec
    Spectrum([-0.149... +- ..., -0.150... +- ...] per unit time, sum -0.3, qr)
    """

    exponents: np.ndarray
    errors: np.ndarray
    total: float = column(name="lyapunov_sum")
    transient: Transient | None = None
    method: str = column(name="spectrum_method", default="qr")
    measured_time: float = float("nan")
    rtol: float | None = None
    rtol_met: bool | None = None
    final_state: np.ndarray | None = field(default=None, repr=False)

    def extra_columns(self, coordinate: int | None = None) -> dict:
        """``lambda_k`` and ``lambda_k_error`` (k = 1 .. dim, largest first): a sweep's table of the spectrum."""
        out = {}
        for k, (value, error) in enumerate(zip(self.exponents, self.errors), start=1):
            out[f"lambda_{k}"], out[f"lambda_{k}_error"] = float(value), float(error)
        return out

    def _short(self) -> str:
        shown = ", ".join(f"{number(x)} +- {number(e)}" for x, e in zip(self.exponents, self.errors))
        return f"Spectrum([{shown}] per unit time, sum {number(self.total)}, {self.method})"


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
