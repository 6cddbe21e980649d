"""The command line: outputs of `nldyn simulate` and one-line errors."""

import json
import os
import subprocess
import sys

import pandas as pd
import pytest

import nldyn
from nldyn.cli import main
from nldyn.models import duffing


def test_simulate_writes_csv_json_png(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["simulate", "--model", "curve-face-gear", "--set", "Omega=0.8", "--set", "I2=0.083",
               "--periods", "12", "--out", str(out)])
    assert rc == 0
    traj = pd.read_csv(out / "trajectory.csv")
    assert list(traj.columns) == ["t", "t_s", "u", "v"]
    sections = pd.read_csv(out / "sections.csv")
    assert len(sections) == 12 * 9
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["params"]["Omega"] == 0.8 and meta["status"] == "ok"
    assert (out / "response.png").stat().st_size > 10_000
    assert "curve-face-gear: ok" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["simulate", "--model", "nope"], "unknown model 'nope'"),
        (["simulate", "--model", "duffing", "--set", "gamma"], "expected NAME=VALUE"),
        (["simulate", "--model", "duffing", "--set", "gamma=abc"], "is not a number"),
        (["simulate", "--model", "duffing", "--set", "gama=1"], "did you mean 'gamma'"),
        (["simulate", "--model", "duffing", "--periods", "0"], "periods = 0"),
        (["simulate", "--model", "duffing", "--periods", "x"], "invalid int value"),
        (["simulate", "--model", "lorenz"], "duration= and dt= are required"),
        (["simulate", "--model", "duffing", "--u0", "1,a"], "--u0"),
        (["simulate"], "required: --model"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_one_line_exit_2(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err


def test_console_script_help():
    done = subprocess.run([sys.executable, "-m", "nldyn", "simulate", "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "--periods" in done.stdout


def test_numerics_and_models_commands(capsys):
    assert main(["numerics"]) == 0 and "runaway_bound" in capsys.readouterr().out
    assert main(["models"]) == 0 and "curve-face-gear" in capsys.readouterr().out
    assert main(["params", "--model", "curve-face-gear"]) == 0 and "provenance" not in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["simulate", "--model", "duffing", "--periods", "1000000000000", "--out", "{tmp}/sim"],   # 14.6 TiB of rows
    ["simulate", "--model", "duffing", "--periods", "2", "--out", "{file}"],                  # --out is a file
    ["sweep", "--model", "duffing", "--param", "omega", "--range", "1:1.2:2", "--out", "/dev/null/x",
     "--workers", "1", "--quiet"],
    ["continue", "--model", "duffing", "--param", "gamma", "--range", "0.3:0.31", "--max-steps", "2",
     "--out", "{file}"],
    ["reproduce", "--quick", "--out", "/dev/null", "--quiet"],
])
def test_every_failure_reaching_the_command_line_is_one_error_line(argv, tmp_path, capsys):
    """An OSError, a MemoryError or any other exception that reaches ``main`` is one line
    ``nldyn: error: ...`` naming the path or the cause, exit 2, never a traceback."""
    target = tmp_path / "a-file"
    target.write_text("not a folder")
    code = main([a.format(tmp=tmp_path, file=target) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("nldyn: error: "), err
    assert "Traceback" not in err[0]


def test_a_closed_pipe_ends_quietly():
    """`nldyn models -v | head` ended in a BrokenPipeError traceback. The reader here closes the pipe
    before anything is written; nldyn stops without a word on stderr."""
    proc = subprocess.Popen([sys.executable, "-m", "nldyn", "models", "-v"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "Exception ignored" not in err and "BrokenPipe" not in err, err


def test_a_second_run_into_the_same_out_names_the_flags_and_overwrite_starts_again(tmp_path, capsys):
    """Re-running into the same --out failed with Python wording ("resume=True"); there was no
    --overwrite."""
    argv = ["sweep", "--model", "duffing", "--param", "omega", "--range", "1:1.1:2", "--transient", "2",
            "--periods", "4", "--workers", "1", "--no-plots", "--quiet", "--out", str(tmp_path / "run")]
    assert main(argv) == 0
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "already holds a run: add --resume to continue it, --overwrite to start again" in err
    assert "resume=True" not in err
    assert main(argv + ["--overwrite"]) == 0
    assert main(argv + ["--resume"]) == 0
    assert main(argv + ["--resume", "--overwrite"]) == 2
    assert "exclude each other" in capsys.readouterr().err


def test_help_shows_the_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "(default: up)" in out and "(default: nldyn-out/sweep)" in out


# -- the command line's rough edges ----------------------------------------------------------------

def _subcommands():
    from nldyn.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return parser, sub.choices


def test_every_subcommand_has_a_description_and_examples_that_parse():
    """`nldyn continue --help` had no description or example. Every subcommand now has both, and each example
    line is a valid command line of the parser (parsed here, not run)."""
    parser, commands = _subcommands()
    for name, sub in commands.items():
        text = sub.format_help()
        assert sub.description and len(sub.description) > 60, name
        lines = text.split("examples:\n", 1)[1].strip().splitlines()
        assert lines, name
        for line in lines:
            words = line.split()
            assert words[:2] == ["nldyn", name], line
            parser.parse_args(words[1:])  # an InputError (Parser.error) if it does not parse


def test_the_help_loads_no_numerical_library():
    """`nldyn --help` took 2 s: `import nldyn` loaded numba, scipy, pandas and the analysers. The package now
    imports each public name when it is first used (nldyn/__init__.py), and the command line's modules import
    numpy and pandas where they run (benchmarks time it: 0.15 s)."""
    code = ("import sys; from nldyn.cli.main import build_parser; build_parser().format_help(); "
            "print(sorted(n for n in ('numpy', 'pandas', 'numba', 'scipy', 'matplotlib') if n in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_public_names_resolve_lazily_and_stay_what_they_are():
    """The lazy names of the package are the objects of their modules, also after the module that defines
    ``simulate`` is imported (a module named like the function would shadow it: it is nldyn/trajectory.py)."""
    import nldyn.trajectory
    from nldyn.sweeps import sweep

    assert callable(nldyn.simulate) and nldyn.simulate is nldyn.trajectory.simulate
    assert nldyn.sweep is sweep and "classify" in dir(nldyn)
    assert set(nldyn.__all__) <= set(dir(nldyn))
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        nldyn.nothing_here  # noqa: B018


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_command_line_outputs_follow_the_umask(tmp_path, umask, mode):
    """Every output was 0600 whatever the umask: the temporary file of the atomic write kept mkstemp's private
    mode through the rename."""
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "nldyn", "simulate", "--model", "duffing", "--periods", "3",
                           "--out", str(out), "--quiet"], capture_output=True, text=True,
                          preexec_fn=lambda: os.umask(umask))
    assert done.returncode == 0, done.stderr
    files = sorted(out.iterdir())
    assert files and all(p.stat().st_mode & 0o777 == mode for p in files), [(p.name, oct(p.stat().st_mode))
                                                                             for p in files]


def test_the_parquet_note_comes_only_where_parquet_is_asked_for_and_once(tmp_path, monkeypatch):
    """The note that pyarrow is missing came on every run. Now: silence by default (the CSV holds the same
    table), one note per process where a Parquet file is asked for (parquet=True, --parquet)."""
    import warnings

    from nldyn import _files

    try:
        import pyarrow  # noqa: F401
        pytest.skip("pyarrow is installed: nothing is missing")
    except ImportError:
        pass
    monkeypatch.setattr(_files, "_PARQUET_NOTED", [])
    sw = nldyn.sweep(duffing(), "omega", [1.0, 1.1], workers=1, progress=False, transient=2, periods=4)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sw.save(tmp_path / "a")
        assert caught == []
        sw.save(tmp_path / "b", parquet=True)
        sw.save(tmp_path / "c", parquet=True)
    assert [str(w.message) for w in caught] == [
        "sweep.parquet not written: pyarrow is not installed (pip install pyarrow, or 'nldyn[all]'); the CSV holds "
        "the same table"]
    with pytest.raises(nldyn.InputError, match="parquet = 'yes'"):
        sw.save(tmp_path / "d", parquet="yes")
