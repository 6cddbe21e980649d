"""``nldyn.analysis.deciding.study``: a classification together with the trajectory it was read from.

A figure of a response (the start-up from rest, the steady response, the phase portrait) and its
classification need the same integration. :func:`study` runs it once: the classification's run records
its own trajectory as it goes (:class:`~nldyn.analysis.running.engine.Recorder`), so nothing is integrated twice.
It is an analysis in the sense of ``nldyn.protocol``, so a sweep can run it at every point.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ...params import ParamVector
from ...results import PointResult, column
from ...settings import RunSettings, run_settings
from ...system import ForcedSystem
from ...trajectory import Trajectory, region_fractions
from ..running.engine import Run
from ..running.transient import settling_time
from ..signals.periodicity import extent_scale
from .classification import Classification
from .classify import _classify, verified
from .regimes import DEFAULT_RULES


@dataclass(frozen=True, repr=False)
class Study(PointResult):
    """``classification`` of a response and the ``trajectory`` it was read from (from the initial state
    through the transient and the measuring window; not stored in checkpoints), with ``settling_time``:
    the time from the start after which every base-section sample stays within ``attractor_match_tol`` x
    size of the final periodic orbit (NaN if the response is not periodic or never settles)."""

    classification: Classification
    settling_time: float
    trajectory: Trajectory | None = column(shown=False, stored=False, default=None)

    @property
    def final_state(self) -> np.ndarray:
        return self.classification.final_state

    @property
    def sections(self) -> np.ndarray:
        return self.classification.sections

    @property
    def label(self) -> str:
        return self.classification.label

    def same_attractor(self, other: Study, numerics) -> bool:
        return self.classification.same_attractor(other.classification, numerics)


def study(system: ForcedSystem, params: ParamVector | Mapping | None = None, *, settings: RunSettings | None = None,
          verify: bool = False, **keywords) -> Study:
    """Classify the point (as :func:`nldyn.classify`, with ``settings`` or its keywords; ``verify``: also
    with h/2 and twice the transient) and keep the trajectory of the classified run (every k-th step, k a
    power of 2 chosen to keep at most ``numerics.execution.max_record_rows`` states, and every base section)."""
    settings = run_settings(settings, **keywords)
    run = Run(system, params, settings, record=True)
    c = _classify(run, DEFAULT_RULES)
    if verify:
        c = verified(system, params, settings, DEFAULT_RULES, c)
    traj = _trajectory(run)
    return Study(c, _settling(system, run, c, traj), traj)


def _trajectory(run: Run) -> Trajectory:
    system, integ, rec = run.system, run.integ, run.recorder
    steps, states, section_steps, sections = rec.record()
    return Trajectory(
        system=system.name, params=run.params, state_names=system.state_names, t=integ.time(steps), u=states,
        section_t=integ.time(section_steps), section=sections, h=run.plan.h, plan=run.plan, status=run.status,
        diverged_at=run.stopped_at if run.status == "diverged" else None,
        region_fractions=region_fractions(system, rec.region_counts) if rec.region_counts is not None else {},
        final_state=run.cursor.u.copy(), final_time=float(integ.time(run.cursor.i)), extra_pieces=rec.extra_pieces,
        time_scale=None if system.time_scale is None else float(system.time_scale(run.params)),
    )


def _settling(system: ForcedSystem, run: Run, c: Classification, traj: Trajectory) -> float:
    if c.period is None or traj.section.shape[0] == 0:
        return float("nan")
    orbit = traj.section[-c.period * run.plan.sections:]
    tol = run.numerics.attractor_match_tol * extent_scale(c.extent, c.angles, run.numerics.size_resolution)
    return settling_time(traj.section_t, traj.section, orbit, tol, c.angles)
