"""The command line never shows a traceback.

1. Every exception class that can reach ``main`` (every built-in Exception subclass, numpy's, numba's, pandas',
   one whose message has several lines and one whose ``__str__`` itself raises) is one line
   ``nldyn: error: ...`` with exit status 2; KeyboardInterrupt is ``nldyn: interrupted``, status 130.
2. Every option of ``simulate``, ``sweep``, ``continue``, ``params`` and ``calibrate``, given a drawn value
   (numbers written every way, huge, negative, nan, paths, empty, unicode), exits 0, 1 (the run finished without
   a result: no branch could start) or 2 (refused), and 1 and 2 come with exactly one line on stderr (besides
   "nldyn: note:" lines, such as a Parquet file not written). Each
   command runs in a forked child (tests/_budget.py); one that passed validation and started a real
   computation is killed after BUDGET_S seconds and counts as accepted.
"""

from __future__ import annotations

import builtins
import os

import numba.core.errors
import numpy as np
import pandas.errors
import pytest
from _budget import run_forked
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nldyn.cli import main
from nldyn.cli.main import build_parser

BUDGET_S = 1.5


def _subclasses(root):
    out, todo = set(), [root]
    while todo:
        for sub in todo.pop().__subclasses__():
            if sub not in out:
                out.add(sub)
                todo.append(sub)
    return out


def _instance(cls):
    """An instance of ``cls`` built from a message, or None if its constructor wants something else."""
    for args in (("boom /tmp/x",), (), (2, "No such file", "/tmp/x")):
        try:
            return cls(*args)
        except Exception:  # noqa: BLE001, S112 - try the next form of arguments
            continue
    return None


class _MultiLine(Exception):
    def __str__(self):
        return "first line\nsecond line\n" + "x" * 5000


class _BrokenStr(Exception):
    def __str__(self):
        raise RuntimeError("__str__ itself fails")


_MODULES = {"builtins", "numpy", "numba", "pandas"}
CLASSES = sorted({c for c in _subclasses(Exception)
                  if c.__module__.partition(".")[0] in _MODULES and not c.__name__.startswith("_")}
                 | {_MultiLine, _BrokenStr, np.linalg.LinAlgError, numba.core.errors.TypingError,
                    pandas.errors.EmptyDataError, MemoryError, OSError, PermissionError},
                 key=lambda c: (c.__module__, c.__qualname__))
assert builtins.ZeroDivisionError in CLASSES


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: f"{c.__module__}.{c.__qualname__}")
def test_every_exception_class_reaching_main_is_one_error_line(cls, monkeypatch, capsys):
    exc = _instance(cls)
    if exc is None:
        pytest.skip(f"{cls.__name__} cannot be built from a message")

    def fail(args):
        raise exc

    monkeypatch.setattr("nldyn.cli.cache.run", fail)
    code = main(["cache"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("nldyn: error: ") and "Traceback" not in err, err


def test_ctrl_c_reaching_main_is_one_line_and_status_130(monkeypatch, capsys):
    def fail(args):
        raise KeyboardInterrupt

    monkeypatch.setattr("nldyn.cli.cache.run", fail)
    assert main(["cache"]) == 130
    assert capsys.readouterr().err == "nldyn: interrupted\n"


BASE = {
    "simulate": ["--model", "duffing", "--periods", "2", "--steps-per-period", "64", "--out", "out-sim", "--quiet"],
    "sweep": ["--model", "duffing", "--param", "omega", "--range", "1:1.1:2", "--transient", "2", "--periods", "4",
              "--workers", "1", "--no-plots", "--quiet", "--out", "out-sweep"],
    "continue": ["--model", "duffing", "--param", "gamma", "--range", "0.3:0.31", "--max-steps", "2", "--transient",
                 "2", "--steps-per-period", "64", "--workers", "1", "--no-plots", "--quiet", "--out", "out-cont"],
    "params": ["--model", "duffing"],
    "calibrate": ["--model", "duffing", "--budget", "1", "--workers", "1", "--quiet", "--out", "out-cal"],
}
SKIPPED = {"--scheduler"}  # a Dask address is tried for scheduler_timeout seconds: test_sweeps.py covers it


def _options(command: str) -> list[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction").choices[command]
    return [a.option_strings[-1] for a in sub._actions
            if a.option_strings and a.nargs is None and a.option_strings[-1] not in SKIPPED | {"--help"}]


TOKENS = st.one_of(
    st.sampled_from(["0", "-1", "1e400", "-1e400", "nan", "inf", "1e12", "1e30", "2.5", "0x10", "1_000", "", " ",
                     "1:2", "1:1:1", "2:1:3", "1:2:1e30", "a:b:c", "1,2,3", "omega=1", "x=", "=1", "omega=nan",
                     "/dev/null", "/", ".", "..", "/proc/1/mem", "no/such/dir/x", "duffing", "curve-face-gear",
                     "os:system", "nldyn.models:duffing", "\x00", "é", "--quiet", "-", "[1,2]", "{}", "None"]),
    st.integers(-10**6, 10**6).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(max_size=8),
)


@pytest.fixture(scope="module")
def _warm(tmp_path_factory):
    """Each base command once in this process: the kernels it compiles are then inherited by every forked
    child, instead of compiled again (and killed by the budget) in each."""
    folder = tmp_path_factory.mktemp("warm")
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        for command, argv in BASE.items():
            # calibrate's base is refused (only the gear has a calibration problem, and it takes minutes): its
            # options are still parsed and checked before the model is
            assert main([command] + argv) in ((2,) if command == "calibrate" else (0, 1)), command
    finally:
        os.chdir(cwd)


@pytest.mark.parametrize("command", sorted(BASE))
def test_every_option_given_any_value_exits_0_1_or_2_with_one_line(command, tmp_path, monkeypatch, _warm):
    monkeypatch.chdir(tmp_path)  # every --out lands in the test's own folder
    escaped = []
    for option in _options(command):
        check = _checker(command, option, escaped)
        settings(max_examples=8, deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])(
            given(token=TOKENS)(check))()
    assert not escaped, "\n".join(dict.fromkeys(escaped))


def _checker(command, option, escaped):
    def check(token):
        argv = list(BASE[command])
        if option in argv:
            argv[argv.index(option) + 1] = token
        else:
            argv += [option, token]
        report = run_forked(lambda: main([command] + argv), BUDGET_S)
        if report["outcome"] == "running":
            return
        if report["outcome"] == "raised":
            if report["type"] == "SystemExit":  # argparse's own exit (--help-like tokens)
                return
            escaped.append(f"{command} {option} {token!r}: {report['type']} escaped main: {report['message'][:200]}")
            return
        code, err = report["value"], report["stderr"]
        said = [line for line in err.splitlines() if not line.startswith("nldyn: note: ")]  # notes are allowed
        if code not in (0, 1, 2) or (code and len(said) != 1) or "Traceback" in err:
            escaped.append(f"{command} {option} {token!r}: exit {code}, stderr {err[:200]!r}")
    return check
