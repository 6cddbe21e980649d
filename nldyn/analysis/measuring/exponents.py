"""Lyapunov exponent estimates and their standard errors: the result types (:class:`Exponent`, :class:`Spectrum`) and
the estimators from the log growth of a tangent vector or a twin per renormalisation block."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numba import njit

from ..._show import number
from ..._sums import mean, pairwise_sum
from ...results import PointResult, column
from ...system import ForcedSystem
from ..running.engine import Transient

FD_JACOBIAN = "finite-difference Jacobian"
HISTORY_POINTS = 2000
"""An exponent's convergence history keeps at most this many entries (blocks evenly spaced, the last one among
them). At low forcing frequency a window has up to 600,000 blocks: a history of every one made a classification
5 to 7 MB, which a sweep's worker pickled back to its parent, for a curve that a figure draws at a few hundred
pixels. The estimate and its error use every block."""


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
        The standard error of ``value``, per unit time (``nldyn.analysis.measuring.exponents.standard_error``:
        from the variance of the log growth summed over stretches of consecutive blocks); NaN for fewer than
        two blocks or a non-finite growth.
    history : ndarray, shape (k,)
        The running estimate after renormalisation blocks, per unit time: after every block, or, for a window of
        more than HISTORY_POINTS (2000) blocks, after HISTORY_POINTS of them evenly spaced, the first and the
        last among them (k = min(blocks, HISTORY_POINTS)).
    history_time : ndarray, shape (k,)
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
    logs = np.ascontiguousarray(logs, dtype=float)
    n = logs.size
    if n < 2 or not np.all(np.isfinite(logs)):
        return float("nan")
    lags = np.unique(np.round(np.geomspace(n / (16 * batches), n / batches, 5)).astype(int))
    lags = lags[lags >= 1]
    if lags.size < 2:
        return float(logs.std(ddof=1) / math.sqrt(n) / block_time)
    a, s = _fit_nonnegative(lags * (1.0 - lags / n), stretch_variances(logs, lags))
    return float(math.sqrt(a + s * n) / (n * block_time))


@njit(cache=True)
def stretch_variances(logs, lags):
    """V(L) = mean over j of (S[j + L] - S[j])^2 for each stretch length L in ``lags`` (int64, each in 1 .. n), S
    (n + 1,) the cumulative sum of the centred ``logs`` (n,) from S[0] = 0: one compiled pass per length instead
    of three numpy passes and two temporary arrays, with numpy's sums (nldyn._sums), so the same to the bit as
    ``np.mean((S[L:] - S[:-L]) ** 2)``."""
    n = logs.shape[0]
    centre = mean(logs)
    S = np.empty(n + 1)
    S[0] = 0.0
    acc = 0.0
    for i in range(n):
        acc += logs[i] - centre
        S[i + 1] = acc
    squares = np.empty(n)
    V = np.empty(lags.shape[0])
    for k in range(lags.shape[0]):
        L = lags[k]
        count = n + 1 - L
        for j in range(count):
            d = S[j + L] - S[j]
            squares[j] = d * d
        V[k] = pairwise_sum(squares, 0, count) / count
    return V


@njit(cache=True)
def running_means(logs, block_time, points):
    """(history, times): the mean growth rate ``cumsum(logs) / times`` after blocks ``k`` and those blocks' ends
    ``times = block_time * (k + 1)``, as numpy computes them (a running sum), in one pass; for every block k, or,
    for more than ``points`` blocks, for ``points`` of them evenly spaced (k = j (n - 1) // (points - 1), the first
    and the last among them)."""
    n = logs.shape[0]
    kept = n if n <= points else points
    history, times = np.empty(kept), np.empty(kept)
    acc = 0.0
    j, keep_next = 0, 0  # the next block kept: computed once per kept block, not divided out at every block
    for i in range(n):
        acc += logs[i]
        if i == keep_next:
            times[j] = block_time * (i + 1)
            history[j] = acc / times[j]
            j += 1
            keep_next = i + 1 if kept == n else (j * (n - 1)) // (kept - 1) if j < kept else n
    return history, times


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
    logs = np.ascontiguousarray(logs, dtype=float)
    if logs.size == 0:
        return Exponent(np.nan, np.nan, np.nan, np.empty(0), np.empty(0), method, transient)
    history, times = running_means(logs, float(block_time), HISTORY_POINTS)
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
        (``nldyn.analysis.measuring.exponents.standard_error``).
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
