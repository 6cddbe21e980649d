"""``nldyn sweep``: a 1-D bifurcation sweep or a 2-D regime map, with CSV/JSON/PNG outputs and resume."""

from __future__ import annotations

import argparse
from pathlib import Path

from .._files import atomic
from ..errors import InputError
from .common import MODEL_HELP, assignments, examples, floats, fresh_checkpoint, model, numerics_overrides, workers


def add_parser(sub) -> None:
    p = sub.add_parser("sweep", help="classify over a parameter range (or a 2-D grid); CSV, JSON, PNGs",
                       description="Classify the response at every value of a parameter (or of a 2-D grid): label, "
                       "period in forcing periods, maxima, Lyapunov exponents, 0-1 test, hysteresis between up and "
                       "down sweeps. Writes sweep.csv, sweep.json, the whole sweep for Sweep.load, and the "
                       "bifurcation diagram, regime strip and exponent (or the regime map). Checkpointed point by "
                       "point in OUT/checkpoint: --resume continues a killed run.",
                       epilog=examples("nldyn sweep --model duffing --param omega --range 0.8:1.6:41 --direction both",
                                       "nldyn sweep --model curve-face-gear:paper --param Omega --range 0.1:5:200 "
                                       "--log",
                                       "nldyn sweep --model duffing --param omega --range 0.8:1.6:21 --param2 gamma "
                                       "--range2 0.1:0.5:11"))
    p.add_argument("--model", required=True, help=MODEL_HELP)
    p.add_argument("--param", required=True, help="swept parameter (see `nldyn params --model ...`)")
    p.add_argument("--range", dest="range_", metavar="START:STOP:COUNT", help="values of --param")
    p.add_argument("--values", help="explicit comma-separated values of --param (instead of --range)")
    p.add_argument("--log", action="store_true", help="geometric spacing for --range")
    p.add_argument("--param2", help="second swept parameter: a 2-D regime map")
    p.add_argument("--range2", metavar="START:STOP:COUNT", help="values of --param2")
    p.add_argument("--log2", action="store_true", help="geometric spacing for --range2")
    p.add_argument("--direction", default="up", choices=("up", "down", "both"), help="continuation direction")
    p.add_argument("--seeding", default="continue", choices=("continue", "fixed"),
                   help="start each point from the previous one's final state, or from the initial state")
    p.add_argument("--ics", type=int, default=None,
                   help="initial conditions per value (coexistence search; default: 1, the model's initial state)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="parameter override (repeatable)")
    p.add_argument("--numerics", action="append", metavar="NAME=VALUE", help="numerics override (repeatable)")
    p.add_argument("--transient", default="auto",
                   help="'auto', or full periods to discard (an autonomous system: a time)")
    p.add_argument("--periods", type=int, default=None,
                   help="full periods in the measuring window (an autonomous system: returns to its section; "
                        "default: adaptive, numerics.measure_min_periods .. measure_periods)")
    p.add_argument("--dt", default=None, help="time step of an autonomous system (default: from its natural period)")
    p.add_argument("--observable", default=None,
                   help="state component whose maxima are counted and whose samples enter the 0-1 test (name or "
                        "index; default the first that is not an angle)")
    p.add_argument("--coordinate", default=None,
                   help="state component whose amplitude and section points are shown (name or index; default the "
                        "observable)")
    p.add_argument("--workers", type=workers, default=None, help="local processes (default: all cores)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address, e.g. tcp://host:8786")
    p.add_argument("--out", default="nldyn-out/sweep", help="output folder (checkpoint in OUT/checkpoint)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep in --out")
    p.add_argument("--overwrite", action="store_true", help="start again in an --out that holds an earlier sweep")
    p.add_argument("--no-plots", action="store_true", help="write no PNGs")
    p.add_argument("--parquet", action="store_true", help="also write the table as Parquet, and say so if pyarrow "
                   "is missing (default: Parquet only if pyarrow is installed)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(func=run)


def _values(text, values, log, option):
    from ..sweeps import parse_range

    if (text is None) == (values is None):
        raise InputError(f"give exactly one of {option} START:STOP:COUNT or --values v1,v2,...")
    return parse_range(text, log, option) if text is not None else floats(values, "--values")


def _component(system, text, option: str):
    """A state component named on the command line: None, a state name, or an index."""
    if text is None or text in system.state_names:
        return text
    try:
        return system.state_index(int(text), option)
    except ValueError:
        names = ", ".join(system.state_names)
        raise InputError(f"{option} {text!r}; allowed: an index or one of {names}") from None


def _transient(text: str, autonomous: bool):
    if text == "auto":
        return "auto"
    try:
        return float(text) if autonomous else int(text)
    except ValueError:
        what = "a time >= 0" if autonomous else "an integer >= 0 (full periods)"
        raise InputError(f"--transient {text!r}; allowed: 'auto' or {what}") from None


def _step(text: str | None):
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        raise InputError(f"--dt {text!r}; allowed: one positive number (the time step)") from None


def run(args: argparse.Namespace) -> int:
    from .. import plot
    from ..sweeps import sweep

    system = model(args.model)
    values = _values(args.range_, args.values, args.log, "--range")
    values2 = None
    if args.param2 is not None:
        if args.range2 is None:
            raise InputError("--param2 needs --range2 START:STOP:COUNT")
        from ..sweeps import parse_range

        values2 = parse_range(args.range2, args.log2, "--range2")
    elif args.range2 is not None:
        raise InputError("--range2 needs --param2")
    out = Path(args.out)
    fresh_checkpoint(out / "checkpoint", args.resume, args.overwrite, "--out")
    sw = sweep(
        system, args.param, values, param2=args.param2, values2=values2, params=assignments(args.set),
        direction=args.direction, seeding=args.seeding, initial_conditions=args.ics,
        transient=_transient(args.transient, system.autonomous), periods=args.periods, dt=_step(args.dt),
        coordinate=_component(system, args.coordinate, "--coordinate"),
        observable=_component(system, args.observable, "--observable"),
        numerics=numerics_overrides(args.numerics), workers=args.workers, scheduler=args.scheduler,
        checkpoint=out / "checkpoint", resume=args.resume, progress=not args.quiet,
    )
    written = sw.save(out, parquet=True if args.parquet else None)  # a missing pyarrow asked for: a note
    if not args.no_plots:
        figures = {"bifurcation": plot.bifurcation, "regimes": plot.regime_strip, "lyapunov": plot.exponent}
        if len(sw.axes) == 2:
            figures = {"map": plot.regime_map}
        for name, make in figures.items():
            path = out / f"{name}.png"
            with atomic(path) as tmp:
                make(sw).savefig(tmp, dpi=120, format="png")
            written.append(path)
    if not args.quiet:
        df = sw.to_frame()
        counts = ", ".join(f"{lab} {n}" for lab, n in df["label"].value_counts().items())
        print(f"{system.name}: {len(df)} rows ({counts}); hysteresis at {int(df['hysteresis'].sum())} rows; "
              f"{sw.meta['points_computed']} computed, {sw.meta['points_from_checkpoint']} from checkpoint, "
              f"{sw.meta['wall_time_s']:.1f} s on {sw.meta['where']} -> {out}")
    return 0
