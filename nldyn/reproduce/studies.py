"""The command line shared by the scripts in ``studies/``: ``--quick``, ``--out``, ``--workers``."""

from __future__ import annotations

import argparse
import time

from ..models import curve_face_gear
from ..numerics import DEFAULT_NUMERICS
from . import steps
from .run import FULL, QUICK

QUICK_NUMERICS = DEFAULT_NUMERICS.replace(measure_periods=60)
"""--quick: a 60-period measuring window instead of 200 (labels of long periods may differ)."""


def _parse(doc: str, argv) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small grids and a shorter window (seconds)")
    ap.add_argument("--out", default=None, help="output folder (default nldyn-out/studies/<script>)")
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    ap.add_argument("--quiet", action="store_true", help="no progress bars")
    return ap.parse_args(argv)


def main(name: str, doc: str, step, argv=None) -> steps.Output:
    """Run ``step(gear, output, quick)`` for the study ``name`` and print what it wrote."""
    args = _parse(doc, argv)
    o = steps.Output(args.out or f"nldyn-out/studies/{name}", workers=args.workers, progress=not args.quiet,
                     numerics=QUICK_NUMERICS if args.quick else DEFAULT_NUMERICS)
    start = time.perf_counter()
    result = step(curve_face_gear(preset="paper"), o, args.quick)
    print(f"{name}: {time.perf_counter() - start:.1f} s -> {o.out}")
    for table in o.tables:
        print(f"  {table}.csv")
    for path, _ in o.figures.values():
        print(f"  {path.relative_to(o.out)}")
    if isinstance(result, dict) and all(isinstance(v, bool) for v in result.values()):
        for claim, ok in result.items():
            print(f"  {claim}: {'holds' if ok else 'does not hold'}")
    return o


def figure(name: str):
    """The step of one of Figs. 4-7 (verification by h/2 and 2x transient except in quick mode)."""
    return lambda gear, o, quick: steps.figure_points(gear, o, names=(name,), verify=not quick)


def omega_ranges(gear, o, quick):
    return steps.omega_ranges(gear, o, QUICK.omega_points if quick else FULL.omega_points)


def continuation(gear, o, quick):
    return steps.continuation_step(gear, o, quick)


def backlash(gear, o, quick):
    return steps.backlash_study(gear, o, QUICK.backlash if quick else FULL.backlash)


def regime_map(gear, o, quick):
    s = QUICK if quick else FULL
    return steps.regime_map(gear, o, s.map_omegas, s.map_backlash)


def calibration(gear, o, quick):
    return steps.calibration(o, quick)


def basins(gear, o, quick):
    from .multistable import basins_step

    return basins_step(gear, o, quick)
