"""Calibration (nldyn.calibrate): a planted truth recovered, the search on a known score, bit-identical
serial and parallel runs, resume after SIGKILL, the journal's damage rules, bad inputs, the paper's target.

Planted truth: the double-well Duffing oscillator x'' + delta x' - x + x^3 = gamma cos(1.2 t) (Guckenheimer
& Holmes 1983, sec. 2.2) has a period-doubling sequence in gamma whose onsets move with the damping delta,
so the labels on a grid of gamma pin delta to a narrow interval; the single-well reading (alpha = +1)
gives period 1 everywhere. The target is the table of the system's own labels at delta = 0.3, alpha = -1.
"""

import contextlib
import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import nldyn
from nldyn import InputError, PointResult, Range
from nldyn.calibration import Probe, Strategy, compact_study, non_dominated, score_readings
from nldyn.calibration.journal import POINTS, Journal
from nldyn.calibration.search import search
from nldyn.calibration.space import make_space
from nldyn.results import decode

FAST = nldyn.DEFAULT_NUMERICS.replace(measure_periods=60, transient_max_periods=400, twin_exponent=False,
                                      steps_per_section=128)
GAMMA = np.linspace(0.2, 0.2875, 8)
TRUTH = {"delta": 0.3, "alpha": -1.0}
SPACE = {"delta": Range(0.1, 0.5), "alpha": (1.0, -1.0)}


def _labels(duff, **params):
    sw = nldyn.sweep(duff, "gamma", GAMMA, params=params, seeding="fixed", numerics=FAST, progress=False, workers=1)
    return sw.to_frame()["label"].tolist()


@pytest.fixture(scope="module")
def table(duff):
    return dict(zip(GAMMA, _labels(duff, **TRUTH)))


@pytest.fixture(scope="module")
def own_labels(table):
    def target(df):
        return float(np.mean([table[g] == lab for g, lab in zip(df["gamma"], df["label"])]))

    return target


def _calibrate(duff, target, **kw):
    kw = {"budget": 60, "numerics": FAST, "workers": 1, "progress": False, "param": "gamma", **kw}
    return nldyn.calibrate(duff, SPACE, target, GAMMA, **kw)


def test_planted_truth_is_recovered(duff, table, own_labels):
    labels = list(table.values())
    assert len(set(labels)) >= 3, labels  # the table is discriminating: period 1, 2 and 4 at least
    cal = _calibrate(duff, own_labels)
    assert cal.search_score == 1.0 and cal.best["alpha"] == -1.0
    # the interval of delta whose labels match the table everywhere, from a scan at step 0.0025
    scan = np.round(np.arange(0.25, 0.35 + 1e-9, 0.0025), 6)
    exact = [d for d in scan if _labels(duff, delta=float(d), alpha=-1.0) == labels]
    assert 0.3 in exact and max(exact) - min(exact) < 0.05, exact
    assert min(exact) - 0.0025 <= cal.best["delta"] <= max(exact) + 0.0025
    df = cal.to_frame()
    assert len(df) <= 60 and set(df["stage"]) == {"screen", "refine"}  # the search may converge early
    assert df["best"].sum() == 1 and df.loc[df["best"], "score"].item() == 1.0


def test_serial_and_two_workers_are_bit_identical(duff, own_labels):
    a = _calibrate(duff, own_labels, budget=14, workers=1)
    b = _calibrate(duff, own_labels, budget=14, workers=2)
    pd.testing.assert_frame_equal(a.to_frame(), b.to_frame(), check_exact=True)
    assert a.best == b.best


def test_dask_cluster_gives_the_same_calibration(duff, own_labels):
    distributed = pytest.importorskip("distributed")
    serial = _calibrate(duff, own_labels, budget=8, workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        on_dask = _calibrate(duff, own_labels, budget=8, workers=None, scheduler=cluster.scheduler_address)
    assert "dask cluster" in on_dask.meta["where"]
    pd.testing.assert_frame_equal(serial.to_frame(), on_dask.to_frame(), check_exact=True)


def test_holdout_grids_and_overfit_flag(duff, own_labels, table):
    held = np.linspace(0.205, 0.2825, 5)
    labels_at = dict(zip(held, _labels_at(duff, held)))

    def both(df):  # the target knows the labels of both grids
        ref = {**table, **labels_at}
        return float(np.mean([ref[g] == lab for g, lab in zip(df["gamma"], df["label"])]))

    cal = _calibrate(duff, both, budget=24, holdout={"held": held}, holdout_top=3)
    df = cal.to_frame()
    assert df["holdout score"].notna().sum() == 3
    assert cal.holdout_score == df.loc[df["best"], "holdout score"].item()
    assert cal.overfit == (cal.holdout_score < cal.search_score - 0.10)


def _labels_at(duff, values):
    sw = nldyn.sweep(duff, "gamma", values, params=TRUTH, seeding="fixed", numerics=FAST, progress=False, workers=1)
    return sw.to_frame()["label"].tolist()


KILLED = """
import sys, numpy as np, nldyn
from nldyn.models import duffing
table = dict(zip(np.linspace(0.2, 0.2875, 8), {labels!r}))
def target(df):
    return float(np.mean([table[g] == l for g, l in zip(df["gamma"], df["label"])]))
FAST = nldyn.DEFAULT_NUMERICS.replace(measure_periods=60, transient_max_periods=400, twin_exponent=False,
                                      steps_per_section=128)
nldyn.calibrate(duffing(), {{"delta": nldyn.Range(0.1, 0.5), "alpha": (1.0, -1.0)}}, target,
                np.linspace(0.2, 0.2875, 8), param="gamma", budget=24, numerics=FAST, workers=2, progress=False,
                checkpoint=sys.argv[1], **{{"transient": "auto"}})
"""


def test_resume_after_sigkill_of_a_two_worker_run_gives_the_same_result(duff, table, own_labels, tmp_path):
    whole = _calibrate(duff, own_labels, budget=24)
    script = tmp_path / "calibrate.py"
    script.write_text(textwrap.dedent(KILLED.format(labels=list(table.values()))))
    folder = tmp_path / "ckpt"
    proc = subprocess.Popen([sys.executable, str(script), str(folder)], stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:  # kill once some points are journalled, long before the end
        p = folder / POINTS
        if p.exists() and p.read_bytes().count(b"\n") >= 40:
            break
        assert proc.poll() is None, proc.stderr.read().decode()
        time.sleep(0.05)
    children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()
    os.kill(proc.pid, signal.SIGKILL)  # its pool workers may outlive it: they must not block the resume
    proc.wait()
    journalled = (folder / POINTS).read_bytes().count(b"\n")
    assert 40 <= journalled < 24 * 8
    with pytest.raises(InputError, match="already holds a calibration"):
        _calibrate(duff, own_labels, budget=24, checkpoint=folder)
    assert any(Path(f"/proc/{c}").exists() for c in children)  # orphaned workers still alive before the fix
    resumed = _calibrate(duff, own_labels, budget=24, checkpoint=folder, resume=True)
    pd.testing.assert_frame_equal(whole.to_frame(), resumed.to_frame(), check_exact=True)
    assert resumed.meta["points_from_checkpoint"] == journalled
    assert resumed.meta["points_from_checkpoint"] + resumed.meta["points_computed"] == 24 * 8
    again = _calibrate(duff, own_labels, budget=24, checkpoint=folder, resume=True)  # nothing left to compute
    pd.testing.assert_frame_equal(whole.to_frame(), again.to_frame(), check_exact=True)
    assert again.meta["points_computed"] == 0
    for pid in children:
        with contextlib.suppress(ProcessLookupError):
            os.kill(int(pid), signal.SIGKILL)


@dataclasses.dataclass(frozen=True)
class _Toy(PointResult):
    label: str
    lle: float
    extent: np.ndarray
    final_state: np.ndarray


def test_journal_drops_a_cut_last_line_and_refuses_damage(tmp_path):
    folder = tmp_path / "j"
    j = Journal(folder, {"x": 1}, resume=False)
    with pytest.raises(InputError, match="in use by another running calibration"):
        Journal(folder, {"x": 1}, resume=True)
    res = _Toy("1-cycle", -0.1, np.zeros((2, 2)), np.array([0.1, 1 / 3]))
    j.append("abc", 0, res)
    j.append("abc", 1, res)
    j.close()
    path = folder / POINTS
    text = path.read_bytes()
    path.write_bytes(text + text[: len(text) // 3])  # a third line cut short by a kill
    k = Journal(folder, {"x": 1}, resume=True)
    fields, arrays = k.done["abc"][1]
    assert sorted(k.done["abc"]) == [0, 1] and arrays["final_state"][1] == 1 / 3 and fields["lle"] == -0.1
    assert decode(_Toy, fields, arrays, None).extent.shape == (2, 2)  # shapes survive, (0, dim) included
    k.close()
    assert path.read_bytes() == text
    path.write_bytes(b"{not json\n" + text)
    with pytest.raises(InputError, match="damaged at line 1"):
        Journal(folder, {"x": 1}, resume=True)


def _toy_space(duff):
    return make_space(duff, {"delta": Range(0.0, 1.0), "gamma": Range(1e-3, 1.0, log=True), "alpha": (1.0, -1.0)},
                      "omega")


def test_search_finds_a_known_plateau_and_keeps_its_budget(duff):
    sp = _toy_space(duff)

    def evaluate(readings, stage):  # piecewise constant; 1 only on a small box with alpha = -1
        out = []
        for r in readings:
            inside = abs(r["delta"] - 0.62) < 0.05 and 0.02 < r["gamma"] < 0.05 and r["alpha"] == -1.0
            out.append({"score": 1.0 if inside else round(1 - abs(r["delta"] - 0.62), 1) / 2})
        return out

    steps = search(sp, evaluate, 120, seed=3)
    assert len(steps) <= 120 and max(s.score for s in steps) == 1.0
    again = search(sp, evaluate, 120, seed=3)
    assert [s.reading for s in steps] == [s.reading for s in again]
    small = search(sp, evaluate, 40, seed=3)
    screen = [s.reading for s in small if s.stage == "screen"]
    assert [s.reading for s in steps][: len(screen)] == screen  # a larger budget keeps the Sobol prefix
    assert len(search(sp, evaluate, 17, seed=3)) == 17
    assert len(steps) == 120 and max(s.candidate for s in steps if s.candidate is not None) >= 4  # restarts


def test_screen_halving_drops_a_worse_choice_after_the_first_rung(duff):
    sp = _toy_space(duff)

    def evaluate(readings, stage):  # alpha = +1 is always worse
        return [{"score": r["delta"] - (1.0 if r["alpha"] == 1.0 else 0.0)} for r in readings]

    steps = search(sp, evaluate, 200, seed=1)
    screen = [s.reading for s in steps if s.stage == "screen"]
    assert sum(r["alpha"] == 1.0 for r in screen) == Strategy().first_rung
    assert sum(r["alpha"] == -1.0 for r in screen) > 4 * Strategy().first_rung
    assert len(screen) <= 100  # within screen_fraction x budget
    full = search(sp, evaluate, 200, seed=1, strategy=Strategy(halving=False))
    # one cross: 2^5 = 32 points per choice, the largest power of 2 with 2 x 32 <= 0.5 x 200
    assert sum(s.reading["alpha"] == 1.0 for s in full if s.stage == "screen") == 32


@pytest.mark.parametrize("space, match", [
    ([1, 2], "allowed: a non-empty mapping"),
    ({}, "allowed: a non-empty mapping"),
    ({"delt": Range(0, 1)}, "unknown parameter 'delt'"),
    ({"gamma": Range(0, 1)}, "is the swept parameter"),
    ({"delta": Range(0, 1000)}, "leaves the parameter's range"),
    ({"delta": ()}, "has no choices"),
    ({"delta": (0.1, 0.1)}, "repeats a choice"),
    ({"delta": ("a",)}, "must be a real number"),
    ({"delta": 0.3}, "allowed: nldyn.Range"),
])
def test_bad_space_is_an_input_error_naming_it(duff, own_labels, space, match):
    with pytest.raises(InputError, match=match):
        nldyn.calibrate(duff, space, own_labels, GAMMA, param="gamma", budget=4, progress=False)


@pytest.mark.parametrize("make, match", [
    (lambda: Range(1, 0), "low must be below high"),
    (lambda: Range(0, 1, log=True), "low must be > 0"),
    (lambda: Range(float("nan"), 1), "finite real number"),
    (lambda: Range("0", 1), "finite real number"),
    (lambda: Range(0, 10**400), "finite real number"),
    (lambda: Strategy(screen_fraction=0), "screen_fraction"),
    (lambda: Strategy(min_step=0.5, initial_step=0.25), "exceeds initial_step"),
])
def test_bad_range_or_strategy(make, match):
    with pytest.raises(InputError, match=match):
        make()


@pytest.mark.parametrize("kw, match", [
    ({"target": 3}, "target = 3; allowed: a callable"),
    ({"target": lambda df: "high"}, "target returned 'score' = 'high'"),
    ({"target": lambda df: {"agreement": 1.0}}, "without 'score'"),
    ({"target": lambda df: 1 / 0}, "raised ZeroDivisionError"),
    ({"budget": 1}, r"budget = 1; allowed: an integer in \[2, 1000000\] \(at least one reading for each of the"),
    ({"budget": 2.5}, "budget = 2.5"),
    ({"values": []}, "values 'grid'.*empty"),
    ({"values": {"holdout a": GAMMA}, "holdout": {"a": GAMMA}}, "start with 'holdout '"),
    ({"values": {"a[1]": GAMMA}}, "without brackets"),
    ({"values": ["0.2", "0.3"]}, "1-D sequence of real numbers"),
    ({"values": [0.2, 10**400]}, "1-D sequence of real numbers"),
    ({"budget": 10**7}, r"budget = 10000000; allowed: an integer in \[2, 1000000\]"),
    ({"target": lambda df: 10**400}, "too large for a float"),
    ({"target": lambda df: {"score": 1.0, 1: 2.0}}, "strings without brackets"),
    ({"target": lambda df: float("nan")}, "non-finite score for every reading"),
    ({"progress": "no"}, "progress = 'no'"),
    ({"checkpoint": "/dev/null"}, "is not a folder"),
    ({"resume": True}, "resume=True needs the checkpoint"),
    ({"param": 3}, "param = 3"),
    ({"seed": -1}, "seed = -1"),
    ({"overfit_margin": 2}, "overfit_margin"),
    ({"frobnicate": 1}, "unknown options"),
])
def test_bad_target_and_options_are_input_errors(duff, own_labels, kw, match):
    kw = {"target": own_labels, "values": GAMMA, "budget": 4, **kw}
    target, values = kw.pop("target"), kw.pop("values")
    kw = {"workers": 1, "progress": False, **kw}
    with pytest.raises(InputError, match=match):
        nldyn.calibrate(duff, SPACE, target, values, param=kw.pop("param", "gamma"), numerics=FAST, **kw)


def test_plain_arrays_for_search_and_holdout_grids(duff):
    def period_one(df):
        return float((df["label"] == "period-1 (1 maximum)").mean())

    cal = _calibrate(duff, period_one, budget=4, holdout=np.linspace(0.205, 0.2825, 5), holdout_top=1)
    assert {"score [grid]", "score [holdout grid]"} <= set(cal.to_frame().columns)


def _forcing_amplitude_claim(df):
    """A claim about a sweep of the forcing frequency: the response at the larger omega is smaller."""
    r = df.set_index("omega")
    return {"score": float(r["amplitude"].iloc[-1] < r["amplitude"].iloc[0]),
            "settled": float(r["settling_time"].max())}


def test_a_probe_grid_sweeps_another_parameter_with_its_own_analysis_and_target(duff, own_labels, tmp_path):
    """A probe (another parameter, fixed values, its own analysis and target) is scored beside the gamma grid; its
    points are its own sweep from the default initial state, journalled and reused on resume."""
    probe = Probe("omega", (1.0, 1.4), params={"gamma": 0.25}, analyse=compact_study, target=_forcing_amplitude_claim)
    grids = {"grid": GAMMA, "claim": probe}
    folder = tmp_path / "ckpt"
    cal = nldyn.calibrate(duff, SPACE, own_labels, grids, param="gamma", budget=4, numerics=FAST, workers=1,
                          progress=False, checkpoint=folder)
    df = cal.to_frame()
    assert {"score [grid]", "score [claim]", "settled [claim]"} <= set(df.columns)
    assert np.allclose(df["score"], (df["score [grid]"] + df["score [claim]"]) / 2)
    # the probe's frame is a sweep of omega at gamma = 0.25 on top of each reading, analysed by compact_study
    frame, frames = score_readings(duff, [{"delta": 0.3, "alpha": -1.0}], own_labels, grids, param="gamma",
                                   numerics=FAST, workers=1, progress=False)
    claim = frames[0]["claim"]
    assert claim["omega"].tolist() == [1.0, 1.4]
    assert "settling_time" in claim and np.isfinite(claim["settling_time"]).any()
    alone = nldyn.sweep(duff, "omega", [1.0, 1.4], params={"gamma": 0.25, "delta": 0.3, "alpha": -1.0},
                        seeding="fixed", analyse=compact_study, numerics=FAST, progress=False, workers=1)
    assert claim["amplitude"].tolist() == alone.to_frame()["amplitude"].tolist()  # the same run, to the bit
    again = nldyn.calibrate(duff, SPACE, own_labels, grids, param="gamma", budget=4, numerics=FAST, workers=1,
                            progress=False, checkpoint=folder, resume=True)
    assert again.meta["points_computed"] == 0 and again.to_frame()["score"].equals(df["score"])


def test_a_reading_may_not_change_what_a_probe_fixes(duff, own_labels):
    probe = Probe("omega", (1.0,), params={"delta": 0.2})
    with pytest.raises(InputError, match=r"\['delta'\] are swept or fixed by a probe"):
        nldyn.calibrate(duff, SPACE, own_labels, {"grid": GAMMA, "p": probe}, param="gamma", budget=4, numerics=FAST,
                        workers=1, progress=False)
    with pytest.raises(InputError, match="probes only"):
        nldyn.calibrate(duff, SPACE, own_labels, {"p": Probe("omega", (1.0,))}, param="gamma", budget=4,
                        numerics=FAST, workers=1, progress=False)
    with pytest.raises(InputError, match="'p'.*omega"):
        nldyn.calibrate(duff, SPACE, own_labels, {"grid": GAMMA, "p": Probe("omega", (-1.0,))}, param="gamma",
                        budget=4, numerics=FAST, workers=1, progress=False)


def test_a_bad_execution_option_leaves_no_checkpoint_behind(duff, own_labels, tmp_path):
    folder = tmp_path / "ckpt"
    with pytest.raises(InputError, match="workers = 0"):
        _calibrate(duff, own_labels, budget=4, checkpoint=folder, workers=0)
    assert not folder.exists()
    assert _calibrate(duff, own_labels, budget=4, checkpoint=folder).meta["points_computed"] == 4 * 8


def test_a_journal_line_edited_by_hand_is_refused(duff, own_labels, tmp_path):
    folder = tmp_path / "ckpt"
    _calibrate(duff, own_labels, budget=4, checkpoint=folder)
    path = folder / POINTS
    lines = path.read_text().splitlines()
    lines[3] = lines[3].replace('"regime": "periodic"', '"regime": "chaotic"', 1)
    assert '"chaotic"' in lines[3]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="damaged at line 4"):
        _calibrate(duff, own_labels, budget=4, checkpoint=folder, resume=True)


def test_score_readings_refuses_unknown_or_swept_names(duff, own_labels):
    for reading, match in (({"delat": 0.3}, "unknown parameter 'delat'"), ({"gamma": 0.3}, "other than 'gamma'"),
                           ({1: 0.3}, "reading key 1"), ({"delta": 10**400}, "too large")):
        with pytest.raises(InputError, match=match):
            score_readings(duff, [reading], own_labels, GAMMA, param="gamma", numerics=FAST, workers=1, progress=False)


def test_invalid_readings_are_recorded_not_raised(gear):
    from nldyn.reproduce.paper import target

    frame, frames = score_readings(gear, [{"mu_formula": 1.0}, {"k": 0.05}], target, [0.8, 1.0], progress=False,
                                   workers=1)
    assert list(frame["status"]) == ["ok", "ok"] and frames[1]["grid"]["Omega"].tolist() == [0.8, 1.0]
    assert frame.loc[0, "labels"].startswith("diverged")  # the printed arctan: negative stiffness, runaway



def _refuses_strong_damping(values):  # a derived-quantity rule of a user model: delta > 0.4 is refused
    if values[0] > 0.4:
        raise InputError(f"delta = {values[0]:g} leaves the model's validity (<= 0.4)")
    return values


def test_readings_the_model_refuses_are_recorded_not_raised(duff, own_labels):
    import dataclasses

    picky = dataclasses.replace(duff, prepare=_refuses_strong_damping)
    frame, frames = score_readings(picky, [{"delta": 0.3}, {"delta": 0.45}], own_labels, GAMMA, param="gamma",
                                   numerics=FAST, workers=1, progress=False)
    assert frame.loc[0, "status"] == "ok" and frame.loc[1, "status"].startswith("invalid: delta = 0.45 leaves")
    assert np.isnan(frame.loc[1, "score"]) and frames[1] == {} and len(frames[0]["grid"]) == len(GAMMA)
    cal = _calibrate(picky, own_labels, budget=16)
    df = cal.to_frame()
    assert (df.loc[df["delta"] > 0.4, "status"].str.startswith("invalid")).all() and cal.best["delta"] <= 0.4


def test_non_dominated_rows():
    df = pd.DataFrame({"a": [1, 0, 1, 0.5, np.nan], "b": [0, 1, 0, 0.5, 1]})
    assert non_dominated(df, ["a", "b"]).index.tolist() == [0, 1, 3]


def test_paper_target_and_ceilings():
    from nldyn.reproduce import calibration as cal
    from nldyn.reproduce import calibration_tables as tables
    from nldyn.reproduce.paper import target

    ceil = tables.ceilings({**cal.TABLE_GRIDS, **cal.HOLDOUT_GRIDS})
    # share of [0.01, 0.38) on a log grid of [0.01, 5]: ln(38) / ln(500) = 0.585; on a linear one 0.37 / 4.99
    assert abs((1 - ceil["log 400"]) - np.log(38) / np.log(500)) < 0.005
    assert abs((1 - ceil["linear 400"]) - 0.37 / 4.99) < 0.005
    df = pd.DataFrame({"Omega": [0.1, 0.8, 1.0, 4.0], "label": ["1-cycle", "9-cycle", "9-cycle", "1-cycle"],
                       "regime": ["periodic"] * 4, "cycles": [1, 9, 9, 1], "loops": [1, 4, 4, 1]})
    t = target(df)
    assert t["score"] == 0.75 and t["agreement 0.01-0.38"] == 0.0 and t["agreement 3-5"] == 1.0
    assert abs(t["boundary 3"] - np.sqrt(1.0 * 4.0)) < 1e-12


def test_cli_calibrate_refuses_models_without_a_problem_and_bad_folders(tmp_path, capsys):
    from nldyn.cli import main

    assert main(["calibrate", "--model", "duffing", "--out", str(tmp_path)]) == 2
    assert "has no calibration problem" in capsys.readouterr().err
    afile = tmp_path / "file"
    afile.write_text("x")
    assert main(["calibrate", "--model", "curve-face-gear", "--out", str(afile)]) == 2
    assert "is a file" in capsys.readouterr().err
    for budget in ("0", "2"):  # the command line says what the API says: one rule, one message
        assert main(["calibrate", "--model", "curve-face-gear", "--budget", budget, "--out", str(tmp_path / "o")]) == 2
        assert f"budget = {budget}; allowed: an integer in [12, 1000000]" in capsys.readouterr().err


def test_the_docs_example_runs_as_written(capsys):
    """docs/calibration.md's example, with the planted-truth test's shorter windows (FAST) passed in."""
    import re

    doc = (Path(__file__).resolve().parents[1] / "docs" / "calibration.md").read_text()
    code = re.search(r"```python\n(.*?)```", doc, flags=re.S).group(1)
    code = code.replace('seeding="fixed", progress=False)', 'seeding="fixed", progress=False, numerics=FAST)')
    code = code.replace("budget=60,", "budget=60, numerics=FAST, progress=False,")
    assert code.count("numerics=FAST") == 2
    namespace = {"FAST": FAST}
    exec(compile(code, "docs/calibration.md", "exec"), namespace)
    cal = namespace["cal"]
    assert "calibration of 'duffing' over gamma" in capsys.readouterr().out
    assert {"score [grid]", "score [holdout grid]"} <= set(cal.to_frame().columns)
    assert cal.holdout_score >= 0.8 and cal.best["alpha"] == -1.0
