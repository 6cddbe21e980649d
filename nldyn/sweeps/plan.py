"""What a sweep computes: the grid, the continuation chains through it, and the work for one point.

A sweep is a list of *chains*. A chain is an ordered list of grid points; with continuation each point
starts from the previous point's final state, so a chain runs point after point, while different chains
(directions, initial conditions, rows of a 2-D map) are independent. Without continuation every point is
a chain of one. The global point index (chain after chain) names each result row and checkpoint file.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._inputs import real_array
from ..errors import InputError
from ..numerics import Numerics
from ..params import ParamVector
from ..protocol import analysis_fingerprint, analysis_name, result_type
from ..results import PointResult
from ..settings import RunSettings
from ..system import ForcedSystem
from .axes import Axis

DIRECTIONS = ("up", "down", "both")
SEEDINGS = ("continue", "fixed")


@dataclass(frozen=True)
class PointTask:
    """One grid point of one chain. ``values`` maps the swept parameter names to their values here;
    ``direction`` is "up", "down" or "fixed"; ``ic`` the index of the chain's initial condition."""

    index: int
    chain: int
    position: int
    values: tuple[tuple[str, float], ...]
    direction: str
    ic: int


@dataclass(frozen=True)
class SweepSpec:
    """Everything that determines a sweep's results (and therefore its checkpoint fingerprint)."""

    system: ForcedSystem
    base: ParamVector
    axes: tuple[Axis, ...]
    direction: str
    seeding: str
    initial_states: np.ndarray  # (n_ic, dim)
    settings: RunSettings  # shared by every point; u0 is each point's seed
    analysis: Callable
    coordinate: int = 0  # the state component the table's amplitude and the diagrams show (not a result input)

    @property
    def numerics(self) -> Numerics:
        return self.settings.numerics

    @property
    def result_type(self) -> type[PointResult]:
        return result_type(self.analysis)

    def chains(self) -> list[list[PointTask]]:
        """The chains in a fixed order: for each value of the second axis (2-D maps), each direction,
        each initial condition. Continuation runs along the first axis."""
        first = self.axes[0].values
        outer = [()] if len(self.axes) == 1 else [((self.axes[1].name, v),) for v in self.axes[1].values]
        name = self.axes[0].name
        chains: list[list[tuple]] = []
        if self.seeding == "fixed":
            for fixed in outer:
                for v in first:
                    for ic in range(len(self.initial_states)):
                        chains.append([(((name, v),) + fixed, "fixed", ic)])
        else:
            directions = ("up", "down") if self.direction == "both" else (self.direction,)
            for fixed in outer:
                for d in directions:
                    order = first if d == "up" else first[::-1]
                    for ic in range(len(self.initial_states)):
                        chains.append([(((name, v),) + fixed, d, ic) for v in order])
        tasks, index = [], 0
        for c, chain in enumerate(chains):
            row = []
            for pos, (values, d, ic) in enumerate(chain):
                row.append(PointTask(index, c, pos, values, d, ic))
                index += 1
            tasks.append(row)
        return tasks

    def fingerprint(self) -> dict:
        """A JSON-able description of every input that changes a result (floats exactly, via repr)."""
        return {
            "system": self.system.name,
            "system_description": self.system.description,
            "params": {k: repr(float(v)) for k, v in self.base.items()},
            "axes": [{"name": a.name, "values": [repr(v) for v in a.values]} for a in self.axes],
            "direction": self.direction,
            "seeding": self.seeding,
            "initial_states": [[repr(float(x)) for x in u] for u in self.initial_states],
            "settings": self.settings.fingerprint(self.system.autonomous),
            "analysis": analysis_fingerprint(self.analysis),
        }

    def digest(self) -> str:
        text = json.dumps(self.fingerprint(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:20]


MAX_INITIAL_CONDITIONS = 100_000
"""The most initial conditions a sweep draws or takes (each is a chain of points)."""


def _box(box, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high), each (dim,), of an ``ic_box``, or an InputError naming it."""
    allowed = f"ic_box = {box!r:.60}; allowed: (low, high), each a number or {dim} numbers, finite, low <= high"
    try:
        low, high = box
        low, high = (np.broadcast_to(real_array("ic_box", b, allowed), (dim,)) for b in (low, high))
    except (TypeError, ValueError):
        raise InputError(allowed) from None
    if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high)) and np.all(low <= high)):
        raise InputError(allowed)
    return low, high


def initial_states(system: ForcedSystem, initial_conditions, box, seed: int) -> np.ndarray:
    """The chains' initial states, (n_ic, dim).

    ``initial_conditions``: None (the system's initial state), an integer n >= 1 (the system's initial
    state plus n - 1 states drawn uniformly from ``box`` = (low, high), each (dim,), with a generator
    seeded by ``seed``), or an array (n, dim) of states.
    """
    u0 = np.asarray(system.initial_state, dtype=float)
    if initial_conditions is None:
        return u0[None, :].copy()
    if isinstance(initial_conditions, (int, np.integer)) and not isinstance(initial_conditions, bool):
        n = int(initial_conditions)
        if not 1 <= n <= MAX_INITIAL_CONDITIONS:
            raise InputError(f"initial_conditions = {n}; allowed: an integer in [1, {MAX_INITIAL_CONDITIONS}] or an "
                             f"array (n, {system.dim})")
        if box is None:
            span = np.maximum(1.0, np.abs(u0))
            low, high = u0 - span, u0 + span
        else:
            low, high = _box(box, system.dim)
        rng = np.random.default_rng(seed)
        drawn = rng.uniform(low, high, size=(n - 1, system.dim))
        return np.vstack([u0[None, :], drawn])
    arr = real_array("initial_conditions", initial_conditions,
                     f"None, an integer >= 1 or an array (n, {system.dim}) of real numbers", ndmin=2)
    if arr.ndim != 2 or arr.shape[1] != system.dim or arr.shape[0] < 1 or not np.all(np.isfinite(arr)):
        raise InputError(f"initial_conditions has shape {arr.shape}; allowed: finite values, shape (n, "
                         f"{system.dim})")
    return arr


def run_point(analysis: Callable, system: ForcedSystem, params: ParamVector, settings: RunSettings) -> PointResult:
    """``analysis(system, params, settings=settings)``, checked against the protocol (docs/architecture.md).
    Runs in worker processes: it must not touch the disk."""
    result = analysis(system, params, settings=settings)
    expected = result_type(analysis)
    if not isinstance(result, expected):
        raise InputError(f"analysis {analysis_name(analysis)} returned a {type(result).__name__}; its return "
                         f"annotation promises a {expected.__name__}")
    state = getattr(result, "final_state", None)
    if state is not None and (not isinstance(state, np.ndarray) or state.shape != (system.dim,)):
        raise InputError(f"analysis {analysis_name(analysis)}: its result's final_state must be an array of shape "
                         f"({system.dim},) or None, got {state!r}")
    return result


def point_params(spec: SweepSpec, task: PointTask) -> ParamVector:
    return spec.system.params(spec.base, **dict(task.values))
