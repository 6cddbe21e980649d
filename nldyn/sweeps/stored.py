"""A sweep written to a folder and read back whole: :func:`write_state` (called by ``Sweep.save``) and
:func:`read_state` (``Sweep.load``).

``<stem>_state.json`` holds everything but arrays: the grid, the run settings, the points (task, seed,
attractor grouping) and each result's fields as ``nldyn.results.encode`` gives them (floats by
repr, so they read back to the bit); ``<stem>_state.npz`` holds the arrays (initial conditions, start
states, each result's array fields). Both are written atomically and read as data: the folder never runs code
(the result type it names is looked up among nldyn's own result types and those the caller passes, never
imported), only the arrays the sweep needs are read, and only once their headers show they fit in the memory
budget. Anything malformed is an InputError naming the file and what is wrong.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._files import MALFORMED, atomic, read_arrays, read_text_own, reason, write_text
from ..errors import InputError
from ..numerics import Numerics
from ..results import decode, encode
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


def read_state(folder, stem: str, system, make, types=(), budget_mb: float | None = None):
    """``make(**fields)`` (the Sweep class) of the sweep :func:`write_state` wrote in ``folder``; ``system`` (a
    ForcedSystem, or None: the shipped model of the stored name) rebuilds the parameter vectors, ``types`` are the
    result types besides nldyn's own that it may hold, and ``budget_mb`` (default: numerics.execution.memory_budget_mb's
    default) bounds the arrays it reads."""
    from ..numerics import DEFAULT_NUMERICS

    folder = Path(folder)
    paths = (folder / f"{stem}_state.json", folder / f"{stem}_state.npz")
    budget = DEFAULT_NUMERICS.execution.memory_budget_mb if budget_mb is None else budget_mb
    try:
        state = json.loads(read_text_own(paths[0], "saved sweep"))
        if not isinstance(state, dict):
            raise TypeError("it is not a JSON object")
        if state.get("format") != FORMAT:
            raise InputError(f"the saved sweep in {str(folder)!r} has format {state.get('format')!r}; this nldyn "
                             f"reads {FORMAT}")
        kind = _result_type(state.get("result_type"), types)
        wanted = {"initial_states", "start_states"} | {f"r{n}_{k}" for n, point in enumerate(state["points"])
                                                       for k in point["arrays"]}
        arrays = read_arrays(paths[1], wanted, budget, "saved sweep")
        return make(**_fields(state, arrays, kind, system))
    except FileNotFoundError:
        raise InputError(f"{str(folder)!r} has no saved sweep {stem!r} ({paths[0].name} and {paths[1].name}, written "
                         "by Sweep.save)") from None
    except InputError as exc:
        if "saved sweep" in str(exc):
            raise
        raise InputError(f"the saved sweep in {str(folder)!r} ({paths[0].name}) holds a value nldyn refuses: "
                         f"{exc}") from None
    except (OSError, EOFError, *MALFORMED) as exc:
        raise InputError(f"the saved sweep in {str(folder)!r} ({paths[0].name}, {paths[1].name}) is damaged or not "
                         f"nldyn's: {reason(exc)}; save it again (Sweep.save) or run the sweep again") from None


def _fields(state: dict, arrays: dict, kind: type, system) -> dict:
    """The Sweep's fields from the parsed files."""
    from ..models import REGISTRY, get

    if system is None:
        if not isinstance(state["system"], str) or state["system"] not in REGISTRY:
            raise InputError(f"the saved sweep is of the system {state['system']!r}, which is not shipped: give "
                             "system= (the ForcedSystem it was run with)")
        system = get(state["system"])
    if system.name != state["system"]:
        raise InputError(f"the saved sweep is of {state['system']!r}, not of system= {system.name!r}")
    results, tasks, seeded = [], [], []
    for n, point in enumerate(state["points"]):
        index, chain, position, values, direction, ic = point["task"]
        tasks.append(PointTask(index, chain, position, tuple((k, float(v)) for k, v in values), direction, ic))
        own = {k: arrays[f"r{n}_{k}"] for k in point["arrays"]}
        results.append(decode(kind, point["fields"], own, system))
        seeded.append(point["seeded_from"])
    grouping = state["grouping"]
    return dict(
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
                       numerics=Numerics.from_dict(d["numerics"]), observable=d["observable"])


def own_result_types() -> list[type]:
    """nldyn's own result types (every PointResult subclass defined in nldyn)."""
    from ..analysis.deciding import classification, study  # noqa: F401 - the analysers' modules define them
    from ..analysis.measuring import exponents, sections  # noqa: F401
    from ..analysis.orbits import orbit  # noqa: F401
    from ..results import PointResult

    found, pending = [], [PointResult]
    while pending:
        for sub in pending.pop().__subclasses__():
            pending.append(sub)
            if sub.__module__.split(".")[0] == "nldyn":
                found.append(sub)
    return found


LEGACY_MODULES = {"Classification": "classify", "PeriodicOrbit": "shooting", "Study": "study"}
"""Where nldyn's result types lived before the analysers were split into sub-packages: sweeps saved then load."""


def _result_type(path, types=()) -> type:
    """The result type named ``path`` ("module:qualname", as write_state wrote it), among ``types`` and nldyn's
    own; never imported."""
    if path is None:
        raise InputError("the saved sweep has no points")
    for t in types:
        if not isinstance(t, type):
            raise InputError(f"types= holds {t!r:.60}; allowed: result types (PointResult subclasses)")
    own = own_result_types()
    known = {f"{t.__module__}:{t.__qualname__}": t for t in (*own, *types)}
    known |= {f"nldyn.analysis.{LEGACY_MODULES[t.__qualname__]}:{t.__qualname__}": t for t in own
              if t.__qualname__ in LEGACY_MODULES}
    if path not in known:
        raise InputError(f"the saved sweep's result type {str(path)!r:.80} is not one of nldyn's, nor among types= "
                         "(Sweep.load(folder, types=[YourResult]) for a result type of your own; a saved folder "
                         "never names code to import)")
    return known[path]


def _plain(value):
    """JSON for the numpy scalars a sweep's metadata may hold."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
