"""The Python side of the RK4 core: step-size rule, excitation tables and advancing a trajectory.

An :class:`Integrator` is made once per (system, parameter point, step size); :meth:`Integrator.advance_steps`
moves a :class:`Cursor` (state, step index, tangents, twin) forward by a number of steps and returns what
was sampled on the way. Analysers call it repeatedly (transients, sections, exponents) without ever
storing a dense trajectory unless they ask for records. Which compiled kernel carries out each advance (the
generic one, the system's specialised one, or a lane of the SIMD kernel) is decided behind the stepper seam
(nldyn/_kernels/steppers.py, tiers.py); every one gives the same bits.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
from numba.core.errors import NumbaError

from ._inputs import is_real, positive_int  # positive_int re-exported: the analysers import it from here
from ._kernels.steppers import NEVER, Chunk, Request, advance_scalar, submit
from ._kernels.tiers import kernels_for
from .errors import InputError
from .numerics import DEFAULT_NUMERICS, Numerics
from .params import ParamVector
from .system import ForcedSystem


@dataclass(frozen=True)
class StepPlan:
    """The time grid of a periodic run.

    ``period`` is the full excitation period, ``sections`` the number of base sections in it,
    ``steps_per_section`` the RK4 steps per base section, so h = period / (sections * steps_per_section).
    ``rule`` says which constraint set the step: ``"user"``, ``"section"``, ``"natural period"``,
    ``"linearised time scale"`` (the Jacobian's fastest rate, for a system without a natural period) or ``"map"`` (a
    discrete map: one step of length 1 per period).
    """

    period: float
    sections: int
    steps_per_section: int
    rule: str

    @property
    def steps_per_period(self) -> int:
        return self.sections * self.steps_per_section

    @property
    def h(self) -> float:
        return self.period / self.steps_per_period


def plan_steps(
    system: ForcedSystem,
    params: ParamVector,
    steps_per_period: int | None = None,
    numerics: Numerics = DEFAULT_NUMERICS,
    u0=None,
) -> StepPlan:
    """Integer steps per excitation period for a periodic system.

    With ``steps_per_period`` given it is used as is (it must be a multiple of the sections per period, so
    that every base section lands on a step). Otherwise the steps per base section are the larger of
    ``numerics.steps_per_section`` and ``ceil(T_section / T_fast * numerics.min_steps_per_natural_period)``,
    where T_fast is the system's ``natural_period`` if it declares one, else the fastest linearised time
    scale 2 pi / max |eigenvalue of df/du| over a probe of one period from ``u0`` (default: the initial state;
    see :func:`linearised_steps`).
    """
    if system.discrete:  # one step of the map per "period"
        if steps_per_period not in (None, 1):
            raise InputError(f"steps_per_period = {steps_per_period!r}: {system.name!r} is a discrete map, one step "
                             "per iteration; allowed: None or 1")
        return StepPlan(1.0, 1, 1, "map")
    T = system.full_period(params)
    if T is None:
        raise InputError(f"system {system.name!r} is autonomous: give dt and duration instead of periods")
    sections = system.sections(params)
    if steps_per_period is not None:
        n = positive_int("steps_per_period", steps_per_period, numerics.min_steps_per_period)
        if n % sections:
            raise InputError(
                f"steps_per_period = {n} must be a multiple of the {sections} sections per period of "
                f"{system.name!r} (e.g. {sections * max(1, round(n / sections))})"
            )
        return StepPlan(T, sections, n // sections, "user")
    per_section = numerics.steps_per_section
    rule = "section"
    if system.natural_period is not None:
        t_nat = system.hinted_time("natural_period", system.natural_period(params))
        if t_nat is not None:
            need = math.ceil((T / sections) / t_nat * numerics.min_steps_per_natural_period)
            if need > per_section:
                per_section, rule = need, "natural period"
    else:
        need = linearised_steps(system, params, T, sections, per_section, numerics, u0)
        if need > per_section:
            per_section, rule = need, "linearised time scale"
    return StepPlan(T, sections, per_section, rule)


PROBE_SAMPLES = 64
"""States of the probe period at which the linearised step rule takes the Jacobian's spectral radius."""
PROBE_ROUNDS = 4
"""The probe is repeated at the refined step at most this many times (until the step stops shrinking)."""
PROBE_MAX_FACTOR = 1024
"""The linearised rule asks for at most this many times ``steps_per_section`` (a Jacobian of 1e300 would ask for
1e301 steps); beyond it give ``steps_per_period`` or declare ``natural_period``."""


def linearised_steps(system: ForcedSystem, params: ParamVector, T: float, sections: int, per_section: int,
                     numerics: Numerics, u0=None) -> int:
    """Steps per base section that resolve the fastest linearised time scale of a system without a declared
    natural period: one period is integrated from ``u0`` at the current step, df/du taken at the start and at
    PROBE_SAMPLES states along it, and T_fast = 2 pi / max |eigenvalue|; the steps per section become
    ``ceil(T_section / T_fast * min_steps_per_natural_period)`` if that is more, and the probe is run again at
    the new step (a step too long for the dynamics shows there as a growing state, i.e. a larger Jacobian),
    at most PROBE_ROUNDS times, and never beyond PROBE_MAX_FACTOR times ``numerics.steps_per_section``.
    Returns ``per_section`` unchanged when the probe finds nothing faster."""
    u = np.array(system.initial_state if u0 is None else u0, dtype=float).reshape(-1)
    if u.shape != (system.dim,) or not np.all(np.isfinite(u)):
        return per_section
    for _ in range(PROBE_ROUNDS):
        n = sections * per_section
        integ = Integrator(system, params, T / n, n, 0.0, numerics.replace(tabulate_excitation=False))
        cur = integ.cursor(u)
        chunk = integ.advance_steps(cur, n, sample_every=max(1, n // PROBE_SAMPLES))
        states = [(0.0, u)] + [(integ.time(i), x) for i, x in zip(chunk.sample_steps, chunk.samples)]
        rate = 0.0
        for t, x in states:
            J = integ.jacobian(float(t), x)
            if np.all(np.isfinite(J)):
                rate = max(rate, float(np.abs(np.linalg.eigvals(J)).max()))
        if not (rate > 0 and math.isfinite(rate)):
            break
        wanted = (T / sections) * rate / (2 * math.pi) * numerics.min_steps_per_natural_period
        need = math.ceil(min(wanted, PROBE_MAX_FACTOR * numerics.steps_per_section))
        if need <= per_section:
            break
        per_section = need
    return per_section


@dataclass
class Cursor:
    """A trajectory in progress: state ``u`` (dim,), global step index ``i``, tangent vectors ``Y``
    (m, dim), twin trajectory ``twin`` (0 or 1, dim). Mutated in place by :meth:`Integrator.advance_steps`."""

    u: np.ndarray
    i: int = 0
    Y: np.ndarray = field(default_factory=lambda: np.empty((0, 1)))
    twin: np.ndarray = field(default_factory=lambda: np.empty((0, 1)))


class Integrator:
    """Fixed-step RK4 for one system at one parameter point.

    Parameters
    ----------
    system, params : the system and its validated parameters.
    h : float
        Step size (time unit of the system).
    steps_per_period : int or None
        Steps per full excitation period (enables the excitation table); None for autonomous systems.
    t0 : float
        Time of step 0; step i is at t0 + i*h.
    numerics : Numerics
        Splitting, tabulation and the runaway bound are read from it.
    """

    def __init__(
        self,
        system: ForcedSystem,
        params: ParamVector,
        h: float,
        steps_per_period: int | None = None,
        t0: float = 0.0,
        numerics: Numerics = DEFAULT_NUMERICS,
    ):
        if not (isinstance(h, (float, int)) and math.isfinite(h) and h > 0):
            raise InputError(f"step size h = {h!r}; allowed: a positive finite number")
        if not is_real(t0):
            raise InputError(f"t0 = {t0!r:.40}; allowed: a finite number")
        self.system = system
        self.params = params
        self.h = float(h)
        self.t0 = float(t0)
        self.numerics = numerics
        with compiling(system):
            self.kernels = kernels_for(system)
        self.n_switch = system.switches.size if system.switches else 0
        self.split = bool(numerics.split_at_switches and self.n_switch)
        n_exc = system.excitation.size if system.excitation else 0
        self.steps_per_table = 0
        self.table = np.empty((0, max(n_exc, 1)))
        if n_exc and steps_per_period and numerics.tabulate_excitation:
            table_mb = 16 * int(steps_per_period) * n_exc / 2**20
            if table_mb > numerics.execution.memory_budget_mb:
                raise InputError(f"steps_per_period = {steps_per_period}: the excitation table would take "
                                 f"{table_mb:.4g} MB, above numerics.execution.memory_budget_mb = "
                                 f"{numerics.execution.memory_budget_mb}; "
                                 "allowed: fewer steps per period, or tabulate_excitation=False")
            self.steps_per_table = int(steps_per_period)
            self.table = np.empty((2 * self.steps_per_table, n_exc))
            self.kernels.tabulate(params.kernel, self.t0, self.h, self.table)
        self._ebuf = np.empty(max(n_exc, 1))

    def time(self, step: int | np.ndarray) -> float | np.ndarray:
        """Time of a global step index: t0 + i*h."""
        return self.t0 + np.asarray(step) * self.h

    def cursor(self, u0=None, *, tangents: int = 0, twin_d0: float = 0.0, start_step: int = 0) -> Cursor:
        """A cursor at ``u0`` (default: the system's initial state) with ``tangents`` orthonormal tangent
        vectors and, if ``twin_d0 > 0``, a twin trajectory displaced by ``twin_d0`` along the first axis."""
        d = self.system.dim
        u = np.array(self.system.initial_state if u0 is None else u0, dtype=np.float64).reshape(-1)
        if u.shape != (d,) or not np.all(np.isfinite(u)):
            raise InputError(f"initial state u0 = {u0!r}; allowed: {d} finite numbers")
        return self.attach(Cursor(u, int(start_step)), tangents, twin_d0)

    def attach(self, cur: Cursor, tangents: int = 0, twin_d0: float = 0.0) -> Cursor:
        """Give ``cur`` ``tangents`` orthonormal tangent vectors (the first axes) and, if ``twin_d0 > 0``, a
        twin trajectory displaced by ``twin_d0`` along the first axis; 0 / 0.0 removes them. Returns cur.

        Tangent vectors follow the system's ``jac``, or for a system without one a Jacobian by central
        differences of ``rhs`` computed in the kernel (about 4e-11 relative, see :meth:`jacobian`)."""
        d = self.system.dim
        cur.Y = np.eye(d)[:tangents].copy() if tangents else np.empty((0, d))
        cur.twin = np.empty((0, d))
        if twin_d0 > 0:
            cur.twin = cur.u[None, :].copy()
            cur.twin[0, 0] += twin_d0
        return cur

    def twin_distance(self, cur: Cursor) -> float:
        """The twin separation d0 for the current state: numerics.twin_separation * max(1, |u|)."""
        return self.numerics.twin_separation * max(1.0, float(np.abs(cur.u).max()))

    def request(self, cur: Cursor, n_steps: int, *, sample_every: int = 0, record_every: int = 0,
                renorm_every: int = 0, twin_d0: float = 0.0) -> Request:
        """The checked request to advance ``cur`` by ``n_steps`` steps with these options (see :meth:`advance`).
        A request whose step count leaves int64, or whose samples, records and logs would take more than
        ``numerics.execution.memory_budget_mb``, is an InputError naming what to shrink."""
        d = self.system.dim
        n_steps = int(n_steps)
        first = cur.i
        if n_steps < 0 or first + n_steps >= NEVER:
            raise InputError(f"{float(n_steps):.3g} RK4 steps from step {first}: the step count leaves 64-bit "
                             "integers; allowed: fewer periods, a shorter duration or a larger step")
        req = Request(self, cur, n_steps, int(sample_every), int(record_every), int(renorm_every), float(twin_d0))
        n_samples, n_records, blocks = req.rows(first, n_steps)
        rows = {"samples": n_samples * d, "records": n_records * d, "exponent logs": blocks * (cur.Y.shape[0] + 1)}
        budget = self.numerics.execution.memory_budget_mb
        if 8 * sum(rows.values()) > budget * 2**20:
            wanted = ", ".join(f"{k} {8 * v / 2**20:.4g} MB" for k, v in rows.items() if v)
            raise InputError(f"advancing {n_steps} steps would keep {wanted}, above "
                             f"numerics.execution.memory_budget_mb = {budget}; allowed: fewer periods or points, "
                             "sparser sampling, or a larger budget")
        return req

    def advance_steps(
        self,
        cur: Cursor,
        n_steps: int,
        *,
        sample_every: int = 0,
        record_every: int = 0,
        renorm_every: int = 0,
        twin_d0: float = 0.0,
    ) -> Chunk:
        """Advance ``cur`` by ``n_steps`` steps (0 for the ``*_every`` options means never).

        The kernel runs in calls of at most ``numerics.execution.kernel_chunk_steps`` steps, so Ctrl-C and progress bars
        are heard between them; the arithmetic is the same as in one call (counters follow the global step
        index). Inside :func:`nldyn.lanes.run_in_lanes` the steps run in the lanes of a shared kernel call, with
        the same result to the bit; elsewhere on the generic or the specialised kernel (``numerics.execution.kernels``),
        again with the same result. A request whose step count leaves int64, or whose samples, records and logs
        would take more than ``numerics.execution.memory_budget_mb``, is an InputError naming what to shrink."""
        req = self.request(cur, n_steps, sample_every=sample_every, record_every=record_every,
                           renorm_every=renorm_every, twin_d0=twin_d0)
        in_lanes = submit(req)
        if in_lanes is not None:
            return in_lanes
        with compiling(self.system):
            kernel = self.kernels.scalar(req.key, self.numerics.execution.kernels)
            return advance_scalar(kernel, req, self.numerics.execution.kernel_chunk_steps)

    def jacobian(self, t: float, u: np.ndarray) -> np.ndarray:
        """df/du at (t, u), shape (dim, dim), as the kernel's tangent vectors see it: the system's ``jac``, or
        for a system without one central differences of ``rhs`` with the step eps^(1/3) max(1, |u_j|) per
        column (nldyn/_kernels/header.py; relative error about eps^(2/3) = 4e-11 for a smooth f)."""
        J = np.empty((self.system.dim, self.system.dim))
        self.kernels.jacobian(float(t), np.ascontiguousarray(u, dtype=np.float64), self.params.kernel, self._ebuf, J)
        return J

    def derivative(self, t: float, u: np.ndarray) -> np.ndarray:
        """f(t, u), shape (dim,), evaluated directly (no table)."""
        du = np.empty(self.system.dim)
        self.kernels.evaluate(float(t), np.ascontiguousarray(u, dtype=np.float64), self.params.kernel, self._ebuf, du)
        return du


@contextmanager
def compiling(system: ForcedSystem):
    """Turn a numba compilation failure of the system's functions into an InputError naming the system."""
    try:
        yield
    except NumbaError as exc:
        skip = ("During:", "Failed in ", "File ", "^", "<")
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip() and not ln.strip().startswith(skip)]
        detail = "; ".join(lines[:3])
        raise InputError(f"system {system.name!r}: its numba functions (rhs, jac, excitation, switches) failed to "
                         f"compile into the RK4 kernel: {detail}") from None

