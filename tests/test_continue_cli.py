"""`nldyn continue` (outputs, the API's numbers to the bit, a period-doubling cascade, one-line errors), the
two-value range form, and the branch figures (nldyn.plot.branches, the overlay on a sweep's diagram)."""

import json

import numpy as np
import pandas as pd
import pytest

import nldyn
from nldyn import InputError
from nldyn.cli import main
from nldyn.plot.branches import _pieces
from nldyn.sweeps import parse_interval, parse_range

HARD = dict(delta=0.1, alpha=1.0, beta=0.05, gamma=0.5)  # hardening Duffing: two folds on [0.8, 2.0]
HARD_ARGS = ["--model", "duffing", "--set", "delta=0.1", "--set", "alpha=1", "--set", "beta=0.05", "--set",
             "gamma=0.5", "--param", "omega", "--range", "0.8:2.0", "--ds", "0.05"]
CASCADE_ARGS = ["--model", "duffing", "--param", "gamma", "--range", "0.2:0.4", "--u0", "1,0", "--ds", "0.01"]


@pytest.fixture(scope="module")
def hard(duff):
    return nldyn.continuation(duff, HARD, "omega", 0.8, 2.0, ds=0.05)


@pytest.fixture(scope="module")
def cascade(duff):
    one = nldyn.continuation(duff, duff.params(gamma=0.2), "gamma", 0.2, 0.4, u0=(1, 0), ds=0.01)
    two = nldyn.switch_branch(duff, one, one.bifurcations[0], 0.4, ds=0.01)
    return one, two


def _read(path):
    # floats to the bit: pandas >= 3 parses them round-trip by default (and deprecates the option)
    old = int(pd.__version__.split(".")[0]) < 3
    return pd.read_csv(path, float_precision="round_trip") if old else pd.read_csv(path)


def test_cli_hardening_duffing_files_and_the_apis_numbers(hard, tmp_path, capsys):
    out = tmp_path / "hard"
    assert main(["continue", *HARD_ARGS, "--out", str(out), "--quiet"]) == 0
    names = {"branch.csv", "bifurcations.csv", "branch.json", "branch.png"}
    try:
        import pyarrow  # noqa: F401

        names.add("branch.parquet")
    except ImportError:
        assert not (out / "branch.parquet").exists()
    assert names <= {p.name for p in out.iterdir()}
    bifs = _read(out / "bifurcations.csv")
    assert list(bifs["kind"]) == ["SN", "SN"]
    assert bifs["omega"].tolist() == [b.value for b in hard.bifurcations]  # to the bit
    points = _read(out / "branch.csv")
    assert set(points["branch"]) == {0} and set(points["period"]) == {1}
    assert points["omega"].tolist() == hard.values.tolist()
    assert points["stable"].tolist() == hard.stable.tolist()
    meta = json.loads((out / "branch.json").read_text())
    assert meta["nldyn_version"] == nldyn.__version__ and meta["model"] == "duffing"
    assert meta["params"]["delta"] == 0.1 and meta["params"]["omega"] == 0.8
    assert meta["options"]["ds"] == 0.05 and meta["branches"][0]["status"] == hard.status
    assert [b["omega"] for b in meta["bifurcations"]] == [b.value for b in hard.bifurcations]
    assert (out / "branch.png").stat().st_size > 10_000
    assert capsys.readouterr().out == ""


def test_cli_summary_names_points_and_bifurcations(tmp_path, capsys):
    assert main(["continue", *HARD_ARGS, "--out", str(tmp_path), "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "branch 0 (period 1, start 0): 74 points" in text and text.count("SN fold (saddle-node) at omega") == 2
    assert not (tmp_path / "branch.png").exists()


def test_cli_cascade_has_periods_1_2_4(tmp_path, capsys):
    out = tmp_path / "cascade"
    assert main(["continue", *CASCADE_ARGS, "--switch-levels", "2", "--out", str(out)]) == 0
    points = _read(out / "branch.csv")
    assert points.groupby("branch")["period"].first().tolist() == [1, 2, 4]
    assert points.groupby("branch")["level"].first().tolist() == [0, 1, 2]
    meta = json.loads((out / "branch.json").read_text())
    assert [b["parent"] for b in meta["branches"]] == [None, 0, 1]
    bifs = _read(out / "bifurcations.csv")
    assert bifs.groupby("branch")["kind"].first().tolist() == ["PD", "PD", "PD"]
    assert "switched at gamma = 0.26558" in capsys.readouterr().out


def test_cli_downwards_range_and_several_starts(tmp_path, capsys):
    out = tmp_path / "down"
    argv = ["continue", *HARD_ARGS[:-4], "--range", "2.0:1.5", "--ds", "0.05", "--starts", "0,0;0.1,0",
            "--workers", "1", "--out", str(out), "--quiet", "--no-plots"]
    assert main(argv) == 0
    points = _read(out / "branch.csv")
    assert set(points["branch"]) == {0, 1} and set(points["start"]) == {0, 1}
    for _, g in points.groupby("branch"):
        assert g["omega"].iloc[0] == 2.0 and g["omega"].iloc[-1] == 1.5


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--model", "nope", "--param", "omega", "--range", "1:2"], "unknown model 'nope'"),
        (["--model", "duffing", "--param", "omeg", "--range", "1:2"], "did you mean 'omega'"),
        (["--model", "duffing", "--param", "omega", "--range", "1"], "allowed: START:STOP"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2:10"], "allowed: START:STOP"),
        (["--model", "duffing", "--param", "omega", "--range", "1:x"], "must be numbers"),
        (["--model", "duffing", "--param", "omega", "--range", "1:1"], "START = STOP"),
        (["--model", "duffing", "--param", "omega", "--range", "1:nan"], "must be finite"),
        (["--model", "duffing", "--param", "omega", "--range=-1:2"], "'omega' = -1 is out of range"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--period", "0"], "--period 0"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--period", "x"], "invalid int value"),
        (["--model", "lorenz", "--param", "rho", "--range", "20:30"], "'lorenz' is autonomous"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--u0", "1"], "2 finite numbers (x, v)"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--u0", "1,0", "--starts", "1,0"],
         "at most one of --u0"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--starts", "1,0;2"], "per state"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--ds", "0"], "--ds 0.0"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--max-steps", "0"], "--max-steps 0"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--switch-levels", "-1"], "--switch-levels"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--resume"], "--resume needs --checkpoint"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--set", "omega=1"], "continuation parameter"),
        (["--model", "duffing", "--param", "omega", "--range", "1:2", "--transient", "x"], "--transient 'x'"),
        (["--model", "duffing", "--range", "1:2"], "required: --param"),
    ],
)
def test_bad_input_one_line_exit_2(argv, fragment, capsys):
    assert main(["continue", *argv]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and err.startswith("nldyn") and "Traceback" not in err


def test_parse_interval_and_the_three_value_form_unchanged():
    assert parse_interval("0.8:2.0") == (0.8, 2.0) and parse_interval(" 2:0.5 ") == (2.0, 0.5)
    assert parse_range("1:2:3").tolist() == [1.0, 1.5, 2.0]
    with pytest.raises(InputError, match="START:STOP:COUNT"):
        parse_range("1:2")


def _lines(fig):
    return [line for ax in fig.axes for line in ax.get_lines() if line.get_xdata().size > 1]


def test_branch_figure_dashed_unstable_solid_stable_and_kind_legend(duff, hard, cascade):
    fig = nldyn.plot.branches(hard, system=duff)
    styles = {line.get_linestyle() for line in _lines(fig)}
    assert {"-", "--"} <= styles
    texts = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert "SN fold (saddle-node)" in texts and "period-1" in texts and not any(t.startswith("PD") for t in texts)
    assert any(leg.get_title().get_text() == "period-p (forcing periods)" for leg in fig.legends)
    assert fig.axes[0].get_xlabel() == "omega"  # the shipped Duffing declares no units: plain words
    assert fig.axes[0].get_ylabel() == "x at phase 0 of each forcing period"
    fig = nldyn.plot.branches(list(cascade), y="amplitude")
    texts = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert "PD period doubling" in texts and {"period-1", "period-2"} <= set(texts)
    colors = {line.get_color() for line in _lines(fig)}
    assert len(colors) == 2  # one per period


def test_stable_and_unstable_pieces_meet_at_the_bifurcation(cascade):
    one = cascade[0]
    pieces = _pieces(one, one.sections[:, :, 0])
    assert [stable for *_, stable in pieces] == [True, False]
    (x_s, y_s, _), (x_u, y_u, _) = pieces
    assert x_s[-1] == x_u[0] and np.array_equal(y_s[-1], y_u[0])
    assert abs(x_s[-1] - one.bifurcations[0].value) < 1e-3


def test_bifurcation_diagram_with_branches_overlaid(duff, hard):
    num = nldyn.DEFAULT_NUMERICS.replace(measure_periods=30)
    sw = nldyn.sweep(duff, "omega", [0.9, 1.2, 1.5], params=HARD, workers=1, numerics=num, progress=False)
    plain = nldyn.plot.bifurcation(sw)
    assert len(plain.legends) == 1
    fig = nldyn.plot.bifurcation(sw, branches=[hard])
    assert len(fig.legends) == 2 and {"-", "--"} <= {line.get_linestyle() for line in _lines(fig)}
    with pytest.raises(ValueError, match="swept 'omega'"):
        nldyn.plot.bifurcation(sw, branches=nldyn.continuation(duff, HARD, "gamma", 0.5, 0.6, max_steps=3))


def test_cli_checkpoint_resume_and_a_branch_that_cannot_start(tmp_path, capsys):
    argv = ["continue", *CASCADE_ARGS, "--switch-levels", "1", "--checkpoint", str(tmp_path / "ck"), "--quiet",
            "--no-plots"]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    assert main([*argv, "--out", str(tmp_path / "b")]) == 2  # the folder holds a run: resume it or choose another
    assert "--resume" in capsys.readouterr().err
    assert main([*argv, "--out", str(tmp_path / "b"), "--resume"]) == 0
    assert (tmp_path / "a" / "branch.csv").read_bytes() == (tmp_path / "b" / "branch.csv").read_bytes()
    # a softening spring from far out: the transient diverges, no orbit to continue (exit 1, files still written)
    out = tmp_path / "none"
    assert main(["continue", "--model", "duffing", "--param", "gamma", "--range", "0.2:0.4", "--set", "beta=-1",
                 "--u0", "3,0", "--out", str(out)]) == 1
    assert "no branch could start" in capsys.readouterr().err
    assert list(_read(out / "branch.csv").columns[:5]) == ["branch", "start", "level", "point", "gamma"]
