"""``nldyn calibrate``: the calibration of a model's unstated quantities against its paper's table."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..errors import InputError
from .common import examples, fresh_checkpoint, workers

PROBLEMS = ("curve-face-gear",)
"""Models with a registered calibration problem (search space, target table, grids)."""


def add_parser(sub) -> None:
    from ..reproduce.timings import about as measured

    about = ("search the unstated quantities of a model for the reading that reproduces its paper's regime table "
             "best: a Sobol screen and a pattern search scored on 48 log + 48 linear Omega values and the figure "
             "claims (Figs. 4-8), a second search of the plausible readings, the best readings re-scored on "
             "400-point held-out grids, then sensitivity maps around the preset; writes "
             "calibration_readings.csv, calibration_plane_*.csv and calibration.json; checkpointed point by point "
             f"in OUT/checkpoint (the whole calibration at budget 500: {measured('calibration_search')} on 2 cores, "
             "docs/performance.md; each map adds plane-points^2 readings)")
    p = sub.add_parser("calibrate", help="search a model's unstated quantities against its paper's regime table",
                       description=about,
                       epilog=examples("nldyn calibrate --model curve-face-gear --budget 100 --out cal",
                                       "nldyn calibrate --model curve-face-gear --out cal --resume"))
    p.add_argument("--model", required=True, help=f"model with a calibration problem: {', '.join(PROBLEMS)}")
    p.add_argument("--budget", type=int, default=500,
                   help="readings evaluated by the search: at least one per combination of the space's discrete "
                        "choices (12 for the gear's), at most 1000000")
    p.add_argument("--out", default="nldyn-out/calibrate", help="output folder")
    p.add_argument("--resume", action="store_true", help="continue the calibration checkpointed in --out")
    p.add_argument("--overwrite", action="store_true", help="start again in an --out that holds an earlier calibration")
    p.add_argument("--workers", type=workers, default=None, help="local processes (default: all cores)")
    p.add_argument("--scheduler", default=None, help="dask scheduler address, e.g. tcp://HOST:8786")
    p.add_argument("--plane-points", type=int, default=None, help="points per axis of each sensitivity map (default 8)")
    p.add_argument("--quiet", action="store_true", help="no progress bars, no summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.model not in PROBLEMS:
        raise InputError(f"--model {args.model!r} has no calibration problem; allowed: {', '.join(PROBLEMS)} "
                         "(calibrate any model from Python with nldyn.calibrate)")
    from ..reproduce import calibration

    if args.plane_points is None:
        args.plane_points = calibration.PLANE_POINTS
    if not 2 <= args.plane_points <= 100:
        raise InputError(f"--plane-points {args.plane_points}; allowed: an integer in [2, 100]")
    if not args.out.strip():
        raise InputError("--out ''; allowed: a folder path")

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {str(out)!r} is a file; allowed: a folder")
    fresh_checkpoint(out / "checkpoint", args.resume, args.overwrite, "--out")
    start = time.perf_counter()
    result = calibration.run(budget=args.budget, workers=args.workers, scheduler=args.scheduler,
                             checkpoint=out / "checkpoint", resume=args.resume, progress=not args.quiet,
                             plane_points=args.plane_points)
    paths = calibration.save(result, out)
    if not args.quiet:
        s = result.summary
        best = ", ".join(f"{k} = {v:g}" for k, v in s["best"].items())
        plausible = ", ".join(f"{k} = {v:g}" for k, v in s["plausible"]["values"].items())
        print(f"nldyn calibrate: {s['evaluated']} + {s['plausible_budget']} readings, "
              f"{time.perf_counter() - start:.0f} s -> {out}")
        print(f"  preset (holds {s['preset_tier']}): {best}")
        print(f"  table agreement {s['search_table_agreement']:.3f} on the search grids, held-out "
              f"{s['holdout_score']:.3f} ({', '.join(f'{k} {v:.3f}' for k, v in s['holdout'].items())})"
              f"{'  OVERFIT' if s['overfit'] else ''}")
        print(f"  best plausible: {plausible}")
        for p in paths:
            print(f"  {p.name}")
    return 0
