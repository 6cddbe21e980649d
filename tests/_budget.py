"""Run a call in a forked child with a time budget: the fuzz tests' way of trying a value that may start a long
computation without letting it (or an interrupted numba compilation) disturb the test process.

The child inherits the imported modules and the compiled kernels, so a call costs what it costs in the parent
plus a fork (about 5 ms). A call still running after the budget is killed and reported as "running": its
inputs passed validation and a real computation started. numpy's ComplexWarning (a complex value silently
made real) is raised as an error in the call, so that it counts as an input that escaped.
"""

from __future__ import annotations

import io
import json
import os
import select
import signal
import sys
import time
import traceback
import warnings

import numpy as np


def run_here(call) -> dict:
    """``call()`` in this process (for calls that compute nothing), reported as :func:`run_forked` does."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", np.exceptions.ComplexWarning)
            call()
    except Exception as exc:  # noqa: BLE001 - reported to the caller, which decides
        return _raised(exc)
    return {"outcome": "result"}


def _raised(exc: BaseException) -> dict:
    from nldyn import InputError

    try:
        message = str(exc)
    except Exception:  # noqa: BLE001
        message = "<str() failed>"
    return {"outcome": "raised", "type": type(exc).__name__, "message": message[:2000],
            "input_error": isinstance(exc, InputError),
            "where": "".join(traceback.format_tb(exc.__traceback__, limit=-3))[-1500:]}


def run_forked(call, budget_s: float) -> dict:
    """``call()`` in a child process. Returns {"outcome": "result"} (with "stderr" if the call wrote any),
    {"outcome": "running"}, or {"outcome": "raised", "type", "message", "input_error", "where"}."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into the test runner
        os.close(read)
        report = {"outcome": "result"}
        err = io.StringIO()
        sys.stderr = err
        warnings.simplefilter("error", np.exceptions.ComplexWarning)  # a complex silently made real is an escape
        try:
            value = call()
            report["value"] = value if isinstance(value, (int, type(None))) else type(value).__name__
        except BaseException as exc:  # noqa: BLE001 - reported to the parent, which decides
            report = _raised(exc)
        report["stderr"] = err.getvalue()[-2000:]
        with os.fdopen(write, "w") as fh:
            fh.write(json.dumps(report))
        os._exit(0)
    os.close(write)
    deadline = time.monotonic() + budget_s
    chunks = []
    with os.fdopen(read) as fh:
        while True:
            left = deadline - time.monotonic()
            ready, _, _ = select.select([fh], [], [], max(left, 0))
            if not ready:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                return {"outcome": "running"}
            data = fh.read()
            chunks.append(data)
            break
    os.waitpid(pid, 0)
    text = "".join(chunks)
    return json.loads(text) if text else {"outcome": "raised", "type": "died", "message": "no report",
                                          "input_error": False, "where": ""}
