"""``nldyn.simulate``: one trajectory of a system, with its stroboscopic samples, as a frozen
:class:`Trajectory`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ._inputs import flag, positive_int
from ._show import Shown, number
from .errors import InputError
from .integrator import Integrator, StepPlan, plan_steps
from .numerics import Numerics
from .params import ParamVector
from .settings import RunSettings, run_settings
from .system import ForcedSystem


@dataclass(frozen=True, repr=False)
class Trajectory(Shown):
    """A simulated trajectory: the recorded states, the stroboscopic samples and how the run ended.

    The result of :func:`simulate` (fixed-step RK4 from ``u0``, nothing discarded). ``to_frame`` gives
    the recorded states as a table and :meth:`section_frame` the samples; ``nldyn simulate`` writes them as
    CSV. A run that diverges is returned with its ``status``, never raised. A frozen dataclass; its ``repr``
    is one line.

    Attributes
    ----------
    system : str
        The name of the system.
    params : ParamVector
        The parameter values of the run.
    state_names : tuple of str
        The names of the state components, shape ``(dim,)`` (the columns of the tables).
    t : ndarray, shape (n,)
        Times of the recorded states, t0 + i h at the recorded steps i: step 0 and every ``record_every``-th
        step (system time unit; the gear models use tau = omega0 t). Empty (n = 0) with ``record=False``.
    u : ndarray, shape (n, dim)
        The recorded states; row 0 is the initial state.
    section_t : ndarray, shape (k,)
        Times of the stroboscopic samples, one after every base section period (every full period for systems
        with one section per period), from the start (nothing is discarded): exactly on RK4 steps, at
        t0 + j T_section, j = 1 .. k (k = periods x sections per period). Empty for an autonomous system
        (its section is a hyperplane: :func:`poincare`, :func:`event_section`).
    section : ndarray, shape (k, dim)
        The states at ``section_t``.
    h : float
        The RK4 step (time unit of the system).
    plan : StepPlan or None
        The time grid of a forced run (``nldyn.integrator.StepPlan``: full period, sections per
        period, steps per section, the rule that set the step); None for an autonomous run.
    status : str
        ``"ok"``, or ``"diverged"`` when a state component left ``numerics.runaway_bound`` in magnitude or
        stopped being finite (the run ends there).
    diverged_at : float or None
        The time the state left the bound; None if the status is "ok".
    region_fractions : dict of str to float
        The fraction of the steps that ended in each named region of the switching surfaces
        (``Switches.region_names``, e.g. the gear models' contact states); empty for a system without
        switches.
    final_state : ndarray, shape (dim,)
        The state where the run ended (after the last step taken: the diverging state if it diverged).
    final_time : float
        The time where the run ended.
    extra_pieces : int
        How many extra pieces RK4 steps were split into at switching surfaces (0 without splitting).
    time_scale : float or None
        Seconds per unit of the system's time (its ``time_scale`` at ``params``; the ``t_s`` column of
        ``to_frame``); None if the system declares none.
    state_units : tuple of str or None
        The system's declared unit of each state component (for axis labels); None if not declared.
    time_unit : str or None
        The system's declared unit of t; None if not declared.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import curve_face_gear, duffing
    >>> traj = nldyn.simulate(duffing(), periods=2, steps_per_period=64)
    >>> traj
    Trajectory('duffing': 129 rows x 2 states, t 0 .. 10.47, h 0.08181, ok)
    >>> traj.t.shape, traj.u.shape, traj.section.shape, traj.status, traj.diverged_at
    ((129,), (129, 2), (2, 2), 'ok', None)
    >>> traj.section_t.round(4).tolist(), round(traj.h * 64, 4)  # the forcing period 2 pi / 1.2
    ([5.236, 10.472], 5.236)
    >>> list(traj.to_frame().columns)
    ['t', 'x', 'v']

    The gear: 9 mesh periods per forcing period, time in tau, seconds in ``t_s``:

    >>> gear = nldyn.simulate(curve_face_gear(), periods=1)
    >>> gear.section.shape, gear.time_unit, gear.state_units, list(gear.to_frame().columns)
    ((9, 2), 'tau', ('um', 'um per unit tau'), ['t', 't_s', 'u', 'v'])
    """

    system: str
    params: ParamVector
    state_names: tuple[str, ...]
    t: np.ndarray
    u: np.ndarray
    section_t: np.ndarray
    section: np.ndarray
    h: float
    plan: StepPlan | None
    status: str
    diverged_at: float | None
    region_fractions: Mapping[str, float]
    final_state: np.ndarray
    final_time: float
    extra_pieces: int
    time_scale: float | None = None
    state_units: tuple[str, ...] | None = None
    time_unit: str | None = None

    def _short(self) -> str:
        span = f"t {number(self.t[0])} .. {number(self.t[-1])}" if self.t.size else "not recorded"
        return (f"Trajectory({self.system!r}: {self.u.shape[0]} rows x {len(self.state_names)} states, {span}, "
                f"h {number(self.h)}, {self.status})")

    def to_frame(self) -> pd.DataFrame:
        """The recorded trajectory: columns ``t``, ``t_s`` (seconds, for systems with a time scale) and
        one per state component."""
        df = pd.DataFrame(self.u, columns=list(self.state_names))
        df.insert(0, "t", self.t)
        if self.time_scale is not None:
            df.insert(1, "t_s", self.t * self.time_scale)
        return df

    def section_frame(self) -> pd.DataFrame:
        """The stroboscopic samples: columns ``t``, ``section`` index and one per state component."""
        df = pd.DataFrame(self.section, columns=list(self.state_names))
        df.insert(0, "t", self.section_t)
        return df


def simulate(
    system: ForcedSystem,
    params: ParamVector | Mapping[str, float] | None = None,
    *,
    settings: RunSettings | None = None,
    periods: int | None = None,
    steps_per_period: int | None = None,
    duration: float | None = None,
    dt: float | None = None,
    u0=None,
    t0: float = 0.0,
    record: bool = True,
    record_every: int | None = None,
    numerics: Numerics | None = None,
) -> Trajectory:
    """Integrate ``system`` with fixed-step RK4 from ``u0``, recording the trajectory.

    Parameters
    ----------
    system : ForcedSystem
        The system.
    params : ParamVector or mapping, optional
        Parameter values (default: the system's defaults).
    settings : RunSettings, optional
        Replaces ``periods``, ``steps_per_period``, ``u0`` and ``numerics``; its transient must be "auto"
        (nothing is discarded here).
    periods : int, optional
        Forced systems: full excitation periods to integrate (default ``numerics.simulate_periods``).
    steps_per_period : int, optional
        Forced systems: RK4 steps per full period (default: the step rule of
        ``nldyn.integrator.plan_steps``).
    duration, dt : float, optional
        Autonomous systems: the time span and the step, in the system's time unit (both required).
    u0 : sequence of float, shape (dim,), optional
        The initial state (default: the system's ``initial_state``).
    t0 : float
        The initial time; step i is at t0 + i h.
    record : bool
        Store the trajectory (False: only the section samples and the final state).
    record_every : int, optional
        Store every N-th step (default: every step, up to ``numerics.execution.max_record_rows`` rows).
    numerics : Numerics, optional
        Every tolerance and threshold (default :data:`nldyn.DEFAULT_NUMERICS`).

    Returns
    -------
    Trajectory
        ``t`` (n,), ``u`` (n, dim), the stroboscopic samples ``section_t``, ``section``, the step ``h``,
        ``status`` ("ok" or "diverged", with ``diverged_at``), ``final_state``; ``to_frame()`` gives the table.
        A run that diverges is returned with its status, never raised.

    Raises
    ------
    InputError
        For an input outside what is allowed above (the message names it), or a request above
        ``numerics.execution.memory_budget_mb``.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> traj = nldyn.simulate(duffing(), periods=2, steps_per_period=64)
    >>> traj.u.shape, traj.status
    ((129, 2), 'ok')
    """
    settings = run_settings(settings, periods=periods, steps_per_period=steps_per_period, u0=u0, numerics=numerics)
    if settings.transient != "auto":
        raise InputError(f"simulate integrates from u0 and discards nothing: settings.transient = "
                         f"{settings.transient!r}; allowed: 'auto' (classify, poincare and lyapunov discard a "
                         "transient)")
    periods, steps_per_period = settings.periods, settings.steps_per_period
    u0, numerics = settings.u0, settings.numerics
    params = system.coerce(params)
    plan, h, n_steps, sample_every = _time_grid(system, params, periods, steps_per_period, duration, dt, numerics,
                                                settings.u0)
    record = flag("record", record)
    if record_every is None:
        record_every = max(1, math.ceil(n_steps / numerics.execution.max_record_rows)) if record else 0
    else:
        record_every = positive_int("record_every", record_every)
    integ = Integrator(system, params, h, plan.steps_per_period if plan else None, t0, numerics)
    cur = integ.cursor(u0)
    start = cur.u.copy()
    chunk = integ.advance_steps(cur, n_steps, sample_every=sample_every, record_every=record_every if record else 0)
    rec_steps = np.concatenate([[0], chunk.record_steps]) if record else np.empty(0, dtype=np.int64)
    rec = np.vstack([start[None, :], chunk.records]) if record else np.empty((0, system.dim))
    return Trajectory(
        system=system.name,
        params=params,
        state_names=system.state_names,
        t=integ.time(rec_steps),
        u=rec,
        section_t=integ.time(chunk.sample_steps),
        section=chunk.samples,
        h=h,
        plan=plan,
        status=chunk.status,
        diverged_at=float(integ.time(cur.i)) if chunk.status != "ok" else None,
        region_fractions=region_fractions(system, chunk.region_counts),
        final_state=cur.u.copy(),
        final_time=float(integ.time(cur.i)),
        extra_pieces=chunk.extra_pieces,
        time_scale=None if system.time_scale is None else float(system.time_scale(params)),
        state_units=system.state_units,
        time_unit=system.time_unit,
    )



def _time_grid(system, params, periods, steps_per_period, duration, dt, numerics, u0=None):
    """(step plan or None, h, steps, sample_every) of a forced run of ``periods`` or an autonomous run of
    ``duration`` with step ``dt``."""
    if system.autonomous:
        if periods is not None or steps_per_period is not None:
            raise InputError(f"system {system.name!r} is autonomous: use duration= and dt=, not periods")
        if dt is None or duration is None:
            raise InputError(f"system {system.name!r} is autonomous: duration= and dt= are required")
        for name, v in (("dt", dt), ("duration", duration)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"{name} = {v!r}; allowed: a positive finite number")
        n_steps = int(round(duration / dt))
        if n_steps < 1:
            raise InputError(f"duration = {duration!r} is shorter than one step dt = {dt!r}")
        return None, float(dt), n_steps, 0
    if duration is not None or dt is not None:
        raise InputError(f"dt and duration are for autonomous systems; {system.name!r} is forced: use periods= and "
                         "steps_per_period=")
    periods = numerics.simulate_periods if periods is None else periods
    plan = plan_steps(system, params, steps_per_period, numerics, u0)
    return plan, plan.h, int(periods) * plan.steps_per_period, plan.steps_per_section

def region_fractions(system: ForcedSystem, counts: np.ndarray) -> dict[str, float]:
    """Map switch sign-pattern step counts to named fractions (empty for systems without switches)."""
    if not system.switches:
        return {}
    total = counts.sum()
    names = system.switches.region_names
    out: dict[str, float] = {}
    for code, c in enumerate(counts):
        name = names.get(code, f"region {code}")
        out[name] = out.get(name, 0.0) + (float(c) / float(total) if total else 0.0)
    return out
