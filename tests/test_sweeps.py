"""Sweeps: bit-identical serial / process pool / Dask results, hysteresis of the hardening Duffing
oscillator against harmonic balance, divergence inside a sweep, checkpoint kill and resume, CLI."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import nldyn
from nldyn import InputError
from nldyn.sweeps import parse_range

FAST = nldyn.DEFAULT_NUMERICS.replace(measure_periods=30, steps_per_section=64, transient_max_periods=200)
GEAR_VALUES = np.geomspace(0.3, 3.0, 40)
# hardening Duffing with a jump region on [1.0, 1.6]
HARD = dict(delta=0.1, alpha=1.0, beta=0.05, gamma=0.5)
HARD_NUM = nldyn.DEFAULT_NUMERICS.replace(measure_periods=60)


def _gear_sweep(gear, **kw):
    return nldyn.sweep(gear, "Omega", GEAR_VALUES, seeding="fixed", transient=40, numerics=FAST, progress=False, **kw)


@pytest.fixture(scope="module")
def gear_serial(gear):
    return _gear_sweep(gear, workers=1)


def test_parallel_sweep_is_bit_identical_to_serial(gear, gear_serial):
    parallel = _gear_sweep(gear, workers=2)
    a, b = gear_serial.to_frame(), parallel.to_frame()
    assert len(a) == 40 and a["label"].notna().all()
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    for p, q in zip(gear_serial.results, parallel.results):
        assert np.array_equal(p.sections, q.sections) and np.array_equal(p.final_state, q.final_state)


def test_dask_local_cluster_sweep_is_bit_identical(gear, gear_serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        on_dask = _gear_sweep(gear, scheduler=cluster.scheduler_address)
    assert "dask cluster" in on_dask.meta["where"]
    pd.testing.assert_frame_equal(gear_serial.to_frame(), on_dask.to_frame(), check_exact=True)


def test_unreachable_scheduler_is_a_clear_error(duff):
    pytest.importorskip("distributed")
    with pytest.raises(InputError, match=r"nothing listens at scheduler 'tcp://127.0.0.1:9' \(connection refused\)"):
        nldyn.sweep(duff, "omega", [1.0], scheduler="tcp://127.0.0.1:9", scheduler_timeout=0.5, progress=False)


def _harmonic_balance(w):
    """First-order harmonic balance amplitudes of x'' + d x' + a x + b x^3 = g cos(w t)
    (Nayfeh & Mook 1979, Nonlinear Oscillations, eq. 4.1.17): the positive roots A of
    [(a - w^2 + 3/4 b A^2)^2 + (d w)^2] A^2 = g^2."""
    d, a, b, g = HARD["delta"], HARD["alpha"], HARD["beta"], HARD["gamma"]
    s = a - w * w
    r = np.roots([9 / 16 * b * b, 1.5 * b * s, s * s + (d * w) ** 2, -g * g])
    r = r[np.abs(r.imag) < 1e-9].real
    return np.sort(np.sqrt(r[r > 0]))


def test_duffing_hysteresis_matches_harmonic_balance(duff):
    w = np.linspace(1.0, 1.6, 13)
    serial = nldyn.sweep(duff, "omega", w, params=HARD, direction="both", numerics=HARD_NUM, workers=1, progress=False)
    df = serial.to_frame()
    assert set(df["direction"]) == {"up", "down"} and (df["label"] == "period-1 (1 maximum)").all()
    for _, row in df.iterrows():
        roots = _harmonic_balance(row["omega"])
        bistable = roots.size == 3
        assert row["hysteresis"] == bistable, row["omega"]
        assert row["coexisting"] == (2 if bistable else 1)
        # up follows the upper branch, down the lower one; harmonic balance within 1.5 %
        expected = roots[-1] if (row["direction"] == "up" or not bistable) else roots[0]
        assert abs(row["amplitude"] / 2 - expected) < 0.015 * expected
    marked = df[df["hysteresis"]]
    assert sorted(set(marked["omega"].round(6))) == [1.2, 1.25]
    up = marked[marked["direction"] == "up"]["amplitude"].to_numpy()
    down = marked[marked["direction"] == "down"]["amplitude"].to_numpy()
    assert np.all(up > 2.5 * down)
    parallel = nldyn.sweep(duff, "omega", w, params=HARD, direction="both", numerics=HARD_NUM, workers=2,
                           progress=False)
    pd.testing.assert_frame_equal(df, parallel.to_frame(), check_exact=True)


def test_several_initial_conditions_find_both_attractors(duff):
    sw = nldyn.sweep(duff, "omega", [1.25], params=HARD, seeding="fixed", initial_conditions=[[0.0, 0.0], [4.0, 0.0]],
                     numerics=HARD_NUM, workers=1, progress=False)
    df = sw.to_frame()
    assert list(df["attractor"]) == [0, 1] and list(df["coexisting"]) == [2, 2]
    drawn = nldyn.sweep(duff, "omega", [1.4], params=HARD, seeding="fixed", initial_conditions=3, numerics=HARD_NUM,
                        workers=1, progress=False)
    again = nldyn.sweep(duff, "omega", [1.4], params=HARD, seeding="fixed", initial_conditions=3, numerics=HARD_NUM,
                        workers=1, progress=False)
    assert np.array_equal(drawn.initial_states, again.initial_states) and drawn.initial_states.shape == (3, 2)
    assert (drawn.to_frame()["coexisting"] == 1).all()  # a single attractor off the jump region


def test_diverging_points_are_labelled_and_the_sweep_finishes(duff):
    # softening Duffing: the forcing drives the state over the potential barrier at large gamma
    sw = nldyn.sweep(duff, "gamma", np.linspace(0.1, 1.5, 8), params=dict(alpha=1.0, beta=-1.0, delta=0.1, omega=1.0),
                     numerics=FAST, workers=1, progress=False)
    df = sw.to_frame()
    diverged = df[df["label"] == "diverged"]
    assert 0 < len(diverged) < len(df)
    assert diverged["diverged_at"].notna().all() and (diverged["diverged_at"] > 0).all()
    assert (df.loc[df["label"] != "diverged", "diverged_at"].isna()).all()
    # a chain restarts from its initial condition after a diverged point
    after = df[(df["label"].shift(1) == "diverged")]
    assert (after["seeded_from"] == "initial condition (previous point diverged)").all()


def test_two_parameter_map(spur):
    sw = nldyn.sweep(spur, "Omega", np.linspace(0.5, 1.5, 4), param2="b", values2=[0.0, 1.0], numerics=FAST,
                     workers=1, progress=False)
    df = sw.to_frame()
    assert len(df) == 8 and set(df["b"]) == {0.0, 1.0} and df.groupby("b").size().tolist() == [4, 4]
    fig = nldyn.plot.regime_map(sw)
    assert len(fig.axes) == 1


def test_plots_and_saved_files(duff, tmp_path):
    sw = nldyn.sweep(duff, "omega", np.linspace(1.0, 1.6, 7), params=HARD, direction="both", numerics=HARD_NUM,
                     workers=1, progress=False)
    for make in (nldyn.plot.bifurcation, nldyn.plot.regime_strip, nldyn.plot.exponent):
        make(sw).savefig(tmp_path / f"{make.__name__}.png")
    paths = sw.save(tmp_path)
    back = pd.read_csv(tmp_path / "sweep.csv")
    df = sw.to_frame()
    assert np.array_equal(back["amplitude"].to_numpy(), df["amplitude"].to_numpy())  # %.17g round-trips
    meta = json.loads((tmp_path / "sweep.json").read_text())
    assert meta["params"]["beta"] == 0.05 and meta["numerics"]["measure_periods"] == 60
    assert meta["seed"] == nldyn.DEFAULT_NUMERICS.seed and meta["nldyn_version"] == nldyn.__version__
    with np.load(tmp_path / "sweep_sections.npz") as z:
        assert np.array_equal(z["point_0"], sw.results[0].sections)
    assert all(p.exists() for p in paths)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(param="omgea", values=[1.0]), "unknown parameter 'omgea'.*did you mean 'omega'"),
        (dict(values=[]), "values of 'omega' are empty"),
        (dict(values=[1.0, 1.0]), "strictly increasing"),
        (dict(values=[1.0, np.nan]), "NaN or inf"),
        (dict(values=[-1.0, 1.0]), "'omega' = -1 is out of range"),
        (dict(direction="sideways"), "direction = 'sideways'; allowed: 'up', 'down', 'both'"),
        (dict(seeding="fixed", direction="both"), "needs seeding='continue'"),
        (dict(workers=0), "workers = 0; allowed"),
        (dict(coordinate=5), r"coordinate = 5 for system 'duffing'; allowed: an index in \[0, 1\]"),
        (dict(initial_conditions=[[1.0, 2.0, 3.0]]), r"initial_conditions has shape \(1, 3\)"),
        (dict(resume=True), "resume=True needs the checkpoint folder"),
        (dict(param2="omega", values2=[1.0]), "same parameter"),
    ],
)
def test_bad_sweep_inputs_name_the_input(duff, kwargs, message):
    args = dict(param="omega", values=[1.0, 1.1])
    args.update(kwargs)
    with pytest.raises(InputError, match=message):
        nldyn.sweep(duff, args.pop("param"), args.pop("values"), progress=False, **args)


@pytest.mark.parametrize(
    "text, log, message",
    [("1:5", False, "START:STOP:COUNT"), ("5:1:10", False, "START > STOP"), ("0:5:10", True, "must be > 0"),
     ("1:5:0", False, "COUNT = 0"), ("1:5:x", False, "COUNT must be an integer"), ("1:1:3", False, "START = STOP")],
)
def test_bad_ranges(text, log, message):
    with pytest.raises(InputError, match=message):
        parse_range(text, log)


def test_parse_range_values():
    assert np.allclose(parse_range("0.01:5:400", log=True)[[0, -1]], [0.01, 5.0])
    assert np.allclose(np.diff(np.log(parse_range("0.01:5:400", log=True))), np.log(500) / 399)
    assert parse_range("2:2:1").tolist() == [2.0]


# --- checkpoints ---------------------------------------------------------------------------------------
CLI_SWEEP = ["sweep", "--model", "duffing", "--param", "omega", "--range", "1:1.6:24", "--direction", "both",
             "--workers", "1", "--no-plots", "--quiet"] + [f"--set={k}={v}" for k, v in HARD.items()] + \
            ["--numerics", "measure_periods=60"]


def _cli(args, **kw):
    return subprocess.run([sys.executable, "-m", "nldyn", *args], capture_output=True, text=True, timeout=300, **kw)


def _rows(folder: Path) -> pd.DataFrame:
    return pd.read_csv(folder / "sweep.csv")


def test_sigkill_half_way_then_resume_loses_and_repeats_nothing(tmp_path):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    done = _cli([*CLI_SWEEP, "--out", str(whole)])
    assert done.returncode == 0, done.stderr
    n = len(_rows(whole))
    proc = subprocess.Popen([sys.executable, "-m", "nldyn", *CLI_SWEEP, "--out", str(killed)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    points = killed / "checkpoint"
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and len(list(points.glob("point-*.npz"))) < n // 2:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = len(list(points.glob("point-*.npz")))
    assert n // 2 <= before < n, "the sweep finished before it could be killed"
    # a kill during a checkpoint write leaves only a temporary file, which resume ignores
    (points / ".tmp-interrupted.npz").write_bytes(b"PK\x03\x04 truncated")
    resumed = _cli([*CLI_SWEEP, "--out", str(killed), "--resume"])
    assert resumed.returncode == 0, resumed.stderr
    a, b = _rows(whole), _rows(killed)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert b["index"].is_unique and sorted(b["index"]) == list(range(n))
    meta = json.loads((killed / "sweep.json").read_text())
    assert meta["points_from_checkpoint"] == before and meta["points_computed"] == n - before
    assert not list(points.glob(".tmp-*"))


def test_damaged_or_foreign_checkpoints_are_refused(duff, tmp_path):
    folder = tmp_path / "ck"
    args = dict(params=HARD, numerics=HARD_NUM, workers=1, progress=False, checkpoint=folder)
    nldyn.sweep(duff, "omega", [1.0, 1.1, 1.2], **args)
    with pytest.raises(InputError, match="already holds a sweep"):
        nldyn.sweep(duff, "omega", [1.0, 1.1, 1.2], **args)
    with pytest.raises(InputError, match=r"different sweep \(differs in: axes\)"):
        nldyn.sweep(duff, "omega", [1.0, 1.1, 1.3], resume=True, **args)
    resumed = nldyn.sweep(duff, "omega", [1.0, 1.1, 1.2], resume=True, **args)
    assert resumed.meta["points_from_checkpoint"] == 3 and resumed.meta["points_computed"] == 0
    (folder / "point-000001.npz").write_bytes(b"not a zip file")
    with pytest.raises(InputError, match="point-000001.npz' is damaged"):
        nldyn.sweep(duff, "omega", [1.0, 1.1, 1.2], resume=True, **args)


def test_cli_sweep_writes_outputs_and_one_line_errors(tmp_path):
    out = tmp_path / "cli"
    done = _cli(["sweep", "--model", "duffing", "--param", "omega", "--range", "1:1.6:5", "--set", "delta=0.1",
                 "--numerics", "measure_periods=30", "--out", str(out), "--workers", "1"])
    assert done.returncode == 0, done.stderr
    assert "duffing: 5 rows" in done.stdout
    for name in ("sweep.csv", "sweep.json", "bifurcation.png", "regimes.png", "lyapunov.png"):
        assert (out / name).exists(), name
    bad = _cli(["sweep", "--model", "duffing", "--param", "omega", "--range", "0:5:10", "--log"])
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "must be > 0" in bad.stderr
    bad = _cli(["sweep", "--model", "duffing", "--param", "omega", "--range", "1:2:3", "--numerics", "seed=x"])
    assert bad.returncode == 2 and "--numerics 'seed=x'" in bad.stderr and "Traceback" not in bad.stderr


KILL_DURING_WRITE = """
import os, signal, sys
import numpy as np
import nldyn.sweeps.checkpoint as ck
from nldyn.cli import main

calls = {"n": 0}
real_savez = np.savez


def savez_then_die(fh, **arrays):  # the 6th point file: half written, then SIGKILL
    calls["n"] += 1
    if calls["n"] == 6:
        fh.write(b"PK\\x03\\x04 half a zip")
        fh.flush()
        os.kill(os.getpid(), signal.SIGKILL)
    real_savez(fh, **arrays)


ck.np.savez = savez_then_die
sys.exit(main(sys.argv[1:]))
"""


def test_sigkill_during_a_checkpoint_write_then_resume(tmp_path):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    assert _cli([*CLI_SWEEP, "--out", str(whole)]).returncode == 0
    script = tmp_path / "die.py"
    script.write_text(KILL_DURING_WRITE)
    dead = subprocess.run([sys.executable, str(script), *CLI_SWEEP, "--out", str(killed)], capture_output=True,
                          timeout=300)
    assert dead.returncode == -signal.SIGKILL
    points = killed / "checkpoint"
    assert len(list(points.glob("point-*.npz"))) == 5 and len(list(points.glob(".tmp-*"))) == 1
    resumed = _cli([*CLI_SWEEP, "--out", str(killed), "--resume"])
    assert resumed.returncode == 0, resumed.stderr
    pd.testing.assert_frame_equal(_rows(whole), _rows(killed), check_exact=True)
    assert json.loads((killed / "sweep.json").read_text())["points_from_checkpoint"] == 5


def _children(pid: int) -> list[int]:
    """Process ids whose parent is ``pid`` (from /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_pool_workers_die_with_a_killed_parent(tmp_path):
    """SIGKILL of the parent of a 2-worker sweep left both workers running (1.3 GB after 8
    kills). The workers now get SIGTERM from the kernel when their parent dies (PR_SET_PDEATHSIG): within 10 s
    none of them is left."""
    proc = subprocess.Popen([sys.executable, "-m", "nldyn", *CLI_SWEEP, "--out", str(tmp_path / "out"), "--workers",
                             "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    points = tmp_path / "out" / "checkpoint"
    deadline = time.monotonic() + 240
    workers: list[int] = []
    while time.monotonic() < deadline and not (len(workers) >= 2 and list(points.glob("point-*.npz"))):
        workers = _children(proc.pid)
        time.sleep(0.05)
    assert len(workers) >= 2, "the pool did not start"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10
    alive = workers
    while alive and time.monotonic() < deadline:
        time.sleep(0.1)
        alive = [w for w in workers if Path(f"/proc/{w}").exists() and "Z" not in
                 Path(f"/proc/{w}/stat").read_text().rsplit(")", 1)[1].split()[0]]
    assert not alive, f"workers {alive} outlived their parent"
