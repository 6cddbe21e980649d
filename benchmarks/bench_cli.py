"""The command line's start: ``nldyn --help`` and ``import nldyn`` in a new process, and writes the "cli" section of
docs/performance.md.

    python benchmarks/bench_cli.py [--repeat N]

The package imports each public name when it is first used, and the command line's modules import numpy and pandas
only where a command runs, so neither start loads numba, scipy, pandas or matplotlib (tests/test_cli.py checks
that; this measures it). Run it on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _docs import write_section, written_by

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = {
    "nldyn --help": [sys.executable, "-m", "nldyn", "--help"],
    "nldyn sweep --help": [sys.executable, "-m", "nldyn", "sweep", "--help"],
    "python -c 'import nldyn'": [sys.executable, "-c", "import nldyn"],
    "python -c 'import nldyn; nldyn.classify' (the analysers loaded)": [sys.executable, "-c",
                                                                        "import nldyn; nldyn.classify"],
    "python -c 'pass' (the interpreter alone)": [sys.executable, "-c", "pass"],
}


def seconds(cmd: list[str], repeat: int) -> float:
    """Median wall seconds of ``cmd`` over ``repeat`` runs (after one run that warms the file cache)."""
    subprocess.run(cmd, capture_output=True, check=True, cwd=ROOT)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    rows = [f"| {what} | {seconds(cmd, args.repeat):.2f} |" for what, cmd in COMMANDS.items()]
    text = "\n".join(["## Command line start", "", f"{written_by('bench_cli.py')}: median of {args.repeat} new "
                      "processes each (target of `nldyn --help`: 0.5 s).", "", "| what | seconds |",
                      "| --- | ---: |", *rows])
    write_section(ROOT / "docs" / "performance.md", "cli", text)
    print(text)


if __name__ == "__main__":
    main()
