"""Shipped models compile once per machine: a second Python process loads the kernel from numba's cache."""

import json
import subprocess
import sys

PROBE = """
import json, time
t = time.perf_counter()
import nldyn
from nldyn.models import spur_gear
from nldyn._kernels.binding import kernels_for
s = spur_gear()
nldyn.simulate(s, s.params(Omega=0.7), periods=2)
entries = kernels_for(s).integrate.entries.values()
print(json.dumps({"hits": sum(sum(e.stats.cache_hits.values()) for e in entries),
                  "misses": sum(sum(e.stats.cache_misses.values()) for e in entries),
                  "cached": kernels_for(s).cached, "seconds": time.perf_counter() - t}))
"""


def _probe():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_second_process_hits_the_cache():
    # the entry specialised for (tangent count, excitation mode) used by simulate must come from the cache
    _probe()  # compiles if this machine has not yet
    warm = _probe()
    assert warm["cached"] and warm["hits"] >= 1 and warm["misses"] == 0


def test_cache_command_reports_and_clears(tmp_path, monkeypatch, capsys):
    from nldyn.cli import main

    monkeypatch.setenv("NLDYN_CACHE_DIR", str(tmp_path))
    (tmp_path / "kernels" / "__pycache__").mkdir(parents=True)
    (tmp_path / "kernels" / "nldyn_kernel_x_0123.py").write_text("# generated")
    (tmp_path / "kernels" / "__pycache__" / "nldyn_kernel_x_0123.integrate-1.py311.nbi").write_bytes(b"0" * 1000)
    assert main(["cache"]) == 0
    assert "1 kernel modules, 2 files" in capsys.readouterr().out
    assert main(["cache", "--clear"]) == 0
    assert not (tmp_path / "kernels").exists()
