"""Transient and measuring window of a forced system: the one integration pass every analyser shares.

:func:`settle` discards a transient (fixed or automatic); :func:`measure` then advances the trajectory,
its section samples, a tangent vector and a twin trajectory together over the measuring window and returns
everything the analysers need. No dense trajectory is kept.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ...errors import InputError
from ...integrator import Chunk, Cursor, Integrator, StepPlan, plan_steps
from ...maps import Transient, Window
from ...params import ParamVector
from ...settings import RunSettings
from ...system import ForcedSystem, check_system
from ..signals.periodicity import detect_period, extent_scale, section_spread
from .flow import FlowRun, step_size
from .periodmap import PeriodMap


def make_run(system: ForcedSystem, params: ParamVector | Mapping | None, settings: RunSettings):
    """The run of one parameter point: a :class:`Run` for a forced system, a
    :class:`~nldyn.analysis.running.flow.FlowRun` (returns to a section in place of periods) for an autonomous one, an
    :class:`IteratedMap` (one step of the map per period) for a discrete map."""
    check_system(system)
    if system.autonomous:
        return FlowRun(system, params, settings)
    if system.discrete:
        return IteratedMap(system, params, settings)
    return Run(system, params, settings)


def verification_settings(system: ForcedSystem, params, settings: RunSettings, base) -> tuple[RunSettings,
                                                                                              RunSettings]:
    """The settings of a convergence check's two runs: half the step, and a fixed transient of twice what
    ``base`` (a result with ``steps_per_period`` and ``transient``) discarded."""
    if system.discrete:
        raise InputError(f"verify=True: {system.name!r} is a discrete map, computed to the bit of its own arithmetic: "
                         "there is no step to halve; allowed: verify=False")
    if system.autonomous:
        h = step_size(system, system.coerce(params), settings)[0]
        return settings.replace(dt=h / 2), settings.replace(transient=max(2 * base.transient.time, 2 * h))
    return (settings.replace(steps_per_period=2 * base.steps_per_period),
            settings.replace(transient=max(1, 2 * base.transient.periods)))


class Run:
    """A forced system at one parameter point with its step plan, integrator and cursor.

    ``status`` is ``"ok"`` until a kernel call ends early; then it keeps that call's status for good:
    ``"diverged"`` (the state became non-finite or left ``numerics.runaway_bound``) or ``"tangent overflow"``
    (a tangent vector's growth over one renormalisation block was not finite, the state still fine), and
    ``stopped_at`` is the time it happened.
    """

    period_unit = "forcing periods"
    """What a period of this map counts (``Classification.period_unit``)."""
    continuous = True
    """Whether the states between two sections are a continuous trajectory (maxima, loops and frequencies of the
    waveform mean something); False for a discrete map, whose waveform is its iterates."""

    def __init__(self, system: ForcedSystem, params: ParamVector | Mapping | None, settings: RunSettings,
                 record: bool = False):
        if system.autonomous:
            raise InputError(f"system {system.name!r} is autonomous: use the dt/duration analysers")
        if settings.dt is not None or settings.section is not None:
            raise InputError(f"system {system.name!r} is forced: settings dt and section are for autonomous "
                             "systems (a forced one steps by steps_per_period and samples once per period); "
                             "allowed: dt=None, section=None")
        self.system = system
        self.params = system.coerce(params)
        self.settings = settings
        self.numerics = numerics = settings.numerics
        self.plan: StepPlan = plan_steps(system, self.params, settings.steps_per_period, numerics, settings.u0)
        self.integ = Integrator(system, self.params, self.plan.h, self.plan.steps_per_period, 0.0, numerics)
        self.cursor: Cursor = self.integ.cursor(settings.u0)
        self.angles: tuple[int, ...] = system.angles
        self.observable: int = system.observable_index(settings.observable)
        self.status = "ok"
        self.stopped_at: float | None = None
        rows = numerics.execution.max_record_rows
        self.recorder = Recorder(self.cursor, self.plan.steps_per_section, rows) if record else None

    def restart(self, u0) -> None:
        """Start again from ``u0`` (dim,) at step 0, on the same step plan and integrator (an excitation table is
        kept, not made again): how a basin computation runs many starts at one parameter point."""
        self.cursor = self.integ.cursor(u0)
        self.status, self.stopped_at = "ok", None

    # -- pieces -------------------------------------------------------------------------------------
    @property
    def steps_per_period(self) -> int:
        """Integration steps per step of the map (per full excitation period; 1 for a discrete map)."""
        return self.plan.steps_per_period

    @property
    def state(self) -> np.ndarray:
        """The current state (dim,), a copy."""
        return self.cursor.u.copy()

    def advance_steps(self, n_steps: int, **kw) -> Chunk:
        """Advance ``n_steps`` integration steps with the options of ``Integrator.advance_steps``; the first
        early end's status is kept (``status``, ``stopped_at``)."""
        if self.recorder is not None:  # what is recorded does not change the arithmetic of a step
            kw.setdefault("sample_every", self.plan.steps_per_section)
            kw.setdefault("record_every", self.recorder.stride)
        chunk = self.integ.advance_steps(self.cursor, n_steps, **kw)
        if self.recorder is not None:
            self.recorder.take(chunk)
        if chunk.status != "ok" and self.status == "ok":
            self.status = chunk.status
            self.stopped_at = float(self.integ.time(self.cursor.i))
        return chunk

    def advance_periods(self, periods: int) -> np.ndarray:
        """Apply the map ``periods`` times: the section points after each, (periods, dim) (fewer if the run
        stopped)."""
        S = self.plan.sections
        chunk = self.advance_steps(periods * self.steps_per_period, sample_every=self.plan.steps_per_section)
        return chunk.samples[S - 1 :: S]

    def attach(self, tangents: int, twin: bool) -> float:
        """Give the state ``tangents`` tangent vectors and, if ``twin``, a twin at the distance the run's
        numerics ask for (returned; 0.0 without a twin)."""
        d0 = self.integ.twin_distance(self.cursor) if twin else 0.0
        self.integ.attach(self.cursor, tangents, d0)
        return d0

    def period_map(self, periods: int) -> PeriodMap:
        """P^``periods`` of this run as a function of the state (with its monodromy), on the run's step grid and
        integrator: what Newton shooting solves."""
        return PeriodMap(self.system, self.params, periods, self.steps_per_period, self.numerics,
                         integrator=self.integ)

    def waveform(self, win: Window, p: int) -> tuple[np.ndarray, np.ndarray]:
        """One response period (p full periods) after the window, every step: times (n,), states (n, dim)."""
        chunk = self.advance_steps(p * self.steps_per_period, record_every=1)
        wave = np.vstack([win.final_state[None, :], chunk.records[:-1]])
        steps = np.concatenate([[chunk.record_steps[0] - 1], chunk.record_steps[:-1]])
        return self.integ.time(steps), wave

    def min_transient_periods(self) -> int:
        n = self.numerics.transient_min_periods
        if self.system.decay_time is not None:
            decay = self.system.hinted_time("decay_time", self.system.decay_time(self.params))
            if decay is not None:
                wanted = self.numerics.transient_decay_multiples * decay / self.plan.period
                n = max(n, math.ceil(min(wanted, self.numerics.transient_max_periods)))  # undamped: decay ~ 1e300
        return n

    def renorm_every(self) -> int:
        """Steps per renormalisation block: the largest divisor of the steps per section whose span is at
        most ``numerics.renorm_time`` (blocks then tile sections and periods exactly)."""
        S = self.plan.steps_per_section
        limit = max(1, int(self.numerics.renorm_time / self.plan.h))
        if S <= limit:
            return S
        return max(d for d in range(1, limit + 1) if S % d == 0)

    # -- phases ------------------------------------------------------------------------------------
    def settle(self) -> Transient:
        """Discard the settings' transient: a number of full periods, or ``"auto"`` (see :class:`Transient`)."""
        num = self.numerics
        transient = self.settings.forced_transient()
        if transient != "auto":
            if transient:
                self.advance_steps(transient * self.steps_per_period)
            return self._transient(transient, "fixed", "fixed" if self.status == "ok" else self.status)
        done = self.min_transient_periods()
        self.advance_steps(done * self.steps_per_period)
        window = max(num.transient_check_periods, 2 * num.max_period)
        history: list[np.ndarray] = []
        previous = np.inf
        while self.status == "ok":
            chunk = self.advance_steps(num.transient_check_periods * self.steps_per_period,
                                       sample_every=self.plan.steps_per_section)
            done += num.transient_check_periods
            base = chunk.samples
            history.append(base[self.plan.sections - 1 :: self.plan.sections])
            full = np.concatenate(history)[-window:]
            scale = extent_scale(chunk.extent, self.angles, num.size_resolution)
            if detect_period(full, num.period_tol, num.max_period, scale, self.angles) is not None:
                return self._transient(done, "auto", "periodic")
            if full.shape[0] >= window:
                mismatch = section_spread(full, num.max_period, scale, self.angles)
                if mismatch > 0.5 * previous:
                    return self._transient(done, "auto", "stationary")
                previous = mismatch
            if done >= num.transient_max_periods:
                return self._transient(done, "auto", "cap reached")
        return self._transient(done, "auto", self.status)

    def _transient(self, periods: int, mode: str, outcome: str) -> Transient:
        return Transient(periods, periods * self.plan.period, mode, outcome)

    def measure(self, tangents: int = 1, twin: bool = True, stop=None, extend=None) -> Window:
        """Advance the settings' ``periods`` (default ``numerics.measure_periods``) full periods sampling
        every base section, with ``tangents`` tangent vectors (none if the system has no Jacobian) and a twin.

        ``stop(window) -> bool``, if given, is asked after ``numerics.measure_min_periods`` periods and then
        every ``numerics.transient_check_periods``: True ends the window early (the adaptive window).
        ``extend(window) -> int``, if given, is asked when the window reaches its length: a positive answer
        continues it by that many periods, the tangent vectors and the twin carried on (an undecided response)."""
        periods = self.settings.periods or self.numerics.measure_periods
        cur = self.cursor
        d0 = self.integ.twin_distance(cur)
        self.integ.attach(cur, tangents if self.system.jac is not None else 0, d0 if twin else 0.0)
        every = self.renorm_every()
        has_tangent = cur.Y.shape[0] > 0
        chunks = []
        done = 0
        step = periods if stop is None else min(periods, self.numerics.measure_min_periods)
        while True:
            chunks.append(self.advance_steps(step * self.steps_per_period, sample_every=self.plan.steps_per_section,
                                             renorm_every=every, twin_d0=d0))
            done += step
            window = self._window(chunks, every, has_tangent, twin)
            if self.status != "ok":
                break
            if done >= periods:
                more = extend(window) if extend is not None else 0
                if more <= 0:
                    break
                periods, step = periods + more, more
                continue
            if stop is not None and stop(window):
                break
            step = min(self.numerics.transient_check_periods, periods - done)
        self.integ.attach(cur)
        return window

    def _window(self, chunks: list[Chunk], every: int, has_tangent: bool, twin: bool) -> Window:
        cur = self.cursor
        samples = np.concatenate([c.samples for c in chunks])
        S = self.plan.sections
        extent = np.array([np.min([c.extent[0] for c in chunks], axis=0),
                           np.max([c.extent[1] for c in chunks], axis=0)])
        return Window(
            sections=samples,
            section_t=self.integ.time(np.concatenate([c.sample_steps for c in chunks])),
            full=samples[S - 1 :: S],
            tangent_log=np.concatenate([c.tangent_log[:, 0] for c in chunks]) if has_tangent else np.empty(0),
            twin_log=np.concatenate([c.twin_log for c in chunks]) if twin else np.empty(0),
            block_time=every * self.plan.h,
            region_counts=np.sum([c.region_counts for c in chunks], axis=0),
            extent=extent,
            status=self.status,
            stopped_at=self.stopped_at,
            final_state=cur.u.copy(),
            final_time=float(self.integ.time(cur.i)),
        )


class IteratedMap(Run):
    """A discrete map u[n+1] = f(n, u[n], p) at one parameter point: the stroboscopic run with one step of the
    map per period (``plan_steps`` gives h = 1, one step per period and per section), so a period-n response
    repeats after n iterations, its exponents are per iteration, its waveform is its iterates, and a tangent
    vector is renormalised after every step (``renorm_time`` >= 1)."""

    period_unit = "iterations"
    continuous = False


class Recorder:
    """The trajectory of a run from its first step: every ``stride``-th state, the stride doubling whenever
    more than ``max_rows`` would be kept (so the record is as dense as the cap allows, for a run whose length
    is not known in advance), and every base-section sample."""

    def __init__(self, cursor: Cursor, steps_per_section: int, max_rows: int):
        self.stride = 1
        self.max_rows = max_rows
        self.steps_per_section = steps_per_section
        self.steps = [np.array([cursor.i], dtype=np.int64)]
        self.states = [cursor.u[None, :].copy()]
        self.section_steps: list[np.ndarray] = []
        self.sections: list[np.ndarray] = []
        self.region_counts: np.ndarray | None = None
        self.extra_pieces = 0

    def take(self, chunk: Chunk) -> None:
        counts = chunk.region_counts
        self.region_counts = counts.copy() if self.region_counts is None else self.region_counts + counts
        self.extra_pieces += chunk.extra_pieces
        keep = chunk.record_steps % self.stride == 0
        self.steps.append(chunk.record_steps[keep])
        self.states.append(chunk.records[keep])
        sel = chunk.sample_steps % self.steps_per_section == 0
        self.section_steps.append(chunk.sample_steps[sel])
        self.sections.append(chunk.samples[sel])
        while sum(s.size for s in self.steps) > self.max_rows:
            self.stride *= 2
            steps, states = np.concatenate(self.steps), np.concatenate(self.states)
            keep = steps % self.stride == 0
            self.steps, self.states = [steps[keep]], [states[keep]]

    def record(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(steps (n,), states (n, dim), section steps (m,), section states (m, dim))."""
        dim = self.states[0].shape[1]
        sections = np.concatenate(self.sections) if self.sections else np.empty((0, dim))
        section_steps = np.concatenate(self.section_steps) if self.section_steps else np.empty(0, dtype=np.int64)
        return np.concatenate(self.steps), np.concatenate(self.states), section_steps, sections
