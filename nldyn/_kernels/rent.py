"""What a system's generic kernel cost in earlier processes on this machine: its *rent*, counted by the tier policy.

The policy (tiers.py) compiles a system's specialised kernels once the generic seconds spent on it reach a fraction
of their compile time (ski rental). Counted in one process only, a job run ten times for 20 s each would never pay
for a compile that one run of 200 s pays for at once, and every short run of ``nldyn reproduce`` would stay on the
generic kernel. So each process adds what it spent, per kernel entry, to ``<specialised module>.rent`` beside the
module when it ends, and the next process starts with that sum: the entries used before are compiled in the
background as soon as the system's first request comes.

The file is a hint, never trusted for more: a missing, damaged or racing file (two processes ending at once may
each add their own part to the same old sum) only moves the moment a compile starts.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .._files import write_text

SUFFIX = ".rent"


def path_of(module: Path) -> Path:
    """The rent file of the specialised module at ``module`` (its ``.py`` file)."""
    return Path(module).with_suffix(SUFFIX)


def read(module: Path) -> tuple[dict[tuple, float], set[tuple]]:
    """(generic seconds per scalar entry key, lane entry keys asked for) that earlier processes recorded for the
    module at ``module``; empty if there is no readable record."""
    try:
        data = json.loads(path_of(module).read_text())
        scalar = {_key(k): float(s) for k, s in data["scalar"]}
        lanes = {_key(k) for k in data["lanes"]}
    except (OSError, ValueError, KeyError, TypeError):
        return {}, set()
    return {k: s for k, s in scalar.items() if math.isfinite(s) and s > 0}, lanes


def add(module: Path, spent: dict[tuple, float], lanes: set[tuple]) -> None:
    """Add ``spent`` (generic seconds per scalar entry key) and ``lanes`` (lane entry keys) to the record of the
    module at ``module``; a record that cannot be written is skipped (it is a hint)."""
    if not spent and not lanes:
        return
    old, old_lanes = read(module)
    for key, seconds in spent.items():
        old[key] = old.get(key, 0.0) + seconds
    data = {"scalar": [[list(k), s] for k, s in sorted(old.items())],
            "lanes": sorted(list(k) for k in old_lanes | lanes)}
    try:
        write_text(path_of(module), json.dumps(data))
    except (OSError, ValueError):  # an unwritable folder, or an InputError for a link in its place
        pass


def _key(value) -> tuple:
    """An entry key from its JSON list: ints (the tangent count) and bools, as Request.key has them."""
    if not isinstance(value, list) or not value or not all(isinstance(v, (int, bool)) for v in value):
        raise ValueError("not an entry key")
    return (int(value[0]), *(bool(v) for v in value[1:]))
