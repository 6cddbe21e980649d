"""Cost of one RK4 step on the generic kernel against the specialised kernel of the same system, side by side in one
run, and what each costs to compile; writes the "tiers" section of docs/performance.md.

    python benchmarks/bench_tiers.py [--steps N] [--repeat R] [--no-write]

Each case advances the same point the same number of steps on both kernels (numerics.execution.kernels "generic" and
"specialised"); the final states, samples and logs are checked equal to the bit before the times are written. The
compile times are this machine's measurements (compile_costs.json in the kernels folder, written by the builders).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from _docs import write_section, written_by

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import nldyn  # noqa: E402
from nldyn._kernels import build  # noqa: E402
from nldyn.integrator import Integrator, plan_steps  # noqa: E402
from nldyn.models import curve_face_gear, duffing  # noqa: E402

MODES = {"plain steps": dict(tangents=0, twin=False),
         "1 tangent and the twin (a classification's window)": dict(tangents=1, twin=True)}


def cases():
    """(what, system, point, steps per period)."""
    gear = curve_face_gear(preset="paper")
    yield "gear (tabulated excitation, backlash, split steps), Omega 0.8", gear, gear.params(Omega=0.8), None
    d = duffing()
    yield "Duffing (forcing in the right-hand side, analytic jac)", d, d.params(), 256


def step_ns(system, point, n_per, tier, tangents, twin, steps, repeat):
    numerics = nldyn.DEFAULT_NUMERICS.replace(kernels=tier)
    plan = plan_steps(system, point, n_per, numerics)
    integ = Integrator(system, point, plan.h, plan.steps_per_period, numerics=numerics)
    options = dict(sample_every=256, renorm_every=256 if (tangents or twin) else 0, twin_d0=1e-8 if twin else 0.0)
    best, out = np.inf, None
    for _ in range(repeat + 1):  # the first run loads (or compiles) the entry
        cur = integ.attach(integ.cursor(), tangents, 1e-8 if twin else 0.0)
        start = time.perf_counter()
        chunk = integ.advance_steps(cur, steps, **options)
        best = min(best, time.perf_counter() - start) if out is not None else best
        out = (cur.u, cur.Y, cur.twin, chunk.samples, chunk.tangent_log, chunk.twin_log)
    return 1e9 * best / steps, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=400_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    rows = []
    for what, system, point, n_per in cases():
        for mode, opts in MODES.items():
            generic, a = step_ns(system, point, n_per, "generic", steps=args.steps, repeat=args.repeat, **opts)
            special, b = step_ns(system, point, n_per, "specialised", steps=args.steps, repeat=args.repeat, **opts)
            if not all(np.array_equal(x, y) for x, y in zip(a, b)):
                raise SystemExit(f"{what}, {mode}: the kernels differ; no timing written")
            rows.append(f"| {what} | {mode} | {generic:.1f} | {special:.1f} | {generic / special:.2f} |")
    costs = build.costs()

    def median(kind):
        found = costs.get(kind)
        return f"{statistics.median(found):.0f} s (median of {len(found)})" if found else "not measured"

    text = "\n".join([
        "## Kernel tiers", "",
        f"{written_by('bench_tiers.py')}; {args.steps} steps from rest, best of {args.repeat}, one process. The "
        "generic kernel (compiled once per machine) calls the system's functions through their C wrappers; the "
        "specialised one has them inlined ([numerics](numerics.md), [\"Compilation and caching\"]"
        "(numerics.md#compilation-and-caching)). Every output was "
        "checked equal to the bit first.", "",
        "| system | steps | generic [ns per step] | specialised [ns per step] | generic / specialised |",
        "| --- | --- | ---: | ---: | ---: |", *rows, "",
        f"Compile times on this machine (builders, `compile_costs.json`): the generic kernel {median('generic')}; "
        f"one specialised scalar entry {median('scalar')}; one lane entry {median('lanes')}. A new system's "
        "wrappers for the generic kernel compile with its own functions, in about a second (`First results`).",
    ])
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "tiers", text)


if __name__ == "__main__":
    main()
