"""The one line a user sees when nldyn compiles something that takes more than a moment.

Long compiles run in builders (build.py) and say so here when they start: the generic kernel the first time on a
machine (the caller waits), a system's fast kernels in the background (the caller goes on), or, for a system whose
functions are bound in memory, its fast kernels in this process. Each text is printed once per process, to stderr,
which a script's terminal and a notebook's cell both show, rather than through ``warnings`` (shown once per call
site, two lines, and not a problem to warn about) or ``logging`` (silent unless configured); in a notebook to stdout,
so that it comes before the results of the cell it announces. Only the main process prints: sweep workers and
builders are silent. ``NLDYN_COMPILE_NOTICE=0`` silences it.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading

_SAID: set[str] = set()
_LOCK = threading.Lock()


def quiet() -> bool:
    """Whether this process keeps compile notices to itself (a worker, a builder, or NLDYN_COMPILE_NOTICE=0)."""
    return (multiprocessing.parent_process() is not None or os.environ.get("NLDYN_BUILDER") == "1"
            or os.environ.get("NLDYN_COMPILE_NOTICE", "1") == "0")


def say(text: str) -> None:
    """Print ``nldyn: <text>`` to stderr (stdout in a notebook), once per process, on a line of its own under any
    progress bar."""
    with _LOCK:
        if text in _SAID or quiet():
            return
        _SAID.add(text)
    from .._progress import tqdm

    # In a notebook the line goes with the cell's printed output, in order: the two streams are shown apart there
    # (stderr after stdout when a notebook is rendered with merged streams), so stderr would put it after the
    # results it announces.
    stream = sys.stdout if "ipykernel" in sys.modules else sys.stderr
    tqdm.write(f"nldyn: {text}", file=stream)
    stream.flush()
