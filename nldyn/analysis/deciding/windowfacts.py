"""The facts a forced or autonomous measuring window gives ``classify``'s decision rules.

:class:`WindowFacts` reads the exponents, the 0-1 test, the period, the spread and the closed curve of a window
once (the window's extension asks them when it reaches its length, the decision again of the same window);
:func:`orbit_facts` adds what Newton on the period map says (``nldyn.analysis.deciding.orbitcheck``);
:func:`settling_facts` the convergence step and the area argument; :func:`settled` is the adaptive window's
stopping rule.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...numerics import Numerics
from ..measuring.contraction import plane_contraction
from ..measuring.exponents import Exponent, exponent_from_logs, tangent_method
from ..orbits.orbit import Refinement
from ..running.engine import Run, Window
from ..signals.chaos01 import zero_one_test
from ..signals.periodicity import detect_period, extent_scale, section_spread
from ..signals.quasiperiodic import closed_curve_ratio, planar_view
from .convergence import converging
from .orbitcheck import approached_orbit, confirm
from .regimes import Converging, Facts, undecided


class WindowFacts:
    """The facts a measuring window gives before any waveform or orbit is read (exponents, 0-1 test, period,
    spread, closed curve), computed once per window: ``classify``'s extension asks them when the window reaches
    its length, and the decision asks them again of the same window."""

    def __init__(self, run: Run, use_twin: bool):
        self.run, self.use_twin = run, use_twin
        self._last: tuple[Window, tuple] | None = None

    def __call__(self, win: Window) -> tuple[Facts, Exponent | None, Exponent | None, float]:
        """(facts, tangent estimate, twin estimate, attractor size) of ``win``."""
        if self._last is not None and self._last[0] is win:
            return self._last[1]
        run, num = self.run, self.run.numerics
        T, angles, k = run.plan.period, run.angles, run.observable
        tangent = exponent_from_logs(win.tangent_log, win.block_time, num.lyapunov_batches, T,
                                     tangent_method(run.system)) if win.tangent_log.size else None
        twin = exponent_from_logs(win.twin_log, win.block_time, num.lyapunov_batches, T, "twin") \
            if self.use_twin else None
        main = tangent or twin
        scale = extent_scale(win.extent, angles, num.size_resolution)  # size of the attractor, from every step
        p = detect_period(win.full, num.period_tol, num.max_period, scale, angles)
        n = win.full.shape[0]
        series = win.sections[-num.k01_max_samples:, k]
        facts = Facts(period=p, cycles=None, loops=None, lle=main.value, zero_band=zero_band(main, num),
                      k01=zero_one_test(series, num.k01_frequencies, num.seed),
                      spread=0.0 if p else section_spread(win.full, num.max_period, scale, angles),
                      closed_curve=closed_curve_ratio(planar_view(win.full, angles)),
                      coordinate=run.system.state_names[k], numerics=num, lle_error=main.error,
                      lle_twin=twin.value if twin is not None and tangent is not None else np.nan,
                      twin_band=zero_band(twin, num) if twin is not None and tangent is not None else np.nan,
                      window_periods=n, k01_samples=int(series.size),
                      sample_time=T / run.plan.sections if math.isfinite(T) else np.nan)
        self._last = (win, (facts, tangent, twin, scale))
        return self._last[1]

    def more_periods(self, win: Window) -> int:
        """``Run.measure``'s ``extend``: double an undecided window (``regimes.undecided``), up to
        ``numerics.extend_max_periods`` periods; 0 for a decided one, or one still converging (the transient is
        continued for that, ``nldyn.analysis.deciding.convergence``)."""
        num = self.run.numerics
        facts, _, _, scale = self(win)
        n = win.full.shape[0]
        room = num.extend_max_periods - n
        if room <= 0 or not undecided(facts):
            return 0
        if converging(win.full, facts.period, num, scale, self.run.angles) is not None:
            return 0
        return min(n, room)


def zero_band(estimate: Exponent, num: Numerics) -> float:
    """The band around 0 within which an exponent estimate counts as not positive: max(``lle_zero_sigmas`` x its
    error, ``lle_zero_floor``)."""
    err = estimate.error
    return max(num.lle_zero_sigmas * (err if np.isfinite(err) else 0.0), num.lle_zero_floor)


def orbit_facts(run: Run, win: Window, facts: Facts, scale: float) -> tuple[Facts, Refinement | None]:
    """What Newton on the period map adds to the facts of a forced window (``nldyn.analysis.deciding.orbitcheck``): a
    periodic reading confirmed or not; for a section that does not repeat and an exponent that is not positive,
    the orbit nearby, and if the section approaches it, that orbit's period (slow convergence is the orbit)."""
    if facts.period:
        check, orbit = confirm(run, win.final_state, facts.period)  # its period may be a divisor of the reading
        trend = facts.converging
        if trend is not None and check.confirmed and trend.period == check.period:
            trend = None  # the section approaches the orbit Newton confirmed: it is that orbit
        return dataclasses.replace(facts, orbit=check, period=check.period, converging=trend), orbit
    if facts.lle > facts.zero_band:
        return facts, None
    found = approached_orbit(run, win, scale, facts.converging)
    if found is None:
        return facts, None
    check, orbit = found
    facts = dataclasses.replace(facts, orbit=check)
    if check.approached is not None:
        facts = dataclasses.replace(facts, period=check.period, converging=None)
    return facts, orbit


def settling_facts(run: Run, win: Window, p: int | None, trend: Converging | None) -> dict:
    """The facts of the convergence step and the area argument (checked only for a section that does not
    repeat): ``converging``, ``contracting_plane``, ``max_divergence``."""
    if p:
        return {"converging": trend}
    plane = plane_contraction(run, win)
    return {"converging": trend, "contracting_plane": plane.contracting, "max_divergence": plane.max_divergence}


def settled(win: Window, num: Numerics, period: float, angles: tuple[int, ...]) -> bool:
    """The adaptive window's stopping rule: the full-period section repeats and the largest exponent is
    below minus its zero band, so more periods cannot change the label (periodic)."""
    logs = win.tangent_log if win.tangent_log.size else win.twin_log
    if logs.size < 2 * num.lyapunov_batches:
        return False
    ex = exponent_from_logs(logs, win.block_time, num.lyapunov_batches, period, "stop")
    band = max(num.lle_zero_sigmas * (ex.error if np.isfinite(ex.error) else np.inf), num.lle_zero_floor)
    if not ex.value < -band:
        return False
    scale = extent_scale(win.extent, angles, num.size_resolution)
    p = detect_period(win.full, num.period_tol, num.max_period, scale, angles)
    return p is not None and win.full.shape[0] >= num.period_repeats * p
