"""The frozen result of :func:`nldyn.calibrate`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._show import Shown, number
from .space import Space


@dataclass(frozen=True, repr=False)
class Calibration(Shown):
    """Every reading a calibration evaluated, and the best one.

    The result of :func:`nldyn.calibrate`. A *reading* is a set of values of the searched parameters; each
    was scored by the target on fixed-seeding sweeps of ``param`` over the search grids (the mean over the
    grids), and the best of the search were scored again on the held-out grids. ``to_frame`` gives
    every reading with its scores; ``print`` it for the best reading and its scores. A frozen dataclass;
    its ``repr`` is one line.

    Attributes
    ----------
    system : str
        The name of the system.
    param : str
        The swept parameter.
    space : Space
        The validated search space (``nldyn.calibration.space.Space``: ``ranges``, (name, :class:`Range`)
        pairs, and ``choices``, (name, tuple of values) pairs, in the order given; ``space.describe()``
        spells it out).
    grids : dict of str to ndarray
        The search grids of ``param`` by name, each of shape ``(n,)`` ("grid" when one array was given).
    holdout_grids : dict of str to ndarray
        The held-out grids by name, which the search never saw; empty without held-out grids.
    records : tuple of dict
        One dict per evaluated reading, in evaluation order (the rows of ``to_frame``): ``reading`` (its
        number), ``stage`` ("screen" or "refine"), ``candidate`` (None while screening), ``round`` (the
        screening rung or the refinement round), the parameter values, ``score`` (the mean over the search
        grids; NaN if a grid's score is not finite or the reading is invalid), the target's entries per grid
        ``"<entry> [<grid>]"``, ``labels`` (label counts on the union of the search grids), ``status``
        ("ok" or "invalid: <why>"), and for the readings scored on held-out grids ``holdout score`` and
        ``"<entry> [holdout <grid>]"``.
    best : dict of str to float
        The chosen reading, parameter -> value: the reading with the highest mean held-out score among the
        ``holdout_top`` best of the search (ties: the higher search score, then the earlier reading); the
        best search score when there are no held-out grids.
    best_reading : int
        The number of ``best`` in ``records`` (-1 only in a Calibration made without readings).
    search_score : float
        The search score of ``best`` (the mean over the search grids).
    holdout_score : float
        The held-out score of ``best`` (the mean over the held-out grids); NaN without held-out grids.
    holdout : dict of str to float
        The score of ``best`` per held-out grid; empty without held-out grids.
    overfit : bool
        True when the held-out score is finite and more than ``overfit_margin`` below the search score on the
        array grids (without the probes, which have no held-out counterpart).
    overfit_margin : float
        That margin, in score units (default 0.10).
    holdout_frames : dict of int to dict
        Reading number -> grid name -> sweep frame (a ``pandas.DataFrame`` of
        :meth:`nldyn.Sweep.to_frame`), for every reading scored on the held-out grids; empty without them.
    meta : dict
        How it ran: ``nldyn_version``, ``budget``, ``seed``, ``where``, ``evaluated`` (readings),
        ``wall_time_s``, ``points_computed``, ``points_from_checkpoint`` and the ``fingerprint`` of its
        inputs.

    Examples
    --------
    Which damping keeps the Duffing oscillator period-1 (a toy target: the share of period-1 labels)?

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> fast = nldyn.DEFAULT_NUMERICS.replace(measure_periods=40, transient_max_periods=200, twin_exponent=False)
    >>> def period_1(frame):
    ...     return float(frame["label"].str.startswith("period-1").mean())
    >>> cal = nldyn.calibrate(duffing(), {"delta": nldyn.Range(0.1, 0.5)}, period_1, [0.1, 0.2], param="gamma",
    ...                       holdout=[0.15, 0.25], budget=4, workers=1, progress=False, numerics=fast)
    >>> cal
    Calibration('duffing' over gamma: 4 readings, best delta=..., search 1, held-out 1)
    >>> len(cal.records), list(cal.best), cal.search_score, cal.holdout_score, cal.overfit
    (4, ['delta'], 1.0, 1.0, False)
    >>> list(cal.grids), list(cal.holdout), cal.best_reading in cal.holdout_frames
    (['grid'], ['grid'], True)
    >>> cal.to_frame()[["reading", "stage", "score", "holdout score", "best"]].shape
    (4, 5)
    """

    system: str
    param: str
    space: Space
    grids: dict
    holdout_grids: dict
    records: tuple[dict, ...] = field(repr=False)
    best: dict = field(default_factory=dict)
    best_reading: int = -1
    search_score: float = math.nan
    holdout_score: float = math.nan
    holdout: dict = field(default_factory=dict)
    overfit: bool = False
    overfit_margin: float = 0.10
    holdout_frames: dict = field(default_factory=dict, repr=False)
    meta: dict = field(default_factory=dict, repr=False)

    def to_frame(self) -> pd.DataFrame:
        """One row per evaluated reading, in evaluation order: ``reading`` (its number), ``stage``
        ("screen" or "refine"), ``candidate`` and ``round`` (refinement only), the parameter values,
        ``score`` (mean over the search grids), ``status``, every target entry per grid as
        ``"<entry> [<grid>]"``, ``labels`` (label counts on the union of the search grids), and for the
        readings scored on held-out grids ``holdout score`` and ``"<entry> [holdout <grid>]"``; ``best``
        marks the chosen reading."""
        df = pd.DataFrame.from_records(list(self.records))
        df["candidate"] = df["candidate"].astype("Int64")
        df["best"] = df["reading"] == self.best_reading
        return df

    def _short(self) -> str:
        best = ", ".join(f"{k}={number(v)}" for k, v in self.best.items())
        return (f"Calibration({self.system!r} over {self.param}: {len(self.records)} readings, best {best}, "
                f"search {number(self.search_score)}, held-out {number(self.holdout_score)})")

    def __str__(self) -> str:
        values = ", ".join(f"{k} = {v:g}" for k, v in self.best.items())
        hold = ", ".join(f"{k} {v:.3f}" for k, v in self.holdout.items())
        lines = [f"calibration of {self.system!r} over {self.param}: {len(self.records)} readings",
                 f"  best (reading {self.best_reading}): {values}",
                 f"  search score {self.search_score:.3f}; held-out {self.holdout_score:.3f} ({hold or 'no grids'})"]
        if self.overfit:
            lines.append(f"  OVERFIT: the held-out score is more than {self.overfit_margin:g} (score units) below "
                         "the search score")
        return "\n".join(lines)


def non_dominated(df: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    """The rows of ``df`` that no other row beats on every one of ``columns`` (higher is better; NaN counts
    as worst), with one row per distinct combination of those values, in the order of ``df``."""
    vals = df[columns].to_numpy(dtype=float)
    vals = np.where(np.isnan(vals), -np.inf, vals)
    keep = []
    seen = set()
    for i, v in enumerate(vals):
        if not np.all(np.isfinite(v)):
            continue
        dominated = np.any(np.all(vals >= v, axis=1) & np.any(vals > v, axis=1))
        key = tuple(v)
        if not dominated and key not in seen:
            seen.add(key)
            keep.append(i)
    return df.iloc[keep]
