"""Benchmark of periodic orbits and continuation; rewrites the "orbits" section of docs/performance.md.

    python benchmarks/bench_orbits.py [--repeat 5] [--no-write]

- The cost of a refined periodic label: ``nldyn.classify`` (``refine=True``, the default: the reading
  checked by Newton) against ``classify(..., refine=False)`` on the curve-face gear (preset 'paper', evidence off, as sweeps call it) at Omega = 0.5, 0.8,
  1.5 and 4 (all periodic), median of --repeat warm runs each. The issue's bound: at most 20 % more.
- One Newton iteration against one plain period: the stroboscopic map with and without the dim tangent
  vectors of the monodromy matrix, at Omega = 0.8.
- Continuation of the gear's period-1 branch from Omega = 0.8 down to 0.3 and up to 5 (default numerics,
  one process, kernels compiled): points and seconds. The issue's bound: at least 200 points in at most 60 s.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import nldyn
from nldyn.analysis.orbits.shooting import periodic_orbit
from nldyn.analysis.running.periodmap import PeriodMap
from nldyn.models import curve_face_gear
from nldyn.reproduce.branches import DS_MAX

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _docs import write_section  # noqa: E402


def median_ms(fn, repeat: int) -> float:
    fn()  # compile / warm
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3


def _span(counts) -> str:
    counts = sorted(counts)
    return f"{counts[0]}" if counts[0] == counts[-1] else f"{counts[0]}-{counts[-1]}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    gear = curve_face_gear("paper")
    rows = []
    for omega in (0.5, 0.8, 1.5, 4.0):
        p = gear.params(Omega=omega)
        plain = median_ms(lambda p=p: nldyn.classify(gear, p, evidence=False, refine=False), args.repeat)
        refined = median_ms(lambda p=p: nldyn.classify(gear, p, evidence=False), args.repeat)
        c = nldyn.classify(gear, p, evidence=False)
        rows.append((omega, c.label, c.orbit.iterations if c.orbit else None, plain, refined))
    p = gear.params(Omega=0.8)
    orbit = periodic_orbit(gear, p)
    smap = PeriodMap(gear, p, 1, orbit.steps_per_period, nldyn.DEFAULT_NUMERICS)
    bare = median_ms(lambda: smap.image(orbit.state, tangents=False), args.repeat)
    tangent = median_ms(lambda: smap.image(orbit.state, tangents=True), args.repeat)
    nldyn.continuation(gear, p, "Omega", 0.8, 0.79, max_steps=3)  # warm
    t = time.perf_counter()
    # the report's largest arclength step for this preset, whose state is hundreds of um (nldyn/reproduce/branches.py)
    down = nldyn.continuation(gear, p, "Omega", 0.8, 0.3, max_steps=2000, ds_max=DS_MAX)
    up = nldyn.continuation(gear, p, "Omega", 0.8, 5.0, max_steps=2000, ds_max=DS_MAX)
    seconds = time.perf_counter() - t
    points = len(down) + len(up)
    lines = [
        "## Periodic orbits and continuation",
        "",
        f"`python benchmarks/bench_orbits.py` ({platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"nldyn {nldyn.__version__}, {time.strftime('%Y-%m-%d')}). Curve-face gear, preset 'paper', default numerics "
        f"({orbit.steps_per_period} steps per period at Omega = 0.8).",
        "",
        "### A periodic label checked by Newton (`classify`, `refine=True` by default) against one that is not",
        "",
        "| Omega | label | Newton iterations | classify, refine=False [ms] | classify [ms] | extra |",
        "| ---: | --- | ---: | ---: | ---: | ---: |",
    ]
    for omega, label, its, plain, refined in rows:
        lines.append(f"| {omega:g} | {label} | {its} | {plain:.1f} | {refined:.1f} | {refined / plain - 1:+.1%} |")
    lines += [
        "",
        "Newton starts from the settled state, which is on the orbit to the section tolerance: here it needed "
        f"{_span(r[2] for r in rows)} iterations, so the cost is the one evaluation of the "
        "period map with the monodromy's tangent vectors that checks the residual and gives the multipliers (an "
        "iteration costs one more). The target: at most 20 % more.",
        "",
        f"One period of the map at Omega = 0.8: {bare:.2f} ms plain, {tangent:.2f} ms with the 2 tangent vectors "
        f"of the monodromy matrix (x{tangent / bare:.2f}).",
        "",
        "### Continuation of the gear's period-1 branch, Omega 0.8 -> 0.3 and 0.8 -> 5",
        "",
        f"{points} points ({len(down)} down, {len(up)} up), {len(down.bifurcations) + len(up.bifurcations)} "
        f"bifurcations located, {seconds:.1f} s in one process ({1e3 * seconds / points:.1f} ms per point, "
        "corrector, multipliers and bifurcation location included). The target: at least 200 points "
        "in at most 60 s on these 2 cores.",
    ]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "orbits", text)


if __name__ == "__main__":
    main()
