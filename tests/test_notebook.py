"""Results and systems show themselves briefly. A ``repr`` is one line under 300 characters (it was a
16 kB dump for a Trajectory, 7 kB for a Sweep); a notebook cell shows the readable summary (``_repr_html_``) and
IPython's pretty printer the same text as ``str``."""

import html

import numpy as np
import pytest

import nldyn
from nldyn.models import curve_face_gear, duffing

DUFF = duffing()


@pytest.fixture(scope="module")
def shown():
    d = DUFF
    cheap = dict(transient=5, periods=10)
    sw = nldyn.sweep(d, "gamma", np.linspace(0.2, 0.4, 5), param2="omega", values2=[1.0, 1.2], workers=1,
                     progress=False, seeding="fixed", **cheap)
    return {
        "classification": nldyn.classify(d, **cheap),
        "system": d, "gear": curve_face_gear(),
        "trajectory": nldyn.simulate(d, periods=50),
        "sweep": sw,
        "section": nldyn.poincare(d, points=20, transient=2),
        "exponent": nldyn.lyapunov(d, periods=10, transient=2),
        "spectrum": nldyn.lyapunov_spectrum(d, periods=10, transient=2),
        "orbit": nldyn.periodic_orbit(d, transient=5),
        "branch": nldyn.continuation(d, {"gamma": 0.25}, "gamma", 0.25, 0.26, max_steps=3, transient=50),
    }


@pytest.mark.parametrize("name", ["classification", "system", "gear", "trajectory", "sweep", "section", "exponent",
                                  "spectrum", "orbit", "branch"])
def test_every_result_and_system_has_a_one_line_repr_under_300_characters(shown, name):
    if name == "branch":
        assert len(shown[name]) > 0, shown[name].status  # a branch with points (the fixture's first had none)
    text = repr(shown[name])
    assert "\n" not in text and len(text) < 300, text
    assert text.startswith(type(shown[name]).__name__ + "("), text


def test_a_notebook_shows_the_readable_summary(shown):
    c = shown["classification"]
    assert html.escape(str(c)) in c._repr_html_() and c.label in c._repr_html_()
    system = shown["gear"]
    page = system._repr_html_()
    assert page.count("<tr>") == len(system.parameters) + 1 and "Omega" in page
    sw = shown["sweep"]
    page = sw._repr_html_()
    assert "<table>" in page and all(html.escape(label) in page for label in sw.label_counts())
    assert sum(sw.label_counts().values()) == len(sw.tasks)

    class Printer:
        def __init__(self):
            self.out = ""

        def text(self, s):
            self.out += s

    p = Printer()
    c._repr_pretty_(p, False)
    assert p.out == str(c)


def test_a_saved_sweep_loads_back_to_the_bit_and_plots_again(shown, tmp_path):
    """There was no Sweep.load, so a saved sweep could not be plotted again."""
    import pandas as pd

    sw = shown["sweep"]
    sw.save(tmp_path)
    back = nldyn.Sweep.load(tmp_path)
    pd.testing.assert_frame_equal(sw.to_frame(), back.to_frame(), check_exact=True)
    for name in ("system", "axes", "direction", "seeding", "tasks", "seeded_from", "attractor", "hysteresis",
                 "settings", "units", "coordinate"):
        assert getattr(back, name) == getattr(sw, name), name
    assert all(np.array_equal(a.sections, b.sections) for a, b in zip(sw.results, back.results))
    assert back.params == sw.params
    nldyn.plot.regime_map(back)
    with pytest.raises(nldyn.InputError, match="has no saved sweep"):
        nldyn.Sweep.load(tmp_path / "nothing")
    with pytest.raises(nldyn.InputError, match="not of system="):
        nldyn.Sweep.load(tmp_path, system=curve_face_gear())
