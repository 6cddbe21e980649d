"""A response still settling when the measuring window ends: its section mismatch shrinks across the window.

A periodic orbit with a Floquet multiplier close to the unit circle is approached slowly. Ueda's oscillator at
k = 0.05, B = 8 is an example: its period-1 orbit has the multiplier -0.986, just past a period doubling, so the
section alternates about the fixed point and the gap closes by 1.4 % per period. The automatic transient stops
(the mismatch did not halve over a block of 40 periods) with a mismatch of 1.6e-5 where ``period_tol`` asks
for 1e-6, and the section "does not repeat". Comparing the two halves of the window tells such a response
from a torus or chaos, whose mismatch does not shrink: :func:`converging` measures it and
:func:`extend_while_converging` continues the transient until the section repeats, stops shrinking, or the
transient reaches ``numerics.transient_max_periods`` (an automatic transient only; a fixed one is the
caller's choice, and a response still converging after it is left unresolved, saying so).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ...numerics import Numerics
from ..running.engine import Run, Transient, Window
from ..signals.periodicity import detect_period, extent_scale, period_mismatch
from .regimes import Converging


def converging(points: np.ndarray, period: int | None, numerics: Numerics, scale: float,
               angles: tuple[int, ...] = ()) -> Converging | None:
    """The smallest period q the section points are still approaching, or None.

    ``points`` (n, dim) are the window's full-period section points, ``period`` the period they repeat
    with (None if they do not), ``scale`` the attractor's size, ``angles`` the angle columns (compared
    modulo 2 pi). q runs over 1..``numerics.max_period``, or
    over the proper divisors of ``period`` (a period-2 repeat may be a period-1 orbit approached with a multiplier
    near -1), and at most half a half-window, so that each half compares at least q pairs (the maximum over
    fewer pairs of a chaotic section fluctuates by factors of 2). The section approaches q if q's mismatch
    (:func:`~.periodicity.period_mismatch`) over the second half of the window is below
    ``numerics.converging_spread_ratio`` times that over the first half.
    """
    P = np.asarray(points, dtype=float)
    half = P.shape[0] // 2
    if half < 2 or numerics.converging_spread_ratio <= 0:
        return None
    first, second = P[:half], P[P.shape[0] - half:]
    limit = numerics.max_period if period is None else period - 1
    for q in range(1, min(limit, half // 2) + 1):
        if period is not None and period % q:
            continue
        a, b = period_mismatch(first, q, scale, angles), period_mismatch(second, q, scale, angles)
        if b < numerics.converging_spread_ratio * a:
            return Converging(q, a, b)
    return None


def periods_to_repeat(trend: Converging, window: int, tol: float) -> int:
    """Full periods after a window of ``window`` periods until the mismatch of ``trend`` falls below ``tol``,
    extrapolating its geometric decay between the halves' starts (``window - window // 2`` periods apart)."""
    rate = math.log(trend.second / trend.first) / (window - window // 2) if trend.second > 0 else -math.inf
    at_end = trend.second * math.exp(rate * (window // 2))
    if not at_end > tol:
        return 0
    return math.ceil(math.log(tol / at_end) / rate)


def extend_while_converging(run: Run, win: Window, tr: Transient,
                            measure: Callable[[], Window]) -> tuple[Window | None, Transient, Converging | None]:
    """Continue the transient of a response that is still converging, and measure it again.

    While the window's section approaches a period (:func:`converging`), the transient is automatic and the
    periods discarded so far (the transient, every earlier window and the extensions) leave room below
    ``numerics.transient_max_periods``, the run advances by the periods the decay needs
    (:func:`periods_to_repeat`, at most the room left) and ``measure()`` takes a new window. A fixed
    transient is never extended (it would no longer be the window the caller asked for), nor the run of an
    autonomous system (it counts returns to a section, not periods).

    Returns the last window (None if the run stopped while it was continued), the transient before it
    (outcome ``"extended"`` if it was continued) and the trend of the last window (None when it is not
    converging any more, or it repeats).
    """
    num, angles = run.numerics, run.angles
    if run.system.autonomous:  # returns to a section, not periods: the step is for forced systems
        return win, tr, None
    while True:
        scale = extent_scale(win.extent, angles, num.size_resolution)
        period = detect_period(win.full, num.period_tol, num.max_period, scale, angles)
        trend = converging(win.full, period, num, scale, angles)
        n = win.full.shape[0]
        room = num.transient_max_periods - tr.periods - n
        if trend is None or room < 0 or tr.mode != "auto":  # a fixed transient is the caller's choice
            return win, tr, trend
        extra = min(periods_to_repeat(trend, n, num.period_tol), room)
        if extra:
            run.advance_periods(extra)
        discarded = tr.periods + n + extra
        tr = Transient(discarded, discarded * run.plan.period, tr.mode, "extended")
        if run.status != "ok":
            return None, tr, None
        win = measure()
        if win.status != "ok":
            return win, tr, None
