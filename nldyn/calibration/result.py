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

    ``records``: one dict per evaluated reading, in evaluation order (see :meth:`to_frame`). ``best``: the
    chosen reading (parameter -> value), ``best_reading`` its number. It is the reading with the highest
    mean held-out score among the ``holdout_top`` best of the search (the best search score when there
    are no held-out grids). ``search_score`` and ``holdout_score`` are its scores (the mean over each set
    of grids), ``holdout`` its score per held-out grid. ``overfit`` is True when the held-out score falls
    more than ``overfit_margin`` below the search score. ``holdout_frames``: reading number -> grid name ->
    sweep frame, for every reading scored on the held-out grids. ``meta``: budget, seed, timing, where
    it ran, how many points came from the checkpoint.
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
            lines.append(f"  OVERFIT: the held-out score is more than {self.overfit_margin:.0%} below the search score")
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
