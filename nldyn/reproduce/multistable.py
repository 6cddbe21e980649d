"""Where the gear is multistable: its basins of attraction and the attractors followed along Omega.

At the ``paper`` preset's backlash of 40 um the gear has one attractor at every Omega a random-start survey tried
(16 starts in |u|, |v| <= 3000 at 48 values of Omega in [0.3, 5]); its period-1 branch has no fold in 0.3-5. At a
backlash of 100 um it is multistable: beside a period-1 orbit of smaller amplitude, three period-1 orbits of about
three times its amplitude coexist, each on an isola of the period-1 map bounded by two folds (all four impact on both
flanks; the contact fractions are in the attractors' table). This step computes the basins at
Omega = 2.2 (:func:`nldyn.basins`), continues every attractor's orbit in Omega to the folds that end it
(:func:`nldyn.continuation`), and follows the basin fractions along Omega (:func:`nldyn.basins_continuation`) against
those folds; it also shows the fractions across Omega = 0.65-0.82 at the preset's own backlash, where an earlier
calibration of the model had two coexisting period-1 orbits and this one has one.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from .. import plot
from ..analysis.orbits.continuation import continuation
from ..analysis.orbits.shooting import periodic_orbit
from ..multistability import basins, basins_continuation

POINT = {"backlash": 100.0, "Omega": 2.2}
"""Where the basins are drawn: 2b = 100 um (Fig. 8's larger backlash) and Omega = 2.2, inside the isolas."""
BOX = 1500.0
"""Starts in |u| <= BOX um and |v| <= BOX um per unit tau (about 2.5 times the large orbits' extent)."""
ALONG = (1.80, 2.60)
"""The Omega range the fractions are followed over: the isolas' folds (about 1.921 and 2.413) and beyond."""
LOW_RANGE = (0.65, 0.82)
"""Omega range of the check at the preset's own backlash."""
DS_MAX = 2.0
"""Largest arclength step of the continuation of each attractor (the state is hundreds of um; see branches.py)."""


def fold_marks(values, gap: float = 0.01) -> list[tuple[float, str]]:
    """One mark per cluster of fold values closer than ``gap`` (the three isolas fold within 3e-4 of each other):
    (its mean, "k folds, low-high")."""
    marks, group = [], []
    for v in sorted(values):
        if group and v - group[-1] > gap:
            marks.append(group)
            group = []
        group.append(v)
    if group:
        marks.append(group)
    return [(float(np.mean(g)), f"SN {g[0]:.4f}" if len(g) == 1 else f"{len(g)} folds, {g[0]:.4f}-{g[-1]:.4f}")
            for g in marks]


def basins_step(gear, o, quick: bool) -> dict:
    """Basins at POINT, each attractor continued to its folds, fractions along ALONG and LOW_RANGE (tables
    basins_attractors, basins_folds, basins_along, basins_events, basins_low_omega; figures basins,
    basins_fractions)."""
    start = time.perf_counter()
    n = 24 if quick else 200
    axis = np.linspace(-BOX, BOX, n)
    params = gear.params(**POINT)
    numerics = o.numerics.replace(basin_discovery_per_axis=3) if quick else o.numerics
    kw = dict(numerics=numerics, workers=o.workers, progress=o.progress)
    b = basins(gear, params, {"u": axis, "v": axis}, **kw)
    seconds = time.perf_counter() - start
    attractors = b.attractors_frame()
    attractors["amplitude_um"] = [a.classification.amplitude for a in b.attractors]
    for name in ("contact", "back contact", "separated"):
        attractors[f"fraction_{name.replace(' ', '_')}"] = [a.classification.region_fractions.get(name, 0.0)
                                                            for a in b.attractors]
    folds, newton, branches = [], [], []
    for a in b.attractors:
        refined = periodic_orbit(gear, params, period=a.period or 1, u0=a.points[0], numerics=o.numerics)
        gap = float(np.abs(refined.state - a.points[0]).max())
        newton.append({"attractor": a.id, "newton_status": refined.status, "newton_residual": refined.residual,
                       "distance_to_refined_um": gap, "stable": refined.stable})
        for stop in (1.5, 3.0):
            branch = continuation(gear, params, "Omega", POINT["Omega"], stop, period=a.period or 1,
                                  u0=a.points[0], ds_max=DS_MAX, max_steps=300 if quick else 2000,
                                  numerics=o.numerics)
            branches.append((a.id, stop, branch))
            for bif in branch.bifurcations:
                folds.append({"attractor": a.id, "towards Omega": stop, "kind": bif.kind, "Omega": bif.value,
                              "located": bif.located})
    attractors = attractors.merge(pd.DataFrame(newton), on="attractor")
    o.table("basins_attractors", attractors)
    fold_table = pd.DataFrame(folds, columns=["attractor", "towards Omega", "kind", "Omega", "located"])
    o.table("basins_folds", fold_table)
    values = np.round(np.linspace(*ALONG, 3 if quick else 17), 4)
    box = {"u": (-BOX, BOX), "v": (-BOX, BOX)}
    along = basins_continuation(gear, "Omega", values, params={"backlash": POINT["backlash"]}, box=box,
                                n=30 if quick else 400, **kw)
    o.table("basins_along", along.to_frame())
    o.table("basins_events", along.events())
    low = basins_continuation(gear, "Omega", np.round(np.linspace(*LOW_RANGE, 2 if quick else 8), 4), box=box,
                              n=20 if quick else 200, **kw)
    o.table("basins_low_omega", low.to_frame())
    o.figure(plot.basins(b), "basins", f"Basins of attraction of the gear at 2b = {POINT['backlash']:g} um, Omega = "
             f"{POINT['Omega']:g}: {n} x {n} starts (u, v at tau = 0), each in the colour of the period-1 orbit it "
             "ends on; white circles: the orbits' points at tau = 0")
    o.figure(plot.fractions(along, marks=fold_marks([f["Omega"] for f in folds if f["kind"] == "SN"])),
             "basins_fractions",
             f"Basin fractions along Omega at 2b = {POINT['backlash']:g} um ({along.results[0].labels.size} random "
             "starts per value, 95 % intervals), with the folds the continuation of each attractor located")
    return {"basins": b, "along": along, "low": low, "folds": fold_table, "seconds": seconds,
            "attractors": attractors, "branches": branches}
