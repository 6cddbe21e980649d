"""Scoring readings: one fixed-seeding sweep per reading over the union of the named grids, scored by the
target on each grid.

A *target* is any callable ``target(frame) -> float | Mapping`` that scores one sweep frame (the rows of
one grid, as :meth:`nldyn.Sweep.to_frame` gives them): a number, or a mapping with the entry ``"score"``
and any other named numbers (per-range scores, boundaries), which are kept as columns. Higher is better.
The score of a reading is the mean of its grids' scores.

A grid is an array of the calibrated parameter's values, or a :class:`Probe`: a sweep of any parameter at
given values of others, with its own analysis and target (a published figure's claims at a few points, next
to a table over a grid).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._files import MALFORMED, reason
from .._inputs import is_number, shown
from ..analysis.deciding.classification import Classification
from ..analysis.deciding.classify import classify
from ..analysis.deciding.study import Study, study
from ..errors import InputError
from ..numerics import Numerics
from ..params import ParamVector
from ..protocol import analysis_name
from ..results import decode
from ..settings import RunSettings
from ..sweeps.api import make_spec
from ..sweeps.axes import make_axis
from ..sweeps.result import build_sweep
from ..sweeps.runner import Job, prepare_kernels, run_jobs
from ..system import ForcedSystem


def compact_classify(system: ForcedSystem, params: ParamVector, *, settings: RunSettings) -> Classification:
    """:func:`nldyn.classify` without the section points (full-period and base) and the evidence: a calibration
    scores table rows only, and with fixed seeding (one response per grid point) no attractor grouping needs the
    sections.
    An analysis in the sense of ``nldyn.protocol``."""
    return _without_sections(classify(system, params, settings=settings, evidence=False))


def _without_sections(c: Classification) -> Classification:
    """``c`` without its section points (full-period and base) and its evidence."""
    empty = np.empty((0, c.final_state.shape[0]))
    return dataclasses.replace(c, sections=empty, base_sections=empty, evidence=None)


def compact_study(system: ForcedSystem, params: ParamVector, *, settings: RunSettings) -> Study:
    """``nldyn.study`` from the point's initial state (its ``settling_time`` from there), without the
    trajectory, the section points and the evidence: what a :class:`Probe` of a start-up needs.
    An analysis in the sense of ``nldyn.protocol``."""
    st = study(system, params, settings=settings)
    return Study(_without_sections(st.classification), st.settling_time)


@dataclass(frozen=True)
class Probe:
    """A grid of a calibration that is not a grid of the calibrated parameter: ``param`` swept over ``values``
    with ``params`` fixed on top of each reading (e.g. the backlash at Omega = 0.8), each point analysed by
    ``analyse`` from the default initial state (fixed seeding) and the frame scored by ``target`` (default:
    the calibration's own target).

    Parameters
    ----------
    param : str
        The parameter swept by this grid.
    values : sequence of float
        Its values, shape (n,).
    params : mapping, optional
        Parameters fixed at these values for every reading (a reading may not override them).
    analyse : callable
        An analysis (``nldyn.protocol``); ``compact_classify`` by default, :func:`compact_study`
        for claims about the start-up (``settling_time``).
    target : callable, optional
        Scores the probe's frame as a calibration target does.
    """

    param: str
    values: tuple
    params: Mapping = field(default_factory=dict)
    analyse: Callable = compact_classify
    target: Callable | None = None

    def describe(self) -> dict:
        """The probe as a calibration's fingerprint records it (values to 9 significant digits)."""
        return {"param": self.param, "values": [f"{float(x):.9g}" for x in self.values],
                "params": {k: repr(float(v)) for k, v in sorted(self.params.items())},
                "analyse": analysis_name(self.analyse),
                "target": None if self.target is None else getattr(self.target, "__qualname__", repr(self.target))}


def _checked_probe(system: ForcedSystem, probe: Probe) -> Probe:
    if probe.target is not None and not callable(probe.target):
        raise InputError(f"probe target = {probe.target!r}; allowed: a callable that scores a sweep frame")
    for k, v in probe.params.items():
        system.parameter(k).check(v)
    return dataclasses.replace(probe, values=tuple(float(x) for x in make_axis(system, probe.param,
                                                                                probe.values).array()),
                               params=dict(probe.params))


def make_grids(system: ForcedSystem, param: str, values, what: str = "values") -> dict[str, np.ndarray | Probe]:
    """``values`` (an array, or a mapping name -> array or :class:`Probe`) as named grids, each validated like a
    sweep axis."""
    grids = dict(values) if isinstance(values, Mapping) else {"grid": values}
    if not grids:
        raise InputError(f"{what} is an empty mapping; allowed: an array of {param} values or a mapping name -> array")
    if all(isinstance(v, Probe) for v in grids.values()):
        raise InputError(f"{what} holds probes only; allowed: at least one array of {param} values beside them")
    out = {}
    for name, v in grids.items():
        if not isinstance(name, str) or not name or "[" in name or "]" in name:
            raise InputError(f"{what} key {name!r}; allowed: a non-empty string naming the grid, without brackets")
        try:
            out[name] = _checked_probe(system, v) if isinstance(v, Probe) else make_axis(system, param, v).array()
        except InputError as exc:
            raise InputError(f"{what} {name!r}: {exc}") from None
    return out


def probe_conflicts(grids: Mapping, names) -> list[str]:
    """The readings' parameter ``names`` that a probe of ``grids`` sweeps or fixes (a reading may not change them)."""
    return sorted({n for g in grids.values() if isinstance(g, Probe) for n in names
                   if n == g.param or n in g.params})


def target_result(target: Callable, frame: pd.DataFrame, grid: str) -> dict[str, float]:
    """The target's verdict on one grid's frame as a dict with a finite-or-NaN float ``score``."""
    try:
        out = target(frame.copy())  # a target that edits its frame cannot change the stored one
    except Exception as exc:  # noqa: BLE001 - a user callable: name it and what it raised
        raise InputError(f"target {getattr(target, '__name__', target)!r} raised {type(exc).__name__} on grid "
                         f"{grid!r}: {exc}") from None
    if isinstance(out, Mapping):
        if "score" not in out:
            raise InputError(f"target returned a mapping without 'score' (keys: {', '.join(map(str, out))})")
        items = dict(out)
    else:
        items = {"score": out}
    clean = {}
    for k, v in items.items():
        if not isinstance(k, str) or "[" in k or "]" in k:
            raise InputError(f"target returned the key {k!r}; allowed: strings without brackets")
        if not is_number(v):
            raise InputError(f"target returned {k!r} = {shown(v)}; allowed: real numbers")
        try:
            clean[k] = float(v)
        except OverflowError:
            raise InputError(f"target returned {k!r} = {shown(v)}, too large for a float") from None
    return clean


@dataclass
class Evaluator:
    """Scores readings of ``system`` (overrides on top of ``base``) on ``grids`` of ``param``, through one
    executor, reusing and appending to ``journal`` (or nothing)."""

    system: ForcedSystem
    param: str
    base: ParamVector
    target: Callable
    grids: dict[str, np.ndarray]
    numerics: Numerics
    options: dict
    executor: object
    journal: object = None
    progress: bool = True
    compiled: bool = False
    computed: int = 0
    """Points computed by this evaluator (the others came from the journal)."""
    reused: int = 0
    """Points taken from the journal."""

    def evaluate(self, readings: list[dict], desc: str) -> tuple[list[dict], list[dict]]:
        """One result per reading (``score``, per-grid target entries ``"<name> [<grid>]"``, ``labels``,
        ``status``) and its frames by grid name (empty for an invalid reading)."""
        union = np.unique(np.concatenate([g for g in self.grids.values() if not isinstance(g, Probe)]))
        sweeps = {None: (self.param, union, {}, compact_classify)}  # None: the union of the parameter's grids
        sweeps.update({name: (g.param, np.asarray(g.values), g.params, g.analyse)
                       for name, g in self.grids.items() if isinstance(g, Probe)})
        jobs, where, results = [], [], [None] * len(readings)
        for n, reading in enumerate(readings):
            try:
                specs = {key: make_spec(self.system, swept, values, param2=None, values2=None,
                                        params=self.system.params(self.base, **reading, **fixed), direction="up",
                                        seeding="fixed", initial_conditions=None, ic_box=None,
                                        settings=RunSettings(numerics=self.numerics, **self.options), analyse=analyse)
                         for key, (swept, values, fixed, analyse) in sweeps.items()}
            except InputError as exc:
                results[n] = ({"score": math.nan, "status": f"invalid: {exc}"}, {})
                continue
            for key, spec in specs.items():
                jobs.append(Job(spec, spec.chains()))
                where.append((n, key))
        if jobs:
            self._run(jobs, where, results, desc)
        return [r[0] for r in results], [r[1] for r in results]

    def _decode(self, digest: str, index: int, record, result_type: type):
        """A journal's stored point as a ``result_type``; an InputError naming the line if it is not one."""
        try:
            return decode(result_type, *record, self.system)
        except MALFORMED as exc:
            raise InputError(f"checkpoint file {self.journal.where(digest, index)} holds a point that is not a "
                             f"result of this calibration ({reason(exc)}); delete the folder to start again") from None

    def _run(self, jobs: list[Job], where: list[tuple], results: list, desc: str) -> None:
        digests = [j.spec.digest() for j in jobs]
        stored = self.journal.done if self.journal is not None else {}
        done = [{i: self._decode(d, i, record, job.spec.result_type) for i, record in stored.get(d, {}).items()
                 if i < job.size} for d, job in zip(digests, jobs)]
        self.reused += sum(len(d) for d in done)
        self.computed += sum(j.size - len(d) for d, j in zip(done, jobs))
        if not self.compiled and any(len(d) < j.size for d, j in zip(done, jobs)):
            prepare_kernels(jobs[0], self.executor.workers)  # before the pool forks; workers inherit them
            self.compiled = True
        record = None
        if self.journal is not None:
            def record(j, task, res):
                self.journal.append(digests[j], task.index, res)
        points = run_jobs(jobs, done, self.executor, record, self.progress, desc)
        frames: dict[int, dict] = {}
        for job, (n, key), pts in zip(jobs, where, points):
            tasks = [t for chain in job.chains for t in chain]
            frames.setdefault(n, {})[key] = build_sweep(job.spec, tasks, pts, {}).to_frame()
        for n, by_key in frames.items():
            results[n] = self._score(by_key)

    def _score(self, sweeps: dict) -> tuple[dict, dict]:
        """The row and the frames by grid name of one reading, from its sweep frames (key None: the union of the
        parameter's grids; a probe's name: its own)."""
        row: dict = {}
        frames, scores = {}, []
        for name, grid in self.grids.items():
            if isinstance(grid, Probe):
                sub, target = sweeps[name], grid.target or self.target
            else:
                sub, target = sweeps[None][sweeps[None][self.param].isin(grid)].reset_index(drop=True), self.target
            frames[name] = sub
            verdict = target_result(target, sub, name)
            scores.append(verdict["score"])
            row.update({f"{k} [{name}]": v for k, v in verdict.items()})
        row = {"score": float(np.mean(scores)) if all(math.isfinite(s) for s in scores) else math.nan, **row}
        counts = sweeps[None]["label"].value_counts()
        row["labels"] = ", ".join(f"{k} {v}" for k, v in counts.items())
        row["status"] = "ok"
        return row, frames
