"""``nldyn reproduce``: the seed paper's reproduction and its regime report."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .common import examples, workers


def add_parser(sub) -> None:
    from ..reproduce.timings import about

    p = sub.add_parser("reproduce", help="reproduce Lin, Liu & Gu (2014): report.html, report.md, CSVs, figures",
                       description="Reproduce the seed paper, Lin, Liu & Gu (2014), orthogonal curve-face gear drive: "
                       "its regime table over Omega (up and down sweeps, labels verified), Figs. 4-8, a map Omega x "
                       "backlash, the periodic branch continued over Omega with its folds and period doublings, and "
                       "the stored calibration of what the paper leaves unstated, re-scored. Writes report.html "
                       "(self-contained), report.md, a CSV for every number shown and the figures into --out.",
                       epilog=examples("nldyn reproduce", "nldyn reproduce --quick --out quick-report"))
    p.add_argument("--quick", action="store_true", help=f"small grids ({about('reproduce_quick')}); default "
                   f"{about('reproduce')} on 2 cores, {about('reproduce_first_run_extra')} more the first time "
                   "(compiling; docs/performance.md, 'Run times')")
    p.add_argument("--out", default="nldyn-out/reproduce", help="output folder")
    p.add_argument("--workers", type=workers, default=None, help="local processes (default: all cores)")
    p.add_argument("--recalibrate", action="store_true", help="run the calibration again (both searches, "
                   f"held-out grids and maps: {about('calibration_search')} on 2 cores) instead of re-scoring the "
                   "stored one")
    p.add_argument("--quiet", action="store_true", help="no progress bars, no summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..reproduce.run import reproduce

    start = time.perf_counter()
    tables = reproduce(Path(args.out), quick=args.quick, workers=args.workers, progress=not args.quiet,
                       recalibrate=args.recalibrate)
    if not args.quiet:
        regimes = tables["regime_table"]
        print(f"nldyn reproduce: {time.perf_counter() - start:.0f} s -> {Path(args.out) / 'report.html'}")
        for r in regimes.itertuples():
            print(f"  Omega {r[1]:g}-{r[2]:g}: paper {r.paper!r}; nldyn {r[5]} (agreement {r.agreement:.0%})")
    return 0
