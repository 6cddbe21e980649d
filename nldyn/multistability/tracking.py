"""Tracking starts until an attractor of the catalogue captures them: the early stop of a basin computation.

A start is iterated on the map (stroboscopic, return or discrete: ``make_run``) from step 0, a few map steps per
kernel call. It is labelled with attractor *a* as soon as ``a.needed`` consecutive section points lie within
``a.radius`` of *a*'s points (nldyn/multistability/catalogue.py), "diverged" if its run diverges, and left undecided
(label -2 here, to be classified in full) after ``numerics.basin_max_periods`` map steps. A start's result depends
only on the start and the catalogue, never on the block it ran in or on the other starts, so a basin grid is the
same to the bit however its blocks were spread over processes, resumed or run in lanes.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..analysis.running.engine import make_run
from ..results import PointResult
from .catalogue import DIVERGED, UNDECIDED, Catalogue

FIRST_CHUNK = 4
"""Map steps in a start's first kernel call; each later call doubles it up to LAST_CHUNK (most starts near an
attractor are captured within a few steps; far ones take longer). Only the calls change, not the result."""
LAST_CHUNK = 32


@dataclass(frozen=True, repr=False)
class Tracked(PointResult):
    """What tracking one block of n starts gave (a checkpoint record).

    ``labels`` (n,): attractor id, -1 diverged, -2 not captured within ``basin_max_periods`` map steps;
    ``steps`` (n,): map steps until that was decided; ``final`` (n, dim): the state when its tracking stopped (at
    the end of the kernel call that decided it; where an undecided start's next round goes on from).
    """

    labels: np.ndarray
    steps: np.ndarray
    final: np.ndarray

    def __post_init__(self):  # a checkpoint gives arrays back as floats (nldyn.results.decode)
        object.__setattr__(self, "labels", np.asarray(self.labels).astype(np.int64))
        object.__setattr__(self, "steps", np.asarray(self.steps).astype(np.int64))

    def _short(self) -> str:
        return f"Tracked({self.labels.size} starts)"


def track(run, catalogue: Catalogue, max_steps: int) -> tuple[int, int]:
    """Iterate ``run`` (a map at step 0 of its start) until the catalogue captures it: (label, map steps)."""
    streak_id, streak, done, chunk = -1, 0, 0, FIRST_CHUNK
    while done < max_steps:
        k = min(chunk, max_steps - done)
        points = run.advance_periods(k)
        for j, a in enumerate(catalogue.which(points)):
            streak = streak + 1 if a == streak_id else 1
            streak_id = a
            if a >= 0 and streak >= catalogue.needed[a]:
                return int(a), done + j + 1
        if run.status != "ok":
            return DIVERGED, done + len(points)
        if len(points) < k:  # a flow that stopped returning to its section (an equilibrium, say)
            return UNDECIDED, done + len(points)
        done += k
        chunk = min(2 * chunk, LAST_CHUNK)
    return UNDECIDED, done


def track_block(system, params, settings, catalogue: Catalogue, starts: np.ndarray, lanes: bool = False) -> Tracked:
    """Track every start of ``starts`` (n, dim) with ``catalogue`` for at most ``numerics.basin_max_periods`` map
    steps each. One map (its step plan, integrator and excitation table) serves the whole block; ``lanes`` runs the
    starts side by side in the SIMD kernel's lanes (nldyn/lanes.py), with the same bits."""
    base = make_run(system, params, settings.replace(u0=starts[0]))
    max_steps = settings.numerics.basin_max_periods
    finals = np.empty_like(starts, dtype=float)

    def one(k: int) -> tuple[int, int]:
        run = copy.copy(base)  # shares the plan and the integrator, owns its cursor
        run.restart(starts[k])
        label, steps = track(run, catalogue, max_steps)
        finals[k] = run.cursor.u
        return label, steps

    if lanes and len(starts) > 1:
        from ..lanes import run_in_lanes

        results, errors = run_in_lanes([partial(one, k) for k in range(len(starts))])
        for err in errors:
            if err is not None:
                raise err
    else:
        results = [one(k) for k in range(len(starts))]
    labels = np.array([r[0] for r in results], dtype=np.int64)
    steps = np.array([r[1] for r in results], dtype=np.int64)
    return Tracked(labels, steps, finals)
