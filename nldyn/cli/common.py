"""Shared pieces of the command line: the one-line-error parser and option parsing."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from .._files import write_text
from ..errors import InputError
from ..numerics import DEFAULT_NUMERICS, Numerics


class HelpWithDefaults(argparse.HelpFormatter):
    """Help texts end with the option's default, when it has one worth saying (not None, not False, not
    already in the text); in a description or an epilog, lines that start with two spaces (the examples) are kept
    as they are, the rest wrapped."""

    def _fill_text(self, text, width, indent):
        return "\n".join(indent + line if line.startswith("  ") else super(HelpWithDefaults, self)._fill_text(
            line, width, indent) for line in text.split("\n"))

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (default not in (None, False, argparse.SUPPRESS) and "%(default)" not in text and "default" not in text
                and action.option_strings):
            text += " (default: %(default)s)"
        return text


def examples(*commands: str) -> str:
    """The epilog of a subcommand's help: its example command lines (tests/test_cli.py parses each one)."""
    return "examples:\n" + "\n".join(f"  {c}" for c in commands)


class Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpWithDefaults)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, no usage dump
        raise InputError(f"{self.prog}: {message}")


def workers(text: str) -> int:
    """The value of ``--workers``: a whole number >= 1, checked before the run starts (the cap on processes per
    core is the executors' to check)."""
    try:
        count = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}; allowed: a whole number >= 1") from None
    if count < 1:
        raise argparse.ArgumentTypeError(f"{count}; allowed: a whole number >= 1")
    return count


def fresh_checkpoint(folder: Path, resume: bool, overwrite: bool, flag: str) -> None:
    """Before a checkpointed run into ``folder``: with ``--overwrite`` delete what an earlier run left there;
    without it (and without ``--resume``) refuse a folder that holds one, naming the flags that decide."""
    from ..sweeps.checkpoint import MANIFEST, clear

    if resume and overwrite:
        raise InputError("--resume and --overwrite exclude each other: continue the earlier run, or start again")
    if overwrite:
        clear(folder)
    elif not resume and (Path(folder) / MANIFEST).exists():
        raise InputError(f"{flag} {str(folder.parent if folder.name == 'checkpoint' else folder)!r} already holds "
                         "a run: add --resume to continue it, --overwrite to start again, or choose another "
                         f"{flag}")


def assignments(items: list[str]) -> dict[str, float]:
    out = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise InputError(f"--set {item!r}: expected NAME=VALUE")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"--set {item!r}: value {value!r} is not a number") from None
    return out


def floats(text: str | None, option: str) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise InputError(f"{option} {text!r}: expected comma-separated numbers") from None


MODEL_HELP = ("a shipped model (see `nldyn models`; curve-face-gear:paper for its calibrated preset) or "
              "MODULE:NAME, in a module of your own (importable from PYTHONPATH or the current folder), an "
              "nldyn.ForcedSystem or a function called with no arguments that returns one")


def model(name: str):
    """The system ``--model`` names. A shipped model's name, alone or with a preset after a colon
    (``curve-face-gear:paper``), is looked up in the registry; anything else with a colon is
    ``module:factory``, the one form that imports code; any other name is an error. A name is never
    evaluated."""
    from ..models import REGISTRY, get

    text = str(name)
    base, sep, attr = text.partition(":")
    if base in REGISTRY:
        return get(text)
    if not sep:
        raise InputError(f"unknown model {text!r}; allowed: {', '.join(REGISTRY)}, curve-face-gear:paper (its "
                         "calibrated preset), or MODULE:NAME for a model of your own (a ForcedSystem or a factory)")
    return factory_model(base, attr, text)


def factory_model(module_name: str, attr: str, text: str):
    """``attr`` of the module ``module_name`` (imported from sys.path or the current folder): a ForcedSystem, or a
    factory called with no arguments; every failure is an InputError naming ``--model text``."""
    from ..system import ForcedSystem

    dotted = (module_name, attr)
    if not all(part.isidentifier() for name in dotted for part in name.split(".")):
        raise InputError(f"--model {text!r}: expected a shipped model's name or MODULE:NAME (a dotted module "
                         "name and a name in it: a ForcedSystem or a factory, e.g. mypackage.models:make_system)")
    factory = _attribute(_import(module_name, text), attr, text)
    if isinstance(factory, ForcedSystem):  # the system itself, as a module defines it
        return factory
    if not callable(factory):
        raise InputError(f"--model {text!r}: {attr} is a {type(factory).__name__}; allowed: an nldyn.ForcedSystem, "
                         "or a function called with no arguments that returns one")
    try:
        system = factory()
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - the user's factory: whatever it raised (exit too), one line
        raise InputError(f"--model {text!r}: {attr}() raised {_one_line(exc)}") from None
    if not isinstance(system, ForcedSystem):
        raise InputError(f"--model {text!r}: {attr}() returned a {type(system).__name__}; allowed: an "
                         "nldyn.ForcedSystem")
    return system


def _import(module_name: str, text: str):
    import importlib
    import os
    import sys

    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())  # kept: worker processes import the model's functions by name too
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name is not None and (module_name + ".").startswith(exc.name + "."):
            raise InputError(f"--model {text!r}: no module named {exc.name!r} on PYTHONPATH or in the current "
                             "folder") from None
        raise InputError(f"--model {text!r}: importing {module_name!r} raised {_one_line(exc)}") from None
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - the user's module: whatever it raised, one line
        raise InputError(f"--model {text!r}: importing {module_name!r} raised {_one_line(exc)}") from None


def _attribute(module, attr: str, text: str):
    found = module
    for part in attr.split("."):
        if not hasattr(found, part):
            raise InputError(f"--model {text!r}: module {module.__name__!r} has no attribute {attr!r}")
        found = getattr(found, part)
    return found


def _one_line(exc: BaseException) -> str:
    first = next((line.strip() for line in str(exc).splitlines() if line.strip()), "")
    return f"{type(exc).__name__}: {first}" if first else type(exc).__name__


def numerics_overrides(items: list[str] | None) -> Numerics:
    """``--numerics NAME=VALUE`` (repeatable) applied to the defaults; values keep the setting's type."""
    changes = {}
    defaults = DEFAULT_NUMERICS.as_dict()
    for item in items or ():
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(f"--numerics {item!r}: expected NAME=VALUE")
        if name not in defaults:
            raise InputError(f"--numerics {item!r}: unknown setting; known: {', '.join(defaults)}")
        kind = type(defaults[name])
        try:
            if kind is bool:
                if text.strip().lower() not in ("true", "false", "1", "0"):
                    raise ValueError
                value = text.strip().lower() in ("true", "1")
            elif kind is int:
                value = int(text)
            else:
                value = float(text)
                if not math.isfinite(value):
                    raise ValueError
        except ValueError:
            raise InputError(f"--numerics {item!r}: {text!r} is not a valid {kind.__name__}") from None
        changes[name] = value
    return DEFAULT_NUMERICS.replace(**changes)


def write_json(path: Path, data: dict) -> None:
    write_text(path, json.dumps(data, indent=2, default=float))
