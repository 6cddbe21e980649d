"""Reliability: fuzzed parameters, numerics and command lines give a result or the documented error
naming the input; bad user functions are reported as such; identical inputs give identical bits."""

import json
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numba import njit

import nldyn
from nldyn import InputError
from nldyn.cli import main
from nldyn.models import duffing

DUFF = duffing()
NAMES = list(DUFF.parameter_names)
values = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6), st.text(max_size=4),
                   st.none(), st.booleans(), st.lists(st.floats(), max_size=2))
keys = st.one_of(st.sampled_from(NAMES), st.text(min_size=1, max_size=8))


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(keys, values, max_size=4))
def test_fuzzed_parameter_dicts_give_a_vector_or_an_error_naming_the_key(d):
    try:
        p = DUFF.params(d)
    except InputError as exc:
        assert any(repr(k) in str(exc) for k in d), str(exc)
    else:
        for k, v in d.items():
            assert p[k] == float(v)


NUMERICS = nldyn.DEFAULT_NUMERICS.as_dict()


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(list(NUMERICS)), values)
def test_fuzzed_numerics_give_settings_or_an_error_naming_the_setting(name, value):
    try:
        nldyn.DEFAULT_NUMERICS.replace(**{name: value})
    except InputError as exc:
        assert name in str(exc)
    except TypeError as exc:  # pragma: no cover - would be a bug: must be an InputError
        pytest.fail(f"TypeError for {name}={value!r}: {exc}")


def test_unknown_numerics_setting_is_named():
    with pytest.raises(InputError, match="unknown numerics setting.*'stepz'"):
        nldyn.DEFAULT_NUMERICS.replace(stepz=3)


OPTION_VALUES = {
    "--model": ["duffing", "linear-oscillator", "nope", "curve-face-gear:papr", ""],
    "--param": ["omega", "gamma", "omgea", "1"],
    "--range": ["1:1.2:2", "0:1:0", "2:1:3", "x", "1:2", "-1:1:2", "1e400:2:2"],
    "--set": ["gamma=0.3", "gamma=x", "nope=1", "=1", "delta=-5", "omega=nan"],
    "--numerics": ["measure_periods=0", "seed=x", "period_tol=-1", "frob=1", "steps_per_section=2", "seed=3"],
    "--periods": ["2", "0", "-3", "x"],
    "--transient": ["auto", "2", "-1", "x"],
    "--workers": ["1", "0", "-2", "x"],
    "--coordinate": ["x", "v", "7", "-1"],
    "--observable": ["x", "v", "7", "-1", "1"],
    "--dt": ["0.01", "0", "-1", "x", "nan"],
    "--direction": ["up", "both", "sideways"],
    "--u0": ["0,0", "1", "a,b", "nan,0"],
}


@st.composite
def command_lines(draw):
    command = draw(st.sampled_from(["simulate", "sweep", "params", "numerics", "models", "frobnicate"]))
    flags = draw(st.lists(st.sampled_from(list(OPTION_VALUES)), max_size=5, unique=True))
    argv = [command]
    for flag in flags:
        argv += [flag, draw(st.sampled_from(OPTION_VALUES[flag]))]
    return argv


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(argv=command_lines())
def test_fuzzed_command_lines_exit_0_or_2_with_one_line(argv, tmp_path_factory, capsys):
    out = tmp_path_factory.mktemp("cli")
    # keep any run that is valid cheap and quiet
    cheap = ["--out", str(out), "--quiet"]
    if argv[0] == "sweep":
        cheap += ["--no-plots", "--numerics", "measure_periods=2", "--numerics", "transient_max_periods=40"]
        if "--workers" not in argv:
            cheap += ["--workers", "1"]
    if argv[0] == "simulate" and "--periods" not in argv:
        cheap += ["--periods", "2"]
    if argv[0] not in ("simulate", "sweep"):
        cheap = []
    code = main(argv + cheap)
    err = capsys.readouterr().err
    assert code in (0, 2), (argv, err)
    if code == 2:
        assert err.count("\n") == 1 and "Traceback" not in err and err.startswith("nldyn"), (argv, err)


@njit
def _uncompilable(t, u, p, du):
    du[0] = u[1] + not_defined_anywhere  # noqa: F821
    du[1] = -u[0]


@njit
def _nan_rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = math.sqrt(-1.0 - u[0] * u[0])


def _period(p):
    return 2 * math.pi


def test_a_rhs_that_does_not_compile_is_reported_as_such():
    bad = nldyn.ForcedSystem(name="bad", rhs=_uncompilable, dim=2, period=_period, defaults={"a": 1.0})
    with pytest.raises(InputError, match="system 'bad'.*failed to compile.*not_defined_anywhere"):
        nldyn.classify(bad)


def test_a_rhs_that_returns_nan_is_a_labelled_divergence():
    bad = nldyn.ForcedSystem(name="nan", rhs=_nan_rhs, dim=2, period=_period, defaults={"a": 1.0})
    c = nldyn.classify(bad)
    assert c.label == "diverged" and c.diverged_at is not None
    assert "non-finite (NaN or inf)" in c.reasons[0]
    traj = nldyn.simulate(bad, periods=3)
    assert traj.status == "diverged"


def test_two_runs_are_bit_identical(gear):
    a = nldyn.classify(gear, {"Omega": 0.8}, periods=40)
    b = nldyn.classify(gear, {"Omega": 0.8}, periods=40)
    pd.testing.assert_frame_equal(a.to_frame(), b.to_frame(), check_exact=True)
    assert np.array_equal(a.sections, b.sections)
    assert np.array_equal(a.evidence.tangent.history, b.evidence.tangent.history)


def test_api_and_cli_sweeps_are_bit_identical(tmp_path):
    args = ["sweep", "--model", "duffing", "--param", "gamma", "--range", "0.2:0.5:4", "--direction", "both",
            "--workers", "1", "--quiet", "--no-plots", "--numerics", "measure_periods=40", "--out", str(tmp_path)]
    assert main(args) == 0
    cli = pd.read_csv(tmp_path / "sweep.csv")
    api = nldyn.sweep(DUFF, "gamma", np.linspace(0.2, 0.5, 4), direction="both", workers=1, progress=False,
                      numerics=nldyn.DEFAULT_NUMERICS.replace(measure_periods=40)).to_frame()
    for col in ("gamma", "lle", "lle_twin", "lle_error", "k01", "amplitude", "final_x", "final_v", "initial_x"):
        assert np.array_equal(cli[col].to_numpy(), api[col].to_numpy(), equal_nan=True), col
    assert list(cli["label"]) == list(api["label"]) and list(cli["direction"]) == list(api["direction"])


INJECTION = 'x""";import os;os.system("touch /tmp/nldyn-pwned");"""'  # an attack through the generated kernel


def test_a_system_name_cannot_carry_code_into_the_generated_kernel():
    """The name is pasted into the generated kernel module. ForcedSystem refuses anything but letters, digits and
    ``_ . : + -``; and the module writes the name only into a comment (repr: no newline), so even a name that got
    past the check cannot end a string and run: the rendered source, parsed, has no statement but the header's."""
    import ast

    from nldyn._kernels.binding import render

    with pytest.raises(InputError, match=r"ForcedSystem name = .*allowed: letters, digits"):
        nldyn.ForcedSystem(name=INJECTION, rhs=DUFF.rhs, dim=2, period=lambda p: 5.0, defaults={"a": 1.0})
    funcs = {"RHS": DUFF.rhs, "JAC": None, "EXCITE": None, "SWITCH": None}
    for lanes in (False, True):  # the scalar kernel's module and the lane kernel's
        source = render(INJECTION, funcs, (2, 0, 0, 1), None, cache=False, lanes=lanes)
        tree = ast.parse(source)
        assert not any(isinstance(node, ast.Import) and any(a.name == "os" for a in node.names) for node in tree.body)
        assert not any("os.system" in ast.unparse(node) for node in tree.body)


@pytest.mark.parametrize("name", ["index", "final_x", "initial_v", "seeded_from"])
def test_a_swept_parameter_named_like_a_sweep_column_is_refused(name):
    """A swept parameter called ``index`` or ``final_x`` overwrote (or was overwritten by) the
    sweep's own column of that name in Sweep.to_frame()."""
    system = nldyn.ForcedSystem(name="collide", rhs=DUFF.rhs, dim=2, period=lambda p: 2 * math.pi / 1.2,
                                state_names=("x", "v"), defaults={"delta": 0.3, "alpha": -1.0, "beta": 1.0,
                                                                  name: 0.5, "omega": 1.2})
    with pytest.raises(InputError, match=rf"parameter\(s\) \['{name}'\] of 'collide' cannot be swept"):
        nldyn.sweep(system, name, [0.3, 0.4], workers=1, progress=False)


def test_duplicate_state_names_are_refused():
    """Duplicate state names overwrote each other's initial_/final_ columns."""
    with pytest.raises(InputError, match=r"state_names = \('x', 'x'\); allowed: None or 2 different non-empty strings"):
        nldyn.ForcedSystem(name="twins", rhs=DUFF.rhs, dim=2, period=lambda p: 5.0, defaults={"a": 1.0},
                           state_names=("x", "x"))


def _system(**kw):
    base = dict(name="fuzzed", rhs=DUFF.rhs, dim=2, period=lambda p: 2 * math.pi / 1.2, defaults=dict(DUFF.defaults))
    return nldyn.ForcedSystem(**{**base, **kw})


@pytest.mark.parametrize("call, match", [
    (lambda: nldyn.sweep(DUFF, "omega", [1.0, 1.1], initial_conditions=3, ic_box=[(0, 1)], workers=1,
                         progress=False), r"ic_box = \[\(0, 1\)\]; allowed: \(low, high\)"),
    (lambda: nldyn.sweep(DUFF, "omega", [1.0, 1.1], initial_conditions=3, ic_box=1.0, workers=1, progress=False),
     r"ic_box = 1.0; allowed"),
    (lambda: nldyn.sweep(DUFF, "omega", [1.0], scheduler="tcp://127.0.0.1:9", scheduler_timeout=math.inf,
                         progress=False), r"scheduler_timeout = inf; allowed"),
    (lambda: nldyn.sweep(DUFF, "omega", [1.0], scheduler="", progress=False), r"scheduler = ''; allowed"),
    (lambda: nldyn.sweep(DUFF, "omega", [1.0], checkpoint=123, workers=1, progress=False),
     r"checkpoint = 123; allowed: a folder path"),
    (lambda: nldyn.simulate(DUFF, periods=2, t0="0"), r"t0 = '0'; allowed: a finite number"),
    (lambda: _system(rhs=None), r"rhs = None; allowed: a numba @njit function"),
    (lambda: _system(dim=True), r"dim = True; allowed: a positive integer"),
    (lambda: nldyn.classify(_system(period=lambda p: None), transient=2, periods=2),
     r"period\(\) returned None \(NoneType\); allowed: a positive finite number"),
    (lambda: nldyn.classify(_system(period=lambda p: "6.28"), transient=2, periods=2),
     r"period\(\) returned '6.28' \(str\)"),
    (lambda: nldyn.classify(_system(period=lambda p: 10**400), transient=2, periods=2), r"period\(\) returned 1000"),
    (lambda: DUFF.params("gamma"), r"params\('gamma'\): the first argument is a mapping"),
    (lambda: nldyn.sweep(DUFF, "omega", [1.0], initial_conditions=10**9, workers=1, progress=False),
     r"initial_conditions = 1000000000; allowed: an integer in \[1, 100000\]"),
    (lambda: nldyn.classify(DUFF, u0=[[0.1, 0.0]], transient=2, periods=2), r"u0 = .*\(shape \(1, 2\)\)"),
])
def test_inputs_the_attack_found_accepted_or_crashing_are_input_errors(call, match):
    """Each was a TypeError, ValueError, KeyError, AttributeError, an OverflowError, a
    silent acceptance (a string period, a 2-D u0 flattened) or an allocation of 16 GB; each is now an
    InputError naming the input."""
    with pytest.raises(InputError, match=match):
        call()


def test_an_overflowing_time_scale_hint_is_ignored_not_raised():
    """natural_period() and decay_time() are hints of the step and transient rules: one that overflows a float
    (10**400) is not used (as one that is not positive), instead of an OverflowError."""
    system = _system(name="hints", natural_period=lambda p: 10**400, decay_time=lambda p: 10**400)
    c = nldyn.classify(system, dict(gamma=0.3), transient=2, periods=4, evidence=False)
    assert c.status == "ok" and c.steps_per_period == nldyn.DEFAULT_NUMERICS.steps_per_section


def test_kernel_calls_in_small_chunks_give_the_same_bits():
    """The kernel runs in calls of at most numerics.execution.kernel_chunk_steps steps, so Ctrl-C is
    heard between them. Splitting a run into 7-step calls changes nothing: the refined classification of the
    Duffing (tangent, twin, sections, waveform, Newton) is the same to the bit."""
    small = nldyn.DEFAULT_NUMERICS.replace(kernel_chunk_steps=7)
    for p in (dict(gamma=0.3), dict(delta=0.1, alpha=1.0, beta=0.05, gamma=0.5, omega=1.2)):
        a = nldyn.classify(DUFF, p, evidence=False, refine=True)
        b = nldyn.classify(DUFF, p, evidence=False, refine=True, numerics=small)
        pd.testing.assert_frame_equal(a.to_frame(), b.to_frame(), check_exact=True)
        assert np.array_equal(a.sections, b.sections) and np.array_equal(a.final_state, b.final_state)


def test_ctrl_c_stops_a_long_integration_at_once(tmp_path):
    """`--steps-per-period 1e12` once ran for more than 10 minutes after SIGINT, inside one kernel call. A run of
    10**12 steps now stops within 2 s of SIGINT: the kernel runs in calls of numerics.execution.kernel_chunk_steps, and
    nothing compiles after "ready" (the system's wrappers compile when its integrator is made; the generic kernel is
    built in advance). The child gets the default SIGINT handler whatever the test runner ignores (a shell starts
    background jobs with SIGINT ignored, and children inherit that)."""
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "long.py"
    script.write_text("from nldyn.integrator import Integrator\nfrom nldyn.models import duffing\n"
                      "d = duffing()\ni = Integrator(d, d.params(), 0.01)\nc = i.cursor()\ni.advance_steps(c, 10)\n"
                      "print('ready', flush=True)\ni.advance_steps(c, 10**12)\n")
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    start = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError("the integration did not stop within 15 s of SIGINT") from None
    assert time.monotonic() - start < 2.0
    assert "KeyboardInterrupt" in proc.stderr.read()


@pytest.mark.parametrize("call, match", [
    (lambda: nldyn.simulate(DUFF, periods=10**12), r"above numerics.execution.memory_budget_mb = 4096"),
    (lambda: nldyn.classify(DUFF, dict(gamma=0.3), periods=10**17), r"leaves 64-bit integers|memory_budget_mb"),
])
def test_requests_above_the_memory_budget_or_int64_are_refused(call, match):
    """`--periods 1e12` made numpy try to allocate 14.6 TiB; now an InputError names the budget."""
    with pytest.raises(InputError, match=match):
        call()


def test_an_excitation_table_above_the_memory_budget_is_refused(spur):
    """`--steps-per-period 1e12` on a tabulated model allocated a 2e12-row table (MemoryError)."""
    with pytest.raises(InputError, match=r"steps_per_period = 1000000000000: the excitation table would take"):
        nldyn.simulate(spur, periods=1, steps_per_period=10**12)


def test_resource_requests_above_the_caps_are_refused_with_the_cap_named():
    """`--workers 2000` forked 2079 processes for a 2-point sweep; a range of 1e8 points took
    5.6 GB before the first point. Now: workers above 4 per core, a sweep above 1e7 points and a --range COUNT
    above 1e7 are refused naming the cap, and a pool never has more processes than chains to run."""
    import os

    from nldyn.sweeps import parse_range
    from nldyn.sweeps.executors import PoolExecutor, SerialExecutor, make_executor

    cores = os.cpu_count() or 1
    with pytest.raises(InputError, match=rf"workers = 2000; allowed: at most 4 per core, {4 * cores} on this"):
        nldyn.sweep(DUFF, "omega", [1.0, 1.1], workers=2000, progress=False)
    with pytest.raises(InputError, match=r"the sweep has 20000000 points .* allowed: at most 10000000"):
        nldyn.sweep(DUFF, "omega", np.linspace(1.0, 2.0, 10**7), direction="both", progress=False)
    with pytest.raises(InputError, match=r"COUNT = 100000000; allowed: an integer in \[1, 10000000\]"):
        parse_range("1:2:100000000")
    assert isinstance(make_executor(2, None, tasks=1), SerialExecutor)
    pool = make_executor(2, None, tasks=5)
    assert isinstance(pool, PoolExecutor) and pool.workers == 2
    pool.close()


def test_a_disk_full_during_the_final_save_leaves_the_previous_file_whole(tmp_path, monkeypatch):
    """A full disk during the final save left sweep.csv cut mid-row, which pandas read without
    error. Outputs now go to a temporary file, flushed and renamed: a failure leaves the previous file as it was
    and no temporary file."""
    import errno

    sw = nldyn.sweep(DUFF, "omega", [1.0, 1.1], workers=1, progress=False, transient=2, periods=4)
    sw.save(tmp_path)
    before = (tmp_path / "sweep.csv").read_bytes()
    original = pd.DataFrame.to_csv

    def half_then_full(self, path, *args, **kw):
        original(self.head(1), path, *args, **kw)
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(pd.DataFrame, "to_csv", half_then_full)
    with pytest.raises(OSError, match="No space left"):
        nldyn.sweep(DUFF, "omega", [1.0, 1.1, 1.2], workers=1, progress=False, transient=2, periods=4).save(tmp_path)
    assert (tmp_path / "sweep.csv").read_bytes() == before
    assert not list(tmp_path.glob(".tmp-*"))


def test_a_point_file_copied_over_another_is_refused_on_resume(tmp_path):
    """After `cp point-000005.npz point-000003.npz`, --resume exited 0 with the wrong row.
    Each point file now records its index, chain, direction, initial condition and parameter values, and a
    resume checks them; a file that is not a point file gets no advice to unpickle it (item 9)."""
    import shutil

    folder = tmp_path / "ck"
    args = dict(workers=1, progress=False, transient=2, periods=4, checkpoint=folder)
    values = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5]
    nldyn.sweep(DUFF, "omega", values, **args)
    shutil.copy(folder / "point-000005.npz", folder / "point-000003.npz")
    with pytest.raises(InputError, match=r"point-000003.npz' holds point 5 .*not point 3 .*copied or renamed"):
        nldyn.sweep(DUFF, "omega", values, resume=True, **args)
    np.savez(folder / "point-000003.npz", fields=np.array([object()], dtype=object))
    with pytest.raises(InputError, match=r"point-000003.npz' is damaged") as info:
        nldyn.sweep(DUFF, "omega", values, resume=True, **args)
    assert "allow_pickle" not in str(info.value)


def test_a_second_writer_on_a_checkpoint_folder_is_refused_while_the_first_holds_it(tmp_path):
    """Two sweeps on one checkpoint folder crashed each other or mixed point files, and a
    resume deleted the live temporary file of a running sweep. The folder is now locked (fcntl.flock) by the
    run that opens it: a second one gets an InputError, and only the lock holder removes .tmp-* files; once
    the first is done, the folder is free."""
    import fcntl

    folder = tmp_path / "ck"
    args = dict(workers=1, progress=False, transient=2, periods=4, checkpoint=folder)
    nldyn.sweep(DUFF, "omega", [1.0, 1.1], **args)
    with open(folder / ".lock", "a+") as lock:  # another writer's lock (flock: per open file, so also here)
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        live = folder / ".tmp-live-write.npz"
        live.write_bytes(b"being written")
        with pytest.raises(InputError, match=r"checkpoint folder .* is in use by another run"):
            nldyn.sweep(DUFF, "omega", [1.0, 1.1], resume=True, **args)
        assert live.exists()  # not removed by the refused run
    resumed = nldyn.sweep(DUFF, "omega", [1.0, 1.1], resume=True, **args)  # the lock is free again
    assert resumed.meta["points_from_checkpoint"] == 2 and not live.exists()


@njit
def _spring(x, out, k):
    out[k] = -x


@njit
def _writes_past_du(t, u, p, du):
    du[0] = u[1]
    du[1] = -p[0] * u[0]
    du[2] = 0.0  # dim is 2


@njit
def _reads_past_p(t, u, p, du):
    du[0] = u[1]
    du[1] = -p[3] * u[0]  # one parameter


@njit
def _helper_writes_past_du(t, u, p, du):
    du[0] = u[1]
    _spring(u[0], du, 2)


@njit
def _within_bounds(t, u, p, du):
    du[0] = u[1]
    _spring(u[0], du, 1)


@pytest.mark.parametrize("rhs, match", [
    (_writes_past_du, r"rhs indexes outside its arrays .*u and du have dim = 2 entries, p has 1"),
    (_reads_past_p, r"rhs indexes outside its arrays"),
    (_helper_writes_past_du, r"rhs indexes outside its arrays"),
])
def test_an_rhs_that_indexes_outside_its_arrays_is_refused_before_it_runs(rhs, match):
    """Numba does not check bounds, so an rhs writing du[dim] or reading past p corrupted
    memory silently. Each user function now runs once as Python (a numba helper it calls too) on arrays of the
    kernel's sizes before its kernels are bound; an IndexError there is an InputError naming the sizes."""
    system = nldyn.ForcedSystem(name="bounds", rhs=rhs, dim=2, period=lambda p: 2 * math.pi, defaults={"k": 1.0})
    with pytest.raises(InputError, match=match):
        nldyn.simulate(system, periods=1, steps_per_period=16)
    ok = nldyn.ForcedSystem(name="bounds", rhs=_within_bounds, dim=2, period=lambda p: 2 * math.pi, defaults={"k": 1.0})
    assert nldyn.simulate(ok, periods=1, steps_per_period=16).status == "ok"


def test_sections_per_period_must_return_a_whole_number():
    """Sections_per_period() returning 2.7 was truncated to 2 silently."""
    for value in (2.7, None, "3", 0):
        with pytest.raises(InputError, match=r"sections_per_period\(\) returned .*allowed: a whole number >= 1"):
            _system(sections_per_period=lambda p, v=value: v).sections(DUFF.params())
    assert _system(sections_per_period=lambda p: 3.0).sections(DUFF.params()) == 3


def test_a_manifest_whose_fingerprint_is_a_list_is_an_input_error(tmp_path):
    """A manifest whose fingerprint is a list gave an AttributeError traceback on resume."""
    folder = tmp_path / "ck"
    kw = dict(transient=2, periods=4, steps_per_period=64, workers=1, progress=False, checkpoint=folder)
    nldyn.sweep(DUFF, "omega", [1.0, 1.1], **kw)
    manifest = folder / "manifest.json"
    data = json.loads(manifest.read_text())
    manifest.write_text(json.dumps({**data, "fingerprint": [1, 2]}))
    with pytest.raises(InputError, match=r"checkpoint manifest .* is unreadable .*fingerprint not a mapping"):
        nldyn.sweep(DUFF, "omega", [1.0, 1.1], resume=True, **kw)


def test_overwrite_spares_a_checkpoint_a_running_calibration_holds(tmp_path):
    """--overwrite deletes an earlier run's checkpoint, never one in use: a sweep's (flock) and a calibration's
    (its journal's lockf, which flock does not see) are both refused while held."""
    import subprocess
    import sys

    from nldyn.sweeps.checkpoint import clear

    folder = tmp_path / "checkpoint"
    folder.mkdir()
    (folder / "manifest.json").write_text("{}")
    holder = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, sys\nfh = open(sys.argv[1], 'a')\nfcntl.lockf(fh, fcntl.LOCK_EX)\nprint('held', flush=True)\n"
        "sys.stdin.read()\n"), str(folder / ".lock")], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(InputError, match="in use by a running calibration"):
            clear(folder)
        assert (folder / "manifest.json").exists()
    finally:
        holder.communicate("")
    clear(folder)
    assert not folder.exists()


def _closure_rhs(k):
    @njit
    def rhs(t, u, p, du):
        du[0] = u[1]
        du[k] = -u[0]  # k = 2 is past the end for dim 2
    return rhs


def test_a_closure_that_indexes_outside_its_arrays_is_refused_too():
    """The bounds probe runs closures too (a factory's numba function, which reads its index from a cell)."""
    bad = nldyn.ForcedSystem(name="closure-bounds", rhs=_closure_rhs(2), dim=2, period=lambda p: 2 * math.pi,
                             defaults={"k": 1.0})
    with pytest.raises(InputError, match=r"rhs indexes outside its arrays"):
        nldyn.simulate(bad, periods=1, steps_per_period=16)
    ok = nldyn.ForcedSystem(name="closure-bounds", rhs=_closure_rhs(1), dim=2, period=lambda p: 2 * math.pi,
                            defaults={"k": 1.0})
    assert nldyn.simulate(ok, periods=1, steps_per_period=16).status == "ok"
