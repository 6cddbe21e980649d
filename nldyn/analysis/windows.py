"""What the transient and the measuring window of a run gave: the records both kinds of run (the stroboscopic
:class:`~nldyn.analysis.engine.Run` of a forced system, the return-map :class:`~nldyn.analysis.flow.FlowRun` of a
flow) return to every analyser."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Transient:
    """How the transient was handled: ``periods`` full periods discarded (``time`` in the system's unit);
    ``mode`` ``"fixed"`` or ``"auto"``; ``outcome`` one of ``"fixed"``, ``"periodic"`` (the section
    repeats), ``"stationary"`` (stopped approaching a periodic orbit), ``"cap reached"``, ``"diverged"``, or
    ``"extended"`` (classify found the measured section still converging and continued the transient:
    ``nldyn.analysis.convergence``)."""

    periods: int
    time: float
    mode: str
    outcome: str


@dataclass(frozen=True)
class Window:
    """The measuring window.

    ``sections`` (n_base, dim): one sample per base section (``sections_per_period`` per full period);
    ``full`` (n_full, dim): one per full period; ``tangent_log`` (blocks,) and ``twin_log`` (blocks,): log
    growth per renormalisation block of ``block_time``; ``region_counts``: steps per switch sign pattern;
    ``extent`` (2, dim): minimum and maximum of each state component over every step of the window.
    """

    sections: np.ndarray
    section_t: np.ndarray
    full: np.ndarray
    tangent_log: np.ndarray
    twin_log: np.ndarray
    block_time: float
    region_counts: np.ndarray
    extent: np.ndarray
    status: str
    stopped_at: float | None
    final_state: np.ndarray
    final_time: float
