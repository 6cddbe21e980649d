"""The gear's periodic branch over Omega: what bounds the regimes the paper names.

The period-1 orbit (the "nine-cycle" at Omega = 0.8) is continued from Omega = 0.8 down to 0.3 and up to 5
under the ``paper`` preset (:func:`nldyn.continuation`); at every period doubling that ends a stable stretch the
period-2 branch is started (:func:`nldyn.switch_branch`), which says whether the doubling is supercritical (a
stable period-2 orbit is born) or subcritical (an unstable one dies: the response jumps). The stable stretches
of the branch, each bounded by the bifurcations at its ends, are then set against the paper's boundaries.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..analysis.orbits.branch import Branch
from ..analysis.orbits.continuation import continuation, switch_branch
from .paper import REGIMES

START = 0.8
"""Where the branch starts: Fig. 5's Omega, where the period-1 orbit is stable and found from rest."""
RANGE = (0.3, 5.0)
"""The Omega range of the branch (the issue's [0.3, 5]; below 0.3 the excitation period grows long)."""
ZOOM = (0.3, 0.5)
"""The Omega window of the close-up figure: the period doubling at Omega = 0.3826 that bounds the stable period-1
stretch below, by the paper's boundary 0.38, and the period-2 branch born there."""
DS_MAX = 1.0
"""Largest arclength step of the full run. The step is measured in the norm of (state, Omega), and under the
``paper`` preset the state is hundreds of um: with the default 0.2 nearly all of it went into the state, Omega
advanced by 5e-5 per point and 2000 points reached only Omega = 0.90. With 1.0 the branch crosses 0.8-5 in about
1400 points; its steps in Omega stay below 0.02 up to Omega = 1 and reach 0.6 only above 1.5, where the largest
multiplier stays below 0.51, so no bifurcation can fall between two points."""
SWITCHED_STEPS = 100
"""Points of each period-2 branch: enough to tell how it leaves the period doubling (its criticality); the
branches wander through many more folds and doublings between Omega = 2.8 and 3.8 beyond that."""


def gear_branches(gear, numerics, quick: bool) -> dict[str, Branch]:
    """The period-1 branch down and up from START, and the period-2 branches born at its period doublings
    that bound a stable stretch. ``quick``: fewer points (larger steps)."""
    steps = 150 if quick else 2000
    ds_max = 0.5 if quick else DS_MAX
    params = gear.params(Omega=START)
    found = {"period-1 down": continuation(gear, params, "Omega", START, RANGE[0], max_steps=steps, ds_max=ds_max,
                                           numerics=numerics),
             "period-1 up": continuation(gear, params, "Omega", START, RANGE[1], max_steps=steps, ds_max=ds_max,
                                         numerics=numerics)}
    for name in ("period-1 down", "period-1 up"):
        branch = found[name]
        for bif in bounding(branch):
            if bif.kind == "PD":
                found[f"period-2 from PD at {bif.value:.4f}"] = switch_branch(
                    gear, branch, bif, max_steps=SWITCHED_STEPS, ds_max=ds_max, numerics=numerics)
    return found


def stable_stretches(branch: Branch) -> list[dict]:
    """Maximal runs of stable points: their Omega range and the bifurcation at each end (None at the end of
    the branch)."""
    stable = branch.stable
    rows = []
    i = 0
    while i < len(branch):
        if not stable[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(branch) and stable[j + 1]:
            j += 1
        before = [b for b in branch.bifurcations if b.after_point == i - 1]
        after = [b for b in branch.bifurcations if b.after_point == j]
        rows.append({"from": float(branch.values[i:j + 1].min()), "to": float(branch.values[i:j + 1].max()),
                     "first point": i, "last point": j, "starts at": before[0] if before else None,
                     "ends at": after[0] if after else None})
        i = j + 1
    return rows


def bounding(branch: Branch) -> list:
    """The bifurcations that end a stable stretch of ``branch`` (at either end)."""
    out = []
    for s in stable_stretches(branch):
        out += [b for b in (s["starts at"], s["ends at"]) if b is not None and b not in out]
    return out


def _describe(bif) -> str:
    return "end of the branch" if bif is None else f"{bif.kind} at {bif.value:.5g}"


def stretch_table(branches: dict[str, Branch]) -> pd.DataFrame:
    """Every stable stretch of every branch, with what bounds it."""
    rows = []
    for name, br in branches.items():
        for s in stable_stretches(br):
            rising = br.values[s["last point"]] >= br.values[s["first point"]]
            low, high = (s["starts at"], s["ends at"]) if rising else (s["ends at"], s["starts at"])
            rows.append({"branch": name, "period": br.period, "Omega from": s["from"], "Omega to": s["to"],
                         "points": s["last point"] - s["first point"] + 1, "bounded below by": _describe(low),
                         "bounded above by": _describe(high)})
    return pd.DataFrame(rows)


def bifurcation_table(branches: dict[str, Branch]) -> pd.DataFrame:
    """Every bifurcation located on every branch; a period doubling that was switched at says whether the
    period-2 orbit born there starts stable (supercritical) or unstable (subcritical)."""
    rows = []
    for name, br in branches.items():
        for b in br.bifurcations:
            row = {"branch": name, **b.row()}
            child = branches.get(f"period-2 from PD at {b.value:.4f}")
            if b.kind == "PD" and child is not None:
                row["criticality"] = ("no period-2 orbit found" if not len(child) else
                                      "supercritical (stable period-2 born)" if child.stable[:3].all() else
                                      "subcritical (unstable period-2 orbit)")
            rows.append(row)
    cols = ["branch", "kind", "name", "Omega", "period", "multiplier_re", "multiplier_im", "located", "bracket",
            "criticality"]
    df = pd.DataFrame(rows)
    return df.reindex(columns=[c for c in cols if c in df.columns or c == "criticality" or not rows])


def boundary_table(branches: dict[str, Branch]) -> pd.DataFrame:
    """For each boundary of the paper's table inside the branch's range: the nearest bifurcation below and above
    it that ends a stable stretch of the period-1 branch (where a stable period-1 response is lost)."""
    ends = [b for name in ("period-1 down", "period-1 up") for b in bounding(branches[name])]
    rows = []
    for omega in sorted({r[1] for r in REGIMES[:-1]}):
        if not RANGE[0] <= omega <= RANGE[1]:
            continue
        row = {"paper boundary": omega}
        for side, sign in (("below", -1.0), ("above", 1.0)):
            on_side = [b for b in ends if (b.value > omega) == (sign > 0)]
            near = min(on_side, key=lambda b, w=omega: abs(b.value - w), default=None)
            row[f"nearest {side}"] = "none in range" if near is None else f"{near.kind} at {near.value:.5g}"
            row[f"distance {side}"] = np.nan if near is None else near.value / omega - 1.0
        rows.append(row)
    return pd.DataFrame(rows)


def points_table(branches: dict[str, Branch]) -> pd.DataFrame:
    """Every point of every branch (the Branch frames, with a ``branch`` column)."""
    return pd.concat([br.to_frame().assign(branch=name) for name, br in branches.items() if len(br)],
                     ignore_index=True)
