"""Measure how long a new user waits for first results: the very first call after install, a new system's first
classification, sweep and periodic orbit, and the same sweep once its fast kernels are compiled; each in a new
process with caches set up as stated. Writes their entries in nldyn/reproduce/data/timings.json and the "first"
section of docs/performance.md.

    python benchmarks/bench_first_results.py

Run it on an otherwise idle machine (about 5 minutes: it compiles the generic kernel once, in an empty cache).
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _docs import write_section, written_by

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from nldyn.reproduce import timings  # noqa: E402

# A 2-D forced system of one's own, written as the README says; NAME and K make it new to the cache each time.
USER = '''
import json, math, sys, time
start = time.perf_counter()
import numpy as np
from numba import njit
import nldyn

K = {k!r}


@njit(cache=True)
def rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = -p[0] * u[1] - u[0] - K * u[0] ** 3 + p[1] * math.cos(p[2] * t)


def period(p):
    return 2 * math.pi / p["w"]


mine = nldyn.ForcedSystem(name={name!r}, rhs=rhs, dim=2, period=period, defaults={{"c": 0.1, "F": 0.3, "w": 1.4}})
out = {{}}
c = nldyn.classify(mine, mine.params(F=0.5))
out["classify"] = time.perf_counter() - start
if "orbit" in sys.argv:
    t = time.perf_counter()
    nldyn.periodic_orbit(mine, mine.params(F=0.1))
    out["orbit"] = time.perf_counter() - t
if "sweep" in sys.argv:
    numerics = nldyn.DEFAULT_NUMERICS.replace(kernels="specialised") if "specialised" in sys.argv else None
    t = time.perf_counter()
    sw = nldyn.sweep(mine, "F", np.linspace(0.1, 2.0, 200), direction="both", progress=False, numerics=numerics)
    out["sweep"] = time.perf_counter() - t
    out["labels"] = sw.to_frame()["label"].value_counts().to_dict()
print(json.dumps(out))
'''
# The 2-degree-of-freedom spur gear pair with backlash of a user (4-D, a switching surface at each edge of the dead
# zone): mesh deflection q, bearing displacement y, half backlash b, mesh stiffness 1 + alpha cos(Omega t).
GEAR_PAIR = '''
import json, math, sys, time
start = time.perf_counter()
import numpy as np
from numba import njit
import nldyn


@njit(cache=True)
def dead_zone(x, b):
    if x > b:
        return x - b
    if x < -b:
        return x + b
    return 0.0


@njit(cache=True)
def rhs(t, u, p, du):
    q, dq, y, dy = u[0], u[1], u[2], u[3]
    zeta, alpha, b, Omega, F, kb, zb = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    mesh = (1.0 + alpha * math.cos(Omega * t)) * dead_zone(q - y, b) + 2.0 * zeta * (dq - dy)
    du[0] = dq
    du[1] = F - mesh
    du[2] = dy
    du[3] = mesh - kb * y - 2.0 * zb * dy


@njit(cache=True)
def edges(u, p, g):
    g[0] = u[0] - u[2] - p[2]
    g[1] = u[0] - u[2] + p[2]


pair = nldyn.ForcedSystem(
    name={name!r}, rhs=rhs, dim=4, period=lambda p: 2 * math.pi / p["Omega"],
    defaults={{"zeta": 0.05, "alpha": 0.2, "b": 1.0, "Omega": 1.3, "F": 0.1, "kb": 1.5, "zb": 0.05}},
    switches=nldyn.Switches(edges, 2))
out = {{}}
nldyn.classify(pair, pair.params())
out["classify"] = time.perf_counter() - start
t = time.perf_counter()
sw = nldyn.sweep(pair, "Omega", np.linspace(0.3, 3.0, 200), direction="both", progress=False)
out["sweep"] = time.perf_counter() - t
out["labels"] = sw.to_frame()["label"].value_counts().head(6).to_dict()
print(json.dumps(out))
'''
SHIPPED = '''
import json, time
start = time.perf_counter()
import nldyn
from nldyn.models import duffing
nldyn.classify(duffing(), duffing().params())
print(json.dumps({"classify": time.perf_counter() - start}))
'''

WHAT = {
    "first_call_after_install": "first nldyn call on a new machine (empty nldyn and numba caches): process start to "
                                "the first classify of the shipped Duffing oscillator, the generic kernel compiling",
    "new_system_first_classify": "a new 2-D system of one's own on a machine where nldyn has run: process start to "
                                 "its first classify",
    "new_system_first_orbit": "the same system's first periodic_orbit, after its first classify",
    "new_system_first_sweep": "the same system's first 200-point sweep with the README's defaults (all cores, both "
                              "directions)",
    "new_system_warm_sweep": "the same sweep on the system's specialised kernels, compiled before",
    "gear_pair_first_classify": "a 4-D gear pair with backlash of one's own (two switching surfaces), machine warm: "
                                "process start to its first classify",
    "gear_pair_first_sweep": "the same gear pair's first 200-point sweep (README defaults)",
}


def _run(script: str, env: dict, *args: str) -> tuple[dict, float, str]:
    """Run ``script`` as a file (numba caches a script's functions only if they have a file) in a new process."""
    path = Path(env["NLDYN_CACHE_DIR"]).parent / f"script_{abs(hash(script))}.py"
    path.write_text(script)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, str(path), *args], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode:
        raise SystemExit(f"failed ({done.returncode}):\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1]), wall, done.stderr


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = {k: v for k, v in os.environ.items() if k not in ("NLDYN_GENERIC_DIR", "NLDYN_COMPILE_NOTICE")}
        env.update(NLDYN_CACHE_DIR=f"{tmp}/nldyn", NUMBA_CACHE_DIR=f"{tmp}/numba", PYTHONPATH=str(ROOT))
        first, first_wall, first_err = _run(SHIPPED, env)
        new, _, _ = _run(USER.format(k=1.0, name="bench-new-a"), env, "orbit")
        fresh = USER.format(k=0.5, name="bench-new-b")
        swept, _, sweep_err = _run(fresh, env, "sweep")
        _run(fresh, env, "sweep", "specialised")  # compiles the specialised entries the sweep uses, then runs
        warm, _, _ = _run(fresh, env, "sweep")
        pair, _, pair_err = _run(GEAR_PAIR.format(name="bench-gear-pair"), env)
    seconds = {"first_call_after_install": first["classify"], "new_system_first_classify": new["classify"],
               "new_system_first_orbit": new["orbit"], "new_system_first_sweep": swept["sweep"],
               "new_system_warm_sweep": warm["sweep"], "gear_pair_first_classify": pair["classify"],
               "gear_pair_first_sweep": pair["sweep"]}
    day = time.strftime("%Y-%m-%d")
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    timings.write({key: {"value": round(value, 2), "unit": "s", "date": day,
                         "how": f"benchmarks/bench_first_results.py: {WHAT[key]} ({machine})"}
                   for key, value in seconds.items()})
    notice = [line for line in first_err.splitlines() if line.startswith("nldyn:")]
    rows = [f"| {WHAT[k]} | {v:.2f} |" for k, v in seconds.items()]
    text = "\n".join([
        "## First results", "",
        f"{written_by('bench_first_results.py')}: each a new process. What a user waits for the first time "
        "([numerics](numerics.md), [\"Compilation and caching\"](numerics.md#compilation-and-caching)):",
        "",
        "| what | seconds |", "| --- | ---: |", *rows, "",
        f"The first call printed {notice!r} (wall time of that process: {first_wall:.1f} s). The first sweep "
        f"labelled {swept['labels']}; its stderr: {[ln for ln in sweep_err.splitlines() if ln.startswith('nldyn:')]!r}. "
        f"The gear pair's sweep labelled {pair['labels']} (the six most frequent labels); its stderr: "
        f"{[ln for ln in pair_err.splitlines() if ln.startswith('nldyn:')]!r}.",
    ])
    write_section(ROOT / "docs" / "performance.md", "first", text)
    print(text)


if __name__ == "__main__":
    main()
