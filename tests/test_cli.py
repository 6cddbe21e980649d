"""The command line: outputs of `nldyn simulate` and one-line errors."""

import json
import subprocess
import sys

import pandas as pd
import pytest

from nldyn.cli import main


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
    """Issue 16, item 3: an OSError, a MemoryError or any other exception that reaches ``main`` is one line
    ``nldyn: error: ...`` naming the path or the cause, exit 2, never a traceback."""
    target = tmp_path / "a-file"
    target.write_text("not a folder")
    code = main([a.format(tmp=tmp_path, file=target) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("nldyn: error: "), err
    assert "Traceback" not in err[0]


def test_a_closed_pipe_ends_quietly():
    """Issue 17: `nldyn models -v | head` ended in a BrokenPipeError traceback. The reader here closes the pipe
    before anything is written; nldyn stops without a word on stderr."""
    proc = subprocess.Popen([sys.executable, "-m", "nldyn", "models", "-v"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "Exception ignored" not in err and "BrokenPipe" not in err, err


def test_a_second_run_into_the_same_out_names_the_flags_and_overwrite_starts_again(tmp_path, capsys):
    """Issue 17: re-running into the same --out failed with Python wording ("resume=True"); there was no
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
