"""Benchmarks share docs/performance.md: each script rewrites only its own section."""

from __future__ import annotations

import os
import platform
import re
import time
from pathlib import Path

ORDER = ("timings", "first", "tiers", "cli", "core", "sweep", "profile", "split", "lanesweep", "orbits", "basins",
         "calibration", "usage")  # "usage" and "lanesweep" are written by hand; the scripts keep them


def write_section(path: Path, key: str, text: str, title: str = "# Performance") -> None:
    """Replace the section ``key`` (between ``<!-- begin key -->`` and ``<!-- end key -->``) of the
    markdown file at ``path``, keeping the other sections, in the order of ``ORDER``."""
    old = path.read_text() if path.exists() else ""
    sections = dict(re.findall(r"<!-- begin (\w+) -->\n(.*?)<!-- end \1 -->", old, flags=re.S))
    sections[key] = text.rstrip() + "\n"
    keys = [k for k in ORDER if k in sections] + sorted(k for k in sections if k not in ORDER)
    body = "\n".join(f"<!-- begin {k} -->\n{sections[k]}<!-- end {k} -->\n" for k in keys)
    path.write_text(f"{title}\n\n{body}")


def written_by(script: str) -> str:
    """The provenance sentence of a section: the command, today's date and the machine (architecture, cores,
    Python and numba versions)."""
    import numba

    return (f"Written by `python benchmarks/{script}` on {time.strftime('%Y-%m-%d')} ({platform.machine()}, "
            f"{os.cpu_count()} cores, Python {platform.python_version()}, numba {numba.__version__})")


def frames_equal(a, b) -> bool:
    """Whether two pandas frames have the same columns, in order, and every column equal (Series.equals: the
    same values and dtypes, NaN equal to NaN)."""
    return list(a.columns) == list(b.columns) and all(a[c].equals(b[c]) for c in a.columns)
