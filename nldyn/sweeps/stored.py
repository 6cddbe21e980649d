"""A sweep written to a folder and read back whole: :func:`write_state` (called by ``Sweep.save``) and
:func:`read_state` (``Sweep.load``).

``<stem>_state.json`` holds everything but arrays: the grid, the run settings, the points (task, seed,
attractor grouping) and each result's fields as :func:`nldyn.analysis.results.encode` gives them (floats by
repr, so they read back to the bit); ``<stem>_state.npz`` holds the arrays (initial conditions, start
states, each result's array fields). Both are written atomically and read with ``allow_pickle=False``: the
folder holds data, never code. The result type is named by its import path and must be importable.
"""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import numpy as np

from .._files import atomic, write_text
from ..analysis.results import decode, encode
from ..errors import InputError
from ..numerics import Numerics
from ..settings import Hyperplane, RunSettings
from .axes import Axis
from .plan import PointTask

FORMAT = 1


def write_state(sw, folder: Path, stem: str) -> list[Path]:
    """Write ``sw`` (a Sweep) as ``<stem>_state.json`` and ``<stem>_state.npz`` in ``folder``."""
    arrays = {"initial_states": np.asarray(sw.initial_states, dtype=float),
              "start_states": np.array([np.asarray(s, dtype=float) for s in sw.start_states]).reshape(
                  len(sw.tasks), -1)}
    points = []
    for n, (task, result) in enumerate(zip(sw.tasks, sw.results)):
        fields, own = encode(result)
        arrays.update({f"r{n}_{k}": v for k, v in own.items()})
        points.append({"task": [task.index, task.chain, task.position, [list(v) for v in task.values],
                                task.direction, task.ic],
                       "fields": fields, "arrays": sorted(own), "seeded_from": sw.seeded_from[n]})
    kind = type(sw.results[0]) if sw.results else None
    state = {
        "format": FORMAT, "system": sw.system, "state_names": list(sw.state_names),
        "params": {k: v for k, v in sw.params.items()},
        "axes": [{"name": a.name, "values": list(a.values), "log": a.log} for a in sw.axes],
        "direction": sw.direction, "seeding": sw.seeding, "settings": _settings(sw.settings),
        "analysis": sw.analysis, "coordinate": sw.coordinate, "meta": sw.meta, "units": dict(sw.units),
        "time_unit": sw.time_unit,
        "result_type": None if kind is None else f"{kind.__module__}:{kind.__qualname__}",
        "grouping": None if sw.attractor is None else [list(sw.attractor), list(sw.coexisting),
                                                        list(sw.hysteresis)],
        "points": points,
    }
    paths = [folder / f"{stem}_state.json", folder / f"{stem}_state.npz"]
    write_text(paths[0], json.dumps(state, default=_plain))
    with atomic(paths[1]) as tmp:
        np.savez_compressed(tmp, **arrays)
    return paths


def read_state(folder, stem: str, system):
    """The Sweep :func:`write_state` wrote in ``folder``; ``system`` (a ForcedSystem, or None: the shipped model
    of the stored name) rebuilds the parameter vectors."""
    from ..models import REGISTRY, get
    from .result import Sweep

    folder = Path(folder)
    paths = (folder / f"{stem}_state.json", folder / f"{stem}_state.npz")
    try:
        state = json.loads(paths[0].read_text())
        with np.load(paths[1], allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise InputError(f"{str(folder)!r} has no saved sweep {stem!r} ({paths[0].name} and {paths[1].name}, written "
                         "by Sweep.save)") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"the saved sweep in {str(folder)!r} is damaged ({type(exc).__name__}: {exc})") from None
    if state.get("format") != FORMAT:
        raise InputError(f"the saved sweep in {str(folder)!r} has format {state.get('format')!r}; this nldyn reads "
                         f"{FORMAT}")
    if system is None:
        if state["system"] not in REGISTRY:
            raise InputError(f"the saved sweep is of the system {state['system']!r}, which is not shipped: give "
                             "system= (the ForcedSystem it was run with)")
        system = get(state["system"])
    if system.name != state["system"]:
        raise InputError(f"the saved sweep is of {state['system']!r}, not of system= {system.name!r}")
    kind = _result_type(state["result_type"])
    results, tasks, seeded = [], [], []
    for n, point in enumerate(state["points"]):
        index, chain, position, values, direction, ic = point["task"]
        tasks.append(PointTask(index, chain, position, tuple((k, float(v)) for k, v in values), direction, ic))
        own = {k: arrays[f"r{n}_{k}"] for k in point["arrays"]}
        results.append(decode(kind, point["fields"], own, system))
        seeded.append(point["seeded_from"])
    grouping = state["grouping"]
    return Sweep(
        system=state["system"], state_names=tuple(state["state_names"]), params=system.params(state["params"]),
        axes=tuple(Axis(a["name"], tuple(float(v) for v in a["values"]), a["log"]) for a in state["axes"]),
        direction=state["direction"], seeding=state["seeding"], initial_states=arrays["initial_states"],
        settings=_read_settings(state["settings"]), analysis=state["analysis"], coordinate=state["coordinate"],
        tasks=tuple(tasks), results=tuple(results), start_states=tuple(arrays["start_states"]),
        seeded_from=tuple(seeded), attractor=None if grouping is None else tuple(grouping[0]),
        coexisting=None if grouping is None else tuple(grouping[1]),
        hysteresis=None if grouping is None else tuple(bool(h) for h in grouping[2]),
        meta=state["meta"], units=state["units"],
        time_unit=str(state.get("time_unit") or ""),
    )


def _settings(s: RunSettings) -> dict:
    plane = s.section
    return {"u0": None if s.u0 is None else list(s.u0), "transient": s.transient, "periods": s.periods,
            "steps_per_period": s.steps_per_period, "dt": s.dt, "observable": s.observable,
            "section": None if plane is None else [list(plane.normal), plane.offset, plane.direction],
            "numerics": s.numerics.as_dict()}


def _read_settings(d: dict) -> RunSettings:
    plane = None if d["section"] is None else Hyperplane(tuple(d["section"][0]), d["section"][1], d["section"][2])
    return RunSettings(u0=None if d["u0"] is None else tuple(d["u0"]), transient=d["transient"],
                       periods=d["periods"], steps_per_period=d["steps_per_period"], dt=d["dt"], section=plane,
                       numerics=Numerics(**d["numerics"]), observable=d["observable"])


def _result_type(path: str | None):
    if path is None:
        raise InputError("the saved sweep has no points")
    module, _, qualname = path.partition(":")
    try:
        found = importlib.import_module(module)
        for part in qualname.split("."):
            found = getattr(found, part)
    except (ImportError, AttributeError):
        raise InputError(f"the saved sweep's result type {path!r} cannot be imported here") from None
    return found


def _plain(value):
    """JSON for the numpy scalars a sweep's metadata may hold."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
