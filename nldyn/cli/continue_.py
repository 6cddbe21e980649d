"""``nldyn continue``: branches of periodic orbits in one parameter (pseudo-arclength continuation), optionally a
period-doubling cascade, with CSV/Parquet/JSON/PNG outputs.

One branch is continued from each start state (``--u0`` or ``--starts``; default the model's initial state) by
:func:`nldyn.continue_branches` (local workers, checkpoint and resume of those branches). With
``--switch-levels L``, :func:`nldyn.switch_branch` then starts the period-2p branch at the first period doubling
of each branch, and again on the new branch, up to L times; switched branches are computed in this process and
are not checkpointed (they are recomputed on ``--resume``).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from .._files import atomic, write_parquet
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
from .sweep import _component, _step, _transient

if TYPE_CHECKING:  # numpy and pandas are imported where they are used: `nldyn --help` must not load them
    import numpy as np
    import pandas as pd


def add_parser(sub) -> None:
    p = sub.add_parser("continue", help="continue branches of periodic orbits in one parameter; CSV, JSON, PNG",
                       description="Follow periodic orbits of a model in one parameter (pseudo-arclength "
                       "continuation of the fixed points of the stroboscopic map; for an autonomous model, of its "
                       "shooting function with the period an unknown), with their Floquet multipliers and "
                       "stability, and locate their folds (SN), branch points (BP), period doublings (PD) and torus "
                       "bifurcations (NS); with --switch-levels, switch to the period-2p branch at each period "
                       "doubling (a cascade). Writes branch.csv, bifurcations.csv, branch.json and branch.png.",
                       epilog=examples("nldyn continue --model duffing --set gamma=0.5 --param omega --range 0.8:2.0",
                                       "nldyn continue --model duffing --param gamma --range 0.2:0.4 --u0 1,0 "
                                       "--switch-levels 2",
                                       "nldyn continue --model curve-face-gear:paper --param Omega --range 0.5:3 "
                                       "--checkpoint ckpt",
                                       "nldyn continue --model rossler --param c --range 2.5:4.3 --switch-levels 3",
                                       "nldyn continue --model lorenz --param rho --range 350:200 --dt 0.002"))
    p.add_argument("--model", required=True, help=MODEL_HELP)
    p.add_argument("--param", required=True, help="continuation parameter (see `nldyn params --model ...`)")
    p.add_argument("--range", dest="range_", required=True, metavar="START:STOP",
                   help="continue from START towards STOP (STOP < START runs downwards; a negative START: "
                        "--range=-1:2)")
    p.add_argument("--period", type=int, default=1, help="period p of the orbits, in forcing periods (an autonomous "
                   "model: returns to its section)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="parameter override (repeatable)")
    p.add_argument("--u0", default=None, help="start state, comma-separated (default: the model's initial state)")
    p.add_argument("--starts", default=None, metavar="A,B;C,D",
                   help="several start states, ';' between states: one branch from each")
    p.add_argument("--ds", type=float, default=None, help="first arclength step (default: numerics.continuation_ds)")
    p.add_argument("--max-steps", type=int, default=500, help="most points per branch")
    p.add_argument("--switch-levels", type=int, default=0, metavar="L",
                   help="switch to the period-2p branch at the first period doubling, up to L times (a cascade)")
    p.add_argument("--transient", default="auto", help="'auto', or full periods integrated from the start state (an "
                   "autonomous model: a time)")
    p.add_argument("--dt", default=None, help="RK4 step of an autonomous model at START (default: from its natural "
                   "period); the steps per period are then kept along the branch")
    p.add_argument("--steps-per-period", type=int, default=None,
                   help="RK4 steps per full period (default: the step rule at START and STOP)")
    p.add_argument("--param2", default=None, metavar="NAME",
                   help="a second parameter: continue every fold (SN), period doubling (PD) and torus (NS) point the "
                        "branches located in (--param, NAME), towards --stop2; writes curves.csv, codim2.csv and "
                        "curves.png (the --range bounds the first parameter along the curves)")
    p.add_argument("--stop2", type=float, default=None, metavar="VALUE", help="where the curves end in --param2 (they "
                   "start at its value in --set, or its default)")
    p.add_argument("--curves", default="SN,PD,NS", metavar="KINDS",
                   help="which bifurcations to continue with --param2, comma-separated (default SN,PD,NS)")
    p.add_argument("--observable", default=None,
                   help="state component whose range is the amplitude and whose section points are plotted "
                        "(name or index; default the first that is not an angle)")
    p.add_argument("--numerics", action="append", metavar="NAME=VALUE", help="numerics override (repeatable)")
    p.add_argument("--workers", type=workers, default=None, help="local processes for several starts (default: all "
                   "cores)")
    p.add_argument("--checkpoint", default=None, metavar="DIR", help="save each finished branch in DIR")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run from --checkpoint DIR")
    p.add_argument("--overwrite", action="store_true", help="start again in a --checkpoint DIR of an earlier run")
    p.add_argument("--out", default="nldyn-out/continue", help="output folder")
    p.add_argument("--no-plots", action="store_true", help="write no PNG")
    p.add_argument("--parquet", action="store_true", help="also write the table as Parquet, and say so if pyarrow "
                   "is missing (default: Parquet only if pyarrow is installed)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(func=run)


def _starts(system, u0: str | None, starts: str | None) -> np.ndarray:
    """(k, dim) start states from ``--u0`` or ``--starts`` (default: the model's initial state)."""
    import numpy as np

    if u0 is not None and starts is not None:
        raise InputError("give at most one of --u0 a,b and --starts 'a,b;c,d'")
    names = ", ".join(system.state_names)
    if starts is not None:
        option, rows = "--starts", [floats(part, "--starts") for part in starts.split(";") if part.strip()]
        if not rows:
            raise InputError(f"--starts {starts!r}: no state; allowed: states of {system.dim} numbers ({names}), "
                             "';' between states")
    elif u0 is not None:
        option, rows = "--u0", [floats(u0, "--u0")]
    else:
        return np.array([system.initial_state], dtype=float)
    for row in rows:
        if len(row) != system.dim or not all(math.isfinite(x) for x in row):
            raise InputError(f"{option} {starts if starts is not None else u0!r}: a state of {len(row)} numbers; "
                             f"allowed: {system.dim} finite numbers ({names}) per state")
    return np.array(rows, dtype=float)


def _checked(args: argparse.Namespace):
    """The system, parameter, range, start states and numerics of the command line, every input validated."""
    from ..sweeps import parse_interval

    system = model(args.model)
    spec = system.parameter(args.param)  # unknown names raise, with close matches
    if spec.choices is not None or spec.integer:
        raise InputError(f"--param {args.param!r} takes {spec.allowed()}; allowed: a parameter with a continuous "
                         "range")
    start, stop = parse_interval(args.range_, "--range")
    for value in (start, stop):
        try:
            spec.check(value)
        except InputError as exc:
            raise InputError(f"--range {args.range_!r}: {exc}") from None
    if args.period < 1:
        raise InputError(f"--period {args.period}; allowed: an integer >= 1 ({_period_unit(system)})")
    if system.autonomous and args.steps_per_period is not None:
        raise InputError(f"--steps-per-period: {system.name!r} is autonomous, its period is an unknown; give its RK4 "
                         "step with --dt")
    if not system.autonomous and args.dt is not None:
        raise InputError(f"--dt: {system.name!r} is forced; its step is set by --steps-per-period")
    if args.max_steps < 1:
        raise InputError(f"--max-steps {args.max_steps}; allowed: an integer >= 1")
    if args.switch_levels < 0:
        raise InputError(f"--switch-levels {args.switch_levels}; allowed: an integer >= 0")
    if args.ds is not None and not (math.isfinite(args.ds) and args.ds > 0):
        raise InputError(f"--ds {args.ds!r}; allowed: a positive finite number (arclength step)")
    if args.steps_per_period is not None and args.steps_per_period < 1:
        raise InputError(f"--steps-per-period {args.steps_per_period}; allowed: an integer >= 1")
    if (args.resume or args.overwrite) and args.checkpoint is None:
        raise InputError(f"--{'resume' if args.resume else 'overwrite'} needs --checkpoint DIR, the folder of the "
                         "earlier run")
    if args.checkpoint is not None:
        fresh_checkpoint(Path(args.checkpoint), args.resume, args.overwrite, "--checkpoint")
    _checked_curves(system, args)
    params = system.params(assignments(args.set))
    if args.param in assignments(args.set):
        raise InputError(f"--set {args.param}=...: {args.param!r} is the continuation parameter; give its values "
                         "with --range START:STOP")
    return system, params, start, stop, _starts(system, args.u0, args.starts), numerics_overrides(args.numerics)


def _checked_curves(system, args) -> None:
    """--param2, --stop2 and --curves, given together and valid."""
    if args.param2 is None:
        if args.stop2 is not None:
            raise InputError("--stop2 needs --param2, the second parameter of the curves")
        return
    spec = system.parameter(args.param2)  # unknown names raise, with close matches
    if args.param2 == args.param:
        raise InputError(f"--param2 {args.param2!r} is --param; allowed: another parameter")
    if spec.choices is not None or spec.integer:
        raise InputError(f"--param2 {args.param2!r} takes {spec.allowed()}; allowed: a parameter with a continuous "
                         "range")
    if args.stop2 is None:
        raise InputError("--param2 needs --stop2 VALUE, where the curves end")
    try:
        spec.check(args.stop2)
    except InputError as exc:
        raise InputError(f"--stop2 {args.stop2!r}: {exc}") from None
    kinds = [k.strip() for k in args.curves.split(",") if k.strip()]
    if not kinds or not set(kinds) <= {"SN", "PD", "NS"}:
        raise InputError(f"--curves {args.curves!r}; allowed: a comma-separated subset of SN, PD, NS")
    args.curve_kinds = tuple(kinds)


def _curves(system, items, args, start: float, stop: float, numerics) -> list[tuple[object, dict]]:
    """Every --curves bifurcation of every branch continued in (--param, --param2), with its record."""
    from ..analysis.orbits.curves import bifurcation_curve

    out = []
    for n, (br, _) in enumerate(items):
        for bif in br.bifurcations:
            if bif.kind not in args.curve_kinds:
                continue
            curve = bifurcation_curve(system, br, bif, args.param2, args.stop2, bounds=sorted((start, stop)),
                                      ds=args.ds, max_steps=args.max_steps, numerics=numerics)
            out.append((curve, {"branch": n, "kind": bif.kind, args.param: bif.value}))
    return out


def _curve_frames(items, param2: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    import pandas as pd

    points, events = [], []
    for n, (curve, rec) in enumerate(items):
        df = curve.to_frame()
        if len(df):
            df.insert(0, "point", range(len(df)))
            df.insert(0, "kind", curve.kind)
            df.insert(0, "branch", rec["branch"])
            df.insert(0, "curve", n)
            points.append(df)
        events += [{"curve": n, "branch": rec["branch"], **pt.row()} for pt in curve.points]
    columns = ["curve", "branch", *(items[0][0].points_frame().columns if items else ["kind"])]
    return (pd.concat(points, ignore_index=True) if points else pd.DataFrame(columns=["curve", "branch", "kind"]),
            pd.DataFrame(events, columns=columns))


def _period_unit(system) -> str:
    return "returns to the section" if system.autonomous else ("iterations" if system.discrete else "forcing periods")


def _first_pd(branch):
    return next((b for b in branch.bifurcations if b.kind == "PD"), None)


def _cascade(system, roots, stop, levels: int, options: dict) -> list[tuple[object, dict]]:
    """Every branch with its record: the roots, then after each the branches switched at successive first
    period doublings (up to ``levels``)."""
    from ..analysis.orbits.continuation import switch_branch

    out = []
    for i, root in enumerate(roots):
        out.append((root, {"start": i, "level": 0, "parent": None, "switched_at": None}))
        parent, current = len(out) - 1, root
        for level in range(1, levels + 1):
            at = _first_pd(current)
            if at is None:
                break
            child = switch_branch(system, current, at, stop, **options)
            out.append((child, {"start": i, "level": level, "parent": parent,
                                "switched_at": {"kind": at.kind, at.param: at.value, "period": at.period}}))
            if not len(child):
                break
            parent, current = len(out) - 1, child
    return out


def _bifurcation_columns(system, param: str) -> list[str]:
    return (["branch", "kind", "name", param, "period", "period_time", "multiplier_re", "multiplier_im",
             "multiplier_abs", "after_point", "bracket", "located"] + [f"state_{k}" for k in range(system.dim)])


def _point_columns(system, param: str) -> list[str]:
    """The columns of branch.csv (those of Branch.to_frame after branch, start, level, point)."""
    import numpy as np

    from ..analysis.orbits.orbit import multiplier_columns

    n_mu = system.dim - 1 if system.autonomous else system.dim  # a flow's trivial multiplier is not among them
    return (["branch", "start", "level", "point", param, "period", "period_time", "arclength", "amplitude", "norm",
             "stable", "max_abs_multiplier", "residual", *system.state_names,
             *multiplier_columns(np.zeros(n_mu, complex))])


def _frames(system, param: str, items) -> tuple[pd.DataFrame, pd.DataFrame]:
    import numpy as np
    import pandas as pd

    points, bifs = [], []
    for n, (br, rec) in enumerate(items):
        df = br.to_frame()
        if len(df):
            df.insert(0, "point", np.arange(len(df)))
            df.insert(0, "level", rec["level"])
            df.insert(0, "start", rec["start"])
            df.insert(0, "branch", n)
            points.append(df)
        bifs += [{"branch": n, **b.row()} for b in br.bifurcations]
    columns = _point_columns(system, param)
    point_frame = pd.concat(points, ignore_index=True) if points else pd.DataFrame(columns=columns)
    return point_frame, pd.DataFrame(bifs, columns=_bifurcation_columns(system, param))


def _plain(row: dict) -> dict:
    import numpy as np

    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in row.items()}


def _summary(items, param: str) -> list[str]:
    lines = []
    for n, (br, rec) in enumerate(items):
        where = f"start {rec['start']}" + (f", switched at {param} = {rec['switched_at'][param]:.9g}"
                                           if rec["switched_at"] else "")
        if not len(br):
            lines.append(f"  branch {n} (period {br.period}, {where}): no points ({br.status})")
            continue
        lines.append(f"  branch {n} (period {br.period}, {where}): {len(br)} points, {int(br.stable.sum())} stable, "
                     f"{param} {br.values.min():.6g} .. {br.values.max():.6g}; {br.status}")
        lines += [f"    {b.kind} {b.name} at {param} = {b.value:.9g}" + ("" if b.located else " (not located to "
                                                                            "tolerance)")
                  for b in br.bifurcations]
    return lines


def _meta(args, system, roots, items, start, stop, starts, numerics, wall, written) -> dict:
    """What branch.json records: the command, the system and parameters, every option, the branches and their
    bifurcations, the wall time and the files written."""
    return {
        "nldyn_version": __version__,
        "model": args.model,
        "system": system.name,
        "description": system.description,
        "params": dict(roots[0].params.items()),  # the continuation parameter at START
        "param": args.param,
        "range": [start, stop],
        "starts": starts.tolist(),
        "options": {"period": args.period, "ds": args.ds, "max_steps": args.max_steps,
                    "switch_levels": args.switch_levels, "transient": args.transient,
                    "steps_per_period": args.steps_per_period, "dt": args.dt, "observable": args.observable,
                    "param2": args.param2, "stop2": args.stop2, "curves": args.curves if args.param2 else None,
                    "workers": args.workers, "checkpoint": args.checkpoint, "resume": args.resume},
        "numerics": numerics.as_dict(),
        "branches": [{"branch": n, **rec, "period": br.period, "points": len(br),
                      "stable_points": int(br.stable.sum()), "steps_per_period": br.steps_per_period,
                      "status": br.status} for n, (br, rec) in enumerate(items)],
        "bifurcations": [{"branch": n, **_plain(b.row())} for n, (br, _) in enumerate(items) for b in br.bifurcations],
        "wall_time_s": wall,
        "files": [p.name for p in written],
    }


def run(args: argparse.Namespace) -> int:
    """``nldyn continue``: validate every option, continue a branch from each start (``continue_branches``),
    switch at the first period doubling up to ``--switch-levels`` times, write branch.csv / .parquet / .json,
    bifurcations.csv and branch.png into ``--out`` and print a summary. Exit 0, or 1 if no branch could start."""
    from .. import plot
    from ..sweeps.branches import continue_branches

    system, params, start, stop, starts, numerics = _checked(args)
    out = Path(args.out)
    try:  # before the computation: a bad --out must not cost it
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {args.out!r}: cannot create the folder ({exc.strerror or exc}); allowed: a folder "
                         "path that is writable") from None
    options = {"period": args.period, "ds": args.ds, "max_steps": args.max_steps}
    observable = _component(system, args.observable, "--observable")
    t0 = time.perf_counter()
    roots = continue_branches(
        system, params, args.param, start, stop, starts=starts,
        transient=_transient(args.transient, system.autonomous), dt=_step(args.dt),
        steps_per_period=args.steps_per_period, numerics=numerics,
        observable=observable, workers=args.workers,
        checkpoint=args.checkpoint, resume=args.resume, progress=not args.quiet, **options)
    switch = {"ds": args.ds, "max_steps": args.max_steps, "numerics": numerics,
              "observable": observable}
    items = _cascade(system, roots, stop, args.switch_levels, switch)
    curves = _curves(system, items, args, start, stop, numerics) if args.param2 is not None else []
    wall = time.perf_counter() - t0

    points, bifs = _frames(system, args.param, items)
    written = [out / "branch.csv", out / "bifurcations.csv", out / "branch.json"]
    for path, frame in zip(written[:2], (points, bifs)):
        with atomic(path) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.17g")
    if write_parquet(points, out / "branch.parquet", True if args.parquet else None):
        written.append(out / "branch.parquet")
    if args.param2 is not None:
        for name, frame in zip(("curves.csv", "codim2.csv"), _curve_frames(curves, args.param2)):
            with atomic(out / name) as tmp:
                frame.to_csv(tmp, index=False, float_format="%.17g")
            written.append(out / name)
        if not args.no_plots and any(len(c) for c, _ in curves):
            fig = plot.curves([c for c, _ in curves if len(c)], system=system)
            with atomic(out / "curves.png") as tmp:
                fig.savefig(tmp, dpi=110, format="png")
            written.append(out / "curves.png")
    if not args.no_plots:
        fig = plot.branches([br for br, _ in items], system=system)
        with atomic(out / "branch.png") as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        written.append(out / "branch.png")
    meta = _meta(args, system, roots, items, start, stop, starts, numerics, wall, written)
    if args.param2 is not None:
        meta["curves"] = [{"curve": n, **rec, "param2": args.param2, "stop2": args.stop2, "points": len(c),
                           "status": c.status, "codim2": [_plain(pt.row()) for pt in c.points]}
                          for n, (c, rec) in enumerate(curves)]
    write_json(out / "branch.json", meta)
    if not args.quiet:
        print(f"{system.name}: {len(items)} branch{'es' if len(items) != 1 else ''} in {args.param} from {start:g} "
              f"towards {stop:g}, {len(bifs)} bifurcation{'s' if len(bifs) != 1 else ''}, {wall:.1f} s -> {out}")
        print("\n".join(_summary(items, args.param)))
        for n, (c, rec) in enumerate(curves):
            print(f"  curve {n} ({c.name} from branch {rec['branch']} at {args.param} = {rec[args.param]:.9g}): "
                  f"{len(c)} points; {c.status}")
            for pt in c.points:
                print(f"    {pt}")
    if not any(len(br) for br, _ in items):
        print(f"nldyn: no branch could start: {items[0][0].status}", file=sys.stderr)
        return 1
    return 0
