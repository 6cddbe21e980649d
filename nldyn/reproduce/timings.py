"""The measured run times that the README, the docs and the command-line help quote, from one file.

``data/timings.json`` is written by the benchmarks (``benchmarks/bench_usage.py``: ``nldyn reproduce`` cold and
warm, and the CI run with the test suite; ``benchmarks/bench_calibrate.py``: the calibration's search), each
entry with its value, unit, date and how it was measured. Every text that gives a time takes it from here
through :func:`about`, and ``tests/test_docstrings.py`` checks that the README says the same.
"""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

FILE = Path(__file__).with_name("data") / "timings.json"


@functools.cache
def measured() -> dict[str, dict]:
    """Every entry of ``data/timings.json``: key -> {"value", "unit" ("s" or "min"), "date", "how"} (none if the
    file is missing or unreadable: the help texts must not fail over it)."""
    try:
        return dict(json.loads(FILE.read_text())["timings"])
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def about(key: str) -> str:
    """The measured time ``key`` as quoted: "about 65 s", "about 15 min" (seconds rounded to 5 above 30 s,
    minutes to the nearest whole minute); "a time not measured yet" if the file has no such entry."""
    entry = measured().get(key)
    if entry is None:
        return "a time not measured yet"
    value, unit = float(entry["value"]), entry["unit"]
    if unit == "s":
        shown = round(value / 5) * 5 if value > 30 else round(value)
        return f"about {max(shown, 1)} s"
    return f"about {max(round(value), 1)} min"


def write(updates: dict[str, dict], path: Path = FILE) -> None:
    """Replace the entries ``updates`` (key -> entry) in ``path``, keeping the others."""
    data = json.loads(path.read_text()) if path.exists() else {"timings": {}}
    data["timings"].update(updates)
    data["timings"] = dict(sorted(data["timings"].items()))
    path.write_text(json.dumps(data, indent=2) + "\n")


QUOTED = {
    "README.md": (
        "It takes {reproduce} on 2 cores (`nldyn reproduce --quick`: {reproduce_quick}) once its kernels are "
        "compiled; the first run on a new machine takes {reproduce_first_run_extra} longer",
        "runs the calibration again (both searches, held-out grids and sensitivity maps: {calibration_search})",
        "pytest-xdist; {test_suite} on 2 cores in CI on a clean clone",
        "Its first classification comes {new_system_first_classify} after the process starts (its first 200-point "
        "sweep takes {new_system_first_sweep})",
        "its first classification then takes {first_call_after_install})",
        "figures) builds in {docs_build} once the kernels are compiled",
    ),
    "docs/reliability.md": ("It takes {validate} once the kernels are cached",),
}
"""Where a text file of the repository quotes a measured time: file -> sentences, ``{key}`` for :func:`about`
(whitespace in the file may differ, e.g. line breaks)."""

_QUOTE = r"about [0-9]+ (?:s|min)"


def _pattern(sentence: str) -> re.Pattern:
    """``sentence`` as a regular expression: each ``{key}`` a quoted time, each run of spaces any whitespace."""
    out = []
    for part in re.split(r"(\{\w+\})", sentence):
        if re.fullmatch(r"\{\w+\}", part):
            out.append(_QUOTE)
        else:
            out += [r"\s+" if token.isspace() else re.escape(token) for token in re.split(r"(\s+)", part) if token]
    return re.compile("".join(out))


def stale_quotes(root: Path) -> list[str]:
    """The quoted sentences of ``root``'s files (:data:`QUOTED`) that do not say what ``data/timings.json`` says."""
    stale = []
    for name, sentences in QUOTED.items():
        text = " ".join((root / name).read_text().split())
        for sentence in sentences:
            said = sentence.format(**{k: about(k) for k in re.findall(r"\{(\w+)\}", sentence)})
            if " ".join(said.split()) not in text:
                stale.append(f"{name}: {sentence}")
    return stale


def _requote(span: str, quotes: list[str]) -> str:
    """``span`` with its quoted times replaced by ``quotes``, in order."""
    pending = iter(quotes)
    return re.sub(_QUOTE, lambda _: next(pending), span)


def refresh_quotes(root: Path) -> None:
    """Rewrite the quoted times of ``root``'s files with the measured ones (the line breaks stay)."""
    for name, sentences in QUOTED.items():
        path = root / name
        text = path.read_text()
        for sentence in sentences:
            quotes = [about(k) for k in re.findall(r"\{(\w+)\}", sentence)]
            text = _pattern(sentence).sub(lambda m, q=quotes: _requote(m.group(0), q), text, count=1)
        path.write_text(text)
