"""Shared pieces of the command line: the one-line-error parser and option parsing."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ..errors import InputError
from ..numerics import DEFAULT_NUMERICS, Numerics


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise InputError(f"{self.prog}: {message}")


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


def model(name: str):
    from ..models import get

    return get(name)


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
    path.write_text(json.dumps(data, indent=2, default=float))
