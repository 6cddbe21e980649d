"""Basins of attraction of the gear on a grid of starts, and what the early stop and the lanes give; writes the
"basins" section of docs/performance.md.

    python benchmarks/bench_basins.py [--n 200] [--workers 2] [--no-write]

The basins are ``nldyn.basins(gear, {"backlash": 100, "Omega": 2.2}, {"u": ..., "v": ...})`` on an n x n grid of
|u|, |v| <= 1500 (the ``paper`` preset; four coexisting period-1 orbits), with the fast kernels compiled (warm).
Runs: the default (tracking on the scalar kernel), the same with lanes (``lane_batch_lanes`` = 4, the default only
with AVX-512), serially in one process, and one killed by SIGKILL half way and resumed from its checkpoint; the
labels of all four are compared. Without the early stop every start would be classified in full: that cost is
measured on 100 starts of the grid and scaled to n x n (an estimate, said so). Run time on 2 cores with n = 200:
about 3 minutes.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _docs import write_section, written_by  # noqa: E402

import nldyn  # noqa: E402
from nldyn.execution import LANE_BATCH_LANES  # noqa: E402
from nldyn.models import curve_face_gear  # noqa: E402

POINT = {"backlash": 100.0, "Omega": 2.2}
KILLED = """
import sys
import numpy as np
import nldyn
from nldyn.models import curve_face_gear
axis = np.linspace(-1500, 1500, {n})
nldyn.basins(curve_face_gear("paper"), {point!r}, {{"u": axis, "v": axis}}, workers={workers}, progress=False,
             checkpoint=sys.argv[1])
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    gear = curve_face_gear("paper")
    axis = np.linspace(-1500.0, 1500.0, args.n)
    grid = {"u": axis, "v": axis}
    specialised = nldyn.DEFAULT_NUMERICS.replace(kernels="specialised")
    nldyn.basins(gear, POINT, {"u": axis[::20], "v": axis[::20]}, numerics=specialised, workers=1, progress=False)
    times, results = {}, {}
    runs = (("default", specialised, args.workers), ("lanes", specialised.replace(lane_batch_lanes=LANE_BATCH_LANES),
                                                     args.workers), ("serial", specialised, 1))
    for name, numerics, workers in runs:
        start = time.perf_counter()
        results[name] = nldyn.basins(gear, POINT, grid, numerics=numerics, workers=workers, progress=False)
        times[name] = time.perf_counter() - start
        print(f"{name}: {times[name]:.1f} s", flush=True)
    b = results["default"]
    resumed, before, total = _killed_and_resumed(args.n, args.workers, gear, grid, specialised)
    same = {name: bool(np.array_equal(r.labels, b.labels)) for name, r in results.items()}
    same["resumed"] = bool(np.array_equal(resumed.labels, b.labels))
    sample = np.linspace(0, args.n * args.n - 1, 100).round().astype(int)
    starts = b.starts().reshape(-1, 2)[sample]
    start = time.perf_counter()
    for u0 in starts:
        nldyn.classify(gear, POINT, u0=u0, evidence=False, numerics=specialised)
    per_start = (time.perf_counter() - start) / len(sample)
    brute = per_start * args.n * args.n / args.workers
    mean_steps = float(b.steps[~b.classified].mean())
    n = args.n * args.n
    text = "\n".join([
        "## Basins of attraction", "",
        f"{written_by('bench_basins.py')}. `nldyn.basins` of `curve-face-gear` (preset `paper`) at 2b = 100 um, "
        f"Omega = 2.2, on a {args.n} x {args.n} grid of (u, v) in [-1500, 1500]^2: {len(b.attractors)} attractors "
        f"(fractions {', '.join(f'{v:.3f}' for v in b.fractions.values())}), fast kernels compiled.", "",
        "| run | wall time (s) | starts/s | labels equal to the default run |", "| --- | ---: | ---: | --- |",
        f"| default: {args.workers} workers, tracking on the scalar kernel | {times['default']:.1f} | "
        f"{n / times['default']:.0f} | - |",
        f"| lanes (`lane_batch_lanes={LANE_BATCH_LANES}`), {args.workers} workers | {times['lanes']:.1f} | "
        f"{n / times['lanes']:.0f} | {same['lanes']} |",
        f"| serial, 1 process | {times['serial']:.1f} | {n / times['serial']:.0f} | {same['serial']} |",
        f"| killed by SIGKILL after {before} of {total} tracking tasks, then resumed | - | - | {same['resumed']} |",
        "",
        f"**Early stop.** {b.meta['starts_classified']} starts were classified in full (the discovery starts); "
        f"every other start was tracked for {mean_steps:.2f} forcing periods on average before an attractor captured "
        f"it. Classifying every start instead (classify, default numerics, {per_start * 1e3:.0f} ms per start, "
        f"measured on 100 starts of the grid) would take about {brute:.0f} s on {args.workers} workers: the early "
        f"stop gives about {brute / times['default']:.0f}x.", "",
        f"**Lanes.** {times['default'] / times['lanes']:.2f}x on this CPU (4 lanes, AVX2). Tracking runs one start "
        "for a few map steps per kernel call; its Python per call (the map, the capture test) weighs as much as the "
        "steps, so the lanes cannot pay it back here, as in whole sweeps (\"Lanes in a whole sweep\").",
    ])
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "basins", text)


def _killed_and_resumed(n: int, workers: int, gear, grid, numerics):
    """Run the basins in a child process, SIGKILL it when half of its tracking tasks are saved, resume here."""
    folder = Path(tempfile.mkdtemp()) / "ck"
    script = folder.parent / "run.py"
    script.write_text(KILLED.format(n=n, point=POINT, workers=workers))
    proc = subprocess.Popen([sys.executable, str(script), str(folder)])
    tracked = folder / "round-0-track"
    total = -(-(n * n - 25) // min(128, max(8, -(-n * n // 64))))
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and len(list(tracked.glob("point-*.npz"))) < total // 2:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = len(list(tracked.glob("point-*.npz")))
    resumed = nldyn.basins(gear, POINT, grid, numerics=numerics, workers=workers, progress=False, checkpoint=folder,
                           resume=True)
    return resumed, before, total


if __name__ == "__main__":
    main()
