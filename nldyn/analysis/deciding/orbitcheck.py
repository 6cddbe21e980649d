"""A periodic reading of a forced response checked by Newton on the period map, and slow convergence read as the orbit.

Two uses, both on the stroboscopic map P^p of a forced system (Newton shooting, ``nldyn.analysis.orbits.shooting``):

* **Confirmation** (:func:`confirm`): a section that repeats with period p is a periodic response only if
  Newton on P^p(u) - u = 0 from the window's last section point converges to an orbit whose Floquet multipliers
  all lie inside the unit circle. The multipliers give the exponent exactly (ln max|mu| / (p T)), where the
  window's estimate has a statistical error. A chaotic band read as "period-14" by a near-repeat fails here.
* **Slow approach** (:func:`approached_orbit`): a multiplier near the unit circle (at a period doubling, mu near
  -1) makes the section close its gap by a fraction of a percent per period, so no window sees it repeat and
  its points lie on a short curve that can pass for a torus. Newton finds the orbit the section is approaching;
  if that orbit attracts and the section's distance from it shrinks across the window, the response is that
  orbit, read from its multipliers rather than from a slowly shrinking spread.

The Newton iterations of a check are capped so that it costs at most about one measuring window.
"""

from __future__ import annotations

import numpy as np

from ...maps import Window
from ..orbits.orbit import Refinement
from ..orbits.shooting import ORBIT_REPEAT_TOL, newton, orbit_result, refine_on, relative_residual
from ..signals.periodicity import detect_period, difference, period_mismatch
from .regimes import Converging, OrbitCheck


def confirm(run, state: np.ndarray, period: int) -> tuple[OrbitCheck, Refinement]:
    """Newton on P^``period`` from ``state`` (dim,), a section point at phase 0 of the excitation, for ``run``
    (a forced :class:`~nldyn.analysis.running.engine.Run` or a map): the check and the refined orbit. An orbit that
    converged is checked against its own period (:func:`own_period`): a section approaching a period-1 orbit
    through a multiplier near -1 alternates, repeats with period 2 within the tolerance, and Newton on P^2
    converges onto the period-1 orbit; the check is then that of P^1. For a flow (a
    :class:`~nldyn.analysis.running.flow.FlowRun`), Newton solves for the period too, from ``state``'s next return
    to the section, and the orbit's own period is its count of returns (``shooting.refine_on``)."""
    orbit = refine_on(run.period_map(period), state, run.observable)
    if orbit.converged and not run.system.autonomous:
        least = own_period(run, orbit.state, period)
        if least < period:
            return confirm(run, orbit.state, least)
    return OrbitCheck(orbit.period, orbit.status, orbit.max_abs_multiplier, orbit.leading_kind), Refinement.of(orbit)


def own_period(run, state: np.ndarray, period: int) -> int:
    """The least d dividing ``period`` for which ``state`` (dim,) is a fixed point of P^d: its relative residual
    max |P^d(u) - u| / max(1, max |u|) within ORBIT_REPEAT_TOL times ``numerics.newton_tol``."""
    tol = ORBIT_REPEAT_TOL * run.numerics.newton_tol
    for d in range(1, period):
        if period % d:
            continue
        smap = run.period_map(d)
        image = smap.image(state, tangents=False)
        if image.status == "ok" and relative_residual(smap.residual(state, image), state) <= tol:
            return d
    return period


def candidate_period(full: np.ndarray, max_period: int, repeats: int, scale: float,
                     angles: tuple[int, ...]) -> int | None:
    """The period q <= ``max_period`` (and fitting ``repeats`` times in the window) for which the full-period
    section points ``full`` (n, dim) come closest to repeating; the smallest of equals. None for a short window."""
    limit = min(max_period, full.shape[0] // max(repeats, 2))
    if limit < 1:
        return None
    mismatch = [period_mismatch(full, q, scale, angles) for q in range(1, limit + 1)]
    return int(np.argmin(mismatch)) + 1


def approached_orbit(run, win: Window, scale: float, trend: Converging | None
                     ) -> tuple[OrbitCheck, Refinement | None] | None:
    """What Newton says about a forced section that does not repeat: the orbit it may be approaching.

    Newton on P^q runs from the window's last section point for q the period the section is still converging to
    (``trend``), or else q = 1 (the orbit a torus born at a Neimark-Sacker bifurcation surrounds, or the period-1
    orbit at a period doubling) and then :func:`candidate_period`, each with at most about one window's worth
    of iterations (an iteration integrates q periods with ``dim`` tangent vectors). The orbit's own period d (a
    divisor of q: near a period doubling, P^2 converges onto the period-1 orbit) is read from its section
    points; its multipliers are then those of P^d. ``approached`` is set when the orbit attracts and the largest
    distance of the window's section points from it (fraction of ``scale``, the attractor's size) is smaller
    over the second half of the window than over the first; the first such orbit is returned, else the first
    check that converged (its multipliers are evidence about a torus around it), else the last. None when no
    candidate period fits the window; the refined orbit whenever Newton converged.
    """
    num, angles, full = run.numerics, run.angles, win.full
    if trend is not None:
        candidates = [trend.period]
    else:
        best = candidate_period(full, num.max_period, num.period_repeats, scale, angles)
        candidates = [] if best is None else list(dict.fromkeys([1, best]))
    found = None
    for q in candidates:
        check, refined = _orbit_near(run, win, scale, q)
        if check.approached is not None:
            return check, refined
        if found is None or (found[0].status != "converged" and check.status == "converged"):
            found = (check, refined)
    return found


def _orbit_near(run, win: Window, scale: float, q: int) -> tuple[OrbitCheck, Refinement | None]:
    """Newton on P^q from the window's last section point, and whether the section approaches that orbit."""
    num, angles, full = run.numerics, run.angles, win.full
    n = full.shape[0]
    iterations = min(num.newton_max_iter, max(2, n // (q * (run.system.dim + 1))))
    smap = run.period_map(q)
    if run.system.autonomous:  # Newton from the next return, the period an unknown; the orbit's own period read
        orbit = refine_on(smap, win.final_state, run.observable, max_iter=iterations)
        if not orbit.converged:
            return OrbitCheck(q, orbit.status, orbit.max_abs_multiplier, orbit.leading_kind), None
        own = smap.with_period(orbit.period, orbit.period_time)
        points = own.section_points(own.unknowns(orbit.state, orbit.period_time))
        check, refined = OrbitCheck(orbit.period, orbit.status, orbit.max_abs_multiplier, orbit.leading_kind), \
            Refinement.of(orbit)
        return _approach(check, refined, full, points[np.all(np.isfinite(points), axis=1)], scale, angles)
    solved = newton(smap, win.final_state, tol=num.newton_tol, max_iter=iterations)
    orbit = orbit_result(smap, solved, None, run.observable)
    if not orbit.converged:
        return OrbitCheck(q, orbit.status, orbit.max_abs_multiplier, orbit.leading_kind), None
    points = solved.image.orbit  # (q, dim): the orbit at each full period
    d = detect_period(np.vstack([points, points]), num.period_tol, q, scale, angles) or q
    if d < q:
        check, refined = confirm(run, points[0], d)
        if check.status != "converged":
            return check, None
        points = points[:d]
    else:
        check, refined = OrbitCheck(q, orbit.status, orbit.max_abs_multiplier, orbit.leading_kind), \
            Refinement.of(orbit)
    return _approach(check, refined, full, points, scale, angles)


def _approach(check: OrbitCheck, refined: Refinement, full: np.ndarray, points: np.ndarray, scale: float,
              angles: tuple[int, ...]) -> tuple[OrbitCheck, Refinement]:
    """``check`` with ``approached`` set if the window's section points ``full`` (n, dim) come closer to the orbit's
    section ``points`` (d, dim) over the second half of the window than over the first."""
    if points.shape[0] == 0:
        return check, refined
    n = full.shape[0]
    distance = np.min([np.max(np.abs(difference(full, p[None, :], angles)), axis=1) for p in points], axis=0) \
        / max(scale, 1e-300)
    half = n // 2
    first, second = float(np.max(distance[:half])), float(np.max(distance[n - half:]))
    if check.confirmed and second < first:
        check = check._replace(approached=(first, second))
    return check, refined
