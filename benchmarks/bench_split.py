"""What a split-enabled step costs on the scalar kernel, against how many steps split; writes the "split" section of
docs/performance.md.

    python benchmarks/bench_split.py [--steps 400000] [--repeat 3] [--no-write]

For gear points (Omega, total backlash), the classification's measuring-window request (one tangent vector, the
twin, renormalised and sampled every section) runs ``--steps`` steps after a 50-period transient on the specialised
scalar kernel, with steps split at the switching surfaces (the default) and without (``split_at_switches=False``);
best of ``--repeat``. If the extra time came from the split steps themselves it would grow with the extra pieces
per step; the table and a line fitted through it show how much does. Run time: about 1 minute.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import nldyn  # noqa: E402
from nldyn.integrator import Integrator, plan_steps  # noqa: E402
from nldyn.models import curve_face_gear  # noqa: E402

POINTS = ((0.05, None), (0.8, None), (1.6, None), (5.0, None), (0.8, 10_000.0), (1.6, 10_000.0))
"""(Omega, total backlash in um or None for the model's default)."""


def per_step(gear, omega, backlash, split, steps, repeat):
    """(ns per step, extra pieces per step) of the measuring-window request at one point."""
    num = nldyn.DEFAULT_NUMERICS.replace(kernels="specialised", split_at_switches=split)
    values = {"Omega": omega} if backlash is None else {"Omega": omega, "backlash": backlash}
    p = gear.params(**values)
    plan = plan_steps(gear, p, None, num)
    integ = Integrator(gear, p, plan.h, plan.steps_per_period, numerics=num)
    settled = integ.cursor()
    integ.advance_steps(settled, 50 * plan.steps_per_period)
    every = num.steps_per_section
    best, chunk = float("inf"), None
    for _ in range(repeat + 1):  # the first run loads the entry
        cur = integ.attach(integ.cursor(settled.u), 1, 1e-8)
        cur.i = settled.i
        start = time.perf_counter()
        chunk = integ.advance_steps(cur, steps, renorm_every=every, sample_every=every, twin_d0=1e-8)
        best = min(best, time.perf_counter() - start)
    return 1e9 * best / steps, chunk.extra_pieces / steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=400_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    from _docs import write_section, written_by

    gear = curve_face_gear()
    rows, pieces_per_step, extra_ns = [], [], []
    for omega, backlash in POINTS:
        split_ns, pieces = per_step(gear, omega, backlash, True, args.steps, args.repeat)
        plain_ns, _ = per_step(gear, omega, backlash, False, args.steps, args.repeat)
        extra = split_ns - plain_ns
        pieces_per_step.append(pieces)
        extra_ns.append(extra)
        rows.append(f"| {omega:g} | {'default' if backlash is None else f'{backlash:g}'} | {pieces:.3%} | "
                    f"{split_ns:.1f} | {plain_ns:.1f} | {extra:.1f} | {extra / max(pieces, 1e-12) / 1e3:.1f} |")
    per_piece, every_step = np.polyfit(pieces_per_step, extra_ns, 1)  # difference = every_step + per_piece * pieces
    text = f"""## Split-enabled steps

{written_by("bench_split.py")}. The gear's measuring-window request (one tangent vector and the twin) on the
specialised scalar kernel, {args.steps} steps after a 50-period transient, best of {args.repeat}, with steps split
at the switching surfaces and without (other trajectories, the same kind of work).

| Omega | total backlash (um) | extra pieces per step | split on [ns/step] | split off [ns/step] | difference [ns/step] | difference per extra piece [us] |
| ---: | ---: | ---: | ---: | ---: | ---: | ---: |
{chr(10).join(rows)}

A straight line through the differences against the extra pieces per step (least squares, {len(POINTS)} points):
{every_step:.1f} ns on every step of the split-enabled loop, whether it splits or not, and {per_piece / 1e3:.1f} us per
extra piece (the root find on the step's cubic Hermite interpolant, two RK4 pieces with the excitation evaluated
directly, and the tangents' Jacobian on the piece's side of the surface). Before the split path made its heap
arrays itself (rk4.heap_scratch), they were made once per call and held across the step loop, and every step of
the split-enabled loop cost about 42 ns more, at any number of pieces: 81-101 ns per step against 39-48 without
splitting, on this machine.
"""
    print(text)
    if not args.no_write:
        write_section(ROOT / "docs" / "performance.md", "split", text)


if __name__ == "__main__":
    main()
