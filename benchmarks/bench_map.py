"""A 2-D regime map (Omega x total backlash of the gear) with lanes and without; writes the "map" section of
docs/performance.md.

    python benchmarks/bench_map.py [--omegas 100] [--backlash 100] [--workers 2] [--no-write]

The map is ``nldyn.sweep(gear, "Omega", ..., param2="backlash", ...)`` at default numerics and seeding (each
backlash row a continuation chain in Omega: the rows' next points share the lanes), classified point by point,
once with lanes (``numerics.execution.lane_batch_lanes`` = 4, the default on a CPU with AVX-512) and once with each
point alone on the scalar kernel (``lane_batch_lanes = 0``, the default elsewhere). Wall times, points per second, and whether the two frames are equal in every
column (labels included). Run time on 2 cores: about 6 minutes with the defaults.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _docs import frames_equal, write_section, written_by  # noqa: E402

import nldyn  # noqa: E402
from nldyn.execution import LANE_BATCH_LANES  # noqa: E402
from nldyn.models import curve_face_gear  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--omegas", type=int, default=100)
    ap.add_argument("--backlash", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    gear = curve_face_gear()
    omegas = np.geomspace(0.01, 5.0, args.omegas)
    backlash = np.linspace(5.0, 200.0, args.backlash)
    nldyn.classify(gear, {"Omega": 1.0}, transient=1, periods=1)
    times, frames = {}, {}
    for lanes in (LANE_BATCH_LANES, 0):
        numerics = nldyn.DEFAULT_NUMERICS.replace(lane_batch_lanes=lanes, kernels="specialised")
        start = time.perf_counter()
        mp = nldyn.sweep(gear, "Omega", omegas, param2="backlash", values2=list(backlash), workers=args.workers,
                         progress=False, numerics=numerics)
        times[lanes > 0] = time.perf_counter() - start
        frames[lanes > 0] = mp.to_frame()
        print(f"lanes {lanes}: {times[lanes > 0]:.1f} s", flush=True)
    a, b = frames[True], frames[False]
    equal = frames_equal(a, b)
    same_labels = float((a["label"] == b["label"]).mean())
    n = args.omegas * args.backlash
    text = "\n".join([
        "## Regime map in lanes", "",
        f"{written_by('bench_map.py')}. A "
        f"{args.omegas} x {args.backlash} map of `curve-face-gear` (defaults): Omega log-spaced on [0.01, 5], "
        f"total backlash 2b on [5, 200] um, default numerics and seeding (each backlash row a continuation "
        f"chain), {args.workers} workers, {n} points classified.", "",
        "| run | wall time (s) | points/s |", "| --- | ---: | ---: |",
        f"| scalar kernel, one point at a time (`lane_batch_lanes=0`) | {times[False]:.1f} | {n / times[False]:.0f} |",
        f"| lanes (`lane_batch_lanes={LANE_BATCH_LANES}`; the default with AVX-512) | {times[True]:.1f} | "
        f"{n / times[True]:.0f} |", "",
        f"Speed-up {times[False] / times[True]:.2f}x. Frames equal in every column: {equal}; labels the same at "
        f"{same_labels:.1%} of the points.",
    ])
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "map", text)


if __name__ == "__main__":
    main()
