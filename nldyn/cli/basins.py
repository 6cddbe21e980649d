"""``nldyn basins``: basins of attraction on a grid of starts, basin fractions from random starts, or both followed
along a parameter; CSV, JSON and PNG outputs, checkpointed, with resume."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from .._files import atomic
from .._version import __version__
from ..errors import InputError
from .common import (
    MODEL_HELP,
    assignments,
    examples,
    floats,
    fresh_checkpoint,
    model,
    numerics_overrides,
    workers,
    write_json,
)
from .sweep import _step, _transient, _values


def add_parser(sub) -> None:
    p = sub.add_parser("basins", help="basins of attraction on a grid, fractions from random starts, or along a "
                       "parameter", description="Which start ends on which attractor. With --grid: the basins on a "
                       "grid of starts (basins.csv, attractors.csv, fractions.csv, basins.json with the basin entropy "
                       "and the uncertainty exponent, basins.png). With --box and --samples: the fractions from random "
                       "starts. With --param as well: the grid or the random starts at every value of the parameter, "
                       "with the attractors matched from value to value (along.csv, events.csv, fractions.png). "
                       "Checkpointed in OUT/checkpoint: --resume continues a killed run.",
                       epilog=examples("nldyn basins --model duffing --set gamma=0 --grid x=-2:2:100 --grid v=-2:2:100",
                                       "nldyn basins --model curve-face-gear:paper --set backlash=100 --set Omega=2.2 "
                                       "--grid u=-1500:1500:200 --grid v=-1500:1500:200",
                                       "nldyn basins --model duffing --set delta=0.1 --set alpha=1 --set beta=0.05 "
                                       "--param omega --range 1.1:1.34:13 --box x=-8:8 --box v=-8:8 --samples 400"))
    p.add_argument("--model", required=True, help=MODEL_HELP)
    p.add_argument("--grid", action="append", metavar="NAME=START:STOP:COUNT",
                   help="a grid axis over a state component (repeatable: one per component, 2 for a picture)")
    p.add_argument("--box", action="append", metavar="NAME=LOW:HIGH",
                   help="random starts: the range of a state component (repeatable; with --samples)")
    p.add_argument("--samples", type=int, default=None, help="number of random starts in --box")
    p.add_argument("--base-state", default=None, help="the other state components of every start, comma-separated "
                   "(default: the model's initial state)")
    p.add_argument("--param", default=None, help="follow the attractors along this parameter (with --range)")
    p.add_argument("--range", dest="range_", metavar="START:STOP:COUNT", help="values of --param")
    p.add_argument("--values", help="explicit comma-separated values of --param (instead of --range)")
    p.add_argument("--log", action="store_true", help="geometric spacing for --range")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="parameter override (repeatable)")
    p.add_argument("--numerics", action="append", metavar="NAME=VALUE",
                   help="numerics override (repeatable), e.g. basin_max_periods=800")
    p.add_argument("--transient", default="auto", help="how starts classified in full discard their transient")
    p.add_argument("--dt", default=None, help="time step of an autonomous system")
    p.add_argument("--section", default=None, metavar="N1,N2,...:OFFSET",
                   help="the return plane of an autonomous system, normal . u = offset (required for one)")
    p.add_argument("--box-cells", type=int, default=5, help="box side of the basin entropy, in grid cells")
    p.add_argument("--workers", type=workers, default=None, help="local processes (default: all cores)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address, e.g. tcp://host:8786")
    p.add_argument("--out", default="nldyn-out/basins", help="output folder (checkpoint in OUT/checkpoint)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    p.add_argument("--overwrite", action="store_true", help="start again in an --out that holds an earlier run")
    p.add_argument("--no-plots", action="store_true", help="write no PNGs")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(func=run)


def _pairs(items: list[str] | None, option: str, parts: int) -> dict[str, list[float]]:
    """NAME=a:b[:c] items as name -> numbers (``parts`` of them)."""
    out: dict[str, list[float]] = {}
    shape = "NAME=START:STOP:COUNT" if parts == 3 else "NAME=LOW:HIGH"
    for item in items or []:
        name, sep, rest = item.partition("=")
        numbers = rest.split(":")
        try:
            if not sep or not name.strip() or len(numbers) != parts:
                raise ValueError
            values = [float(x) for x in numbers]
        except ValueError:
            raise InputError(f"{option} {item!r}; allowed: {shape}") from None
        if name.strip() in out:
            raise InputError(f"{option} names {name.strip()!r} twice; allowed: each component once")
        out[name.strip()] = values
    return out


def _grid(items) -> dict | None:
    import numpy as np

    grid = {}
    for name, (start, stop, count) in _pairs(items, "--grid", 3).items():
        if not (count.is_integer() and 2 <= count <= 100_000) or not (math.isfinite(start) and math.isfinite(stop)
                                                                       and start < stop
                                                                       and math.isfinite(stop - start)):
            raise InputError(f"--grid {name}={start:g}:{stop:g}:{count:g}; allowed: finite START < STOP and an integer "
                             "COUNT from 2 to 100000")
        grid[name] = np.linspace(start, stop, int(count))
    return grid or None


def _section(text: str | None):
    if text is None:
        return None
    normal, sep, offset = text.partition(":")
    try:
        return (tuple(float(x) for x in normal.split(",")), float(offset) if sep else 0.0)
    except ValueError:
        raise InputError(f"--section {text!r}; allowed: N1,N2,...:OFFSET, e.g. 1,0,0:0 for the plane x = 0") from None


def run(args: argparse.Namespace) -> int:
    from .. import plot
    from ..multistability import basin_fractions, basins, basins_continuation

    system = model(args.model)
    grid = _grid(args.grid)
    box = {k: tuple(v) for k, v in _pairs(args.box, "--box", 2).items()} or None
    if (grid is None) == (box is None):
        raise InputError("give --grid NAME=START:STOP:COUNT (a grid of starts) or --box NAME=LOW:HIGH with "
                         "--samples N (random starts), one of the two")
    if not 2 <= args.box_cells <= 10_000:
        raise InputError(f"--box-cells {args.box_cells}; allowed: an integer from 2 (the box side, in grid cells)")
    if box is not None and args.samples is None:
        raise InputError("--box needs --samples N (the number of random starts)")
    if box is None and args.samples is not None:
        raise InputError("--samples needs --box NAME=LOW:HIGH")
    out = Path(args.out)
    fresh_checkpoint(out / "checkpoint", args.resume, args.overwrite, "--out")
    kw = dict(base_state=floats(args.base_state, "--base-state"), transient=_transient(args.transient,
              system.autonomous), dt=_step(args.dt), section=_section(args.section),
              numerics=numerics_overrides(args.numerics), workers=args.workers, scheduler=args.scheduler,
              checkpoint=out / "checkpoint", resume=args.resume, progress=not args.quiet)
    out.mkdir(parents=True, exist_ok=True)
    params = system.params(assignments(args.set))
    if args.param is not None:
        values = _values(args.range_, args.values, args.log, "--range")
        along = basins_continuation(system, args.param, values, params=params, box=box, n=args.samples or 500,
                                    grid=grid, **kw)
        _csv(out / "along.csv", along.to_frame())
        _csv(out / "events.csv", along.events())
        if not args.no_plots:
            _png(out / "fractions.png", plot.fractions(along))
        summary = str(along)
    else:
        if args.range_ is not None or args.values is not None:
            raise InputError("--range and --values need --param")
        if grid is not None:
            result = basins(system, params, grid, **kw)
            _csv(out / "basins.csv", result.to_frame())
        else:
            result = basin_fractions(system, params, box, args.samples, **kw)
            _csv(out / "samples.csv", result.samples_frame())
        _csv(out / "attractors.csv", result.attractors_frame())
        _csv(out / "fractions.csv", result.fractions_frame())
        meta = {"nldyn_version": __version__, "model": system.name, "params": dict(params), **result.meta}
        if grid is not None and min(a.size for a in result.axes) < args.box_cells:
            meta["basin_entropy"] = (f"not computed: --box-cells {args.box_cells} is larger than the grid's shortest "
                                     f"side ({min(a.size for a in result.axes)})")
        elif grid is not None:
            e = result.entropy(args.box_cells)
            meta["basin_entropy"] = {"S_b": e.basin_entropy, "S_bb": e.boundary_entropy, "box_cells": e.box,
                                     "fractal_by_log2_criterion": e.fractal}
            try:
                u = result.uncertainty_exponent()
                meta["uncertainty_exponent"] = {"alpha": u.alpha, "alpha_error": u.alpha_error,
                                                "boundary_dimension": u.boundary_dimension}
            except InputError as exc:  # one basin: no boundary to measure
                meta["uncertainty_exponent"] = str(exc)
        write_json(out / "basins.json", meta)
        if grid is not None and len(grid) == 2 and not args.no_plots:
            _png(out / "basins.png", plot.basins(result))
        summary = str(result)
        if isinstance(meta.get("basin_entropy"), dict):
            e = meta["basin_entropy"]
            summary += (f"\n  basin entropy S_b {e['S_b']:.4g}, boundary S_bb {e['S_bb']:.4g} (boxes of "
                        f"{e['box_cells']}; fractal by S_bb > log 2: {e['fractal_by_log2_criterion']})")
        if isinstance(meta.get("uncertainty_exponent"), dict):
            u = meta["uncertainty_exponent"]
            summary += f"\n  uncertainty exponent alpha {u['alpha']:.4g} +- {u['alpha_error']:.2g}"
    if not args.quiet:
        print(f"{summary}\n-> {out}")
    return 0


def _csv(path: Path, frame) -> None:
    with atomic(path) as tmp:
        frame.to_csv(tmp, index=False)


def _png(path: Path, fig) -> None:
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
