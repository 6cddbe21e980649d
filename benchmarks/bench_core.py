"""Benchmark of the RK4 core; rewrites its section of docs/performance.md.

    python benchmarks/bench_core.py [--steps 2000000] [--repeat 5] [--no-write]

Measures, on this machine:
- ns per RK4 step of nldyn's kernel for the curve-face gear model (excitation tabulated and direct) and
  for Duffing, against plain hand-written numba loops of the same right-hand side;
- cold and warm start of a new Python process running a short gear simulation (empty caches vs warm);
- the observed order of RK4 on the backlash oscillator with and without step splitting.
Timings are the best of --repeat runs. Runs in about two minutes (most of it cold compilation).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import nldyn
from nldyn.integrator import Integrator, plan_steps
from nldyn.models import curve_face_gear, duffing, spur_gear

cfg = importlib.import_module("nldyn.models.curve_face_gear")  # the module (nldyn.models exports the factory)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from _docs import write_section  # noqa: E402
from _reference_loops import plain_duffing, plain_gear_direct, plain_gear_tabulated, scalar_gear_tabulated  # noqa: E402


def best_ns(fn, n, repeat):
    fn(1000)
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn(n)
        best = min(best, time.perf_counter() - t)
    return best / n * 1e9


def step_costs(n, repeat):
    rows = []
    gear = curve_face_gear()
    p = gear.params(Omega=0.8)
    plan = plan_steps(gear, p)
    for label, tab in (("tabulated", True), ("direct", False)):
        numerics = nldyn.DEFAULT_NUMERICS.replace(tabulate_excitation=tab)
        integ = Integrator(gear, p, plan.h, plan.steps_per_period, numerics=numerics)
        cur = integ.cursor()
        ours = best_ns(lambda k, integ=integ, cur=cur: integ.advance_steps(cur, k), n, repeat)
        kv = np.array(p.kernel)
        if tab:
            table = integ.table.copy()
            plain = best_ns(lambda k, kv=kv, table=table: plain_gear_tabulated(np.zeros(2), kv, table, plan.steps_per_period,
                                                                              plan.h, k),
                            n, repeat)
            scalar = best_ns(lambda k, kv=kv, table=table: scalar_gear_tabulated(np.zeros(2), kv, table,
                                                                                plan.steps_per_period, plan.h, k),
                             n, repeat)
        else:
            plain = best_ns(lambda k, kv=kv: plain_gear_direct(np.zeros(2), kv, plan.h, k), n, repeat)
        rows.append((f"curve-face gear, excitation {label}", ours, plain))
    duff = duffing()
    p = duff.params()
    plan = plan_steps(duff, p)
    integ = Integrator(duff, p, plan.h, plan.steps_per_period)
    cur = integ.cursor()
    ours = best_ns(lambda k, integ=integ, cur=cur: integ.advance_steps(cur, k), n, repeat)
    kv = np.array(p.kernel)
    plain = best_ns(lambda k: plain_duffing(np.array([0.1, 0.0]), kv, plan.h, k), n, repeat)
    rows.append(("Duffing", ours, plain))
    rows.append(("curve-face gear, tabulated, numba loop with scalar locals", scalar, scalar))
    return rows


C_SOURCE = ROOT / "benchmarks" / "c" / "gear_rk4.c"
C_FLAGS = ["-O3", "-march=native"]  # numba also compiles for the host CPU; no -ffast-math, like nldyn
# gcc contracts a*b + c into one fused multiply-add by default (-ffp-contract=fast), a different rounding from
# nldyn's (numba with fastmath off never fuses); with contraction off the C arithmetic is nldyn's, to the bit.
C_BUILDS = {"same arithmetic": ["-ffp-contract=off"], "gcc default (fused multiply-add)": []}


def run_c(n, repeat, extra_flags, plan, kv):
    """Best ns per step of the three C runs (direct, tabulated, split), their final states (3, 2) and the
    extra pieces of the split run; None without gcc."""
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "gear_rk4"
        try:
            subprocess.run(["gcc", *C_FLAGS, *extra_flags, "-o", str(exe), str(C_SOURCE), "-lm"], check=True,
                           capture_output=True)
        except (OSError, subprocess.CalledProcessError):
            return None
        names = ["A", "K", "N1", "ALPHA_U_RAD", "FACE_WIDTH", "Q", "KM_MEAN", "W1", "OMEGA1", "I1", "I2", "T2",
                 "R_CF", "RADIUS_SCALE", "INERTIA_SIGN", "FORCE_SCALE", "E1_BAR", "OMEGA", "PHI1", "ZETA", "B_BAR"]
        args = [repr(float(kv[getattr(cfg, k)])) for k in names] + [repr(plan.h), "0.0", "0.0"]
        runs = [subprocess.run([str(exe), str(n), str(2 * plan.steps_per_period), *args], check=True,
                               capture_output=True, text=True).stdout.split() for _ in range(repeat)]
    vals = np.array(runs, dtype=float)
    return vals[:, :3].min(axis=0), vals[0, 3:9].reshape(3, 2), int(vals[0, 9])


def c_reference(n, repeat):
    """nldyn's tabulated gear kernel, without and with step splitting, against the C loops of
    benchmarks/c/gear_rk4.c built here with gcc (each build of C_BUILDS); None without gcc.

    Returns {"ours": {split: ns}, "ours_final": {split: state}, "pieces": nldyn's extra pieces, "builds":
    {build: {"ns": (direct, tabulated, split), "diff": {split: max relative difference of the final state
    from nldyn's}, "pieces": extra pieces}}}."""
    gear = curve_face_gear()
    p = gear.params(Omega=0.8)
    plan = plan_steps(gear, p)
    out = {"ours": {}, "ours_final": {}, "builds": {}}
    for split in (False, True, "direct"):
        numerics = nldyn.DEFAULT_NUMERICS.replace(split_at_switches=split is True,
                                                  tabulate_excitation=split != "direct")
        integ = Integrator(gear, p, plan.h, plan.steps_per_period, numerics=numerics)
        steps = n if split != "direct" else max(n // 10, 1000)
        out["ours"][split] = best_ns(lambda k, integ=integ: integ.advance_steps(integ.cursor(np.zeros(2)), k), steps, repeat)
        cur = integ.cursor(np.zeros(2))
        chunk = integ.advance_steps(cur, n)
        out["ours_final"][split] = cur.u.copy()
        if split is True:
            out["pieces"] = chunk.extra_pieces
    for build, flags in C_BUILDS.items():
        got = run_c(n, repeat, flags, plan, p.kernel)
        if got is None:
            return None
        ns, finals, pieces = got
        row = {"direct": 0, False: 1, True: 2}  # C's final states: direct, tabulated, split
        diff = {split: float(np.abs(finals[i] - out["ours_final"][split]).max() / np.abs(finals[i]).max())
                for split, i in row.items()}
        out["builds"][build] = {"ns": tuple(float(x) for x in ns), "diff": diff, "pieces": pieces}
    return out


START_PROBE = """
import time
t = time.perf_counter()
import nldyn
from nldyn.models import curve_face_gear
g = curve_face_gear()
nldyn.simulate(g, g.params(Omega=0.8), periods=2)
print(time.perf_counter() - t)
"""


def start_times():
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NLDYN_CACHE_DIR=tmp, NUMBA_CACHE_DIR=os.path.join(tmp, "numba"))
        run = lambda: float(subprocess.run([sys.executable, "-c", START_PROBE], env=env, capture_output=True,  # noqa: E731
                                           text=True, check=True).stdout.split()[-1])
        cold = run()
        warm = min(run() for _ in range(3))
    return cold, warm


FIRST_CLASSIFY = """
import time
t = time.perf_counter()
import nldyn
from nldyn.models import curve_face_gear
g = curve_face_gear()
t1 = time.perf_counter()
nldyn.classify(g, {"Omega": 0.8})
t2 = time.perf_counter()
nldyn.classify(g, {"Omega": 0.8})
t3 = time.perf_counter()
print(t1 - t, t2 - t1, t3 - t2)
"""


def reproduce_start(cold: bool):
    """Wall time of `nldyn reproduce --quick` with empty caches (cold) and again (warm), and in a warm new
    process: import time, first classify, second classify (their difference is loading the kernels)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NLDYN_CACHE_DIR=os.path.join(tmp, "k"), NUMBA_CACHE_DIR=os.path.join(tmp, "numba"))
        if not cold:
            env = dict(os.environ)

        def quick():
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "nldyn", "reproduce", "--quick", "--quiet", "--out",
                            os.path.join(tmp, "out")], env=env, check=True, capture_output=True)
            return time.perf_counter() - t

        first = quick()
        second = quick()
        probe = subprocess.run([sys.executable, "-c", FIRST_CLASSIFY], env=env, capture_output=True, text=True,
                               check=True).stdout.split()
    return first, second, [float(x) for x in probe]


def observed_orders():
    spur = spur_gear()
    p = spur.params(Omega=1.3, zeta=0.05, alpha=0.2, b=1.0, F_mean=0.1, e_amp=0.3)
    T, u0 = 6 * 2 * math.pi / 1.3, [0.5, 0.2]

    def final(n, split):
        numerics = nldyn.DEFAULT_NUMERICS.replace(split_at_switches=split)
        integ = Integrator(spur, p, T / n, None, numerics=numerics)
        cur = integ.cursor(u0)
        integ.advance_steps(cur, n)
        return cur.u.copy()

    ref = final(2**17, True)
    ns = np.array([128, 256, 512, 1024, 2048])
    out = {}
    for split in (True, False):
        errs = [np.linalg.norm(final(n, split) - ref) for n in ns]
        out[split] = (-np.polyfit(np.log(ns), np.log(errs), 1)[0], errs)
    return ns, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    costs = step_costs(args.steps, args.repeat)
    c_ref = c_reference(args.steps, args.repeat)
    cold, warm = start_times()
    rq_cold, rq_warm, (t_import, t_first, t_second) = reproduce_start(cold=True)
    ns, orders = observed_orders()
    lines = ["| system | nldyn kernel (ns/step) | plain numba loop (ns/step) | ratio |", "| --- | ---: | ---: | ---: |"]
    for label, ours, plain in costs[:3]:
        lines.append(f"| {label} | {ours:.1f} | {plain:.1f} | {ours / plain:.2f} |")
    if c_ref is not None:
        scalar_tab = costs[3][1]
        ours = c_ref["ours"]
        ours_direct = ours["direct"]
        lines += ["", f"Against plain C (`benchmarks/c/gear_rk4.c`, gcc {' '.join(C_FLAGS)}): the same RK4 with the "
                  f"same excitation, once without splitting and once redoing a step that crosses a gap edge in "
                  f"pieces ending on it, as nldyn does ({args.steps} steps at Omega = 0.8; nldyn added "
                  f"{c_ref['pieces']} pieces). gcc fuses multiply-adds by default, which rounds differently; "
                  "built with `-ffp-contract=off` the C code does nldyn's arithmetic and ends on the same state.",
                  "", "| curve-face gear | nldyn (ns/step) | C build | C (ns/step) | ratio | final state vs nldyn |",
                  "| --- | ---: | --- | ---: | ---: | ---: |"]
        for build, res in c_ref["builds"].items():
            c_direct, c_tab, c_split = res["ns"]
            same = lambda d: "identical" if d == 0.0 else f"{d:.1e} relative"  # noqa: E731
            lines += [f"| tabulated, no splitting | {ours[False]:.1f} | {build} | {c_tab:.1f} | "
                      f"{ours[False] / c_tab:.2f} | {same(res['diff'][False])} |",
                      f"| tabulated, split at the gap edges (nldyn's default) | {ours[True]:.1f} | {build} | "
                      f"{c_split:.1f} | {ours[True] / c_split:.2f} | {same(res['diff'][True])}, "
                      f"{res['pieces']} pieces |",
                      f"| direct, no splitting | {ours_direct:.1f} | {build} | {c_direct:.1f} | "
                      f"{ours_direct / c_direct:.2f} | {same(res['diff']['direct'])} |"]
        c_tab_default = c_ref["builds"]["gcc default (fused multiply-add)"]["ns"][1]
        lines += ["", f"A hand-written numba loop of the tabulated step with scalar locals instead of arrays takes "
                  f"{scalar_tab:.1f} ns ({scalar_tab / c_tab_default:.2f}x the default C build).", "",
                  f"Tabulation speeds nldyn's step up {ours_direct / ours[False]:.1f}x."]
    table = "\n".join(lines)
    order_rows = "\n".join(
        f"| {'split at |u| = b' if split else 'not split'} | {orders[split][0]:.2f} | "
        + ", ".join(f"{e:.2e}" for e in orders[split][1]) + " |"
        for split in (True, False)
    )
    report = TEMPLATE.format(
        date=time.strftime("%Y-%m-%d"), machine=f"{platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, numba {__import__('numba').__version__}", steps=args.steps,
        repeat=args.repeat, table=table, cold=cold, warm=warm, ns=", ".join(map(str, ns)), orders=order_rows,
        rq_cold=rq_cold, rq_warm=rq_warm, t_import=t_import, t_first=t_first, t_second=t_second,
        t_load=t_first - t_second,
    )
    print(report)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "core", report)
        (ROOT / "benchmarks" / "last_core.json").write_text(json.dumps(
            {"costs": costs, "cold_s": cold, "warm_s": warm,
             "orders": {str(k): v[0] for k, v in orders.items()},
             "c": None if c_ref is None else {"ours_ns": {str(k): v for k, v in c_ref["ours"].items()},
                                              "builds": {b: r["ns"] for b, r in c_ref["builds"].items()}}},
            indent=2))


TEMPLATE = """## RK4 core

Written by `python benchmarks/bench_core.py` on {date} ({machine}). Best of {repeat} runs of {steps} steps.

### Cost of one RK4 step

The same algorithm (classical RK4, fixed step, gear excitation from the same table or evaluated directly)
in nldyn's kernel and in a plain numba loop written by hand for that one right-hand side. nldyn's step also
does what the plain loop does not: it checks the switching surfaces (and splits the step when one is
crossed), counts the contact state, and checks for divergence.

{table}

Targets: within 1.2x of the plain numba loop and of the C reference of the same algorithm
(the project's targets). Where a ratio is above 1.2 the target is not met. The plain numba loop is what a careful user
writes: its scratch vectors are heap arrays, so its stage values go through memory.

What made the kernel fast (from 500 ns/step in its first version; see `nldyn/_kernels/rk4.py`):
- no function passed as an argument (it also defeats numba's on-disk cache);
- no array views in the step (each is a reference-counted struct);
- the step's scratch arrays live on the stack with shapes that are compile-time constants
  (`nldyn/_kernels/scratch.py`), so LLVM keeps the stage values in registers (45 -> 20 ns per gear step);
  the rare split path works on heap copies, so that no stack array escapes into a call;
- features that are off are not compiled in: the tangent count, the excitation mode, the twin trajectory
  and step splitting are compile-time literals, so a plain run carries no tangent, twin, table-free or
  split code (compiled-in but unused twin and split code cost 3 and 2.5 ns per step);
- the crossing search stops when the switching function is exactly zero (regula falsi stalled there
  and bisected 30 more times: 800 -> 180 ns per crossing);
- the gear model evaluates cos and sin of the pitch angle once per excitation evaluation and its
  equation functions are inlined into it (131 -> 73 ns per evaluation);
- counters instead of integer modulo for sampling and table rows.

### Start-up

A new Python process that imports nldyn and integrates 2 excitation periods of the gear model:

| caches | seconds |
| --- | ---: |
| cold (empty numba and nldyn caches: everything compiles) | {cold:.1f} |
| warm (second process, kernels from the on-disk cache) | {warm:.2f} |

`nldyn reproduce --quick` in a new process:

| caches | seconds |
| --- | ---: |
| cold (empty numba and nldyn caches: every kernel specialisation compiles) | {rq_cold:.0f} |
| warm (the same command again) | {rq_warm:.0f} |

In a warm new process: `import nldyn` {t_import:.2f} s; the first gear `classify` {t_first:.2f} s, the
second {t_second:.2f} s, so loading the compiled kernels from the cache costs {t_load:.2f} s (target: under
2 s of compilation in a warm start; nothing compiles then).

### Order of accuracy at the backlash kink

Spur-gear backlash oscillator (Omega = 1.3, zeta = 0.05, alpha = 0.2, b = 1, F = 0.1, e = 0.3), error of
the state after 6 periods against 2^17 split steps, for {ns} steps; order = slope of log error.

| RK4 | observed order | errors |
| --- | ---: | --- |
{orders}
"""


if __name__ == "__main__":
    main()
