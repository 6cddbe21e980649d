"""Benchmark of the paper's calibration; rewrites the "calibration" section of docs/performance.md.

    python benchmarks/bench_calibrate.py [--budget 500] [--no-write]

- The search of ``nldyn calibrate --model curve-face-gear`` (nldyn/reproduce/calibration.py) with
  --budget readings on the 48 + 48-point Omega grid and the figure probes (4 + 6 points), on every core, no checkpoint, kernels already
  compiled: wall time of the search and of the held-out re-scoring, readings and points per second.
- The cost of one reading on the search grid by input-speed reading (coupled, fixed), which explains
  the total: with a fixed input speed a full excitation period is up to 311 mesh periods at Omega = 5.
Run time on 2 cores: about 15 minutes with the defaults (it is not part of run_all.py).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import nldyn
from nldyn.calibration import score_readings
from nldyn.reproduce import calibration as cal
from nldyn.reproduce.paper import target

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from _docs import write_section, written_by  # noqa: E402

COUPLED = {"k": 0.05, "e1": 30.0, "I2": 0.05, "alpha_u": 20.0, "inertia_sign": -1.0, "speed_coupling": 1.0,
           "radius_convention": 0.0}


def reading_cost(reading: dict) -> tuple[float, int]:
    """Wall seconds of one reading on the search grids, on every core, and its number of points."""
    t = time.perf_counter()
    frame, frames = score_readings(cal.gear(), [reading], target, cal.SEARCH_GRIDS, progress=False)
    return time.perf_counter() - t, reading_points()


def reading_points() -> int:
    """Points of one reading: the union of the table's Omega grids and every probe's points."""
    return (len(np.unique(np.concatenate(list(cal.TABLE_GRIDS.values()))))
            + sum(len(p.values) for p in cal.PROBES.values()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=cal.BUDGET)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    g = cal.gear()
    nldyn.classify(g, {"Omega": 1.0}, transient=1, periods=1, numerics=cal.CALIBRATION_NUMERICS)  # compile/load
    costs = {name: reading_cost({**COUPLED, "speed_coupling": sc}) for name, sc in (("coupled", 1.0), ("fixed", 0.0))}
    start = time.perf_counter()
    c = nldyn.calibrate(g, cal.SPACE, target, cal.SEARCH_GRIDS, budget=args.budget, holdout=cal.HOLDOUT_GRIDS,
                        holdout_top=cal.HOLDOUT_TOP, seed=cal.SEED, progress=True)
    total = time.perf_counter() - start
    df = c.to_frame()
    n_points = reading_points()
    held_points = len(np.unique(np.concatenate(list(cal.HOLDOUT_GRIDS.values()))))
    fixed = int((df["speed_coupling"] == 0).sum())
    text = f"""## Calibration

{written_by('bench_calibrate.py')}.

The search of `nldyn calibrate --model curve-face-gear` (space, grids and strategy in [reproduction](reproduction.md)),
budget {args.budget}, on {c.meta['where']}, no checkpoint, kernels already compiled; numerics
`CALIBRATION_NUMERICS` (the defaults without the twin exponent).

| what | value |
| --- | ---: |
| readings evaluated | {len(df)} (screen {int((df['stage'] == 'screen').sum())}, refinement {int((df['stage'] == 'refine').sum())}; {fixed} with a fixed input speed) |
| points per reading (search grids) | {n_points} |
| search and held-out re-scoring of the best {cal.HOLDOUT_TOP} ({held_points} points each) | {total / 60:.1f} min |
| readings per second | {len(df) / total:.2f} |
| best search score / held-out score | {c.search_score:.3f} / {c.holdout_score:.3f} |
| one reading, coupled input speed | {costs['coupled'][0]:.2f} s |
| one reading, fixed input speed | {costs['fixed'][0]:.2f} s |

Target: a 500-reading calibration on the 96-point grid in at most 15 minutes on 2 cores. A
reading with a fixed input speed costs {costs['fixed'][0] / costs['coupled'][0]:.0f}x a coupled one: its full
excitation period is the shaft's half-turn, up to 311 mesh periods at Omega = 5, and the transient and
measuring windows count full periods. The screen's successive halving drops those readings after its first
rung when they score worse.
"""
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "calibration", text)
        from nldyn.reproduce import timings

        # the whole-space search alone; the quoted "calibration_search" is the whole nldyn calibrate run (both
        # searches, held-out grids, maps), measured from the command
        timings.write({"calibration_whole_space_search": {
            "value": round(total / 60, 2), "unit": "min", "date": time.strftime("%Y-%m-%d"),
            "how": f"benchmarks/bench_calibrate.py: nldyn.calibrate of the curve-face gear, budget {args.budget}, "
                   f"search and held-out re-scoring, {c.meta['where']}, kernels compiled"}})


if __name__ == "__main__":
    main()
