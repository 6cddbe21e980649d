"""Step throughput of the lane-batched kernel against the scalar kernel, side by side in one run, and whether LLVM
vectorised the lane loops; writes the "lanes" section of docs/performance.md.

    python benchmarks/bench_lanes.py [--steps N] [--repeat R] [--no-write]

Each case advances the same points, one at a time through ``Integrator.advance`` and together through
``LaneBatch.advance`` (one kernel call per chunk), with the same numerics; the results are checked equal to the
bit before the times are written. Plain steps only: the lanes do not carry tangents or the twin yet.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numba
import numpy as np
from _docs import write_section

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from nldyn.integrator import Integrator, plan_steps  # noqa: E402
from nldyn.lanes import LaneBatch  # noqa: E402
from nldyn.models import curve_face_gear, duffing  # noqa: E402


def cases(lanes: int):
    gear = curve_face_gear(preset="paper")
    n_per = 9 * 256
    yield ("curve-face gear (paper preset), tabulated excitation, backlash switches, Omega 0.7 .. 1.4",
           gear, [gear.params(Omega=w) for w in np.linspace(0.7, 1.4, lanes)], n_per)
    d = duffing()
    yield ("Duffing, forcing evaluated in the right-hand side, gamma 0.2 .. 0.5", d,
           [d.params(gamma=g) for g in np.linspace(0.2, 0.5, lanes)], 256)


def timed(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def run_case(system, points, n_per, steps, repeat):
    integrators = [Integrator(system, p, plan_steps(system, p, n_per).h, n_per) for p in points]
    batch = LaneBatch(integrators)
    warm = 2 * n_per
    for integ in integrators:  # compile / load and leave the transient from rest
        integ.advance(integ.cursor(), warm)
    batch.advance([i.cursor() for i in integrators], warm)

    def scalar():
        out = []
        for integ in integrators:
            cur = integ.cursor()
            integ.advance(cur, steps)
            out.append(cur.u)
        return out

    def lanes():
        cursors = [i.cursor() for i in integrators]
        batch.advance(cursors, steps)
        return [c.u for c in cursors]

    same = all(np.array_equal(a, b) for a, b in zip(scalar(), lanes()))
    t_scalar, t_lanes = timed(scalar, repeat), timed(lanes, repeat)
    per = steps * len(points)
    return 1e9 * t_scalar / per, 1e9 * t_lanes / per, same


_ASM_PROBE = """
import json, re, sys
import numpy as np
from nldyn.integrator import Integrator, plan_steps
from nldyn.lanes import LaneBatch
from nldyn.models import curve_face_gear
gear = curve_face_gear(preset="paper")
its = [Integrator(gear, p, plan_steps(gear, p, 2304).h, 2304)
       for p in [gear.params(Omega=w) for w in np.linspace(0.7, 1.4, 8)]]
batch = LaneBatch(its)
batch.advance([i.cursor() for i in its], 100)
entry = getattr(sys.modules[batch.kernels.module_name], "integrate_lanes_entry")
asm = "\\n".join(entry.inspect_asm().values())
print(json.dumps({"packed": len(re.findall(r"\\bv(?:add|sub|mul|div)pd\\b", asm)),
                  "scalar": len(re.findall(r"\\bv(?:add|sub|mul|div)sd\\b", asm)),
                  "fma": len(re.findall(r"\\bvf(?:n?m)(?:add|sub)", asm)),
                  "lines": asm.count("\\n")}))
"""


def vector_instructions() -> dict[str, int]:
    """Packed against scalar double arithmetic in the gear's lane kernel (its tabulated, split entry, with
    integrate_lanes inlined into it), compiled afresh in a child process: numba cannot show the assembly of code
    it loaded from its cache."""
    import json
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NLDYN_CACHE_DIR": f"{tmp}/nldyn", "NUMBA_CACHE_DIR": f"{tmp}/numba",
               "PYTHONPATH": str(ROOT)}
        start = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", _ASM_PROBE], env=env, capture_output=True, text=True, check=True)
        counts = json.loads(out.stdout.strip().splitlines()[-1])
        counts["cold_seconds"] = time.perf_counter() - start
    return counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=500_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    from nldyn._kernels.binding import kernels_for

    n_lanes = kernels_for(curve_face_gear(preset="paper")).lanes
    rows = []
    for what, system, points, n_per in cases(n_lanes):
        scalar, lane, same = run_case(system, points, n_per, args.steps, args.repeat)
        if not same:
            raise SystemExit(f"{what}: lanes and scalar kernel differ; no timing written")
        rows.append(f"| {what} | {scalar:.1f} | {lane:.1f} | {scalar / lane:.2f}x |")
    asm = vector_instructions()
    text = "\n".join([
        "## Lanes (issue 18, first part)", "",
        f"Written by `python benchmarks/bench_lanes.py` on {time.strftime('%Y-%m-%d')} ({platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}, numba {numba.__version__}); {n_lanes} lanes "
        f"(AVX-512: 8, else 4), {args.steps} steps per point, best of {args.repeat}, one process. Plain steps: no "
        "tangents, no twin. Every lane's final state equals the scalar kernel's to the bit (checked before timing).",
        "", "| system | scalar kernel [ns per step and point] | lanes [ns per step and point] | speed-up |",
        "| --- | ---: | ---: | ---: |", *rows, "",
        f"Vectorisation (numba's `inspect_asm` of the gear's lane entry, tabulated and split, compiled afresh): "
        f"{asm['packed']} packed and {asm['scalar']} scalar double additions, subtractions, multiplications and "
        f"divisions, {asm['fma']} fused multiply-adds, in {asm['lines']} lines. A cold start that compiles the "
        f"gear's scalar and lane kernels and runs 100 steps took {asm['cold_seconds']:.0f} s.", "",
        "What limits it (targets: 4x with tangents and twin; not met yet): the system's functions take one point's "
        "1-D vectors, so each lane's stage copies its state out of the lane-last arrays, takes a view of its "
        "parameter row (a reference-counted array struct, four times per step and lane) and calls the inlined "
        "functions on scalars; LLVM vectorises none of it, and the gain is only the overlap of the lanes' "
        "dependency chains. Duffing, whose right-hand side calls cos (a libm call per lane and stage), gains "
        "nothing. Measured on a 2-state backlash oscillator written outside nldyn (8 lanes, AVX-512 machine, "
        "bit-identical too): stages written directly on lane-last arrays 3.3x the scalar loop, the same stages "
        "through a per-lane call with a parameter view 2.5x; neither was vectorised (0 packed instructions), so "
        "the overlap alone gives up to about 3x, and the views and copies cost part of it. Next: per-lane code "
        "generated unrolled, with the parameter views made once per call, then system functions on lane-last "
        "arrays so that the stage arithmetic itself can vectorise.",
    ])
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "lanes", text)


if __name__ == "__main__":
    main()
