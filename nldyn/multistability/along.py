"""``nldyn.basins_continuation``: the attractors and their basin fractions followed across a parameter.

At each value of the parameter the basins are computed afresh (:func:`nldyn.basin_fractions` from random starts,
or :func:`nldyn.basins` on a grid), so no attractor is carried over by assumption. An attractor at one value is
then the continuation of the attractor at the previous value whose points its basin holds (basin enclosure, one of
the matchings of Attractors.jl: the previous attractor's first point is tracked at the new value with the new
attractors); when several previous attractors land in one basin, the nearest one continues it
(:func:`attractor_distance`: the symmetric Hausdorff distance of two periodic orbits' points, the difference of two
chaotic attractors' extents, relative to the larger size) and the others end. An attractor with no predecessor
*appears* between the two values; one with no successor *disappears* there: where a fold, or a crisis, ends it.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._inputs import flag, positive_int
from .._show import Shown, number
from ..analysis.deciding.regimes import Regime
from ..analysis.running.engine import make_run
from ..analysis.signals.periodicity import difference
from ..errors import InputError
from ..numerics import Numerics
from ..params import ParamVector
from ..settings import RunSettings, run_settings
from ..sweeps.axes import make_axis
from ..sweeps.checkpoint import check_resume
from ..system import ForcedSystem
from .api import MAX_STARTS, basin_fractions, basins
from .catalogue import Attractor, Catalogue
from .result import Basins, Fractions, fraction_table
from .stages import claim_folder
from .tracking import track


@dataclass(frozen=True, repr=False)
class AttractorsAlong(Shown):
    """Attractors and their basin fractions at each value of a parameter (:func:`nldyn.basins_continuation`).

    Attributes
    ----------
    system : str
        The system's name.
    param : str
        The parameter followed.
    values : ndarray, shape (n,)
        Its values, increasing.
    results : tuple of Basins or Fractions
        The basin computation at each value.
    tracks : tuple of tuple of int
        ``tracks[k][a]``: the track (an attractor followed across values, 0, 1, ... in order of appearance) of
        attractor ``a`` at value ``k``.
    meta : dict
        Wall time.
    units : dict
        The unit of every state component and parameter (the figures' axes).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> along = nldyn.basins_continuation(duffing(), "gamma", [0.0, 0.01], box={"x": (-2, 2), "v": (-2, 2)}, n=20,
    ...                                   workers=1, progress=False)
    >>> along.to_frame()[["gamma", "track", "fraction"]].shape
    (4, 3)
    >>> along.events().empty
    True
    """

    system: str
    param: str
    values: np.ndarray
    results: tuple
    tracks: tuple
    meta: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)

    @property
    def n_tracks(self) -> int:
        return 1 + max((t for ts in self.tracks for t in ts), default=-1)

    def to_frame(self) -> pd.DataFrame:
        """One row per (value, outcome): the parameter, ``track`` (-1 diverged, -2 undecided), the attractor's id at
        that value, its label, period, ``fraction``, ``error``, ``low`` and ``high`` (Wilson 95 %)."""
        rows = []
        for k, (value, res) in enumerate(zip(self.values, self.results)):
            for r in fraction_table(res.labels, res.attractors).itertuples():
                a = res.attractors[r.attractor] if r.attractor >= 0 else None
                rows.append({self.param: float(value), "track": self.tracks[k][r.attractor] if a else r.attractor,
                             "attractor": r.attractor, "label": r.label, "period": a.period if a else None,
                             "fraction": r.fraction, "error": r.error, "low": r.low, "high": r.high})
        return pd.DataFrame(rows)

    def events(self) -> pd.DataFrame:
        """Where each track appears and disappears: one row per event with ``track``, ``event`` ("appears" or
        "disappears"), ``after`` and ``before`` (the two values it falls between) and the attractor's label."""
        rows = []
        for t in range(self.n_tracks):
            present = [k for k, ts in enumerate(self.tracks) if t in ts]
            first, last = present[0], present[-1]
            label = self._attractor(first, t).label
            if first > 0:
                rows.append({"track": t, "event": "appears", "after": float(self.values[first - 1]),
                             "before": float(self.values[first]), "label": label})
            if last < self.values.size - 1:
                rows.append({"track": t, "event": "disappears", "after": float(self.values[last]),
                             "before": float(self.values[last + 1]), "label": label})
        frame = pd.DataFrame(rows, columns=["track", "event", "after", "before", "label"])
        return frame.sort_values(["after", "track"], kind="stable").reset_index(drop=True)

    def _attractor(self, k: int, track: int) -> Attractor:
        return self.results[k].attractors[self.tracks[k].index(track)]

    def attractor(self, track: int) -> Attractor:
        """The attractor of ``track`` at the first value where it is present."""
        return self._attractor(next(k for k, ts in enumerate(self.tracks) if track in ts), track)

    def _short(self) -> str:
        return (f"AttractorsAlong({self.system!r}: {self.values.size} values of {self.param}, {self.n_tracks} "
                "attractors followed)")

    def __str__(self) -> str:
        lines = [f"attractors of {self.system} along {self.param} = {number(float(self.values[0]))} .. "
                 f"{number(float(self.values[-1]))} ({self.values.size} values; matched by basin enclosure)"]
        for t in range(self.n_tracks):
            present = [k for k, ts in enumerate(self.tracks) if t in ts]
            a = self._attractor(present[0], t)
            lines.append(f"  track {t}: {a.describe()}, at {self.param} = "
                         f"{number(float(self.values[present[0]]))} .. {number(float(self.values[present[-1]]))}")
        for e in self.events().itertuples():
            lines.append(f"  track {e.track} {e.event} between {self.param} = {number(e.after)} and {number(e.before)}")
        return "\n".join(lines)


def attractor_distance(a: Attractor, b: Attractor, angles: tuple[int, ...]) -> float:
    """How far apart two attractors are, relative to the larger size: for two periodic ones of one period the
    symmetric Hausdorff distance of their points (max norm), for two non-periodic ones of one regime the largest
    difference of their extents; infinity for attractors of different kinds."""
    size = max(a.size, b.size)
    if a.regime is not b.regime or a.period != b.period:
        return float("inf")
    if a.regime is Regime.PERIODIC:
        gaps = np.abs(difference(a.points[:, None, :], b.points[None, :, :], angles)).max(axis=2)
        return float(max(gaps.min(axis=1).max(), gaps.min(axis=0).max()) / size)
    plain = [j for j in range(a.points.shape[1]) if j not in angles]
    if not plain:
        return 0.0
    ea, eb = np.asarray(a.classification.extent), np.asarray(b.classification.extent)
    return float(np.abs(ea[:, plain] - eb[:, plain]).max() / size)


def match_attractors(system, params, settings, previous: tuple[Attractor, ...],
                     current: tuple[Attractor, ...]) -> dict[int, int]:
    """current id -> previous id: each previous attractor's first point is tracked at the current parameter point
    with the current attractors (basin enclosure); when several land in one basin, the nearest
    (:func:`attractor_distance`) continues it and the others end."""
    if not previous or not current:
        return {}
    catalogue = Catalogue(current, system.angles, 0.0)
    run = make_run(system, params, settings.replace(u0=previous[0].points[0]))
    landed: dict[int, list[tuple[float, int]]] = {}
    for p in previous:
        run.restart(p.points[0])
        label, _ = track(run, catalogue, settings.numerics.basin_max_periods)
        if label >= 0:
            landed.setdefault(label, []).append((attractor_distance(p, current[label], system.angles), p.id))
    return {c: min(candidates)[1] for c, candidates in landed.items()}


def basins_continuation(system: ForcedSystem, param: str, values, *, params: ParamVector | Mapping | None = None,
                        box=None, n: int = 500, grid=None, base_state=None, settings: RunSettings | None = None,
                        transient: int | str = "auto", periods: int | None = None,
                        steps_per_period: int | None = None, dt: float | None = None, section=None,
                        numerics: Numerics | None = None, workers: int | None = None, scheduler=None,
                        scheduler_timeout: float = 10.0, checkpoint=None, resume: bool = False,
                        progress: bool = True) -> AttractorsAlong:
    """Attractors and their basin fractions at every value of ``param``, matched from value to value.

    Parameters
    ----------
    system : ForcedSystem
        As for :func:`nldyn.basins`.
    param : str
        The parameter.
    values : sequence of float, shape (k,)
        Its values, strictly increasing, at least 2.
    params : ParamVector or mapping, optional
        The other parameters (default: the system's defaults).
    box, n : as for :func:`nldyn.basin_fractions`
        Random starts at each value (the default way).
    grid : as for :func:`nldyn.basins`, optional
        A grid of starts at each value instead of ``box``.
    base_state, settings, ..., progress : as for :func:`nldyn.basins`
        ``checkpoint`` holds one sub-folder per value.

    Returns
    -------
    AttractorsAlong
        ``to_frame()`` (fraction of every track at every value), ``events()`` (where an attractor appears or
        disappears) and each value's result in ``results``.

    Raises
    ------
    InputError
        For any input outside what is allowed above (the message names it), and neither or both of ``box`` and
        ``grid``.

    Examples
    --------
    >>> import numpy as np, nldyn
    >>> from nldyn.models import duffing
    >>> along = nldyn.basins_continuation(duffing(), "gamma", [0.0, 0.01], params={"delta": 0.3},
    ...                                   box={"x": (-2, 2), "v": (-2, 2)}, n=20, workers=1, progress=False)
    >>> along.n_tracks
    2
    """
    settings = run_settings(settings, transient=transient, periods=periods, steps_per_period=steps_per_period,
                            dt=dt, section=section, numerics=numerics)
    check_resume(checkpoint, resume, "basin computation")
    resume = flag("resume", resume)
    n = positive_int("n", n, 2)
    axis = make_axis(system, param, values)
    if axis.size < 2:
        raise InputError(f"values has {axis.size} entry; allowed: at least 2 values of {param!r}")
    if (box is None) == (grid is None):
        raise InputError("give box= (random starts at each value) or grid= (a grid of starts), one of the two")
    if box is not None and axis.size * n > MAX_STARTS:
        raise InputError(f"{axis.size} values x n = {n} starts is {axis.size * n}; allowed: at most {MAX_STARTS} in "
                         "all")
    base = system.coerce(params)
    top = claim_folder(checkpoint, {"system": system.name, "param": param, "values": [repr(float(v)) for v in
                                                                                       axis.values]},
                       resume, "basins along a parameter")
    begin = time.perf_counter()
    results: list[Basins | Fractions] = []
    for k, value in enumerate(axis.values):
        point = system.params(base, **{param: float(value)})
        folder = None if top is None else top / f"value-{k:04d}"
        kw = dict(base_state=base_state, settings=settings, workers=workers, scheduler=scheduler,
                  scheduler_timeout=scheduler_timeout, checkpoint=folder,
                  resume=resume and folder is not None and folder.exists(), progress=progress)
        results.append(basins(system, point, grid, **kw) if grid is not None else
                       basin_fractions(system, point, box, n, **kw))
    tracks: list[tuple[int, ...]] = []
    count = 0
    for k, res in enumerate(results):
        matched = match_attractors(system, res.params, settings, results[k - 1].attractors, res.attractors) if k else {}
        own = []
        for a in res.attractors:
            if a.id in matched:
                own.append(tracks[k - 1][matched[a.id]])
            else:
                own.append(count)
                count += 1
        tracks.append(tuple(own))
    return AttractorsAlong(system.name, param, np.asarray(axis.values, dtype=float), tuple(results), tuple(tracks),
                           {"wall_time_s": time.perf_counter() - begin}, results[0].units)
