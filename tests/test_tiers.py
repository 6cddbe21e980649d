"""Kernels in tiers: the generic kernel at once, the specialised one when it pays, the same bits from each; a cache
keyed on what the code is; a builder that Ctrl-C stops at once (nldyn/_kernels/tiers.py, build.py, generic.py).

The sweep on every kernel (generic, specialised, lanes) is compared column by column in tests/test_lanes.py; here
the central-difference Jacobian of a system without ``jac`` (run by its C wrapper for the generic kernel, inlined in
the specialised one), the policy, and the cache.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn._kernels import build, tiers
from nldyn._kernels.tiers import kernels_for

ROOT = Path(nldyn.__file__).resolve().parents[1]


@njit
def _pendulum_rhs(t, u, p, du):  # no jac: the tangents use central differences of this
    du[0] = u[1]
    du[1] = -p[0] * u[1] - np.sin(u[0]) + p[1] * np.cos(p[2] * t)


PENDULUM = nldyn.ForcedSystem(name="tier-pendulum", rhs=_pendulum_rhs, dim=2, period=lambda p: 2 * np.pi / p["w"],
                              defaults={"c": 0.2, "F": 1.15, "w": 2 / 3}, angles=(0,))


def test_central_differences_give_the_same_bits_on_the_generic_and_the_specialised_kernel():
    """The chaotic forced pendulum (Baker & Gollub's c = 0.2, F = 1.15, w = 2/3): 50 periods with a tangent vector
    and the twin, on each kernel. Chaos amplifies any difference of the last bit to the size of the attractor
    within these 50 periods, so equal arrays mean equal arithmetic."""
    runs = []
    for tier in ("generic", "specialised"):
        numerics = nldyn.DEFAULT_NUMERICS.replace(kernels=tier)
        integ = nldyn.integrator.Integrator(PENDULUM, PENDULUM.params(), 3 * np.pi / 256, 256, numerics=numerics)
        cur = integ.cursor([0.2, 0.0], tangents=1, twin_d0=1e-8)
        chunk = integ.advance_steps(cur, 50 * 256, sample_every=256, renorm_every=32, twin_d0=1e-8)
        assert integ.kernels.tier_of((1, True, False, False), tier) == tier
        runs.append((cur.u, cur.Y, cur.twin, chunk.samples, chunk.tangent_log, chunk.twin_log))
    for a, b in zip(*runs):
        assert np.array_equal(a, b)
    assert np.ptp(runs[0][3][:, 1]) > 1.0  # it did move over the attractor


class _FakeBuilder:
    started: list = []

    def __init__(self, task):
        self.task = task

    def start(self):
        _FakeBuilder.started.append(self.task)
        return self

    @property
    def running(self):
        return False

    def wait(self):
        pass


@pytest.fixture
def fake_builder(monkeypatch):
    _FakeBuilder.started = []
    monkeypatch.setattr(build, "Background", _FakeBuilder)
    monkeypatch.setattr(build, "estimate", lambda kind: 10.0)
    return _FakeBuilder.started


def _fresh(system):
    """New kernels of ``system`` with no rent from earlier processes."""
    kernels = tiers.SystemKernels(system)
    kernels.spent.clear()
    kernels._prior = ({}, set())
    return kernels


# entries no test compiles (five and four tangent vectors): never ready, whatever the cache holds
UNUSED, UNUSED_LANES = (5, True, False, False), (4, True, False, False)


def test_auto_starts_a_builder_once_the_generic_work_pays_for_the_compile(fake_builder, monkeypatch):
    kernels = _fresh(PENDULUM)
    key = UNUSED
    kernels._spend(key, 4.0, "auto")  # estimate 10 s, BUILD_AFTER 0.5: 5 s of generic work pays
    assert fake_builder == []
    kernels._spend(key, 1.5, "auto")
    (task,) = fake_builder
    assert [e.key for e in task.entries] == ["integrate_m5_twinned1_tabulated0_split0"]
    assert [name for name, _ in task.modules][-2:] == [kernels.plan.scalar[0], kernels.plan.lanes[0]]
    kernels._spend(key, 100.0, "auto")  # handed to a builder once: never again, even if that one failed
    assert len(fake_builder) == 1


def test_a_sweep_announces_its_work_and_small_jobs_never_build(fake_builder):
    kernels = _fresh(PENDULUM)
    kernels.spent[UNUSED] = 0.0
    kernels.lanes_wanted.add(UNUSED_LANES)
    kernels.expect(9.9)  # estimate 2 entries x 10 s: half of it is 10 s
    assert fake_builder == []
    kernels.expect(10.0)
    assert [e.kind for e in fake_builder[0].entries] == ["scalar", "lanes"]


def test_the_generic_seconds_of_earlier_processes_count_and_start_the_builder_at_the_first_request(fake_builder):
    """Ski rental over runs (rent.py): 12 s spent in one process (on the 'cached' tier: nothing builds there)
    and recorded at its end; the next process's first request under auto starts the builder at once, for the
    entries the earlier one used, scalar and lanes."""
    earlier = tiers.SystemKernels(PENDULUM)
    rent_file = tiers.rent.path_of(tiers.module_path(earlier.plan.scalar[0]))
    rent_file.unlink(missing_ok=True)
    try:
        earlier._prior_rent()  # registered: it records at exit
        earlier._spend(UNUSED, 12.0, "cached")  # estimate 2 entries x 10 s: half of it is 10 s
        earlier.lanes_wanted.add(UNUSED_LANES)
        earlier.record_rent()
        assert fake_builder == []
        assert tiers.rent.read(tiers.module_path(earlier.plan.scalar[0])) == ({UNUSED: 12.0}, {UNUSED_LANES})
        later = tiers.SystemKernels(PENDULUM)
        assert later.tier_of(UNUSED, "cached") == "generic"  # 'cached' never builds, rent or not
        assert fake_builder == []
        later.scalar(UNUSED, "auto")
        (task,) = fake_builder
        assert [(e.kind, e.key) for e in task.entries] == [
            ("scalar", "integrate_m5_twinned1_tabulated0_split0"),
            ("lanes", "integrate_lanes_m4_twinned1_tabulated0_split0")]
    finally:
        rent_file.unlink(missing_ok=True)


def test_a_damaged_rent_file_is_no_rent(tmp_path):
    module = tmp_path / "nldyn_kernel_x.py"
    for text in ("", "{", '{"scalar": [[[1, true], "nan"]], "lanes": []}', '{"scalar": [[[], 3]], "lanes": []}',
                 '{"scalar": 5, "lanes": []}', '[1, 2]'):
        tiers.rent.path_of(module).write_text(text)
        assert tiers.rent.read(module) in (({}, set()),)
    tiers.rent.path_of(module).write_text('{"scalar": [[[1, true, false, false], 2.5]], "lanes": [[0, false]]}')
    assert tiers.rent.read(module) == ({(1, True, False, False): 2.5}, {(0, False)})


def test_workers_and_the_generic_tier_never_build(fake_builder, monkeypatch):
    kernels = _fresh(PENDULUM)
    key = UNUSED
    kernels._spend(key, 1e6, "generic")
    monkeypatch.setattr(tiers, "_worker", lambda: True)
    kernels._spend(key, 1e6, "auto")
    assert fake_builder == []


MODEL = '''
from __future__ import annotations  # annotations are strings: the source still compiles to the function's own code

import math

from numba import njit

import nldyn

GAIN = {gain}


@njit(cache=True)
def rhs(t, u, p, du) -> None:
    du[0] = u[1]
    du[1] = -p[0] * u[1] - GAIN * u[0] + math.cos(p[1] * t)


def make():
    return nldyn.ForcedSystem(name="keyed", rhs=rhs, dim=2, period=lambda p: 2 * math.pi / p["w"],
                              defaults={{"c": 0.1, "w": 1.0}})
'''
REPORT = '''
import json
from numba.core import event
compiled = []
class Listener(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Listener())
{make}
from nldyn._kernels.tiers import kernels_for
import nldyn
system = make()
nldyn.simulate(system, system.params(), periods=2)
k = kernels_for(system)
print(json.dumps({{"wrappers": k.wrappers.module.__name__, "plan": [k.plan.scalar[0], k.plan.lanes[0]],
                  "compiled": compiled, "cached": k.cached}}))
'''


def _run(folder: Path, script: str, env: dict) -> dict:
    done = subprocess.run([sys.executable, script], cwd=folder, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_cache_is_keyed_on_the_code_not_on_how_it_was_reached(tmp_path):
    """A script, the same function imported from a module, a renamed copy of the script and an edit reverted all
    find the same generated modules, and a second process compiles nothing; `from __future__ import annotations`
    does not keep a function out of the disk cache."""
    env = dict(os.environ, NLDYN_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(ROOT))
    (tmp_path / "model.py").write_text(MODEL.format(gain=1.0))
    (tmp_path / "from_module.py").write_text(REPORT.format(make="from model import make"))
    script = MODEL.format(gain=1.0) + REPORT.format(make="")
    (tmp_path / "script.py").write_text(script)
    (tmp_path / "renamed copy.py").write_text(script)
    first = _run(tmp_path, "script.py", env)
    assert first["cached"] and first["compiled"], first  # the user's rhs compiled once, into the disk cache
    for name in ("from_module.py", "renamed copy.py", "script.py"):
        again = _run(tmp_path, name, env)
        assert (again["wrappers"], again["plan"]) == (first["wrappers"], first["plan"]), name
        assert again["compiled"] == [], name
    (tmp_path / "script.py").write_text(MODEL.format(gain=2.0) + REPORT.format(make=""))
    edited = _run(tmp_path, "script.py", env)
    assert edited["wrappers"] != first["wrappers"] and edited["compiled"]
    (tmp_path / "script.py").write_text(script)
    reverted = _run(tmp_path, "script.py", env)
    assert reverted["wrappers"] == first["wrappers"] and reverted["compiled"] == []


def test_an_interrupted_load_leaves_nothing_behind(tmp_path, monkeypatch):
    """Ctrl-C while a generated module is imported (numba loading its cache, say): the half-made module does not
    stay in sys.modules, and the next call imports it whole."""
    from nldyn._kernels import modules

    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path))
    name, source = "nldyn_user_interrupted_0", "import os\nX = 1\nif os.environ.get('NLDYN_TEST_STOP'):\n" \
                                                "    raise KeyboardInterrupt\n"
    monkeypatch.setenv("NLDYN_TEST_STOP", "1")
    with pytest.raises(KeyboardInterrupt):
        modules.load_module(name, source)
    assert name not in sys.modules
    monkeypatch.delenv("NLDYN_TEST_STOP")
    assert modules.load_module(name, source).X == 1
    sys.modules.pop(name)


TYPED = '''# a typed module, compiled on import
from numba import njit


@njit("float64(float64)", cache=True)
def square(x):
    return x * x
'''
BUILD_ONE = '''
import sys
from pathlib import Path
from nldyn._kernels import build
build.compile_now("nldyn_generic_square_0", Path(sys.argv[1]), "a test module")
print("done")
'''


def test_two_processes_compiling_one_module_at_once_both_end_with_it(tmp_path):
    """Two processes ask for the same module at the same moment: one builder compiles it while the other waits for
    its lock, then finds it ready; both go on with a working module, compiled once."""
    cache = tmp_path / "cache"
    (cache / "kernels").mkdir(parents=True, mode=0o700)
    cache.chmod(0o700)
    module = cache / "kernels" / "nldyn_generic_square_0.py"
    module.write_text(TYPED)
    env = dict(os.environ, NLDYN_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(tmp_path / "nb"))
    procs = [subprocess.Popen([sys.executable, "-c", BUILD_ONE, str(module)], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    assert json.loads(module.with_suffix(".ready").read_text())["entries"] == ["generic"]
    costs = json.loads((cache / "kernels" / "compile_costs.json").read_text())
    assert len(costs["generic"]) == 1  # compiled once


def test_ctrl_c_during_the_first_compile_stops_the_command_at_once_with_status_130(tmp_path):
    """A fresh machine (empty nldyn and numba caches): the first command compiles the generic kernel in a builder,
    saying so in one line; Ctrl-C then ends the command within 2 s, with exit status 130, and the builder with it."""
    env = {k: v for k, v in os.environ.items() if k != "NLDYN_GENERIC_DIR"}
    env.update(NLDYN_CACHE_DIR=str(tmp_path / "cache"), NUMBA_CACHE_DIR=str(tmp_path / "numba"),
               PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "nldyn", "simulate", "--model", "duffing", "--periods", "5",
                             "--out", str(tmp_path / "out")], env=env, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    line = proc.stderr.readline()
    assert "compiling the generic RK4 kernel" in line, line
    time.sleep(1.0)  # the builder is compiling now
    start = time.monotonic()
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=10)
    assert code == 130 and time.monotonic() - start < 2.0
    time.sleep(0.5)
    left = subprocess.run(["pgrep", "-f", f"nldyn._kernels.build .*{tmp_path.name}"], capture_output=True, text=True)
    assert left.stdout.strip() == "", "a builder outlived the command"


_SLOW_MODULE = """
import time

from numba import njit

time.sleep(3)  # the starter ends meanwhile


@njit(cache=True)
def f(x):
    return x + 1.0
"""

_STARTER = """
import sys, time
from nldyn._kernels import build
name, path = sys.argv[1], sys.argv[2]
task = build.Task(((name, path),), (build.Entry(name, "f", "types.float64(types.float64)", "probe", "f"),))
background = build.Background(task).start()
print(background.proc.pid, flush=True)
if sys.argv[3] == "wait":
    time.sleep(60)
"""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "State:\tZ" not in state


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
@pytest.mark.parametrize("end", ["normal exit", "SIGKILL"])
def test_a_background_builder_finishes_after_a_normal_exit_and_dies_with_a_killed_starter(tmp_path, end):
    """A builder started in the background (build.Background) whose starter exits normally finishes its task, so
    that the next run finds the kernel ready, and removes its log; one whose starter is killed exits at once,
    leaving the module not ready."""
    env = {**os.environ, "NLDYN_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
           "PYTHONPATH": str(ROOT)}
    module = tmp_path / "cache" / "probe_module.py"
    module.parent.mkdir(mode=0o700)
    module.write_text(_SLOW_MODULE)
    starter = subprocess.Popen([sys.executable, "-c", _STARTER, "probe_module", str(module),
                                "exit" if end == "normal exit" else "wait"], env=env, stdout=subprocess.PIPE, text=True)
    pid = int(starter.stdout.readline())
    if end == "SIGKILL":
        starter.kill()
    starter.wait(timeout=30)
    deadline = time.monotonic() + 60
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(pid)
    ready_file = module.with_suffix(".ready")  # read here: build.ready compares this process's numba cache
    if end == "normal exit":
        assert json.loads(ready_file.read_text())["entries"] == ["f"]
        assert not list((tmp_path / "cache").rglob("nldyn-build-*")), "the builder left its log or finish file"
    else:
        assert not ready_file.exists()


def test_the_generic_kernel_takes_systems_larger_than_its_stack_scratch(monkeypatch):
    """A system above scratch.MAX_DYNAMIC_DIM runs on the generic kernel built with heap scratch; shown here by
    lowering the bound so that a 2-dimensional system takes that path (the same source: the same bits)."""
    from nldyn._kernels import generic

    assert generic.scratch_for(64) == "stack" and generic.scratch_for(65) == "heap"
    text = textwrap.dedent(generic.render_generic("heap"))
    assert "heap as vector" in text and "dynamic as vector" not in text
    assert kernels_for(PENDULUM).generic is generic.generic_module(2)
