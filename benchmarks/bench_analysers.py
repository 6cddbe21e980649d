"""Benchmark of the analysers; rewrites docs/performance-analysers.md.

    python benchmarks/bench_analysers.py [--repeat 5] [--no-write]

- One ``nldyn.classify`` call on the curve-face gear model at default numerics (Omega = 0.8, Table 1,
  automatic transient), median of --repeat warm runs, split into transient, section-only window,
  and the exponent window (tangent + twin), as the classifier's phases.
- The Lorenz largest exponent over the same span (dt = 0.005, 100 time units transient, 1000 measured)
  with nldyn (tangent method) and, if installed, pynamicalsys's ``lyapunov`` (its rk4, same dt), same
  machine, same run. pynamicalsys is installed for the benchmark only (``pip install pynamicalsys``).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

import nldyn
from nldyn.analysis.running.engine import Run
from nldyn.models import curve_face_gear, lorenz

ROOT = Path(__file__).resolve().parents[1]


def timed(fn, repeat):
    fn()  # compile / warm
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3, out


def classify_split(repeat):
    gear = curve_face_gear()
    p = gear.params(Omega=0.8)
    total, c = timed(lambda: nldyn.classify(gear, p), repeat)

    def phases():
        out = {}
        run = Run(gear, p)
        t = time.perf_counter()
        run.settle("auto")
        out["transient"] = time.perf_counter() - t
        state = (run.cursor.u.copy(), run.cursor.i)
        t = time.perf_counter()
        run.measure(tangents=0, twin=False)
        out["section window"] = time.perf_counter() - t
        run.cursor.u[:], run.cursor.i = state
        t = time.perf_counter()
        run.measure(tangents=1, twin=True)
        out["section + exponents window"] = time.perf_counter() - t
        return out

    phases()
    runs = [phases() for _ in range(repeat)]
    split = {k: statistics.median(r[k] for r in runs) * 1e3 for k in runs[0]}
    return total, split, c


def lorenz_times(repeat):
    dt, transient, span = 0.005, 100.0, 1000.0
    ours_ms, ours = timed(lambda: nldyn.lyapunov(lorenz(), method="tangent", dt=dt, duration=span,
                                                 transient=transient).value, repeat)
    try:
        from pynamicalsys import ContinuousDynamicalSystem
    except ImportError:
        return ours_ms, ours, None, None
    ds = ContinuousDynamicalSystem(model="lorenz system")
    ds.integrator("rk4", time_step=dt)
    u0 = np.array([1.0, 1.0, 1.0])
    theirs_ms, theirs = timed(lambda: float(np.atleast_1d(ds.lyapunov(u0, span + transient, parameters=[10.0, 28.0, 8 / 3],
                                                                      transient_time=transient, num_exponents=1))[0]),
                              repeat)
    return ours_ms, ours, theirs_ms, theirs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    total, split, c = classify_split(args.repeat)
    ours_ms, ours, theirs_ms, theirs = lorenz_times(args.repeat)
    rows = "\n".join(f"| {k} | {v:.1f} |" for k, v in split.items())
    if theirs_ms is None:
        peer = "pynamicalsys is not installed here: `pip install pynamicalsys` and rerun for the comparison."
    else:
        peer = (f"| pynamicalsys 1.x `lyapunov` (rk4, QR) | {theirs_ms:.0f} | {theirs:.4f} |\n\n"
                f"Ratio pynamicalsys / nldyn: {theirs_ms / ours_ms:.1f}x.")
    report = f"""# Performance of the analysers

Written by `python benchmarks/bench_analysers.py` on {time.strftime("%Y-%m-%d")} ({platform.machine()},
{os.cpu_count()} cores, Python {platform.python_version()}). Medians of {args.repeat} warm runs.

## One `classify` call, curve-face gear model, Omega = 0.8, default numerics

Result: {c.label}, transient {c.transient.periods} periods ({c.transient.outcome}), then
{c.sections.shape[0]} measured excitation periods (the adaptive window stopped early: settled periodic
response; 9 mesh periods each, 2304 steps per period). The parts below are timed with the full
{c.thresholds['measure_periods']}-period window, as a chaotic response would get.

| part | ms |
| --- | ---: |
| whole `classify` call | {total:.1f} |
{rows}

The exponent window advances the trajectory, the tangent vector and the twin trajectory in one loop; the
difference between the last two rows is the cost of both exponent estimates. The rest of the whole call
(beyond transient + exponent window) is the 0-1 test, the closed-curve test and the dense response period.

## Lorenz largest exponent, dt = 0.005, 100 transient + 1000 measured time units

| implementation | ms | exponent |
| --- | ---: | ---: |
| nldyn `lyapunov(method="tangent")` | {ours_ms:.0f} | {ours:.4f} |
{peer}
"""
    print(report)
    if not args.no_write:
        (ROOT / "docs" / "performance-analysers.md").write_text(report)


if __name__ == "__main__":
    main()
