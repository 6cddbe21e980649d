"""The one line a user sees when nldyn compiles something that takes more than a moment.

Long compiles run in builders (build.py) and say so here when they start: the generic kernel the first time on a
machine (the caller waits), a system's fast kernels in the background (the caller goes on), or, for a system whose
functions are bound in memory, its fast kernels in this process. Each text is printed once per process, to stderr,
which a script's terminal and a notebook's cell both show, rather than through ``warnings`` (shown once per call
site, two lines, and not a problem to warn about) or ``logging`` (silent unless configured). Only the main process
prints: sweep workers and builders are silent. ``NLDYN_COMPILE_NOTICE=0`` silences it.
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
    """Print ``nldyn: <text>`` to stderr, once per process, on a line of its own under any progress bar."""
    with _LOCK:
        if text in _SAID or quiet():
            return
        _SAID.add(text)
    from .._progress import tqdm

    tqdm.write(f"nldyn: {text}", file=sys.stderr)
    sys.stderr.flush()  # before what the call prints next (a notebook shows the streams in the order they flush)
