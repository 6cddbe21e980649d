"""Calibration: which reading of what the paper leaves unstated reproduces its regime table best?

A *reading* is a set of overrides of the curve-face gear model's assumed parameters and reading
switches (MODEL.md). Stage A crosses the three that change the forcing most (I2 = 0.83 or 0.083, the sign
of the inertial torque, coupled or fixed input speed); stage B varies k, e1, the radius convention and the
mu formula one at a time around the best of stage A. Each reading is scored by a fixed-seeding sweep on a
log-spaced Omega grid: the fraction of grid points whose class agrees with the paper, and the boundaries.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from ..models import curve_face_gear
from ..numerics import DEFAULT_NUMERICS, Numerics
from ..sweeps import sweep
from .paper import boundaries, score

STAGE_A = {"I2": (0.83, 0.083), "inertia_sign": (1.0, -1.0, 0.0), "speed_coupling": (1.0, 0.0)}
STAGE_B = {"k": (0.05, 0.15), "e1": (5.0, 20.0), "radius_convention": (1.0,), "mu_formula": (1.0,)}
QUICK_A = {"I2": (0.83, 0.083), "inertia_sign": (1.0, 0.0)}


def describe(reading: dict) -> str:
    return ", ".join(f"{k}={v:g}" for k, v in reading.items()) or "MODEL.md defaults"


def evaluate(reading: dict, omegas: np.ndarray, numerics: Numerics, workers, progress: bool) -> tuple[dict, pd.DataFrame]:
    """Score one reading: (summary row, the sweep's frame)."""
    gear = curve_face_gear()
    sw = sweep(gear, "Omega", omegas, params=reading, seeding="fixed", numerics=numerics, workers=workers,
               progress=progress)  # fmt: skip
    df = sw.to_frame()
    row = {"reading": describe(reading), **reading, **score(df)}
    for b in boundaries(df):
        row[f"boundary {b['paper']:g}"] = b["found"]
    row["labels"] = ", ".join(f"{k} {v}" for k, v in df["label"].value_counts().items())
    return row, df


def calibrate(omegas: np.ndarray, quick: bool = False, numerics: Numerics = DEFAULT_NUMERICS, workers=None,
              progress: bool = True) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:  # fmt: skip
    """Run both stages (stage A only, reduced, with ``quick``). Returns the score table, best first, and the
    sweep frame of every reading by its description."""
    rows, frames = [], {}
    grid = QUICK_A if quick else STAGE_A
    readings = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())]
    for r in readings:
        row, df = evaluate(r, omegas, numerics, workers, progress)
        rows.append(row)
        frames[row["reading"]] = df
    if not quick:
        best = max(rows, key=lambda r: r["agreement"])
        base = {k: best[k] for k in grid}
        for name, values in STAGE_B.items():
            for v in values:
                r = {**base, name: v}
                row, df = evaluate(r, omegas, numerics, workers, progress)
                rows.append(row)
                frames[row["reading"]] = df
    table = pd.DataFrame(rows).sort_values("agreement", ascending=False, kind="stable").reset_index(drop=True)
    return table, frames
