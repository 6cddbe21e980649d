"""The ``nldyn`` command line. Every bad input prints one line ``nldyn: error: ...`` and exits 2."""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

from .._files import atomic
from .._version import __version__
from ..errors import InputError
from ..numerics import DEFAULT_NUMERICS
from . import basins, cache, calibrate, continue_, reproduce, sweep, validate
from .common import MODEL_HELP, Parser, assignments, examples, floats, model, write_json


def cmd_simulate(args) -> int:
    from ..plot import response
    from ..trajectory import simulate

    system = model(args.model)
    params = system.params(assignments(args.set))
    if system.autonomous:
        traj = simulate(system, params, dt=args.dt, duration=args.duration, u0=floats(args.u0, "--u0"),
                        record_every=args.record_every)
    else:
        traj = simulate(system, params, periods=args.periods, steps_per_period=args.steps_per_period,
                        u0=floats(args.u0, "--u0"), record_every=args.record_every)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name, frame in (("trajectory.csv", traj.to_frame()), ("sections.csv", traj.section_frame())):
        with atomic(out / name) as tmp:
            frame.to_csv(tmp, index=False)
    meta = {
        "nldyn_version": __version__,
        "model": system.name,
        "params": dict(params),
        "numerics": DEFAULT_NUMERICS.as_dict(),
        "h": traj.h,
        "plan": None if traj.plan is None else traj.plan.__dict__,
        "status": traj.status,
        "diverged_at": traj.diverged_at,
        "region_fractions": traj.region_fractions,
        "final_state": traj.final_state.tolist(),
        "time_scale_s": traj.time_scale,
    }
    write_json(out / "metadata.json", meta)
    fig = response(traj, steady_periods=args.plot_periods, title=f"{system.name}: " + _brief(params, args.set))
    with atomic(out / "response.png") as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    if not args.quiet:
        rows = len(traj.t)
        print(f"{system.name}: {traj.status}, {rows} rows, {len(traj.section_t)} section samples -> {out}")
    return 0


def _brief(params, assigned) -> str:
    names = list(assignments(assigned)) or list(params)[:1]
    return ", ".join(f"{n} = {params[n]:g}" for n in names)


def cmd_models(args) -> int:
    from ..models import REGISTRY

    for name, factory in REGISTRY.items():
        system = factory()
        if args.verbose:
            print(system.describe())
        else:
            print(f"{name:<20} {system.description}")
    return 0


def cmd_params(args) -> int:
    print(model(args.model).describe())
    return 0


def cmd_numerics(args) -> int:
    print(DEFAULT_NUMERICS)
    return 0


def build_parser() -> Parser:
    parser = Parser(prog="nldyn", description="Nonlinear dynamics of forced oscillators.")
    parser.add_argument("--version", action="version", version=f"nldyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)

    sim = sub.add_parser("simulate", help="integrate one trajectory; CSV, JSON and a response PNG",
                         description="Integrate one trajectory of a model (forced: a number of forcing periods; "
                         "autonomous: --dt and --duration) and write trajectory.csv, its stroboscopic samples, a "
                         "JSON of the run and response.png (time series, phase portrait, Poincare section).",
                         epilog=examples("nldyn simulate --model duffing --set gamma=0.5 --periods 100",
                                         "nldyn simulate --model lorenz --dt 0.01 --duration 50 --out lorenz-run"))
    sim.add_argument("--model", required=True, help=MODEL_HELP)
    sim.add_argument("--set", action="append", metavar="NAME=VALUE", help="parameter override (repeatable)")
    sim.add_argument("--periods", type=int, default=None,
                     help=f"full excitation periods (default: numerics.simulate_periods, "
                          f"{DEFAULT_NUMERICS.simulate_periods})")
    sim.add_argument("--steps-per-period", type=int, default=None, help="RK4 steps per full period")
    sim.add_argument("--dt", type=float, default=None, help="step size (autonomous models)")
    sim.add_argument("--duration", type=float, default=None, help="time span (autonomous models)")
    sim.add_argument("--u0", default=None, help="initial state, comma-separated")
    sim.add_argument("--record-every", type=int, default=None, help="store every N-th step")
    sim.add_argument("--plot-periods", type=int, default=10, help="periods in the phase portrait")
    sim.add_argument("--out", default="nldyn-out/simulate", help="output folder")
    sim.add_argument("--quiet", action="store_true", help="print nothing on success")
    sim.set_defaults(func=cmd_simulate)

    models = sub.add_parser("models", help="list the shipped models",
                            description="List the shipped models, one line each, or with --verbose their parameter "
                            "tables (name, default, range, unit, where the value comes from).",
                            epilog=examples("nldyn models", "nldyn models --verbose"))
    models.add_argument("--verbose", "-v", action="store_true", help="with their parameter tables")
    models.set_defaults(func=cmd_models)

    params = sub.add_parser("params", help="parameter table of a model (default, range, unit, provenance)",
                            description="Print a model's parameters: default, allowed range, unit and provenance "
                            "(stated in its paper, derived, or a calibrated reading).",
                            epilog=examples("nldyn params --model curve-face-gear",
                                            "nldyn params --model curve-face-gear:paper"))
    params.add_argument("--model", required=True, help=MODEL_HELP)
    params.set_defaults(func=cmd_params)

    sweep.add_parser(sub)
    basins.add_parser(sub)
    continue_.add_parser(sub)
    calibrate.add_parser(sub)
    reproduce.add_parser(sub)
    validate.add_parser(sub)
    cache.add_parser(sub)

    numerics = sub.add_parser("numerics", help="print every numerical setting and threshold",
                              description="Print every numerical setting and threshold of nldyn (the defaults "
                              "that --numerics NAME=VALUE overrides), with what each one decides.",
                              epilog=examples("nldyn numerics"))
    numerics.set_defaults(func=cmd_numerics)
    return parser


def _note(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning on the command line: one line ``nldyn: note: ...``, not Python's two with the source line, on a
    line of its own under a progress bar that is being drawn."""
    from .._progress import tqdm

    tqdm.write(f"nldyn: note: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        if getattr(args, "plot_periods", 1) < 1:
            raise InputError(f"--plot-periods {args.plot_periods}: allowed: an integer >= 1")
        with warnings.catch_warnings():
            warnings.showwarning = _note
            code = args.func(args)
        sys.stdout.flush()  # a closed pipe shows here, not as an "Exception ignored" at exit
        return code
    except BrokenPipeError as exc:
        if _stdout_closed():  # `nldyn models -v | head`: the reader is gone; stop quietly, as cat does
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 141
        print(f"nldyn: error: {describe_failure(exc)}", file=sys.stderr)
        return 2
    except InputError as exc:
        msg = str(exc)
        print(msg if msg.startswith("nldyn") else f"nldyn: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        from .._kernels.build import stop_started

        stop_started()  # a background compile does not outlive an interrupted command
        print("nldyn: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - one line per failure, never a traceback (NLDYN_TRACEBACK=1 shows it)
        if os.environ.get("NLDYN_TRACEBACK") == "1":
            raise
        print(f"nldyn: error: {describe_failure(exc)}", file=sys.stderr)
        return 2


def _stdout_closed() -> bool:
    """Whether standard output is a pipe whose reader has gone (another pipe may have broken instead)."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        return True
    except (OSError, ValueError):
        return False
    return False


def describe_failure(exc: Exception) -> str:
    """One line for an exception that reached the command line: the path and the system's reason for a file
    error, what to shrink for a memory error, the type and message otherwise."""
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{where}{exc.strerror or exc} (a file or folder could not be read or written; check the path, its " \
               "permissions and the free space)"
    if isinstance(exc, MemoryError):
        return ("out of memory: the request is too large for this machine (fewer --periods, points in --range or "
                "recorded rows)")
    try:
        text = " ".join(str(exc).split())[:300]
    except Exception:  # noqa: BLE001 - an exception whose message cannot be made still gets its line
        text = "(its message could not be formatted)"
    return f"{type(exc).__name__}: {text} (set NLDYN_TRACEBACK=1 to see where; please report it if an option is fine)"


if __name__ == "__main__":
    sys.exit(main())
