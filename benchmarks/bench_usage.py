"""Measure the run times the README, the docs and the command-line help quote, and write them to
nldyn/reproduce/data/timings.json (their one source), the "timings" section of docs/performance.md and the
README's quoted times.

    python benchmarks/bench_usage.py          # nldyn reproduce: cold (empty caches) and warm, default and --quick
    python benchmarks/bench_usage.py --ci     # also .ci/run on a fresh clone of HEAD (lint, tests, docs; ~15 min)
    python benchmarks/bench_usage.py --docs   # only the documentation site's build, kernels cached

Run it on an otherwise idle machine. The calibration's search time comes from benchmarks/bench_calibrate.py,
which writes its own entry.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _docs import write_section

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from nldyn.reproduce import timings  # noqa: E402

WHAT = {
    "reproduce": "nldyn reproduce (defaults), every kernel compiled (after two runs and their builders), all cores",
    "reproduce_quick": "nldyn reproduce --quick, every kernel compiled, all cores",
    "reproduce_first_run": "nldyn reproduce (defaults) with empty nldyn and numba caches: the generic kernel "
                           "compiling, then the run on it while the gear's fast kernels compile in the background",
    "reproduce_first_run_extra": "the first run minus a run with every kernel compiled",
    "validate": "nldyn validate, kernels cached",
    "docs_build": "sphinx-build -W of the documentation site (notebooks executed), kernels cached",
    "ci": ".ci/run on a fresh clone: virtual environment, install, lint, tests, docs build",
    "test_suite": "pytest in .ci/run (one worker per core, cold caches: most of it compiling each system's kernels)",
    "calibration_search": "nldyn calibrate --model curve-face-gear --budget 500: both searches, held-out re-scoring, "
                          "sensitivity maps",
}


def _timed(cmd: list[str], env: dict, cwd: Path | None = None, check: bool = True) -> tuple[float, str, int]:
    """Wall seconds of ``cmd``, its output and exit status (a failure stops the benchmark if ``check``)."""
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    if done.returncode and check:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    return time.perf_counter() - start, done.stdout + done.stderr, done.returncode


def _builders_done(cache: Path, limit_s: float = 900.0) -> None:
    """Wait until no kernel builder of the cache ``cache`` runs (they finish their task after their starter ends)."""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        found = subprocess.run(["pgrep", "-f", "nldyn._kernels.build"], capture_output=True, text=True).stdout.split()
        mine = [pid for pid in found if str(cache) in _environ(pid)]
        if not mine:
            return
        time.sleep(2.0)
    raise SystemExit(f"kernel builders still running after {limit_s:.0f} s")


def _environ(pid: str) -> str:
    try:
        return Path(f"/proc/{pid}/environ").read_bytes().decode(errors="replace")
    except OSError:
        return ""


def reproduce_times(scratch: Path) -> dict[str, float]:
    """Seconds of nldyn reproduce (defaults) with empty caches, then, once its kernels are all compiled (two runs
    and their background builders), of the default and --quick runs, and of nldyn validate warm."""
    cache = scratch / "nldyn-cache"
    env = {**os.environ, "NLDYN_CACHE_DIR": str(cache), "NUMBA_CACHE_DIR": str(scratch / "numba")}
    env.pop("NLDYN_GENERIC_DIR", None)
    env.pop("NLDYN_KERNELS", None)
    nldyn = [sys.executable, "-m", "nldyn", "reproduce", "--quiet", "--out"]
    first = _timed(nldyn + [str(scratch / "cold")], env)[0]
    _builders_done(cache)
    _timed(nldyn + [str(scratch / "second")], env)  # starts the builds the first run's rent did not reach
    _builders_done(cache)
    full = _timed(nldyn + [str(scratch / "full")], env)[0]
    quick = _timed(nldyn + [str(scratch / "quick"), "--quick"], env)[0]
    _builders_done(cache)
    _timed([sys.executable, "-m", "nldyn", "validate"], env)  # compiles the validation systems' kernels
    validate = _timed([sys.executable, "-m", "nldyn", "validate"], env)[0]
    return {"reproduce": full, "reproduce_quick": quick, "reproduce_first_run": first,
            "reproduce_first_run_extra": first - full, "validate": validate}


def ci_times(scratch: Path) -> tuple[dict[str, float], str]:
    """Seconds of .ci/run on a fresh clone of HEAD and of its pytest (from pytest's own summary line), and ""
    or the tail of its output if it failed (the times are recorded either way: a run's length is measured)."""
    clone = scratch / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    env = {**os.environ, "NLDYN_CACHE_DIR": str(scratch / "ci-cache"), "NUMBA_CACHE_DIR": str(scratch / "ci-numba"),
           "HOME": str(scratch / "home")}
    total, out, code = _timed(["./.ci/run"], env, cwd=clone, check=False)
    found = re.findall(r"passed.* in ([0-9.]+)s", out)
    if not found:
        raise SystemExit("no pytest summary line in the .ci/run output:\n" + out[-3000:])
    times = {"test_suite": float(found[-1])}
    if not code:
        times["ci"] = total  # a failed run stopped early: its total is not the length of a run
    return times, "" if not code else out[-3000:]


def table() -> str:
    rows = [f"| {WHAT.get(key, key)} | {timings.about(key)[6:]} | {e['value']:.4g} {e['unit']} | {e['date']} |"
            for key, e in timings.measured().items()]
    return "\n".join(["## Run times", "",
                      "What the README and the command-line help quote, all from nldyn/reproduce/data/timings.json "
                      "(written by `python benchmarks/bench_usage.py [--ci]` and `benchmarks/bench_calibrate.py`; "
                      "2 cores).", "",
                      "| what | quoted | measured | date |", "| --- | ---: | ---: | --- |", *rows])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ci", action="store_true", help="also time .ci/run on a fresh clone (about 15 min)")
    ap.add_argument("--docs", action="store_true", help="only time the documentation build (kernels cached)")
    args = ap.parse_args()
    if args.docs:
        with tempfile.TemporaryDirectory() as tmp:
            seconds = {"docs_build": _timed([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                                             str(ROOT / "docs"), str(Path(tmp) / "html")], dict(os.environ))[0]}
        _record(seconds)
        return
    failed = ""
    with tempfile.TemporaryDirectory() as tmp:
        seconds = reproduce_times(Path(tmp))
        if args.ci:
            measured, failed = ci_times(Path(tmp))
            seconds.update(measured)
    _record(seconds)
    if failed:
        raise SystemExit(".ci/run failed (its times are recorded above):\n" + failed)


def _record(seconds: dict[str, float]) -> None:
    """Write ``seconds`` (key -> seconds) to timings.json, the "timings" section and the README's quotes."""
    day = time.strftime("%Y-%m-%d")
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    entries = {}
    for key, value in seconds.items():
        minutes = key in ("ci", "test_suite")
        entries[key] = {"value": round(value / 60 if minutes else value, 2), "unit": "min" if minutes else "s",
                        "date": day, "how": f"benchmarks/bench_usage.py: {WHAT[key]} ({machine})"}
    timings.write(entries)
    timings.measured.cache_clear()
    write_section(ROOT / "docs" / "performance.md", "timings", table())
    timings.refresh_quotes(ROOT)  # the README's quoted times (nldyn.reproduce.timings.QUOTED)
    print(table())


if __name__ == "__main__":
    main()
