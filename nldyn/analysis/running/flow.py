"""Autonomous systems through an event section: the return map in place of the stroboscopic map.

A flow du/dt = f(u) has no excitation period to sample at; its Poincare map is the return map to a
hyperplane n . u = c crossed in one direction (:class:`~nldyn.settings.Hyperplane`). :class:`FlowRun` is
the counterpart of :class:`~nldyn.analysis.running.engine.Run` with the same phases (``settle``, ``measure``,
``waveform``), so ``classify``, ``poincare`` and ``sweep`` take autonomous systems unchanged: a "period" is
one return to the section, and the run's ``plan.period`` is the mean return time (time unit of the system).

Streaming: the trajectory advances in chunks of ``numerics.section_chunk_steps`` RK4 steps recorded at every
step; :class:`~nldyn.analysis.running.crossings.Crossings` keeps the crossings of each chunk (each located by
bisection on the cubic Hermite interpolant of its step, in one compiled loop per chunk) and drops the chunk.
Memory is O(chunk + returns) whatever the duration; the transient keeps only the returns its convergence test
reads.

Default section (``settings.section`` None), placed while the transient runs
(:class:`~nldyn.analysis.running.crossings.Locator`): through the mean of the attractor, normal along the coordinate
whose mean is crossed (upward) most often, ties (within ``numerics.section_tie`` of the most) going to the
largest standard deviation; crossed upward. The mean and the counts are those of the latest half of the chunks
seen, so the approach from the initial state drops out. For Lorenz (10, 28, 8/3) this is z = 23.5 (the mean of
z) upward, for Rossler (a = b = 0.2) x = 0.14 to 0.18 (the mean of x, near 0) upward: the classical sections z
= const and x = 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...integrator import Chunk, Integrator
from ...maps import Transient, Window
from ...params import ParamVector
from ...settings import AUTO, Hyperplane, RunSettings
from ...system import ForcedSystem
from ..signals.periodicity import detect_period, extent_scale, section_spread
from .crossings import Crossings, Locator, brackets
from .flowmap import FlowPeriodMap


def step_size(system: ForcedSystem, params: ParamVector, settings: RunSettings) -> tuple[float, str]:
    """The RK4 step h of an autonomous run and the rule that set it: ``settings.dt`` ("user"), else the
    natural period over ``numerics.autonomous_steps_per_natural_period`` ("natural period")."""
    if settings.dt is not None:
        return settings.dt, "user"
    if system.natural_period is not None:
        t_nat = system.hinted_time("natural_period", system.natural_period(params))
        if t_nat is not None:
            return t_nat / settings.numerics.autonomous_steps_per_natural_period, "natural period"
    raise InputError(f"system {system.name!r} is autonomous and declares no natural_period: give its RK4 step "
                     "dt= (time unit of the system, e.g. dt=0.01) or settings=RunSettings(dt=...)")


@dataclass
class FlowPlan:
    """The time grid of an autonomous run: step ``h`` (set by ``rule``, "user" or "natural period"), the
    section ``plane`` (None until the default one is placed) and ``period``, the mean return time to it over
    the transient (NaN until two returns were seen). ``sections`` is 1: every return is a full section."""

    h: float
    rule: str
    plane: Hyperplane | None
    period: float = math.nan
    sections: int = 1


class FlowRun:
    """An autonomous system at one parameter point, seen through its section: a :class:`~nldyn.maps.Map`, with
    returns to the section in place of excitation periods (``plan.period`` is the mean return time)."""

    period_unit = "returns to the section"
    continuous = True

    def __init__(self, system: ForcedSystem, params: ParamVector | Mapping | None, settings: RunSettings):
        if settings.steps_per_period is not None:
            raise InputError(f"system {system.name!r} is autonomous: it has no period to divide; give its step "
                             f"dt= instead of steps_per_period = {settings.steps_per_period}")
        plane = settings.section
        if plane is not None and len(plane.normal) != system.dim:
            raise InputError(f"section normal = {list(plane.normal)}; allowed: {system.dim} numbers (the state "
                             f"{', '.join(system.state_names)} of {system.name!r})")
        self.system = system
        self.params = system.coerce(params)
        self.settings = settings
        self.numerics = num = settings.numerics
        h, rule = step_size(system, self.params, settings)
        self.plan = FlowPlan(h, rule, plane)
        self.integ = Integrator(system, self.params, h, None, 0.0, num)
        self.cursor = self.integ.cursor(settings.u0)
        self.angles: tuple[int, ...] = system.angles
        self._observable = None if settings.observable is None else system.observable_index(settings.observable)
        self.status = "ok"
        self.stopped_at: float | None = None
        self.chunk = num.section_chunk_steps
        # steps per renormalisation block: at most renorm_time, and at most a chunk (a step so small that a
        # block would outgrow a chunk renormalises more often, which costs time, not accuracy)
        self.every = max(1, min(int(min(num.renorm_time / h, 2.0**62)), self.chunk))

    def restart(self, u0) -> None:
        """Start again from ``u0`` (dim,) at step 0, on the same step plan and integrator (an excitation table is
        kept, not made again): how a basin computation runs many starts at one parameter point."""
        self.cursor = self.integ.cursor(u0)
        self.status, self.stopped_at = "ok", None

    @property
    def observable(self) -> int:
        """The state component read for cycles, the 0-1 test and amplitudes: the settings' ``observable``, or
        the first component that is not an angle and that the section does not fix (its normal has no part
        along it), so that it varies from return to return."""
        normal = self.plan.plane.normal if self.plan.plane is not None else (0.0,) * self.system.dim
        free = [k for k in range(self.system.dim) if k not in self.angles and normal[k] == 0.0]
        k = self._observable
        if k is None:
            return free[0] if free else self.system.observable_index()
        if normal[k] != 0.0 and sum(n != 0.0 for n in normal) == 1:
            names = ", ".join(self.system.state_names[j] for j in free) or "none"
            raise InputError(f"observable = {self.system.state_names[k]!r} is constant on the section "
                             f"{self.plan.plane} of {self.system.name!r}: its section samples cannot show chaos; "
                             f"allowed: a component the section does not fix ({names})")
        return k

    @property
    def steps_per_period(self) -> int:
        """Integration steps per mean return (0 while the return time is unknown)."""
        T = self.plan.period
        return int(round(T / self.plan.h)) if math.isfinite(T) else 0

    @property
    def state(self) -> np.ndarray:
        """The current state (dim,), a copy."""
        return self.cursor.u.copy()

    def attach(self, tangents: int, twin: bool) -> float:
        """Give the state ``tangents`` tangent vectors and, if ``twin``, a twin at the distance the run's
        numerics ask for (returned; 0.0 without a twin)."""
        d0 = self.integ.twin_distance(self.cursor) if twin else 0.0
        self.integ.attach(self.cursor, tangents, d0)
        return d0

    def renorm_every(self) -> int:
        """Integration steps per renormalisation block: ``numerics.renorm_time`` (at most a chunk)."""
        return self.every

    def advance_periods(self, periods: int) -> np.ndarray:
        """Apply the return map ``periods`` times: the next returns to the section, (periods, dim) (fewer if the
        run ends or no return comes in ``section_idle_chunks`` chunks)."""
        return self.returns(periods)[0]

    def period_map(self, periods: int) -> FlowPeriodMap:
        """The shooting function of the orbits of ``periods`` returns to this run's section, the period an unknown
        (:class:`~nldyn.analysis.running.flowmap.FlowPeriodMap`), with about the run's step: what Newton solves."""
        steps = max(1, self.steps_per_period) if self.plan.period > 0 else None  # None: set by the map's start
        return FlowPeriodMap(self.system, self.params, periods, steps, self.numerics, plane=self.plan.plane,
                             run_step=self.plan.h)

    def advance_steps(self, n_steps: int, **kw) -> Chunk:
        """Advance ``n_steps`` integration steps with the options of ``Integrator.advance_steps``; keep the first
        early end's status."""
        chunk = self.integ.advance_steps(self.cursor, n_steps, **kw)
        if chunk.status != "ok" and self.status == "ok":
            self.status = chunk.status
            self.stopped_at = float(self.integ.time(self.cursor.i))
        return chunk

    def _recorded(self, n_steps: int | None = None, **kw) -> Chunk:
        """Advance one chunk (or ``n_steps``) recorded at every step: what the crossings are read from."""
        return self.advance_steps(self.chunk if n_steps is None else n_steps, record_every=1, **kw)

    def crossings(self, keep: int | None = None) -> Crossings:
        """A crossing detector for the section, starting at the cursor."""
        return Crossings(self.integ, self.plan.plane, self.cursor.u, self.cursor.i, keep)

    # -- transient ---------------------------------------------------------------------------------
    def settle(self) -> Transient:
        """Discard the settings' transient, a time or ``"auto"``: place the default section (if none is given)
        from the statistics of the first part, then count returns to it. ``"auto"``: the section is placed once
        the latest half of the chunks holds ``numerics.transient_min_periods`` returns (and at least
        ``transient_decay_multiples`` decay times passed, if the system declares one); then blocks of
        ``transient_check_periods`` returns until the return map repeats ("periodic"), stops approaching a
        periodic orbit ("stationary"), ``transient_max_periods`` returns ("cap reached") or no return comes in
        ``section_idle_chunks`` chunks ("no returns"). A time: its first half places the default section.
        Either way the transient ends on a renormalisation block boundary (the window's blocks are whole)."""
        t = self.settings.transient
        return self._settle_auto() if t == AUTO else self._settle_fixed(float(t))

    def _transient(self, returns: int, mode: str, outcome: str, crossings: Crossings | None) -> Transient:
        if self.status == "ok" and self.cursor.i % self.every:  # to the next block boundary
            chunk = self._recorded(self.every - self.cursor.i % self.every)
            if crossings is not None:
                crossings.take(chunk)
                returns = crossings.count
        if crossings is not None:
            self.plan.period = crossings.mean_return_time()
        return Transient(returns, float(self.integ.time(self.cursor.i)), mode,
                         outcome if self.status == "ok" else self.status)

    def _steps(self, n: int, sink) -> None:
        """Advance n steps chunk by chunk, feeding each chunk to ``sink.take``."""
        while n > 0 and self.status == "ok":
            chunk = self._recorded(min(n, self.chunk))
            sink.take(chunk)
            n -= chunk.steps

    def _settle_fixed(self, time: float) -> Transient:
        n = int(round(time / self.plan.h))
        if self.plan.plane is None:  # placed from the first half, at least one step of it
            n = max(n, 2)
            first = n // 2
            locator = Locator(self.cursor.u)
            self._steps(first, locator)
            self.plan.plane = locator.plane(self.numerics.section_tie, self.angles)
            n -= first
        crossings = self.crossings(keep=1)
        self._steps(n, crossings)
        return self._transient(crossings.count, "fixed", "fixed", crossings)

    def _locate(self) -> str | None:
        """Place the default section (see :meth:`settle`); the outcome "no returns" if it never gets ready."""
        num = self.numerics
        min_time = 0.0
        if self.system.decay_time is not None:
            decay = self.system.hinted_time("decay_time", self.system.decay_time(self.params))
            min_time = num.transient_decay_multiples * decay if decay is not None else 0.0
        locator, idle = Locator(self.cursor.u), 0
        while self.status == "ok":
            idle = 0 if locator.take(self._recorded()) else idle + 1
            enough = len(locator.sizes) >= 2 and locator.crossings().max() >= num.transient_min_periods
            if enough and self.integ.time(self.cursor.i) >= min_time:
                break
            if idle >= num.section_idle_chunks:
                self.plan.plane = locator.plane(num.section_tie, self.angles)
                return "no returns"
        self.plan.plane = locator.plane(num.section_tie, self.angles)
        return None

    def _settle_auto(self) -> Transient:
        num = self.numerics
        if self.plan.plane is None:
            outcome = self._locate()
            if outcome is not None or self.status != "ok":
                return self._transient(0, "auto", outcome or self.status, None)
        window = max(num.transient_check_periods, 2 * num.max_period)
        crossings = self.crossings(keep=window)
        previous = np.inf
        while self.status == "ok":
            scale = self._collect(crossings, crossings.count + num.transient_check_periods)
            if scale is None:
                return self._transient(crossings.count, "auto", "no returns", crossings)
            full = crossings.points
            if detect_period(full, num.period_tol, num.max_period, scale, self.angles) is not None:
                return self._transient(crossings.count, "auto", "periodic", crossings)
            if full.shape[0] >= window:
                mismatch = section_spread(full, num.max_period, scale, self.angles)
                if mismatch > 0.5 * previous:
                    return self._transient(crossings.count, "auto", "stationary", crossings)
                previous = mismatch
            if crossings.count >= num.transient_max_periods:
                return self._transient(crossings.count, "auto", "cap reached", crossings)
        return self._transient(crossings.count, "auto", self.status, crossings)

    def _collect(self, crossings: Crossings, count: int, **kw) -> float | None:
        """Advance chunks until ``crossings`` has ``count`` returns; the size of the attractor over those chunks
        (their extent), or None if ``section_idle_chunks`` chunks in a row brought no return."""
        lo, hi = np.full(self.system.dim, np.inf), np.full(self.system.dim, -np.inf)
        idle = 0
        while crossings.count < count and self.status == "ok":
            chunk = self._recorded(**kw)
            lo, hi = np.minimum(lo, chunk.extent[0]), np.maximum(hi, chunk.extent[1])
            idle = 0 if crossings.take(chunk) else idle + 1
            if idle >= self.numerics.section_idle_chunks:
                return None
        return extent_scale(np.array([lo, hi]), self.angles, self.numerics.size_resolution)

    # -- measuring window --------------------------------------------------------------------------
    def measure(self, tangents: int = 1, twin: bool = True, stop=None, extend=None) -> Window:
        """Advance chunks until the settings' ``periods`` (default ``numerics.measure_periods``) returns to the
        section were seen, with ``tangents`` tangent vectors (none without a Jacobian) and a twin; ``sections``
        and ``full`` are the returns. ``stop(window) -> bool`` is asked once ``numerics.measure_min_periods``
        returns were seen and then every ``transient_check_periods`` more: True ends the window early.
        ``extend(window) -> int`` is asked when the window has its returns: a positive answer asks for that
        many more (the tangent vectors and the twin carried on)."""
        num = self.numerics
        target = self.settings.periods or num.measure_periods
        cur = self.cursor
        d0 = self.integ.twin_distance(cur)
        self.integ.attach(cur, tangents if self.system.jac is not None else 0, d0 if twin else 0.0)
        has_tangent = cur.Y.shape[0] > 0
        crossings = self.crossings()
        chunks: list[Chunk] = []
        check_at = target if stop is None else min(target, num.measure_min_periods)
        idle = 0
        while self.status == "ok" and idle < num.section_idle_chunks:
            chunk = self._recorded(renorm_every=self.every, twin_d0=d0)
            idle = 0 if crossings.take(chunk) else idle + 1
            chunks.append(_lean(chunk))
            if crossings.count < check_at:
                continue
            window = self._window(chunks, crossings, has_tangent, twin)
            if crossings.count >= target:
                more = extend(window) if extend is not None else 0
                if more <= 0:
                    break
                target = check_at = crossings.count + more
            elif stop is not None and stop(window):
                break
            else:
                check_at = min(check_at + num.transient_check_periods, target)
        self.integ.attach(cur)
        return self._window(chunks, crossings, has_tangent, twin)

    def _window(self, chunks: list[Chunk], crossings: Crossings, has_tangent: bool, twin: bool) -> Window:
        cur, dim = self.cursor, self.system.dim
        points = crossings.points
        extent = np.array([np.min([c.extent[0] for c in chunks], axis=0), np.max([c.extent[1] for c in chunks],
                                                                                  axis=0)])
        return Window(
            sections=points,
            section_t=crossings.times,
            full=points,
            tangent_log=np.concatenate([c.tangent_log[:, 0] for c in chunks]) if has_tangent else np.empty(0),
            twin_log=np.concatenate([c.twin_log for c in chunks]) if twin else np.empty(0),
            block_time=self.every * self.plan.h,
            region_counts=np.sum([c.region_counts for c in chunks], axis=0),
            extent=extent if chunks else np.full((2, dim), np.nan),
            status=self.status,
            stopped_at=self.stopped_at,
            final_state=cur.u.copy(),
            final_time=float(self.integ.time(cur.i)),
        )

    # -- after the window --------------------------------------------------------------------------
    def returns(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """The next ``count`` returns to the section: points (n, dim) and times (n,) (fewer if the run ends or
        no return comes in ``section_idle_chunks`` chunks)."""
        crossings = self.crossings()
        self._collect(crossings, count)
        return crossings.points[:count], crossings.times[:count]

    def waveform(self, win: Window, p: int) -> tuple[np.ndarray, np.ndarray]:
        """One response period (p returns) after the window, every step: the states from the step after the
        next return to the step before the p-th return after that; times (n,), states (n, dim)."""
        normal, plane = np.asarray(self.plan.plane.normal), self.plan.plane
        last_u, last_i = self.cursor.u.copy(), self.cursor.i
        kept_u: list[np.ndarray] = []
        kept_i: list[np.ndarray] = []
        seen, idle = -1, 0  # returns since the first one; -1 before it
        while self.status == "ok" and idle < self.numerics.section_idle_chunks:
            chunk = self._recorded()
            U = np.vstack([last_u[None, :], chunk.records])
            steps = np.concatenate([[last_i], chunk.record_steps])
            last_u, last_i = U[-1].copy(), int(steps[-1])
            ks = brackets(U @ normal - plane.offset, plane.direction)
            idle = 0 if ks.size else idle + 1
            start, end = (1 if seen >= 0 else None), U.shape[0]
            for k in ks:
                seen += 1
                if seen == 0:
                    start = k + 1
                elif seen == p:
                    end = k + 1
                    break
            if start is not None:
                kept_u.append(U[start:end])
                kept_i.append(steps[start:end])
            if seen >= p:
                break
        if not kept_u:
            return np.empty(0), np.empty((0, self.system.dim))
        return self.integ.time(np.concatenate(kept_i)), np.concatenate(kept_u)


def _lean(chunk: Chunk) -> Chunk:
    """``chunk`` without its every-step records (the window keeps its logs, extent and counts only)."""
    empty = np.empty((0, chunk.records.shape[1]))
    return Chunk(chunk.status, chunk.steps, chunk.samples, chunk.sample_steps, empty,
                 np.empty(0, dtype=np.int64), chunk.tangent_log, chunk.twin_log, chunk.region_counts, chunk.extent,
                 chunk.extra_pieces)
