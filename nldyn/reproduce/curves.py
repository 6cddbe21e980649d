"""The gear's bifurcation curves: how the boundaries the branches found move with the backlash and the STE amplitude.

Two families of curves (:func:`nldyn.continue_curves`), each started at a bifurcation an earlier stage located:

* the **period doubling** that ends the stable period-1 stretch below Omega = 0.38 (``branches.py``, at the preset's
  2b = 40 um) continued in (Omega, backlash) down to 10 and up to 150 um, and in (Omega, e1) over 30-120 um;
* the **folds** of the large period-1 orbit the basins found at 2b = 100 um, Omega = 2.2 (``multistable.py``: it
  lives on an isola, between a fold near Omega = 1.92 and one near 2.41), continued in (Omega, backlash) down
  towards 40 um, where the two folds meet and the isola is born, and up to 150 um.

The first is drawn over the regime map Omega x backlash, with the folds; the report says which curve ends which of
the paper's regimes, and where the curves stop and why.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from .. import plot
from ..sweeps.curves import continue_curves

PD_BACKLASH = (10.0, 150.0)
"""Where the period doubling's curve goes in backlash 2b [um] from the preset's 40."""
PD_E1 = (30.0, 120.0)
"""Where it goes in the STE amplitude e1 [um] from the preset's 69.9."""
FOLD_BACKLASH = (40.0, 150.0)
"""Where the isola's folds go in backlash from 100 um."""
OMEGA_BOUNDS = (0.3, 5.0)
"""The Omega range of every curve (the branches' range)."""
DS_MAX = 2.0
"""Largest arclength step (the state is tens to hundreds of um, as on the branches)."""


def _isola(multi: dict):
    """(branch up, its fold, branch down, its fold) of the first attractor whose continuation found a fold on
    both sides of Omega = 2.2, or None."""
    by_attractor: dict[int, dict] = {}
    for aid, stop, branch in multi["branches"]:
        sn = next((b for b in branch.bifurcations if b.kind == "SN"), None)
        if sn is not None:
            by_attractor.setdefault(aid, {})[stop > 2.2] = (branch, sn)
    for sides in by_attractor.values():
        if len(sides) == 2:
            return (*sides[True], *sides[False])
    return None


def curves_step(gear, o, quick: bool, branches: dict, multi: dict, regime_map) -> dict:
    """Every curve (tables curves_points, curves_codim2, curves_summary; figures map_omega_backlash_curves,
    curves_omega_e1)."""
    start = time.perf_counter()
    steps = 60 if quick else 600
    options = dict(bounds=OMEGA_BOUNDS, ds_max=DS_MAX, max_steps=steps, numerics=o.numerics, workers=o.workers,
                   progress=o.progress)
    down = branches["branches"]["period-1 down"]
    pd_point = next((b for b in down.bifurcations if b.kind == "PD"), None)
    starts, names = [], []
    if pd_point is not None:
        starts += [(down, pd_point, stop) for stop in PD_BACKLASH]
        names += [f"PD from Omega = {pd_point.value:.4f} towards 2b = {stop:g}" for stop in PD_BACKLASH]
    isola = _isola(multi)
    if isola is not None:
        up, hi, low, lo = isola
        starts += [(up, hi, FOLD_BACKLASH[0]), (up, hi, FOLD_BACKLASH[1]), (low, lo, FOLD_BACKLASH[1])]
        names += [f"SN from Omega = {hi.value:.4f} towards 2b = {FOLD_BACKLASH[0]:g}",
                  f"SN from Omega = {hi.value:.4f} towards 2b = {FOLD_BACKLASH[1]:g}",
                  f"SN from Omega = {lo.value:.4f} towards 2b = {FOLD_BACKLASH[1]:g}"]
    backlash = continue_curves(gear, starts, "backlash", **options) if starts else ()
    e1 = continue_curves(gear, [(down, pd_point, stop) for stop in PD_E1], "e1", **options) if pd_point else ()
    e1_names = [f"PD from Omega = {pd_point.value:.4f} towards e1 = {stop:g}" for stop in PD_E1] if pd_point else []
    seconds = time.perf_counter() - start
    curves = list(zip(names, backlash)) + list(zip(e1_names, e1))
    o.table("curves_summary", summary_table(curves))
    o.table("curves_points", points_table(curves))
    o.table("curves_codim2", codim2_table(curves))
    if backlash:
        o.figure(plot.regime_map(regime_map, colors=o.label_colors(regime_map.results), curves=list(backlash)),
                 "map_omega_backlash_curves", "The regime map Omega x total backlash 2b with the bifurcation curves "
                 "of the period-1 orbits: the period doubling that ends the stable stretch below Omega = 0.38 "
                 "(dashed) and the folds of the large orbit's isola (solid)")
    if e1:
        o.figure(plot.curves(list(e1), system=gear), "curves_omega_e1",
                 "The period doubling of the period-1 orbit in (Omega, e1), the STE amplitude [um], at 2b = 40 um")
    return {"backlash": backlash, "e1": e1, "names": names + e1_names, "seconds": seconds,
            "pd": pd_point, "isola": isola}


def summary_table(curves) -> pd.DataFrame:
    rows = []
    for name, c in curves:
        row = {"curve": name, "kind": c.kind, "second parameter": c.param2, "points": len(c), "status": c.status}
        if len(c):
            row.update({"Omega range": f"{c.values.min():.4f} .. {c.values.max():.4f}",
                        f"{c.param2} range": f"{c.values2.min():.4g} .. {c.values2.max():.4g}",
                        "codimension-2 points": ", ".join(f"{p.kind} ({'located' if p.located else 'detected'}) at "
                                                          f"Omega = {p.value:.4f}, {p.param2} = {p.value2:.4g}"
                                                          for p in c.points) or "none"})
        rows.append(row)
    return pd.DataFrame(rows)


def points_table(curves) -> pd.DataFrame:
    frames = []
    for n, (_, c) in enumerate(curves):
        df = c.to_frame()
        if len(df):
            df.insert(0, "curve", n)
            df.insert(1, "kind", c.kind)
            frames.append(df)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=["curve", "kind"])


def codim2_table(curves) -> pd.DataFrame:
    return pd.DataFrame([{"curve": n, **p.row()} for n, (_, c) in enumerate(curves) for p in c.points])


def lowest_backlash(curves) -> float | None:
    """The smallest backlash any of ``curves`` reaches (where a fold pair meets: the isola's birth)."""
    values = [float(c.values2.min()) for c in curves if len(c)]
    return min(values) if values else None


def crossing(curve, value2: float) -> float | None:
    """The curve's Omega where its ``param2`` equals ``value2`` on its first monotone stretch from the start
    (linear between points), or None."""
    v2, v1 = curve.values2, curve.values
    for i in range(len(curve) - 1):
        if (v2[i] - value2) * (v2[i + 1] - value2) <= 0 and v2[i] != v2[i + 1]:
            return float(np.interp(value2, sorted([v2[i], v2[i + 1]]),
                                   [v1[i], v1[i + 1]] if v2[i] < v2[i + 1] else [v1[i + 1], v1[i]]))
    return None
