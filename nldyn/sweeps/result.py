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

from ..analysis.attractors import group_attractors
from ..numerics import Numerics
from ..system import ParamVector
from .axes import Axis
from .plan import PointTask, SweepSpec


@dataclass(frozen=True)
class Sweep:
    """Results of :func:`nldyn.sweep`.

    ``points[i]`` is the result of ``tasks[i]``: ``row`` (scalar results), ``sections`` (n_full, dim)
    full-period section points of the measuring window, ``extent`` (2, dim), ``final_state`` (dim,).
    ``attractor[i]`` numbers the distinct attractors found at task i's grid point (0, 1, ...);
    ``coexisting[i]`` is how many there are there; ``hysteresis[i]`` is True where the up and the down
    sweep (same initial condition) end on different attractors. ``meta``: version, timing, where it ran.
    """

    system: str
    state_names: tuple[str, ...]
    params: ParamVector
    axes: tuple[Axis, ...]
    direction: str
    seeding: str
    initial_states: np.ndarray
    numerics: Numerics
    coordinate: int
    tasks: tuple[PointTask, ...]
    points: tuple[dict, ...] = field(repr=False)
    attractor: tuple[int, ...] = field(repr=False)
    coexisting: tuple[int, ...] = field(repr=False)
    hysteresis: tuple[bool, ...] = field(repr=False)
    meta: dict = field(repr=False)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    def to_frame(self) -> pd.DataFrame:
        """One row per (grid point, direction, initial condition), sorted by the swept values (second axis
        first), then direction and initial condition. ``index`` is the point's position in the sweep."""
        records = []
        for task, pt, a, n, h in zip(self.tasks, self.points, self.attractor, self.coexisting, self.hysteresis):
            rec = {"index": task.index, **dict(task.values), "direction": task.direction, "ic": task.ic,
                   "chain": task.chain, "step": task.position}  # fmt: skip
            rec.update(pt["row"])
            rec.update(attractor=a, coexisting=n, hysteresis=h)
            rec.update({f"final_{s}": float(x) for s, x in zip(self.state_names, pt["final_state"])})
            records.append(rec)
        df = pd.DataFrame.from_records(records)
        df = df.astype({"period": "Int64", "cycles": "Int64", "loops": "Int64"})  # None where not periodic
        keys = list(reversed(self.names)) + ["direction", "ic"]
        return df.sort_values(keys, kind="stable").reset_index(drop=True)

    def section_points(self, coordinate: int | None = None, direction: str | None = None):
        """Bifurcation-diagram data: (values (n,), points (n,), labels (n,)) with one entry per section
        point of every row (first axis value, section coordinate, the row's label)."""
        k = self.coordinate if coordinate is None else coordinate
        xs, ys, labels = [], [], []
        for task, pt in zip(self.tasks, self.points):
            if direction is not None and task.direction != direction:
                continue
            sec = np.asarray(pt["sections"])
            if sec.size == 0:
                continue
            xs.append(np.full(sec.shape[0], task.values[0][1]))
            ys.append(sec[:, k])
            labels.append(np.full(sec.shape[0], pt["row"]["label"], dtype=object))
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
            "numerics": self.numerics.as_dict(),
            **self.meta,
        }

    def save(self, folder: str | os.PathLike, stem: str = "sweep") -> list[Path]:
        """Write ``<stem>.csv`` (and ``<stem>.parquet`` if pyarrow is installed), ``<stem>.json``
        (metadata) and ``<stem>_sections.npz`` (section points per row index). Returns the paths."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        df = self.to_frame()
        paths = [folder / f"{stem}.csv", folder / f"{stem}.json", folder / f"{stem}_sections.npz"]
        df.to_csv(paths[0], index=False, float_format="%.17g")
        paths[1].write_text(json.dumps(self.metadata(), indent=1, default=str))
        np.savez_compressed(paths[2], **{f"point_{t.index}": p["sections"] for t, p in zip(self.tasks, self.points)})
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            return paths
        df.to_parquet(folder / f"{stem}.parquet", index=False)
        return paths + [folder / f"{stem}.parquet"]


def build_sweep(spec: SweepSpec, tasks: list[PointTask], points: list[dict], meta: dict) -> Sweep:
    """Assemble the result: group the responses at each grid point into attractors and mark hysteresis."""
    at_point: dict[tuple, list[int]] = defaultdict(list)
    for t in tasks:
        at_point[t.values].append(t.index)
    attractor = [0] * len(tasks)
    coexisting = [1] * len(tasks)
    hysteresis = [False] * len(tasks)
    for idx in at_point.values():
        responses = [{**points[i]["row"], "sections": points[i]["sections"], "extent": points[i]["extent"]}
                     for i in idx]  # fmt: skip
        ids = group_attractors(responses, spec.numerics)
        by_ic: dict[int, dict[str, int]] = defaultdict(dict)
        for i, a in zip(idx, ids):
            attractor[i], coexisting[i] = a, len(set(ids))
            by_ic[tasks[i].ic][tasks[i].direction] = a
        for i in idx:
            d = by_ic[tasks[i].ic]
            hysteresis[i] = "up" in d and "down" in d and d["up"] != d["down"]
    return Sweep(
        system=spec.system.name, state_names=tuple(spec.system.state_names), params=spec.base, axes=spec.axes,
        direction=spec.direction, seeding=spec.seeding, initial_states=spec.initial_states,
        numerics=spec.numerics, coordinate=spec.options.coordinate, tasks=tuple(tasks), points=tuple(points),
        attractor=tuple(attractor), coexisting=tuple(coexisting), hysteresis=tuple(hysteresis), meta=meta,
    )  # fmt: skip
