"""Benchmark of sweeps; rewrites the "sweep" section of docs/performance.md.

    python benchmarks/bench_sweep.py [--points 400] [--subset 10] [--scipy-span 0.05] [--repeat 3] [--no-write]

- A --points log-spaced Omega sweep of the curve-face gear model on [0.01, 5] with classification
  (default numerics, automatic transient, exponents by tangent and twin), independent points (fixed
  initial condition), on 1 core and on every core, each on the scalar kernel and in lanes (the runs
  alternate): wall time, points per second, speed-ups, and whether the four frames are equal in every column.
- The same work for --subset of those points (every k-th) with nldyn, with a scipy ``solve_ivp``
  (RK45, rtol 1e-6, atol 1e-9) loop integrating the state and one tangent vector over the same time span
  that nldyn integrated at each point, and with pynamicalsys's rk4 ``lyapunov`` at nldyn's step (installed
  for the benchmark only). The peers are timed over the first --scipy-span fraction of each
  span and scaled linearly (its cost is proportional to the span; the full spans would take hours).
Run time on 2 cores: about 15 minutes with the defaults.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

import nldyn
from nldyn._kernels.header import lane_count
from nldyn.execution import LANE_BATCH_LANES
from nldyn.integrator import plan_steps
from nldyn.models import curve_face_gear
from nldyn.models._backlash import B_SLOT, ZETA_SLOT, oscillator_jac, oscillator_rhs
from nldyn.models.curve_face_gear import excite

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from _docs import frames_equal, write_section  # noqa: E402

# the warm speed: the specialised kernels; lanes on, whatever this CPU's default (cpu.lanes_pay_in_sweeps)
FAST = nldyn.DEFAULT_NUMERICS.replace(kernels="specialised", lane_batch_lanes=LANE_BATCH_LANES)


def timed_sweep(system, values, workers, numerics=FAST, repeat=1):
    """(sweep, best wall time of ``repeat`` runs); the kernels it needs are compiled or loaded first."""
    nldyn.classify(system, {"Omega": float(values[0])}, transient=1, periods=1, numerics=numerics)
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        sw = nldyn.sweep(system, "Omega", values, seeding="fixed", workers=workers, progress=False,
                         numerics=numerics)
        best = min(best, time.perf_counter() - t)
    return sw, best


def scipy_point(system, omega, span_time, fraction):
    """Seconds solve_ivp needs for state + tangent over ``fraction`` of ``span_time``, scaled to all of it."""
    p = system.params(Omega=omega)
    k = p.kernel
    e = np.empty(system.excitation.size)
    du, J = np.empty(system.dim), np.empty((system.dim, system.dim))
    excite, rhs, jac = system.excitation.function, system.rhs, system.jac

    def f(t, y):
        excite(t, k, e)
        rhs(t, y[:2], k, e, du)
        jac(t, y[:2], k, e, J)
        return np.concatenate([du, J @ y[2:]])

    y0 = np.concatenate([np.asarray(system.initial_state, float), [1.0, 0.0]])
    span = span_time * fraction
    t = time.perf_counter()
    sol = solve_ivp(f, (0.0, span), y0, method="RK45", rtol=1e-6, atol=1e-9)
    return (time.perf_counter() - t) / fraction, sol.nfev


@njit
def gear_f(time, u, p):  # pynamicalsys's signature: f(time, u, parameters) -> du
    e = np.empty(2)
    excite(time, p, e)
    du = np.empty(2)
    oscillator_rhs(u, p[ZETA_SLOT], p[B_SLOT], e[0], e[1], du)
    return du


@njit
def gear_jac(time, u, p):
    e = np.empty(2)
    excite(time, p, e)
    J = np.empty((2, 2))
    oscillator_jac(u, p[ZETA_SLOT], p[B_SLOT], e[0], J)
    return J


def pynamicalsys_point(system, omega, span_time, fraction):
    """Seconds pynamicalsys's rk4 ``lyapunov`` (same h as nldyn) needs for ``fraction`` of the span, scaled;
    None if pynamicalsys is not installed."""
    try:
        from pynamicalsys import ContinuousDynamicalSystem
    except ImportError:
        return None
    p = system.params(Omega=omega)
    h = plan_steps(system, p, None, nldyn.DEFAULT_NUMERICS).h
    ds = ContinuousDynamicalSystem(equations_of_motion=gear_f, jacobian=gear_jac, system_dimension=2,
                                   number_of_parameters=p.kernel.size)
    ds.integrator("rk4", time_step=h)
    u0 = np.asarray(system.initial_state, float)
    ds.lyapunov(u0, 20 * h, parameters=p.kernel)  # compile outside the clock
    t = time.perf_counter()
    ds.lyapunov(u0, span_time * fraction, parameters=p.kernel)
    return (time.perf_counter() - t) / fraction


def span_of(system, row, numerics):
    """Time nldyn integrated at a point: transient + window (+ one response period if periodic)."""
    plan = plan_steps(system, system.params(Omega=row["Omega"]), None, numerics)
    periods = row["transient_periods"] + row["window_periods"] + (row["period"] if row["period"] > 0 else 0)
    return periods * plan.period


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=400)
    ap.add_argument("--subset", type=int, default=10)
    ap.add_argument("--scipy-span", type=float, default=0.05)
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs of each full sweep")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    gear = curve_face_gear()
    values = np.geomspace(0.01, 5.0, args.points)
    nldyn.classify(gear, {"Omega": 1.0}, periods=2, numerics=FAST)  # compile / load the kernels outside the timings
    cores = os.cpu_count() or 1
    scalar = FAST.replace(lane_batch_lanes=0)
    # the scalar and lane runs alternate, so that a change in the machine's load touches both alike
    one_scalar, t1s = timed_sweep(gear, values, 1, scalar, repeat=args.repeat)
    one, t1 = timed_sweep(gear, values, 1, repeat=args.repeat)
    many_scalar, tns = timed_sweep(gear, values, cores, scalar, repeat=args.repeat)
    many, tn = timed_sweep(gear, values, cores, repeat=args.repeat)
    tangent_only, t_tan = timed_sweep(gear, values, cores, FAST.replace(twin_exponent=False),
                                      repeat=args.repeat)
    same_labels = (tangent_only.to_frame()["label"] == one.to_frame()["label"]).mean()
    df1 = one.to_frame()
    identical = all(frames_equal(df1, other.to_frame()) for other in (many, one_scalar, many_scalar))
    counts = ", ".join(f"{lab} {n}" for lab, n in df1["label"].value_counts().items())
    window_counts = ", ".join(f"{n} points {w}" for w, n in df1["window_periods"].value_counts().sort_index().items())
    pick = values[:: max(1, args.points // args.subset)][: args.subset]
    sub, t_sub = timed_sweep(gear, pick, 1, repeat=args.repeat)
    sub_df = sub.to_frame().fillna({"period": 0})
    scipy_s, nfev, peer_s = 0.0, 0, 0.0
    for _, row in sub_df.iterrows():
        span = span_of(gear, row, nldyn.DEFAULT_NUMERICS)
        s, n = scipy_point(gear, row["Omega"], span, args.scipy_span)
        scipy_s += s
        nfev += n
        peer = pynamicalsys_point(gear, row["Omega"], span, args.scipy_span)
        peer_s = None if peer is None or peer_s is None else peer_s + peer
    peer_row = ("| pynamicalsys `lyapunov` (its rk4 at nldyn's h, one exponent, over the same fraction, scaled) | "
                f"{peer_s:.1f} | {peer_s / t_sub:.1f} |" if peer_s is not None else
                "| pynamicalsys | not installed (`pip install pynamicalsys` for the comparison) | |")
    machine = (f"{platform.machine()}, {cores} cores, Python {platform.python_version()}, numba "
               f"{__import__('numba').__version__}")
    text = f"""## Sweeps

Written by `python benchmarks/bench_sweep.py` on {time.strftime('%Y-%m-%d')} ({machine}).

A {args.points}-point log-spaced Omega sweep of the curve-face gear model (`curve-face-gear`, defaults) on
[0.01, 5], every point classified at default numerics: automatic transient, the step rule of
[numerics](numerics.md) (natural period at low Omega), the adaptive measuring window
({nldyn.DEFAULT_NUMERICS.measure_min_periods}-{nldyn.DEFAULT_NUMERICS.measure_periods} periods, here
{window_counts}) with tangent and twin exponents; independent points (`seeding="fixed"`). Labels: {counts}.
Wall times are the best of {args.repeat} runs; the runs of one configuration alternate with the others' (on a shared machine the times vary by
10-30 % from run to run: compare the rows of one run).

| run | wall time (s) | points/s | speed-up | lanes against scalar |
| --- | ---: | ---: | ---: | ---: |
| 1 core, scalar kernel (`lane_batch_lanes=0`) | {t1s:.1f} | {args.points / t1s:.1f} | 1.00 | |
| 1 core, lanes ({lane_count()} per call) | {t1:.1f} | {args.points / t1:.1f} | {t1s / t1:.2f} | {t1s / t1:.2f}x |
| {cores} cores (process pool), scalar kernel | {tns:.1f} | {args.points / tns:.1f} | {t1s / tns:.2f} | |
| {cores} cores, lanes | {tn:.1f} | {args.points / tn:.1f} | {t1s / tn:.2f} | {tns / tn:.2f}x |
| {cores} cores, lanes, tangent exponent only (`twin_exponent=False`) | {t_tan:.1f} | {args.points / t_tan:.1f} | {t1s / t_tan:.2f} | |

The four frames (1 and {cores} cores, with and without lanes) are {'equal in every column' if identical else 'NOT equal'};
without the twin cross-check {same_labels:.1%} of the labels are the same (the twin only adds `lle_twin`). Where the
time of a sweep goes, and why the lanes gain what they gain: "Sweep profile" below.

Continuation (`seeding="continue"`) runs each direction as one chain: a 1-D sweep in one direction uses one
core, `direction="both"` two.

Same work on {len(pick)} of the points (every {max(1, args.points // args.subset)}th), state and one tangent vector:

| integrator | seconds | ratio |
| --- | ---: | ---: |
| nldyn (classification, 1 core) | {t_sub:.2f} | 1 |
| scipy `solve_ivp` RK45 loop (rtol 1e-6, atol 1e-9; {nfev} RHS calls over {args.scipy_span:.0%} of the spans, scaled) | {scipy_s:.1f} | {scipy_s / t_sub:.0f} |
{peer_row}

nldyn's time for these points includes the whole classification (transient detection, the section window,
both exponents, the 0-1 test); the peers integrate the state and one tangent vector only.
"""
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "sweep", text)


if __name__ == "__main__":
    main()
