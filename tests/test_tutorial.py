"""docs/tutorial.md runs as written: its first code cell (``%%writefile my_ueda.py``) becomes my_ueda.py, the other
cells run in order (the documentation build runs them too, as a notebook; this runs them without Jupyter). A bare
last line of a cell (a figure the notebook displays) is an expression here, evaluated and discarded."""

import re
import sys
from pathlib import Path

import pytest

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.md"


def test_tutorial_code_runs(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```\{code-cell\} ipython3\n(.*?)```", TUTORIAL.read_text(), flags=re.S)
    module, session = blocks[0], blocks[1:]
    magic, _, source = module.partition("\n")
    assert magic == "%%writefile my_ueda.py"
    (tmp_path / "my_ueda.py").write_text(source)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    namespace: dict = {}
    for code in session:
        exec(compile(code, str(TUTORIAL), "exec"), namespace)
    out = capsys.readouterr().out
    assert "ueda: chaotic" in out  # B = 7.5, c = 0.05: Ueda's chaotic attractor
    assert "label stable" in out
    assert (tmp_path / "ueda_bifurcation.png").exists() and (tmp_path / "ueda_map.png").exists()
    assert set(namespace["df"]["direction"]) == {"up", "down"} and len(namespace["df"]) == 72
    sys.modules.pop("my_ueda", None)


def test_unpicklable_system_is_refused_for_worker_processes():
    # lambdas travel by value (tests/test_user_systems.py); a lock they close over cannot travel at all
    import math
    import threading

    import numpy as np
    from numba import njit

    import nldyn

    @njit
    def rhs(t, u, p, du):
        du[0] = -p[0] * u[0] + math.cos(t)

    lock = threading.Lock()
    mine = nldyn.ForcedSystem(name="local", rhs=rhs, dim=1, period=lambda p: lock.locked() or 2 * math.pi,
                              defaults={"a": 1.0})
    with pytest.raises(nldyn.InputError, match="cannot be sent to worker processes.*lock.*workers=1"):
        nldyn.sweep(mine, "a", np.array([1.0, 2.0]), seeding="fixed", workers=2, progress=False)
