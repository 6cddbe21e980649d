"""Throughput of the lane-batched kernel against the scalar kernel, side by side in one run, whether LLVM vectorised
the lane loops, the lane entries' cold compile time, and a 400-point classification sweep with and without lanes;
writes the "lanes" section of docs/performance.md.

    python benchmarks/bench_lanes.py [--steps N] [--repeat R] [--points P] [--no-write]

Each case advances the same points, one at a time through ``Integrator.advance_steps`` on the specialised scalar kernel
and together through ``LaneBatch.advance_steps``, with the same numerics and options; every output is checked equal to
the bit before the times are written. The scalar C reference is benchmarks/c/gear_rk4.c (plain steps: it has no
tangent or twin).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from _docs import frames_equal, write_section, written_by

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import nldyn  # noqa: E402
from nldyn.execution import LANE_BATCH_LANES  # noqa: E402
from nldyn.integrator import Integrator, plan_steps  # noqa: E402
from nldyn.lanes import LaneBatch  # noqa: E402
from nldyn.models import curve_face_gear, duffing  # noqa: E402


def cases(lanes: int):
    """(what, system, points, steps per period, advance options, tangents, twin)."""
    gear = curve_face_gear()
    omegas = np.linspace(0.7, 1.4, lanes)
    points = [gear.params(Omega=w) for w in omegas]
    yield ("gear, plain steps (tabulated excitation, backlash switches, split steps)", gear, points, None, {}, 0,
           False)
    S = nldyn.DEFAULT_NUMERICS.steps_per_section
    yield ("gear, the classification's measuring window: 1 tangent, twin, renormalised and sampled every section",
           gear, points, None, dict(sample_every=S, renorm_every=S, twin_d0=1e-8), 1, True)
    d = duffing()
    yield ("Duffing, plain steps (forcing evaluated in the right-hand side)", d,
           [d.params(gamma=g) for g in np.linspace(0.2, 0.5, lanes)], 256, {}, 0, False)


def timed(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


SPECIALISED = nldyn.DEFAULT_NUMERICS.replace(kernels="specialised")


def run_case(system, points, n_per, options, tangents, twin, steps, repeat):
    plans = [plan_steps(system, p, n_per) for p in points]
    integrators = [Integrator(system, p, plan.h, plan.steps_per_period, numerics=SPECIALISED)
                   for p, plan in zip(points, plans)]
    batch = LaneBatch(integrators)

    def cursors():
        return [integ.attach(integ.cursor(), tangents, 1e-8 if twin else 0.0) for integ in integrators]

    def scalar():
        cs = cursors()
        return cs, [integ.advance_steps(cur, steps, **options) for integ, cur in zip(integrators, cs)]

    def lanes():
        cs = cursors()
        return cs, batch.advance_steps(cs, steps, **options)

    batch.advance_steps(cursors(), 1000, **options)  # compile or load
    for integ, cur in zip(integrators, cursors()):
        integ.advance_steps(cur, 1000, **options)
    (sc, sk), (lc, lk) = scalar(), lanes()
    same = all(np.array_equal(a.u, b.u) and np.array_equal(a.Y, b.Y) and np.array_equal(a.twin, b.twin)
               for a, b in zip(sc, lc))
    same &= all(np.array_equal(getattr(a, f), getattr(b, f)) for a, b in zip(sk, lk)
                for f in ("samples", "tangent_log", "twin_log", "region_counts", "extent"))
    t_scalar, t_lanes = timed(scalar, repeat), timed(lanes, repeat)
    per = steps * len(points)
    pieces = sum(k.extra_pieces for k in sk) / per
    return 1e9 * t_scalar / per, 1e9 * t_lanes / per, same, pieces


_ASM_PROBE = """
import json, re, sys, time
import numpy as np
from nldyn._kernels import binding
from nldyn._kernels.header import lane_count
from nldyn._kernels.resolve import resolve
from nldyn.integrator import Integrator, plan_steps
from nldyn.lanes import LaneBatch
from nldyn.models import curve_face_gear
gear = curve_face_gear()
its = [Integrator(gear, p, plan_steps(gear, p).h, plan_steps(gear, p).steps_per_period)
       for p in [gear.params(Omega=w) for w in np.linspace(0.7, 1.4, lane_count())]]
batch = LaneBatch(its[:1])
# compiled here, in memory (numba shows no assembly of code loaded from its cache, where a builder puts it)
kernels = binding.in_memory(gear.name, resolve(gear), binding.sizes_of(gear))
out = {}
for m in (0, 1):
    entry = kernels.integrate_lanes.entries[(m, bool(m), True, True)]
    requests = [i.request(i.attach(i.cursor(), m, 1e-8 * m), 100, renorm_every=64, twin_d0=1e-8 * m) for i in its]
    engine = type(batch.engine)(its[0])
    start = time.perf_counter()
    engine.call(requests, entry)
    seconds = time.perf_counter() - start
    asm = "\\n".join(entry.inspect_asm().values())
    out[m] = {"packed": len(re.findall(r"\\bv(?:add|sub|mul|div)pd\\b", asm)),
              "scalar": len(re.findall(r"\\bv(?:add|sub|mul|div)sd\\b", asm)),
              "fma": len(re.findall(r"\\bvf(?:n?m)(?:add|sub)", asm)),
              "gather": len(re.findall(r"\\bvgather", asm)), "seconds": seconds}
print(json.dumps(out))
"""


def vector_instructions() -> dict:
    """Per lane entry of the gear (plain, and with 1 tangent and the twin; tabulated, split): packed against
    scalar double arithmetic, fused multiply-adds and gathers in its assembly, and its cold compile time, in a
    child process with empty caches (numba cannot show the assembly of code it loaded from its cache)."""
    import json
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NLDYN_CACHE_DIR": f"{tmp}/nldyn", "NUMBA_CACHE_DIR": f"{tmp}/numba",
               "PYTHONPATH": str(ROOT)}
        out = subprocess.run([sys.executable, "-c", _ASM_PROBE], env=env, capture_output=True, text=True, check=True)
        return {int(k): v for k, v in json.loads(out.stdout.strip().splitlines()[-1]).items()}


def c_plain_step(repeat: int) -> float | None:
    """ns per tabulated, split gear step of benchmarks/c/gear_rk4.c (gcc, same arithmetic), or None without gcc."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_core import run_c

    gear = curve_face_gear()
    p = gear.params(Omega=0.8)
    got = run_c(2_000_000, repeat, ["-ffp-contract=off"], plan_steps(gear, p), p.kernel)
    return None if got is None else float(got[0][2])


def sweep_times(points: int) -> dict:
    """Wall seconds of the --points fixed-seeding classification sweep of bench_sweep.py on 1 and 2 workers, with
    lanes (lane_batch_lanes = LANE_BATCH_LANES) and without; and whether the frames are equal in every column."""
    gear = curve_face_gear()
    values = np.geomspace(0.01, 5.0, points)
    out, frames = {}, {}
    for lanes in (LANE_BATCH_LANES, 0):
        numerics = SPECIALISED.replace(lane_batch_lanes=lanes)
        for workers in (1, 2):
            best = np.inf
            for _ in range(2):
                start = time.perf_counter()
                sw = nldyn.sweep(gear, "Omega", values, seeding="fixed", workers=workers, progress=False,
                                 numerics=numerics)
                best = min(best, time.perf_counter() - start)
            out[lanes > 0, workers] = best
            frames[lanes > 0, workers] = sw.to_frame()
    out["equal"] = frames_equal(frames[True, 2], frames[False, 2])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--points", type=int, default=400)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    from nldyn._kernels.header import lane_count

    n_lanes = lane_count()
    rows = []
    for what, system, points, n_per, options, tangents, twin in cases(n_lanes):
        scalar, lane, same, pieces = run_case(system, points, n_per, options, tangents, twin, args.steps,
                                              args.repeat)
        if not same:
            raise SystemExit(f"{what}: lanes and scalar kernel differ; no timing written")
        rows.append(f"| {what} | {pieces:.2%} | {scalar:.1f} | {lane:.1f} | {scalar / lane:.2f}x |")
    c_ns = c_plain_step(args.repeat)
    c_row = ("| scalar C reference (benchmarks/c/gear_rk4.c, gcc -O3 -march=native -ffp-contract=off), plain "
             f"tabulated split steps at Omega 0.8 | | {c_ns:.1f} | | |" if c_ns is not None else
             "| scalar C reference | (gcc not found) | | | |")
    asm = vector_instructions()
    sweep = sweep_times(args.points)
    text = "\n".join([
        "## Lanes", "",
        f"{written_by('bench_lanes.py')}; {n_lanes} lanes "
        f"(AVX2 or AVX-512: 8, else 4), {args.steps} steps per point from rest, best of {args.repeat}, one process. Every "
        "output of every lane (state, tangents, twin, samples, logs, region counts, extent) equals the scalar "
        "kernel's to the bit (checked before timing). The gear points are Omega 0.7 .. 1.4 of `curve-face-gear` "
        "(defaults), each with its own step and table; split pieces are the extra pieces per step.", "",
        "| case | split pieces per step | scalar kernel [ns per step and point] | lanes [ns per step and point] "
        "| speed-up |", "| --- | ---: | ---: | ---: | ---: |", *rows, c_row, "",
        "Assembly of the gear's lane entries (numba `inspect_asm`, tabulated and split, compiled afresh): plain: "
        f"{asm[0]['packed']} packed and {asm[0]['scalar']} scalar double additions, subtractions, multiplications "
        f"and divisions, {asm[0]['gather']} gathers; with tangent and twin: {asm[1]['packed']} packed, "
        f"{asm[1]['scalar']} scalar, {asm[1]['gather']} gathers; fused multiply-adds: {asm[0]['fma']} and "
        f"{asm[1]['fma']}. Cold compile of each entry (in memory, with its first call): "
        f"{asm[0]['seconds']:.0f} s plain, {asm[1]['seconds']:.0f} s with tangent and twin.", "",
        f"A {args.points}-point fixed-seeding classification sweep (the one of the Sweeps section), wall time: "
        f"1 worker {sweep[False, 1]:.1f} s without lanes, {sweep[True, 1]:.1f} s with; 2 workers "
        f"{sweep[False, 2]:.1f} s without, {sweep[True, 2]:.1f} s with. Frames equal in every column: "
        f"{sweep['equal']}.",
    ])
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "lanes", text)


if __name__ == "__main__":
    main()
