"""User systems that just work: a system written in a script (lambdas, numba functions of ``__main__``) runs on
worker processes, compiles only its small wrappers for the generic kernel (about a second, quietly) and loads them
from the disk cache in every later process; a model of the user's own module works in the CLI as
``--model module:factory``."""

import json
import math
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numba import float64, njit
from numpy import cos

import nldyn
from nldyn._kernels.tiers import memory_notice
from nldyn._kernels.user_source import Unsupported, user_module
from nldyn.cli import main

ROOT = Path(nldyn.__file__).resolve().parents[1]

# an analysis in an importable module (protocol rule 7); the system itself lives in the script's __main__
ANALYSIS = '''
import dataclasses
import numpy as np
import nldyn
from nldyn import PointResult


@dataclasses.dataclass(frozen=True)
class Amplitude(PointResult):
    peak_to_peak: float
    final_state: np.ndarray


def amplitude(system, params, *, settings) -> Amplitude:
    traj = nldyn.simulate(system, params, settings=settings.replace(transient="auto"))
    x = traj.u[traj.t >= traj.t[-1] / 2, 0]
    return Amplitude(float(x.max() - x.min()), traj.final_state)
'''

# the linear oscillator x'' + 2 zeta omega_n x' + omega_n^2 x = F cos(omega t) as a user writes it in a script:
# a numba helper and a constant in __main__, lambdas for every Python-side function, switches with a lambda
SCRIPT = '''
import json, math, sys, time
t_start = time.perf_counter()
from numba.core import event

compiled = []


class Listener(event.Listener):  # numba announces every compilation its disk cache could not serve
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].__qualname__)

    def on_end(self, ev):
        pass


event.register("numba:compile", Listener())
import numpy as np
from numba import njit
import nldyn
from amp import amplitude

TWO = 2.0


@njit
def damping(p, v):
    return TWO * p[0] * p[1] * v


@njit
def rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = -damping(p, u[1]) - p[1] ** 2 * u[0] + p[2] * math.cos(p[3] * t)


@njit
def side(u, p, g):
    g[0] = u[0]


system = nldyn.ForcedSystem(
    name="script-oscillator", rhs=rhs, dim=2, defaults={"zeta": 0.2, "omega_n": 1.0, "F": 1.0, "omega": 0.9},
    period=lambda p: 2 * math.pi / p["omega"], natural_period=lambda p: 2 * math.pi / p["omega_n"],
    decay_time=lambda p: 1 / (p["zeta"] * p["omega_n"]), prepare=lambda v: v,
    switches=nldyn.Switches(side, 1, {0: "left", 1: "right"}, describe=lambda f: {"right": f.get("right", 0.0)}))
FAST = nldyn.DEFAULT_NUMERICS.replace(steps_per_section=64, transient_max_periods=200)


def spawned(system, params, settings):
    return repr(amplitude(system, params, settings=settings).peak_to_peak), compiled

if __name__ == "__main__":
    run = dict(analyse=amplitude, periods=60, numerics=FAST, progress=False)
    one = nldyn.sweep(system, "omega", [0.5, 0.9, 1.3], workers=1, **run)
    first = time.perf_counter() - t_start
    two = nldyn.sweep(system, "omega", [0.5, 0.9, 1.3], workers=2, **run)
    out = {"first_result_s": first, "same_with_workers": bool(one.to_frame().equals(two.to_frame())),
           "ranges": [repr(r.peak_to_peak) for r in one.results], "compiled": compiled}
    if "--spawn" in sys.argv:  # a fresh worker process: the system by value, its kernels from the disk cache
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        settings = nldyn.RunSettings(periods=60, numerics=FAST)
        with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
            far = pool.submit(spawned, system, system.params(omega=0.9), settings).result()
        out["spawned"], out["spawned_compiled"] = far
    print(json.dumps(out))
'''


def _env(**extra) -> dict:
    env = dict(os.environ, **extra)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env.pop("NLDYN_COMPILE_NOTICE", None)
    return env


@pytest.fixture(scope="module")
def script_runs(tmp_path_factory):
    """The script run twice in new processes with a cache folder of its own."""
    folder = tmp_path_factory.mktemp("script")
    (folder / "amp.py").write_text(ANALYSIS)
    (folder / "script.py").write_text(SCRIPT)
    env = _env(NLDYN_CACHE_DIR=str(folder / "cache"))
    runs = []
    for args in ([], ["--spawn"]):
        done = subprocess.run([sys.executable, "script.py", *args], cwd=folder, env=env, capture_output=True,
                              text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        runs.append((json.loads(done.stdout.strip().splitlines()[-1]), done.stderr))
    return folder / "cache" / "kernels", runs


def test_a_script_system_compiles_its_wrappers_once_quietly_then_loads_from_the_disk_cache(script_runs):
    kernels, ((first, first_err), (second, second_err)) = script_runs
    # first run: the system's C wrappers (rhs, its central-difference jac, the switch) and the user's functions
    # compile in about a second, on the generic kernel compiled once for the machine (no line: no wait)
    assert "compiling" not in first_err, first_err
    assert {"rhs", "damping", "side"} <= set(first["compiled"])  # (numba announces no cfunc compile)
    assert not any("integrate" in name for name in first["compiled"])  # no kernel entry compiled in the process
    # second run, and its spawned worker: everything from the disk cache
    assert second["compiled"] == [] and second["spawned_compiled"] == [] and "compiling" not in second_err
    assert len(list(kernels.glob("nldyn_wrap_script_oscillator_*.py"))) == 1
    # the user's numba functions (rhs with its helper and constant; the switch) live in generated modules
    (rhs_module,) = kernels.glob("nldyn_user_rhs_*.py")
    assert "TWO = 2.0" in rhs_module.read_text() and "def damping(p, v):" in rhs_module.read_text()
    assert len(list(kernels.glob("nldyn_user_side_*.py"))) == 1


def test_a_script_system_gives_the_same_numbers_on_workers_in_later_runs_and_against_the_closed_form(script_runs):
    _, ((first, _), (second, _)) = script_runs
    assert first["same_with_workers"] and second["same_with_workers"]  # to_frame() of workers=2 == workers=1
    assert first["ranges"] == second["ranges"]  # to the bit (repr), compiled then loaded from the cache
    assert second["spawned"] == second["ranges"][1]
    for omega, text in zip([0.5, 0.9, 1.3], first["ranges"]):
        # steady-state range 2 F / sqrt((wn^2 - w^2)^2 + (2 zeta wn w)^2) (Rao, Mechanical Vibrations, eq. 3.29);
        # 1e-3 relative: the maximum of 64 samples per period misses the peak by up to 1 - cos(pi / 64)
        expected = 2.0 / math.hypot(1.0 - omega**2, 2 * 0.2 * omega)
        assert float(text) == pytest.approx(expected, rel=1e-3)


# --- what goes into a generated module, and what is refused (no compilation: fast) ----------------------
SCALE = 3.0
TABLE = np.ones(3)


@njit
def _reads_a_constant(t, u, p, du):
    du[0] = SCALE * u[0] + math.cos(t)


@njit
def _reads_an_array(t, u, p, du):
    du[0] = TABLE[0] * u[0]


@njit
def _names_numba_and_numpy_objects(t, u, p, du):
    buf = np.zeros(1, float64)
    buf[0] = cos(u[0])
    du[0] = buf[0]


def _closure(k):
    @njit
    def inner(t, u, p, du):
        du[0] = k * u[0]

    return inner


def test_generated_modules_freeze_constants_and_closures_and_are_named_by_their_content():
    made = user_module(_reads_a_constant)
    assert "SCALE = 3.0" in made.source and "import math as math" in made.source
    assert made.name.startswith("nldyn_user__reads_a_constant_") and made.function == "_reads_a_constant"
    three, four = user_module(_closure(3.0)), user_module(_closure(4.0))
    assert "k = 3.0" in three.source and "k = 4.0" in four.source and three.name != four.name
    assert user_module(_closure(3.0)).name == three.name  # the same content, the same module
    imported = user_module(_names_numba_and_numpy_objects).source
    assert "from numba import float64 as float64" in imported and "from numpy import cos as cos" in imported


def test_functions_that_cannot_be_written_out_are_refused_with_the_reason_the_notice_gives():
    with pytest.raises(Unsupported, match="reads the global 'TABLE', a ndarray"):
        user_module(_reads_an_array)
    with pytest.raises(Unsupported, match="lambda"):
        user_module(njit(lambda t, u, p, du: None))
    text = memory_notice("mine", "'f' reads the global 'TABLE', a ndarray")
    assert text.startswith("compiling the fast kernels of 'mine' in memory, once per process")
    assert text.endswith("not cached on disk: 'f' reads the global 'TABLE', a ndarray)")


def test_kernels_bind_closures_through_a_generated_module_and_refused_functions_in_memory(tmp_path, monkeypatch):
    from nldyn._kernels.tiers import kernels_for

    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path))
    period = {"period": lambda p: 2 * math.pi}
    on_disk = kernels_for(nldyn.ForcedSystem(name="closure", rhs=_closure(5.0), dim=1, defaults={}, **period))
    module = tmp_path / "kernels" / f"{on_disk.plan.scalar[0]}.py"
    assert on_disk.cached and module.exists()
    (user,) = (tmp_path / "kernels").glob("nldyn_user_inner_*.py")
    assert f"from {user.stem} import inner as RHS" in module.read_text()
    table = np.ones(3)

    @njit
    def over_an_array(t, u, p, du):
        du[0] = table[0] * u[0]

    in_memory = kernels_for(nldyn.ForcedSystem(name="array", rhs=over_an_array, dim=1, defaults={}, **period))
    assert not in_memory.cached and in_memory.plan is None  # its wrappers compiled in memory, for the generic kernel
    assert in_memory.resolved.reason == ("'over_an_array' closes over 'table', a ndarray: allowed are numbers, "
                                         "strings, tuples of them, modules, numba functions and objects importable "
                                         "by name")


@pytest.mark.parametrize("cell_name", ["<ipython-input-3-0123>", "/tmp/ipykernel_1/2345.py"])
def test_a_notebook_cells_function_is_written_out_from_the_source_ipython_registers(cell_name, monkeypatch):
    import linecache

    cell = "import math\nfrom numba import njit\nK = 2.0\n\n@njit\ndef rhs(t, u, p, du):\n    du[0] = K * math.cos(t)\n"
    monkeypatch.setitem(linecache.cache, cell_name, (len(cell), None, cell.splitlines(True), cell_name))
    namespace = {"__name__": "__main__"}
    exec(compile(cell, cell_name, "exec"), namespace)
    made = user_module(namespace["rhs"])
    assert "K = 2.0" in made.source and "du[0] = K * math.cos(t)" in made.source


def test_a_source_edited_after_import_is_refused(tmp_path, monkeypatch):
    (tmp_path / "edited_mod.py").write_text("from numba import njit\n\n\n@njit\ndef f(t, u, p, du):\n"
                                            "    du[0] = 2.0 * u[0]\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import edited_mod

    assert "2.0 * u[0]" in user_module(edited_mod.f).source
    (tmp_path / "edited_mod.py").write_text("from numba import njit\n\n\n@njit\ndef f(t, u, p, du):\n"
                                            "    du[0] = 3.0 * u[0]\n")
    with pytest.raises(Unsupported, match="is not the code it runs"):
        user_module(edited_mod.f)
    sys.modules.pop("edited_mod")


def test_lambdas_travel_by_value_and_importable_functions_by_name():
    from nldyn.models import duffing

    mine = nldyn.ForcedSystem(name="lambdas", rhs=_reads_a_constant, dim=1, defaults={"w": 2.0},
                              period=lambda p: 2 * math.pi / p["w"], prepare=lambda v: np.append(v, 2 * v[0]))
    back = pickle.loads(pickle.dumps(mine))
    assert back.full_period(back.params(w=4.0)) == math.pi / 2 and back.params().kernel.tolist() == [2.0, 4.0]
    shipped = pickle.dumps(duffing())
    assert b"nldyn.models.duffing" in shipped and b"co_code" not in shipped  # by name: no code inside


# --- the command line: --model module:factory -------------------------------------------------------------
MODELS = '''
import dataclasses, math
from nldyn.models import duffing

NOT_CALLABLE = 3


def make():
    return dataclasses.replace(duffing(), period=lambda p: 2 * math.pi / p["omega"], description="mine")


def broken():
    raise RuntimeError("no such gear")


def not_a_system():
    return 42


SYSTEM = make()  # a ForcedSystem defined in the module: --model my_models:SYSTEM takes it as it is
'''


@pytest.fixture
def models_dir(tmp_path, monkeypatch):
    (tmp_path / "my_models.py").write_text(MODELS)
    (tmp_path / "raises_on_import.py").write_text("1 / 0\n")
    # a module called like a registry model, and one like a plain name: neither may ever be imported
    for name in ("duffing", "plainname"):
        (tmp_path / f"{name}.py").write_text(f"open({str(tmp_path / (name + '.imported'))!r}, 'w').close()\n"
                                             "def make():\n    raise SystemExit('imported')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    for name in ("my_models", "raises_on_import", "duffing", "plainname"):
        sys.modules.pop(name, None)


def test_cli_runs_a_three_point_sweep_of_a_model_from_the_users_module(models_dir, tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "nldyn", "sweep", "--model", "my_models:make", "--param", "omega",
                           "--range", "1:1.2:3", "--numerics", "measure_periods=30", "--workers", "1", "--no-plots",
                           "--out", str(out)], env=_env(PYTHONPATH=str(models_dir)), capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert "duffing: 3 rows" in done.stdout
    assert len((out / "sweep.csv").read_text().strip().splitlines()) == 4  # header + 3 points


@pytest.mark.parametrize("name, fragment", [
    ("no_such_module_here:make", "no module named 'no_such_module_here'"),
    ("my_models:absent", "module 'my_models' has no attribute 'absent'"),
    ("my_models:NOT_CALLABLE", "NOT_CALLABLE is a int; allowed: an nldyn.ForcedSystem, or a function"),
    ("my_models:broken", "broken() raised RuntimeError: no such gear"),
    ("my_models:not_a_system", "not_a_system() returned a int; allowed: an nldyn.ForcedSystem"),
    ("raises_on_import:make", "importing 'raises_on_import' raised ZeroDivisionError: division by zero"),
    ("my models:make", "expected a shipped model's name or MODULE:NAME"),
    ("plainname", "unknown model 'plainname'; allowed: curve-face-gear"),  # a plain name is looked up, never imported
    ("duffing:make", "model 'duffing' has no presets"),  # a registry name before the colon: the registry
])
def test_cli_model_errors_are_one_line(models_dir, name, fragment, capsys):
    assert main(["params", "--model", name]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nldyn: error: ")
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err
    assert not list(models_dir.glob("*.imported"))


def test_cli_model_registry_presets_and_factories_both_resolve(models_dir, capsys):
    assert main(["params", "--model", "curve-face-gear:paper"]) == 0
    assert "curve-face-gear" in capsys.readouterr().out
    assert main(["params", "--model", "my_models:make"]) == 0
    assert capsys.readouterr().out.startswith("duffing: mine")
    assert main(["params", "--model", "my_models:SYSTEM"]) == 0  # an object, not only a factory
    assert capsys.readouterr().out.startswith("duffing: mine")
    assert not list(models_dir.glob("*.imported"))


def test_the_readmes_own_systems_run_as_written(tmp_path):
    """The README's "Your own system" blocks (and its map), run as one script: rhs reads the parameters through the
    positions that ForcedSystem.index gives (users had only p[0] ... p[8] against period()'s names), and the dead zone,
    with its switches declared, keeps RK4's order (within 0.3 of 4) and is told nothing about a kink."""
    import re

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()  # the clone's (nldyn may be installed)
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    first = next(b for b in blocks if 'name="my-duffing"' in b)
    gap = next(b for b in blocks if 'name="my-dead-zone"' in b)
    mapped = next(b for b in blocks if '"my-henon"' in b)
    script = tmp_path / "mine.py"
    script.write_text(first + "\nprint(C, F, W, traj.final_state.shape)\n" + gap
                      + "\nprint(round(c.verification.step_order, 1), sorted(c.region_fractions))\n" + mapped
                      + "\nprint(round(spectrum.total, 9), round(spectrum.exponents[0], 2))\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=_env(), timeout=300)
    assert done.returncode == 0, done.stderr
    mine, dead_zone, henon = done.stdout.splitlines()[:3]
    assert henon.split() == [str(round(math.log(0.3), 9)), "0.42"]  # det J = -b; Sprott (2003): 0.41922
    assert mine.split()[:3] == ["0", "1", "2"]
    order, regions = dead_zone.split(maxsplit=1)
    assert abs(float(order) - 4.0) <= 0.3 and "gap" in regions, done.stdout
    assert "RK4 converges at order" not in done.stderr
