"""The frozen result of a sweep: one row per (grid point, direction, initial condition) plus the section
points of each, for bifurcation diagrams and regime maps."""

from __future__ import annotations

import json
import os
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .._files import atomic, write_parquet, write_text
from .._inputs import choice
from .._show import Shown, number
from ..analysis.deciding.attractors import group_attractors
from ..errors import InputError
from ..numerics import Numerics
from ..params import ParamVector
from ..protocol import analysis_name, shown_name
from ..results import PointResult
from ..settings import RunSettings
from .axes import Axis
from .plan import PointTask, SweepSpec
from .runner import seed_state
from .stored import read_state, write_state


@dataclass(frozen=True, repr=False)
class Sweep(Shown):
    """Results of :func:`nldyn.sweep`: one analysis result per (grid point, direction, initial condition).

    ``to_frame`` gives the table (one row per point, sorted by the swept values), :meth:`section_points`
    the bifurcation-diagram data, :meth:`label_counts` the labels; :meth:`save` writes it and :meth:`load`
    reads it back equal, field by field. The figures of :mod:`nldyn.plot` take it. The points are in task
    order (chain after chain: ``tasks[i]``, ``results[i]``, ``start_states[i]`` and ``seeded_from[i]``
    belong together), not in table order. A frozen dataclass; its ``repr`` is one line.

    Attributes
    ----------
    system : str
        The name of the system.
    state_names : tuple of str
        The names of its state components, shape ``(dim,)`` (they name the ``initial_<name>`` and
        ``final_<name>`` columns).
    params : ParamVector
        The base parameters; at each point the swept ones take the point's values (``tasks[i].values``).
    axes : tuple of Axis
        The swept parameters, one or two (a 2-D regime map): each a ``nldyn.sweeps.axes.Axis`` with ``name``,
        ``values`` (n,) strictly increasing, and ``log`` (logarithmic spacing, for plots).
    direction : str
        "up", "down" or "both" (an up and a down sweep, to expose hysteresis), as asked.
    seeding : str
        "continue" (each point starts from the previous point's final state along the first axis) or
        "fixed" (every point from its initial condition).
    initial_states : ndarray, shape (n_ic, dim)
        The chains' initial conditions.
    settings : RunSettings
        The set-up every point shared (``u0`` None: each point's start is ``start_states[i]``).
    analysis : str
        The name of the analysis run at every point, ``module.qualname`` with a partial's bound arguments
        (default ``"nldyn.analysis.deciding.classify.classify(evidence=False)"``).
    coordinate : int
        The state component whose range is the table's amplitude and whose section points the bifurcation
        diagram shows.
    tasks : tuple of PointTask
        The points, chain after chain: each a ``nldyn.sweeps.plan.PointTask`` with its ``index`` (the
        table's ``index`` column), ``chain``, ``position`` in the chain, ``values`` (swept name, value)
        pairs, ``direction`` ("up", "down" or "fixed") and ``ic`` (the row of ``initial_states``).
    results : tuple of PointResult
        ``results[i]`` is the analysis result of ``tasks[i]`` (a :class:`~nldyn.Classification` by
        default), unchanged.
    start_states : tuple of ndarray
        ``start_states[i]``, shape ``(dim,)``: the state point i started from.
    seeded_from : tuple of str
        Where that state came from: "initial condition", "previous point", or "initial condition (previous
        point diverged)" (a chain restarts after a diverged point).
    attractor : tuple of int or None
        If the result type can compare attractors (``same_attractor``): ``attractor[i]`` numbers the
        distinct attractors found at task i's grid point (0, 1, ...); otherwise None.
    coexisting : tuple of int or None
        ``coexisting[i]``: how many distinct attractors there are at task i's grid point; None as
        ``attractor``.
    hysteresis : tuple of bool or None
        ``hysteresis[i]``: True where the up and the down sweep (same initial condition) end on different
        attractors at task i's grid point; None as ``attractor``.
    meta : dict
        Where and how it ran: ``nldyn_version``, ``seed``, ``where`` (e.g. "serial", "2 local processes"),
        ``wall_time_s``, ``points_computed`` and ``points_from_checkpoint``.
    units : dict of str to str
        The declared unit of each parameter and state component by name (for axis labels; "" if not
        declared).
    time_unit : str
        The declared unit of the system's time; "" if not declared.
    names : tuple of str
        Property: the swept parameter names, in axis order.
    numerics : Numerics
        Property: ``settings.numerics``.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> sw = nldyn.sweep(duffing(), "gamma", [0.1, 0.2], direction="both", transient=20, periods=40,
    ...                  workers=1, progress=False)
    >>> sw
    Sweep('duffing': gamma 0.1 .. 0.2 (2 values), both, 1 initial condition, 4 points; period-1 (1 maximum) x4)
    >>> len(sw.tasks), sw.names, sw.initial_states.shape, sw.seeded_from[:2]
    (4, ('gamma',), (1, 2), ('initial condition', 'previous point'))
    >>> type(sw.results[0]).__name__, sw.coexisting, sw.hysteresis
    ('Classification', (1, 1, 1, 1), (False, False, False, False))
    >>> sw.to_frame()[["gamma", "direction", "label", "hysteresis"]]
       gamma direction                 label  hysteresis
    0    0.1      down  period-1 (1 maximum)       False
    1    0.1        up  period-1 (1 maximum)       False
    2    0.2      down  period-1 (1 maximum)       False
    3    0.2        up  period-1 (1 maximum)       False
    """

    system: str
    state_names: tuple[str, ...]
    params: ParamVector
    axes: tuple[Axis, ...]
    direction: str
    seeding: str
    initial_states: np.ndarray
    settings: RunSettings
    analysis: str
    coordinate: int
    tasks: tuple[PointTask, ...]
    results: tuple[PointResult, ...] = field(repr=False)
    start_states: tuple[np.ndarray, ...] = field(repr=False)
    seeded_from: tuple[str, ...] = field(repr=False)
    attractor: tuple[int, ...] | None = field(repr=False)
    coexisting: tuple[int, ...] | None = field(repr=False)
    hysteresis: tuple[bool, ...] | None = field(repr=False)
    meta: dict = field(repr=False)
    units: dict = field(default_factory=dict, repr=False)
    time_unit: str = field(default="", repr=False)

    def _axes_text(self) -> str:
        return " x ".join(f"{a.name} {number(a.values[0])} .. {number(a.values[-1])} ({a.size} values"
                          f"{', log' if a.log else ''})" for a in self.axes)

    def label_counts(self) -> dict[str, int]:
        """How many points carry each label, most frequent first (results without a label: none)."""
        counts: dict[str, int] = {}
        for r in self.results:
            legend = r.legend()
            if legend is not None:
                counts[legend.label] = counts.get(legend.label, 0) + 1
        return dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))

    def _short(self) -> str:
        labels = self.label_counts()
        top = ", ".join(f"{k} x{v}" for k, v in list(labels.items())[:3]) + (", ..." if len(labels) > 3 else "")
        ics = self.initial_states.shape[0]
        return (f"Sweep({self.system!r}: {self._axes_text()}, {self.direction}, {ics} initial condition"
                f"{'s' if ics != 1 else ''}, {len(self.tasks)} points" + (f"; {top})" if labels else ")"))

    def __str__(self) -> str:
        lines = [f"sweep of {self.system!r} by {shown_name(self.analysis)}: {self._axes_text()}",
                 f"  direction {self.direction}, seeding {self.seeding}, {self.initial_states.shape[0]} initial "
                 f"condition(s), {len(self.tasks)} points"]
        lines += [f"  {v:>6}  {k}" for k, v in self.label_counts().items()]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        import html

        rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{v}</td></tr>" for k, v in self.label_counts().items())
        return (f"<p><b>sweep of {html.escape(self.system)}</b>: {html.escape(self._axes_text())}; direction "
                f"{self.direction}, {len(self.tasks)} points</p>"
                + (f"<table><tr><th>label</th><th>points</th></tr>{rows}</table>" if rows else ""))

    @classmethod
    def load(cls, folder: str | os.PathLike, stem: str = "sweep", system=None, types=(),
             memory_budget_mb: float | None = None) -> Sweep:
        """The sweep :meth:`save` wrote in ``folder``, equal to it field by field (its frame to the bit).

        Parameters
        ----------
        folder : str or path
            The folder given to :meth:`save` (``nldyn sweep --out``).
        stem : str
            The file stem given to :meth:`save`.
        system : ForcedSystem, optional
            The system the sweep ran (it rebuilds the parameter vectors); default: the shipped model of that
            name, an InputError for a user system.
        types : sequence of type, optional
            Result types of your own that the sweep may hold (its analysis's, ``nldyn.protocol``);
            nldyn's own are always known. The folder names its result type, but never decides what code runs:
            a name that is neither is an InputError.
        memory_budget_mb : float, optional
            The most the arrays read may take (default: ``Numerics().execution.memory_budget_mb``); only the arrays the
            sweep needs are read, and only once their headers show they fit.

        Raises
        ------
        InputError
            A folder without a saved sweep, or one whose files are damaged or not nldyn's (naming the file and
            what is wrong).
        """
        return read_state(folder, stem, system, cls, tuple(types), memory_budget_mb)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    @property
    def numerics(self) -> Numerics:
        return self.settings.numerics

    def to_frame(self) -> pd.DataFrame:
        """One row per (grid point, direction, initial condition), sorted by the swept values (second axis
        first), then direction and initial condition. ``index`` is the point's position in the sweep; the
        result's columns come from its type (:meth:`PointResult.row`)."""
        records = []
        for n, (task, res) in enumerate(zip(self.tasks, self.results)):
            rec = {"index": task.index, **dict(task.values), "direction": task.direction, "ic": task.ic,
                   "chain": task.chain, "step": task.position}
            row = res.row(self.coordinate)
            clash = sorted(set(row) & set(rec))
            if clash:
                raise InputError(f"the result of point {task.index} has the column(s) {clash}, which name a swept "
                                 "parameter or a sweep column; rename them in the analysis' result")
            rec.update(row)
            rec["seeded_from"] = self.seeded_from[n]
            rec.update({f"initial_{s}": float(x) for s, x in zip(self.state_names, self.start_states[n])})
            if self.attractor is not None:
                rec.update(attractor=self.attractor[n], coexisting=self.coexisting[n], hysteresis=self.hysteresis[n])
            final = getattr(res, "final_state", None)
            if final is not None:
                rec.update({f"final_{s}": float(x) for s, x in zip(self.state_names, final)})
            records.append(rec)
        df = pd.DataFrame.from_records(records)
        types = {k: v for k, v in type(self.results[0]).dtypes().items() if k in df} if self.results else {}
        df = df.astype(types)
        keys = list(reversed(self.names)) + ["direction", "ic"]
        return df.sort_values(keys, kind="stable").reset_index(drop=True)

    def section_points(self, coordinate: int | None = None, direction: str | None = None, which: str = "period"):
        """Bifurcation-diagram data, one entry per section point of every result that has them.

        Parameters
        ----------
        coordinate : int, optional
            State component; default the sweep's ``coordinate``.
        direction : {"up", "down", "fixed"}, optional
            Only the points of this direction; default all.
        which : {"period", "base"}
            ``"period"``: the full-period section (``sections``, one point per forcing period); ``"base"``:
            every base section (``base_sections``, e.g. the gear's 9 mesh periods per forcing period).

        Returns
        -------
        values : ndarray, shape (n,)
            The first axis value of each point.
        points : ndarray, shape (n,)
            The section coordinate.
        labels : ndarray of object, shape (n,)
            The label of the result each point belongs to.
        """
        which = choice("which", which, ("period", "base"))
        field = "sections" if which == "period" else "base_sections"
        k = self.coordinate if coordinate is None else coordinate
        xs, ys, labels = [], [], []
        for task, res in zip(self.tasks, self.results):
            if direction is not None and task.direction != direction:
                continue
            sec = np.asarray(getattr(res, field, np.empty((0, 0))))
            if sec.size == 0:
                continue
            xs.append(np.full(sec.shape[0], task.values[0][1]))
            ys.append(sec[:, k])
            legend = res.legend()
            labels.append(np.full(sec.shape[0], "" if legend is None else legend.label, dtype=object))
        if not xs:
            return np.empty(0), np.empty(0), np.empty(0, dtype=object)
        return np.concatenate(xs), np.concatenate(ys), np.concatenate(labels)

    def metadata(self) -> dict:
        """Everything needed to rerun the sweep: full parameter set, axes, numerics, version, seed."""
        return {
            "system": self.system,
            "params": dict(self.params.items()),
            "axes": [{"name": a.name, "values": list(a.values), "log": a.log} for a in self.axes],
            "direction": self.direction,
            "seeding": self.seeding,
            "initial_states": self.initial_states.tolist(),
            "coordinate": self.coordinate,
            "analysis": self.analysis,
            "settings": {k: v for k, v in vars(self.settings).items() if k != "numerics"},
            "numerics": self.numerics.as_dict(),
            "units": dict(self.units),
            "time_unit": self.time_unit,
            **self.meta,
        }

    def save(self, folder: str | os.PathLike, stem: str = "sweep", parquet: bool | None = None) -> list[Path]:
        """Write ``<stem>.csv``, ``<stem>.json`` (metadata), ``<stem>_sections.npz`` (section points per row
        index), ``<stem>_state.json`` / ``<stem>_state.npz`` (the whole sweep, which :meth:`load` reads back) and
        ``<stem>.parquet`` (the CSV's table: ``parquet=None`` if pyarrow is installed, ``True`` always, with one
        note per process if pyarrow is missing, ``False`` never). Returns the paths written."""
        if not isinstance(parquet, (bool, type(None))):
            raise InputError(f"parquet = {parquet!r}; allowed: None (if pyarrow is installed), True or False")

        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        df = self.to_frame()
        paths = [folder / f"{stem}.csv", folder / f"{stem}.json", folder / f"{stem}_sections.npz"]
        paths += write_state(self, folder, stem)
        with atomic(paths[0]) as tmp:
            df.to_csv(tmp, index=False, float_format="%.17g")
        write_text(paths[1], json.dumps(self.metadata(), indent=1, default=str))
        with atomic(paths[2]) as tmp:
            np.savez_compressed(tmp, **{f"point_{t.index}": np.asarray(getattr(r, "sections", np.empty((0, 0))))
                                        for t, r in zip(self.tasks, self.results)})
        table = folder / f"{stem}.parquet"
        return paths + [table] if write_parquet(df, table, parquet) else paths


def build_sweep(spec: SweepSpec, tasks: list[PointTask], results: dict[int, PointResult], meta: dict) -> Sweep:
    """Assemble the result: the seeds of every point, and, where the result type can compare attractors,
    the responses at each grid point grouped into attractors and hysteresis marked."""
    chains: dict[int, list[PointTask]] = defaultdict(list)
    for t in tasks:
        chains[t.chain].append(t)
    seeds = {t.index: seed_state(spec, chains[t.chain], t.position, results) for t in tasks}
    ordered = [results[t.index] for t in tasks]
    grouped = hasattr(spec.result_type, "same_attractor")
    attractor, coexisting, hysteresis = (_attractors(spec, tasks, ordered) if grouped else (None, None, None))
    return Sweep(
        system=spec.system.name, state_names=tuple(spec.system.state_names), params=spec.base, axes=spec.axes,
        direction=spec.direction, seeding=spec.seeding, initial_states=spec.initial_states, settings=spec.settings,
        analysis=analysis_name(spec.analysis), coordinate=spec.coordinate, tasks=tuple(tasks),
        results=tuple(ordered), start_states=tuple(np.asarray(seeds[t.index][0], dtype=float) for t in tasks),
        seeded_from=tuple(seeds[t.index][1] for t in tasks), attractor=attractor, coexisting=coexisting,
        hysteresis=hysteresis, meta=meta, units=system_units(spec.system),
        time_unit=spec.system.time_unit or "",
    )


def system_units(system) -> dict[str, str]:
    """The declared unit of every parameter and state component of ``system``, by name."""
    units = {p.name: p.unit for p in system.parameters}
    units.update(zip(system.state_names, system.state_units or ("",) * system.dim))
    return units


def _attractors(spec: SweepSpec, tasks: list[PointTask], results: list[PointResult]):
    at_point: dict[tuple, list[int]] = defaultdict(list)
    for n, t in enumerate(tasks):
        at_point[t.values].append(n)
    attractor = [0] * len(tasks)
    coexisting = [1] * len(tasks)
    hysteresis = [False] * len(tasks)
    for idx in at_point.values():
        ids = group_attractors([results[i] for i in idx], spec.numerics)
        by_ic: dict[int, dict[str, int]] = defaultdict(dict)
        for i, a in zip(idx, ids):
            attractor[i], coexisting[i] = a, len(set(ids))
            by_ic[tasks[i].ic][tasks[i].direction] = a
        for i in idx:
            d = by_ic[tasks[i].ic]
            hysteresis[i] = "up" in d and "down" in d and d["up"] != d["down"]
    return tuple(attractor), tuple(coexisting), tuple(hysteresis)
