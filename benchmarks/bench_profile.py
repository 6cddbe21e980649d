"""Where a sweep's time goes: the kernel by entry, the lane calls, the split steps, the tabulation, the analysis's
own Python and the pickling of the results; writes the "profile" section of docs/performance.md.

    python benchmarks/bench_profile.py [--points 400] [--repeat 3] [--json out.json] [--before before.json]
        [--no-write]

The 400-point fixed-seeding Omega sweep of the gear (the one of the Sweeps section) runs in this process (one
worker, so that every part can be timed): on the scalar kernel (``lane_batch_lanes=0``), in lanes, and on the
scalar kernel without split steps (``split_at_switches=False``: other results, the same work but the split path,
which bounds what the split path costs). The parts are timed by wrapping the functions that do them:

- kernel: each scalar kernel call (``steppers.advance_scalar``, by its entry: tangent count and twin), each lane
  call (``LaneEngine.call``: packing, the kernel entry and unpacking; the entry alone is timed too);
- tabulation: the excitation tables (``SystemKernels.tabulate``);
- the analysis's Python: a point's time less the kernel and tabulation time inside it (scalar run; median and
  90th percentile per point); in lanes, the sweep's time less its lane calls, scalar calls and tabulations;
- pickling: ``pickle.dumps`` and ``loads`` of every result, as a pool worker hands it to its parent.

``--json`` saves the numbers; ``--before`` reads those of an earlier commit (the same script run there, with
``PYTHONPATH`` pointing to its tree) and shows them beside these. Each configuration runs ``--repeat`` times,
alternating with the others, and its fastest run is shown. Run time: about 3 minutes per repeat.
"""

from __future__ import annotations

import argparse
import json
import pickle
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import nldyn  # noqa: E402
import nldyn.integrator as integrator_module  # noqa: E402
import nldyn.lanes as lanes_module  # noqa: E402
from nldyn import lane_engine  # noqa: E402
from nldyn._kernels import tiers  # noqa: E402
from nldyn._kernels.header import lane_count  # noqa: E402
from nldyn.execution import LANE_BATCH_LANES  # noqa: E402
from nldyn.models import curve_face_gear  # noqa: E402
from nldyn.sweeps import runner  # noqa: E402

ENTRY_NAMES = {(0, False): "plain steps (transient, waveform)", (1, True): "measuring window (tangent and twin)",
               (1, False): "tangent only", (0, True): "twin only"}


def entry_name(m: int, twinned: bool) -> str:
    return ENTRY_NAMES.get((m, twinned), f"{m} tangents{', twin' if twinned else ''}")


class Clock:
    """Seconds and counts of the wrapped parts of one sweep."""

    def __init__(self):
        self.seconds: dict[str, float] = defaultdict(float)
        self.steps: dict[str, int] = defaultdict(int)
        self.points: list[tuple[float, float]] = []  # (point seconds, kernel and tabulation seconds in it)
        self.in_kernel = 0.0  # running total of kernel and tabulation seconds (scalar run)
        self.pieces = 0
        self.all_steps = 0


def install(clock: Clock) -> None:
    """Wrap the timed functions (once per process; they report to ``clock.current``)."""
    scalar_advance = integrator_module.advance_scalar

    def advance(kernel, req, chunk_steps):
        start = time.perf_counter()
        chunk = scalar_advance(kernel, req, chunk_steps)
        dt = time.perf_counter() - start
        c = clock.current
        name = "scalar kernel: " + entry_name(req.key[0], req.key[1])
        c.seconds[name] += dt
        c.steps[name] += chunk.steps
        c.in_kernel += dt
        return chunk

    integrator_module.advance_scalar = advance
    lanes_module.advance_scalar = advance

    tabulate = tiers.SystemKernels.tabulate

    def tab(self, *args):
        start = time.perf_counter()
        tabulate(self, *args)
        dt = time.perf_counter() - start
        clock.current.seconds["tabulation"] += dt
        clock.current.in_kernel += dt

    tiers.SystemKernels.tabulate = tab

    call = lane_engine.LaneEngine.call

    def lane_call(self, requests, entry):
        m, twinned = max(r.tangents for r in requests), any(r.twinned for r in requests)
        before = [r.done for r in requests]

        def timed_entry(*args):
            start = time.perf_counter()
            entry(*args)
            clock.current.seconds["lane kernel entries alone"] += time.perf_counter() - start

        start = time.perf_counter()
        call(self, requests, timed_entry)
        c = clock.current
        name = "lane calls: " + entry_name(m, twinned)
        c.seconds[name] += time.perf_counter() - start
        c.steps[name] += sum(r.done - b for r, b in zip(requests, before))

    lane_engine.LaneEngine.call = lane_call

    run_point = runner.run_point

    def point(*args):
        c = clock.current
        k0, start = c.in_kernel, time.perf_counter()
        res = run_point(*args)
        c.points.append((time.perf_counter() - start, c.in_kernel - k0))
        return res

    runner.run_point = point

    advance_steps = integrator_module.Integrator.advance_steps

    def counted(self, *args, **kwargs):
        chunk = advance_steps(self, *args, **kwargs)
        clock.current.pieces += chunk.extra_pieces
        clock.current.all_steps += chunk.steps
        return chunk

    integrator_module.Integrator.advance_steps = counted


def profile(name: str, gear, values, numerics, clock_holder) -> dict:
    clock = Clock()
    clock_holder.current = clock
    start = time.perf_counter()
    sw = nldyn.sweep(gear, "Omega", values, seeding="fixed", workers=1, progress=False, numerics=numerics)
    wall = time.perf_counter() - start
    pickled = [pickle.dumps(r) for r in sw.results]
    t = time.perf_counter()
    for blob in pickled:
        pickle.loads(blob)
    unpickle = time.perf_counter() - t
    t = time.perf_counter()
    for r in sw.results:
        pickle.dumps(r)
    dump = time.perf_counter() - t
    kernel = sum(v for k, v in clock.seconds.items() if k.startswith(("scalar kernel", "lane calls", "tabulation")))
    py = [p - k for p, k in clock.points[1:]]  # the first is prepare_kernels's warm-up point
    return {"name": name, "wall": wall, "seconds": dict(clock.seconds), "steps": dict(clock.steps),
            "python_total": wall - kernel, "python_median_ms": 1e3 * float(np.median(py)) if py else None,
            "python_p90_ms": 1e3 * float(np.percentile(py, 90)) if py else None,
            "pickle_s": dump + unpickle, "pickle_mb": sum(map(len, pickled)) / 2**20,
            "pieces_per_step": clock.pieces / max(clock.all_steps, 1), "lanes": lane_count(),
            "frame": sw.to_frame()}


def table(runs: list[dict], points: int) -> str:
    parts = sorted({k for r in runs for k in r["seconds"]})
    head = "| part | " + " | ".join(r["name"] for r in runs) + " |\n| --- |" + " ---: |" * len(runs)
    rows = [head]
    for part in parts:
        cells = []
        for r in runs:
            s, n = r["seconds"].get(part), r["steps"].get(part)
            cells.append("" if s is None else f"{s:.2f} s" + (f" ({1e9 * s / n:.1f} ns/step)" if n else ""))
        rows.append(f"| {part} | " + " | ".join(cells) + " |")
    rows.append("| the analysis's Python and the scheduling (the rest) | "
                + " | ".join(f"{r['python_total']:.2f} s" for r in runs) + " |")
    rows.append("| per point: median, 90th percentile | " + " | ".join(
        f"{r['python_median_ms']:.1f}, {r['python_p90_ms']:.1f} ms" if r["python_median_ms"] is not None
        and "lanes" not in r["name"] else "" for r in runs) + " |")
    rows.append("| pickling the results (dumps + loads, not in the wall time) | " + " | ".join(
        f"{r['pickle_s']:.2f} s, {r['pickle_mb']:.0f} MB" for r in runs) + " |")
    rows.append("| split pieces per step | " + " | ".join(f"{r['pieces_per_step']:.2%}" for r in runs) + " |")
    rows.append("| **wall time** | " + " | ".join(f"**{r['wall']:.2f} s**" for r in runs) + " |")
    return "\n".join(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=3, help="runs of each configuration; the fastest is shown")
    ap.add_argument("--json", type=Path)
    ap.add_argument("--before", type=Path)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    from _docs import frames_equal, write_section, written_by

    gear = curve_face_gear()
    values = np.geomspace(0.01, 5.0, args.points)
    fast = nldyn.DEFAULT_NUMERICS.replace(kernels="specialised")
    configs = [("scalar kernel", fast.replace(lane_batch_lanes=0)),
               (f"lanes ({lane_count()})", fast.replace(lane_batch_lanes=LANE_BATCH_LANES)),
               ("scalar, no split steps (other results)", fast.replace(lane_batch_lanes=0, split_at_switches=False))]
    for _, numerics in configs:  # load (or compile) every kernel entry the sweeps use, outside the clocks
        nldyn.sweep(gear, "Omega", values[::25], seeding="fixed", workers=1, progress=False, numerics=numerics)

    class Holder:
        current = Clock()

    install(Holder)
    best: dict[str, dict] = {}
    for _ in range(args.repeat):  # the configurations alternate; each keeps its fastest run (a noisy machine)
        for name, numerics in configs:
            run = profile(name, gear, values, numerics, Holder)
            if name not in best or run["wall"] < best[name]["wall"]:
                best[name] = run
    runs = [best[name] for name, _ in configs]
    equal = frames_equal(runs[0]["frame"], runs[1]["frame"])
    for r in runs:
        r.pop("frame")
    if args.json:
        args.json.write_text(json.dumps(runs, indent=1))
    before = ""
    if args.before:
        old = json.loads(args.before.read_text())
        for r in old:
            r["name"] = "before: " + r["name"]
        before = ("\n\nThe same script at the commit before issue 31's work (4 lanes on this CPU then; the exponent's "
                  "statistics in numpy, its history at every block):\n\n" + table(old[:2], args.points))
    lanes_gain = runs[0]["wall"] / runs[1]["wall"]

    def kernel_of(run, prefixes=("scalar kernel", "lane calls")):
        return sum(v for k, v in run["seconds"].items() if k.startswith(prefixes))

    def per_step(run, part):
        s, n = run["seconds"].get(part, 0.0), run["steps"].get(part, 0)
        return 1e9 * s / n if n else float("nan")

    window, plain = ("scalar kernel: " + entry_name(1, True), "scalar kernel: " + entry_name(0, False))
    scalar, lanes, unsplit = runs
    text = f"""## Sweep profile

{written_by("bench_profile.py")}. The {args.points}-point fixed-seeding Omega sweep of `curve-face-gear` (defaults,
default numerics, the one of the Sweeps section) in one process, one worker, each part timed by wrapping the
function that does it (the script's docstring says which); each column is the fastest of {args.repeat} runs, the
columns alternating. Scalar and lane frames equal in every column: {equal}. "ns/step" is per step and point.

{table(runs, args.points)}{before}

Reading it:
- With lanes the kernel's time goes from {kernel_of(scalar):.2f} s to {kernel_of(lanes):.2f} s
  ({kernel_of(scalar) / kernel_of(lanes):.2f}x the scalar speed) and the sweep's from {scalar['wall']:.2f} s to {lanes['wall']:.2f} s
  ({lanes_gain:.2f}x). On a shared machine these vary from run to run more than the columns of one run do. In the
  sweep a lane step costs more than in `bench_lanes.py`'s batch of neighbouring points
  from rest (the "Lanes" section): here the lanes hold points in different phases, and a call leaves its
  vectorised loop at any lane's renormalisation, sample or split step ("Lanes in a whole sweep").
- The analysis's own Python ({scalar['python_total']:.2f} s, {scalar['python_median_ms']:.1f} ms per point at the
  median) is the same with and without lanes: with lanes it is {lanes['python_total'] / lanes['wall']:.0%} of the
  sweep.
- Splitting steps at the switching surfaces ({scalar['pieces_per_step']:.2%} extra pieces per step): without it the
  scalar measuring window takes {per_step(unsplit, window):.1f} ns per step against {per_step(scalar, window):.1f},
  the plain steps {per_step(unsplit, plain):.1f} against {per_step(scalar, plain):.1f} (other results: the
  trajectories differ, so this bounds the cost rather than measures it; "Split-enabled steps" below separates the
  cost of a split from that of the loop that can split).
"""
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "profile", text)


if __name__ == "__main__":
    main()
