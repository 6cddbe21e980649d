"""Shipped models compile once per machine: a second Python process loads the kernel from numba's cache; the
kernels folder is pruned beyond its size cap, oldest first."""

import importlib
import json
import os
import subprocess
import sys
import textwrap

import pytest

PROBE = """
import json, sys, time
from numba.core import event
compiled = []
class Listener(event.Listener):
    def on_start(self, ev):
        compiled.append(getattr(ev.data.get("dispatcher"), "__qualname__", "?"))
    def on_end(self, ev):
        pass
event.register("numba:compile", Listener())
t = time.perf_counter()
import nldyn
from nldyn.models import spur_gear
from nldyn._kernels.tiers import kernels_for
s = spur_gear()
nldyn.classify(s, s.params(Omega=0.7), transient=2, periods=4)
print(json.dumps({"compiled": compiled, "cached": kernels_for(s).cached, "seconds": time.perf_counter() - t}))
"""


def _probe():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_second_process_hits_the_cache():
    # the generic kernel, the system's wrappers and the analysers' compiled helpers all come from the disk cache:
    # numba announces every compilation its cache could not serve, and a second process hears none
    _probe()  # compiles what this machine has not yet
    warm = _probe()
    assert warm["cached"] and warm["compiled"] == []


def test_cache_command_reports_and_clears(tmp_path, monkeypatch, capsys):
    from nldyn.cli import main

    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path))
    (tmp_path / "kernels" / "__pycache__").mkdir(parents=True)
    (tmp_path / "kernels" / "nldyn_kernel_x_0123.py").write_text("# generated")
    (tmp_path / "kernels" / "__pycache__" / "nldyn_kernel_x_0123.integrate-1.py311.nbi").write_bytes(b"0" * 1000)
    assert main(["cache"]) == 0
    assert "1 kernel; 2 files" in capsys.readouterr().out
    assert main(["cache", "--clear"]) == 0
    assert not (tmp_path / "kernels").exists()


def _module(folder, name, size, used):
    """A fake generated module of ``size`` bytes (source + one numba cache file), last used at ``used``."""
    (folder / "__pycache__").mkdir(parents=True, exist_ok=True)
    source = folder / f"{name}.py"
    source.write_text("#")
    (folder / "__pycache__" / f"{name}.integrate_entry-1.py311.nbi").write_bytes(b"0" * (size - 1))
    os.utime(source, (used, 1_000_000))
    return source


def test_pruning_deletes_the_modules_used_longest_ago_until_the_cap_holds(tmp_path, monkeypatch):
    import types

    from nldyn._kernels.cache_folder import modules, prune

    folder = tmp_path / "kernels"
    for i, name in enumerate(["nldyn_kernel_a_1", "nldyn_user_rhs_2", "nldyn_kernel_b_3", "nldyn_kernel_c_4"]):
        _module(folder, name, 1000, used=2_000_000 + i)  # a is the oldest, c the newest
    (folder / "compile_costs.json").write_text("{}")  # not a module: never pruned
    monkeypatch.setitem(sys.modules, "nldyn_kernel_a_1", types.ModuleType("nldyn_kernel_a_1"))  # in use here
    assert prune(folder, cap=2500) == ["nldyn_user_rhs_2", "nldyn_kernel_b_3"]
    assert sorted(modules(folder)) == ["nldyn_kernel_a_1", "nldyn_kernel_c_4"]
    assert (folder / "compile_costs.json").exists()
    assert os.stat(folder / "nldyn_kernel_c_4.py").st_mtime == 1_000_000  # numba's stamp of the source is kept
    assert prune(folder, cap=0) == ["nldyn_kernel_c_4"]  # a module in use survives even a cap of 0
    assert sorted(modules(folder)) == ["nldyn_kernel_a_1"]


def test_loading_marks_a_module_used_without_touching_its_modification_time(tmp_path):
    from nldyn._kernels.cache_folder import touch

    source = _module(tmp_path, "nldyn_kernel_x_1", 10, used=2_000_000)
    touch(source)
    assert os.stat(source).st_atime > 2_000_000 and os.stat(source).st_mtime == 1_000_000


def test_a_new_module_prunes_the_folder_to_the_cap_from_the_environment(tmp_path, monkeypatch):
    from nldyn import InputError
    from nldyn._kernels.cache_folder import cap_bytes
    from nldyn._kernels.modules import load_module

    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path))
    stale = _module(tmp_path / "kernels", "nldyn_kernel_stale_0", 5000, used=2_000_000)
    monkeypatch.setenv("NLDYN_CACHE_MAX_MB", "0.001")  # 1000 bytes
    assert cap_bytes() == 1000
    load_module("nldyn_user_tiny_0", "X = 1\n")
    assert not stale.exists() and (tmp_path / "kernels" / "nldyn_user_tiny_0.py").exists()
    sys.modules.pop("nldyn_user_tiny_0")
    monkeypatch.setenv("NLDYN_CACHE_MAX_MB", "lots")
    with pytest.raises(InputError, match="NLDYN_CACHE_MAX_MB = 'lots'; allowed: a size in MB >= 0"):
        cap_bytes()


def test_the_kernel_cache_is_private_and_an_open_one_is_refused(tmp_path, monkeypatch):
    """The cache folder holds code nldyn imports (and numba's index files, which it unpickles),
    so anyone who can write it can run code as the user. A new cache folder is created 0700; one that group or
    others may write is refused with an InputError naming it and the fix."""
    import stat

    from nldyn import InputError
    from nldyn._kernels.cache_folder import trusted_kernels_dir

    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path / "fresh"))
    folder = trusted_kernels_dir()
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700 and stat.S_IMODE(folder.parent.stat().st_mode) == 0o700
    folder.chmod(0o777)
    with pytest.raises(InputError, match=r"kernel cache folder .* can be written by group or others: its files are "
                                         r"code nldyn imports"):
        trusted_kernels_dir()


def test_nldyn_cache_lists_each_system_with_its_versions(tmp_path, monkeypatch, capsys):
    """`nldyn cache` shows one line per system, with how many versions of its
    kernel module are kept and their size, so a user sees what the cache holds."""
    from nldyn.cli import main

    folder = tmp_path / "c" / "kernels"
    folder.mkdir(parents=True)
    for name, size in (("nldyn_kernel_curve_face_gear_0123456789abcdef", 1000),
                       ("nldyn_kernel_curve_face_gear_fedcba9876543210", 3000),
                       ("nldyn_kernel_duffing_00000000aaaaaaaa", 500), ("nldyn_user_rhs_1111111122222222", 200)):
        (folder / f"{name}.py").write_bytes(b"#" * size)
    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path / "c"))
    assert main(["cache"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "3 kernel, 1 script function; 4 files" in out[0]
    rows = {line.split()[0]: line for line in out[1:]}
    assert set(rows) == {"curve_face_gear", "duffing", "rhs"}
    assert "2 version(s)" in rows["curve_face_gear"] and "0.00 MB" in rows["curve_face_gear"]
    assert "script function" in rows["rhs"] and "1 version(s)" in rows["duffing"]


def _write_package(root, files):
    for name, text in files.items():
        (root / name).write_text(textwrap.dedent(text))


def test_an_edit_of_one_model_file_changes_only_the_digests_of_the_systems_using_it(tmp_path, monkeypatch):
    """The kernel digest covers the files a system's functions come from (and the numba
    functions they call, and the constants they freeze), not every file of their folder: an edit of one model
    recompiled every model."""
    from nldyn._kernels.header import functions_of
    from nldyn._kernels.modules import digest
    from nldyn._kernels.provenance import provenance
    from nldyn.models import curve_face_gear, duffing

    pkg = tmp_path / "digestpkg"
    pkg.mkdir()
    _write_package(pkg, {
        "__init__.py": "",
        "helpers.py": """
            from numba import njit
            K = 2.0

            @njit
            def spring(x):
                return K * x
            """,
        "a.py": """
            from numba import njit
            from .helpers import spring
            GAIN = 3.0

            @njit
            def rhs(t, u, p, du):
                du[0] = u[1]
                du[1] = -GAIN * spring(u[0])
            """,
        "b.py": """
            from numba import njit

            @njit
            def rhs(t, u, p, du):
                du[0] = u[1]
                du[1] = -u[0]
            """,
    })
    monkeypatch.syspath_prepend(str(tmp_path))
    a = importlib.import_module("digestpkg.a")
    b = importlib.import_module("digestpkg.b")

    def digests():
        return digest("source", [a.rhs]), digest("source", [b.rhs])

    first = digests()
    assert set(provenance([a.rhs]).files) == {"digestpkg.a", "digestpkg.helpers"}
    assert set(provenance([b.rhs]).files) == {"digestpkg.b"}
    (pkg / "b.py").write_text((pkg / "b.py").read_text() + "# an edit\n")
    after_b = digests()
    assert after_b[0] == first[0] and after_b[1] != first[1]
    (pkg / "helpers.py").write_text((pkg / "helpers.py").read_text() + "# an edit\n")  # a calls into it
    after_helpers = digests()
    assert after_helpers[0] != after_b[0] and after_helpers[1] == after_b[1]
    monkeypatch.setattr(a, "GAIN", 4.0)  # a frozen constant set at run time, no file changed
    assert digests()[0] != after_helpers[0]

    gear, duff = (set(provenance(functions_of(s).values()).files) for s in (curve_face_gear(), duffing()))
    assert duff == {"nldyn.models.duffing"}
    assert {"nldyn.models.curve_face_gear", "nldyn.models.curve_face_equations"} <= gear
    assert "nldyn.models.duffing" not in gear


HOLDER = """
import fcntl, os, sys
fd = os.open(sys.argv[1], os.O_RDONLY)
fcntl.flock(fd, fcntl.LOCK_SH)
print("held", flush=True)
sys.stdin.read()
"""


def test_a_new_version_prunes_the_stale_versions_of_the_same_system_but_not_one_a_process_holds(tmp_path,
                                                                                              monkeypatch):
    """Writing a new version of a system's module deletes its older versions (the same variant line) beyond the
    KEEP_VERSIONS used last (so that an edit reverted finds its kernels again), never another system's, and never
    one that a live process still has loaded (it holds a shared lock on the file for as long as it runs)."""
    from nldyn._kernels.cache_folder import KEEP_VERSIONS, VARIANT, modules
    from nldyn._kernels.modules import load_module

    assert KEEP_VERSIONS == 3
    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path))
    folder = tmp_path / "kernels"
    for i, (name, variant) in enumerate((("nldyn_user_f_0", "same"), ("nldyn_user_f_1", "same"),
                                         ("nldyn_user_f_2", "same"), ("nldyn_user_f_3", "same"),
                                         ("nldyn_user_f_4", "same"), ("nldyn_user_g_1", "other"),
                                         ("nldyn_kernel_f_1", "same"))):  # a kernel module is no version of a user's
        _module(folder, name, 100, used=2_000_000 + i)  # f_0 used longest ago
        (folder / f"{name}.py").write_text(f"{VARIANT}{variant}\n")
        os.utime(folder / f"{name}.py", (2_000_000 + i, 1_000_000))
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder / "nldyn_user_f_0.py")],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        load_module("nldyn_user_f_5", f"{VARIANT}same\nX = 5\n")
        # kept: f_2, f_3, f_4 (used last) and f_0 (held); f_1 goes
        assert sorted(modules(folder)) == ["nldyn_kernel_f_1", "nldyn_user_f_0", "nldyn_user_f_2", "nldyn_user_f_3",
                                           "nldyn_user_f_4", "nldyn_user_f_5", "nldyn_user_g_1"]
    finally:
        holder.communicate("")
    load_module("nldyn_user_f_6", f"{VARIANT}same\nX = 6\n")  # f_5 is held by this process
    assert sorted(modules(folder)) == ["nldyn_kernel_f_1", "nldyn_user_f_3", "nldyn_user_f_4", "nldyn_user_f_5",
                                       "nldyn_user_f_6", "nldyn_user_g_1"]
    for name in ("nldyn_user_f_5", "nldyn_user_f_6"):
        sys.modules.pop(name)


# -- numba's files are checked before they are trusted, and a damaged or full cache never costs the run

USER_SYSTEM = """
import json, sys
import numpy as np
from numba import njit
import nldyn
from nldyn._kernels.numba_cache import cache_path
from nldyn._kernels.tiers import kernels_for

@njit(cache=True)
def rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = -p[0] * u[1] - u[0] + p[1] * np.cos(p[2] * t)

system = nldyn.ForcedSystem(name="cache-attack-oscillator", rhs=rhs, dim=2, period=lambda p: 2 * np.pi / p["w"],
                            defaults={"c": 0.1, "F": 1.0, "w": 1.3})
c = nldyn.classify(system, {}, transient=2, periods=4)
wrappers = kernels_for(system).wrappers.module.__file__
print(json.dumps({"label": c.label, "wrappers": wrappers, "numba": str(cache_path(wrappers))}))
"""


def _run_user_system(tmp_path, env=None, umask=None):
    """Run USER_SYSTEM from a file (numba caches only functions with a file) in a fresh process; the suite's
    generic kernel and numba cache are shared, the nldyn cache is ``tmp_path / 'cache'``."""
    script = tmp_path / "user_system.py"
    script.write_text(USER_SYSTEM)
    env = {**os.environ, "NLDYN_CACHE_DIR": str(tmp_path / "cache"), **(env or {})}
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env,
                          preexec_fn=None if umask is None else (lambda: os.umask(umask)))
    out = json.loads(done.stdout.strip().splitlines()[-1]) if done.returncode == 0 else None
    return done, out


def _numba_files(out):
    from pathlib import Path

    stem = Path(out["wrappers"]).stem + "."
    return sorted(p for p in Path(out["numba"]).iterdir() if p.name.startswith(stem))


@pytest.mark.parametrize("damage", ["random index", "empty index", "random data", "overflowing index"])
def test_a_damaged_numba_cache_file_is_removed_and_the_run_completes(tmp_path, damage):
    """The attack: random bytes in an *.nbi gave UnpicklingError on every later run; an empty one EOFError
    ("please report it"); random *.nbc "unpickling stack underflow". Now the damaged file is removed, the kernel
    compiles again with one notice naming the cache and nldyn cache --clear, and the next run is clean."""
    first, out = _run_user_system(tmp_path)
    assert first.returncode == 0, first.stderr
    files = _numba_files(out)
    index = [p for p in files if p.suffix == ".nbi"]
    data = [p for p in files if p.suffix == ".nbc"]
    assert index and data
    target = {"random index": index, "empty index": index, "random data": data, "overflowing index": index}[damage]
    # "overflowing index": a pickle length of 2^64 - 1 bytes, OverflowError when read (random bytes did it in CI once)
    content = {"empty index": b"", "overflowing index": b"\x8e" + b"\xff" * 8}
    for p in target:
        p.write_bytes(content.get(damage) or os.urandom(300))
    second, again = _run_user_system(tmp_path)
    assert second.returncode == 0, second.stderr
    assert again["label"] == out["label"]
    assert "held a damaged file" in second.stderr and "nldyn cache --clear" in second.stderr
    assert "Traceback" not in second.stderr
    third, _ = _run_user_system(tmp_path)
    assert third.returncode == 0 and "damaged" not in third.stderr


def test_a_numba_cache_that_cannot_be_written_leaves_the_kernels_in_memory(tmp_path):
    """The attack: a cache where nldyn's modules fit but numba's .nbc do not: OSError [Errno 28] from numba's
    _save_data, and the classification was lost. Simulated by making numba's data writes fail with ENOSPC."""
    script = tmp_path / "full.py"
    script.write_text("import errno\nfrom numba.core import caching\n"
                      "def full(self, name, data):\n"
                      "    raise OSError(errno.ENOSPC, 'No space left on device')\n"
                      "caching.IndexDataCacheFile._save_data = full\n" + USER_SYSTEM)
    env = {**os.environ, "NLDYN_CACHE_DIR": str(tmp_path / "cache")}
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert "cannot be written (No space left on device)" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_numbas_cache_of_nldyns_kernels_is_private_whatever_the_umask(tmp_path):
    """The attack: with umask 000, numba made kernels/__pycache__ 0777 and its files 0666; another user wrote a
    pickle there and the next run ran it. The folder is now made 0700 before numba writes there, the files in it
    are made private, and a folder or file that another user could have written is refused."""
    done, out = _run_user_system(tmp_path, umask=0)
    assert done.returncode == 0, done.stderr
    from pathlib import Path

    folder = Path(out["numba"])
    assert folder.stat().st_mode & 0o077 == 0, oct(folder.stat().st_mode)
    done, out = _run_user_system(tmp_path, umask=0)  # loading: the files numba made 0666 become private
    assert done.returncode == 0, done.stderr
    assert all(p.stat().st_mode & 0o022 == 0 for p in _numba_files(out))
    os.chmod(folder, 0o777)
    refused, _ = _run_user_system(tmp_path)
    assert refused.returncode != 0 and "can be written by group or others" in refused.stderr
    os.chmod(folder, 0o700)
    if os.getuid() == 0:  # root can hand a file to another user: the planted pickle of the attack
        os.chown(_numba_files(out)[0], 65534, 65534)
        refused, _ = _run_user_system(tmp_path)
        assert refused.returncode != 0 and "owned by another user" in refused.stderr
