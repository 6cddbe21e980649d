"""Figures read at a glance. Every label present has its own colour (the old 12-colour palette gave
1-cycle and 13-cycle the same); every axis carries the declared units; legends fit inside the figure. Each
plot function is rendered (Agg, at its own size) for a shipped model and for a user system."""

from __future__ import annotations

import math

import matplotlib
import matplotlib.patches
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from numba import njit

import nldyn
from nldyn.analysis.deciding.regimes import Regime
from nldyn.models import curve_face_gear, duffing
from nldyn.plot.palette import BASE, periodic_colors
from nldyn.results import Legend

DELTA_E_MIN = 10.0
"""Smallest CIELAB distance accepted between two label colours (2.3 is a just-noticeable difference; the
closest pair of tab20, a dark and a light blue, is 16.6)."""


def _lab(colours):
    from nldyn.plot.palette import _lab as lab

    return lab(list(colours))


def _labels(n_periodic: int):
    out = [Legend(f"period-{p} ({c} maxima)", Regime.PERIODIC, p, c) for p in range(1, n_periodic + 1) for c in (1,)]
    out += [Legend(r.value, r) for r in (Regime.QUASI_PERIODIC, Regime.CHAOTIC, Regime.UNRESOLVED, Regime.DIVERGED)]
    return out


@pytest.mark.parametrize("n", [1, 12, 13, 14, 15, 40, 80])
def test_every_label_has_its_own_colour_however_many(n):
    """Every label its own colour, but beyond MAX_PERIODIC_SHOWN periodic labels those of period >= 8 share one
    colour and one legend entry (30 shades cannot be told apart; the CSV has the exact labels)."""
    from nldyn.plot.palette import GROUP_PERIOD, LONG_PERIODS, MAX_PERIODIC_SHOWN

    colors = nldyn.plot.label_colors(_labels(n))
    grouped = [lab for lab, c in colors.items() if c == LONG_PERIODS]
    expected = [f"period-{p} (1 maxima)" for p in range(GROUP_PERIOD, n + 1)] if n > MAX_PERIODIC_SHOWN else []
    assert grouped == expected
    own = {lab: c for lab, c in colors.items() if lab not in grouped}
    assert len(colors) == n + 4 and len(set(own.values())) == len(own) and LONG_PERIODS not in own.values()
    lab = _lab(list(own.values()) + ([LONG_PERIODS] if grouped else []))
    distance = np.linalg.norm(lab[:, None] - lab[None], axis=2)
    np.fill_diagonal(distance, np.inf)
    assert distance.min() >= DELTA_E_MIN, distance.min()
    assert colors["period-1 (1 maxima)"] == BASE[0] and colors[Regime.CHAOTIC.value] == "#d62728"
    assert periodic_colors(n)[:14] == list(BASE[:n])


@pytest.mark.parametrize("n", [2, 8, 15, 30])
def test_neighbours_in_a_legend_differ_plainly_in_colour(n):
    """Neighbouring legend entries (period-1 (2 maxima) and period-14 (12 maxima), period-7 and
    period-21) were hard to tell apart. Entries next to each other now differ by a CIELAB distance of at least 25
    (about ten just-noticeable differences), with 2, 8, 15 and 30 labels, periodic (of mixed periods and maxima)
    and not."""
    from nldyn.plot.labels import legend_entries
    from nldyn.plot.palette import delta_e

    labels = [Legend(f"period-{1 + k // 2} ({1 + k // 2 + k % 2} maxima)", Regime.PERIODIC, 1 + k // 2,
                     1 + k // 2 + k % 2) for k in range(n - 2)]
    labels += [Legend(r.value, r) for r in (Regime.QUASI_PERIODIC, Regime.CHAOTIC)]
    entries = legend_entries(nldyn.plot.label_colors(labels))
    gaps = [delta_e(a[1], b[1]) for a, b in zip(entries, entries[1:])]
    assert min(gaps) >= 25.0, list(zip(entries, gaps))


def _render(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _check_figure(fig, *, units: tuple[str, ...] = ()):
    """Legends inside the figure with distinct colours, every axis labelled, the units shown."""
    renderer = _render(fig)
    box = fig.bbox
    text = []
    for legend in fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]:
        ext = legend.get_window_extent(renderer)
        assert ext.x0 >= box.x0 - 1 and ext.x1 <= box.x1 + 1 and ext.y0 >= box.y0 - 1 and ext.y1 <= box.y1 + 1, \
            f"legend {legend.get_title().get_text()!r} outside the figure: {ext} vs {box}"
        colours = [matplotlib.colors.to_hex(h.get_facecolor()) for h in legend.legend_handles
                   if isinstance(h, matplotlib.patches.Patch)]
        assert len(colours) == len(set(colours)), colours
    for ax in fig.axes:
        if not ax.get_visible() or not ax.has_data() or ax.get_label() == "<colorbar>":
            continue
        assert ax.get_xlabel() and ax.get_ylabel(), (ax.get_title(), ax.get_xlabel(), ax.get_ylabel())
        text += [ax.get_xlabel(), ax.get_ylabel()]
    for unit in units:
        assert any(unit in t for t in text), (unit, text)


@pytest.fixture(scope="module")
def duffing_sweep():
    d = duffing()
    return nldyn.sweep(d, "gamma", np.linspace(0.2, 0.5, 8), params=dict(delta=0.3, alpha=-1.0, beta=1.0, omega=1.2),
                       transient=20, periods=20, workers=1, progress=False, direction="both")


@njit
def _forced_van_der_pol(t, u, p, du):
    du[0] = u[1]
    du[1] = p[0] * (1.0 - u[0] * u[0]) * u[1] - u[0] + p[1] * math.cos(p[2] * t)


def _user_system():
    return nldyn.ForcedSystem(name="forced-vdp", rhs=_forced_van_der_pol, dim=2,
                              defaults={"mu": nldyn.Parameter("mu", 1.0, 0.0, 10.0, unit="-"),
                                        "F": nldyn.Parameter("F", 0.5, 0.0, 10.0, unit="N"),
                                        "w": nldyn.Parameter("w", 1.1, 0.01, 10.0, unit="rad/s")},
                              period=lambda p: 2 * math.pi / p["w"], state_names=("x", "v"), state_units=("m", "m/s"))


def test_the_sweep_figures_of_a_shipped_model(duffing_sweep):
    sw = duffing_sweep
    for fig in (nldyn.plot.bifurcation(sw), nldyn.plot.regime_strip(sw), nldyn.plot.exponent(sw)):
        _check_figure(fig)
        # no unit declared: the name alone ("gamma [x/time^2]" read as a formula)
        assert fig.axes[-1].get_xlabel() == "gamma", fig.axes[-1].get_xlabel()


def test_the_figures_of_a_user_system_show_its_units():
    s = _user_system()
    sw = nldyn.sweep(s, "w", np.linspace(0.8, 1.4, 4), param2="F", values2=[0.5, 1.0], transient=10, periods=10,
                     workers=1, progress=False, seeding="fixed")
    for fig in (nldyn.plot.bifurcation(sw), nldyn.plot.regime_strip(sw), nldyn.plot.regime_map(sw)):
        _check_figure(fig, units=("rad/s",))
    _check_figure(nldyn.plot.bifurcation(sw), units=("x [m]",))
    _check_figure(nldyn.plot.regime_map(sw), units=("F [N]",))
    traj = nldyn.simulate(s, periods=20)
    _check_figure(nldyn.plot.response(traj, x="v", y="x"), units=("v [m/s]", "x [m]"))


def test_the_gear_axes_carry_micrometres():
    g = curve_face_gear()
    traj = nldyn.simulate(g, periods=3)
    fig = nldyn.plot.response(traj)
    _check_figure(fig, units=("u [µm]",))


def test_a_legend_of_many_labels_fits_in_columns():
    from matplotlib.figure import Figure

    from nldyn.plot.labels import _label_legend

    colors = nldyn.plot.label_colors(_labels(30))
    fig = Figure(figsize=(11, 2.1), layout="constrained")
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1])
    ax.set(xlabel="x", ylabel="y")
    _label_legend(fig, [ax], True, colors)
    _check_figure(fig)
    assert fig.legends[0]._ncols >= 2


def test_reference_ranges_are_drawn_on_the_strip_and_the_diagram(duffing_sweep):
    """The paper's ranges were not drawn, so a reader compared by table. ``bands`` draws each range's
    boundaries and names it; a malformed band is an InputError."""
    bands = [(0.2, 0.3, "first range"), (0.3, 0.5, "second range")]
    for fig in (nldyn.plot.regime_strip(duffing_sweep, bands=bands), nldyn.plot.bifurcation(duffing_sweep,
                                                                                          bands=bands)):
        _check_figure(fig)
        texts = [t.get_text() for ax in fig.axes for t in ax.texts]
        assert "first range" in texts and "second range" in texts
    with pytest.raises(nldyn.InputError, match="bands entry"):
        nldyn.plot.regime_strip(duffing_sweep, bands=[(0.3, 0.2, "backwards")])


def _caller_axes(count: int, figsize=(12, 4)):
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, list(np.ravel(fig.subplots(1, count, squeeze=False)))


def test_every_plot_function_draws_into_the_callers_axes(duffing_sweep):
    """``ax=`` on every plot function. Each draws into the axes it is given (one per panel), returns
    their figure, keeps its legends inside it, and refuses axes of the wrong number."""
    s = _user_system()
    grid = nldyn.sweep(s, "w", np.linspace(0.8, 1.4, 3), param2="F", values2=[0.5, 1.0], transient=10, periods=10,
                       workers=1, progress=False, seeding="fixed")
    branch = nldyn.continuation(duffing(), duffing().params(gamma=0.2, delta=0.3, alpha=-1.0, beta=1.0, omega=1.2),
                                "gamma", 0.2, 0.3, max_steps=30)
    frame = __import__("pandas").DataFrame({"a": [1.0, 2.0, 1.0, 2.0], "b": [1.0, 1.0, 3.0, 3.0],
                                            "score": [0.1, 0.5, 0.7, 0.9]})
    traj = nldyn.simulate(s, periods=20)
    cases = [
        (lambda ax: nldyn.plot.bifurcation(duffing_sweep, ax=ax), 2),
        (lambda ax: nldyn.plot.bifurcation(duffing_sweep, direction="up", ax=ax), 1),
        (lambda ax: nldyn.plot.regime_strip(duffing_sweep, ax=ax), 1),
        (lambda ax: nldyn.plot.exponent(duffing_sweep, ax=ax), 1),
        (lambda ax: nldyn.plot.regime_map(grid, ax=ax), 1),
        (lambda ax: nldyn.plot.response(traj, ax=ax), 3),
        (lambda ax: nldyn.plot.branches(branch, ax=ax), 1),
        (lambda ax: nldyn.plot.calibration_map(frame, "a", "b", ["score"], ax=ax), 1),
    ]
    for draw, panels in cases:
        fig, axes = _caller_axes(panels)
        out = draw(axes[0] if panels == 1 else axes)
        assert out is fig and all(ax.has_data() for ax in axes)
        _check_figure(fig)
        wrong = _caller_axes(panels + 1)[1]
        with pytest.raises(nldyn.InputError, match="ax = "):
            draw(wrong)


@pytest.fixture(scope="module")
def gear_sweep():
    g = curve_face_gear(preset="paper")
    return nldyn.sweep(g, "Omega", [1.2, 1.5, 1.8], transient=60, periods=24, workers=1, progress=False,
                       seeding="fixed")


def test_the_gear_diagram_can_show_every_mesh_period(gear_sweep):
    """The gear's diagram drew one full-period point per Omega, so the 9 mesh-period points that show
    the structure were missing. ``section="base"`` draws every base section: 9 per forcing period, so 9 times
    as many points, and a period-1 response shows 9 distinct values per Omega (the mesh periods differ)."""
    sw = gear_sweep
    x1, y1, _ = sw.section_points(0, which="period")
    x9, y9, _ = sw.section_points(0, which="base")
    assert y9.size == 9 * y1.size > 0
    for omega, res in zip(sw.axes[0].array(), sw.results):
        assert res.period == 1, res.label
        at = np.round(y9[x9 == omega], 6)
        assert np.unique(at).size == 9, at
    fig = nldyn.plot.bifurcation(sw, section="base")
    drawn = sum(line.get_xdata().size for line in fig.axes[0].lines)
    assert drawn == y9.size
    assert "every base section" in fig.axes[0].get_ylabel() and "[µm]" in fig.axes[0].get_ylabel()
    with pytest.raises(nldyn.InputError, match="section = "):
        nldyn.plot.bifurcation(sw, section="mesh")


def test_a_log_symmetric_axis_keeps_the_bulk_linear():
    """``yscale="symlog"``: linear within the median, over the parameter values, of the largest magnitude at
    each value (here 2.0: values 1, 2, 3 reach 1, 2, 5e4), logarithmic beyond."""
    from nldyn.plot.sweeps import _symlog_threshold

    x = np.array([1, 1, 2, 2, 3, 3], dtype=float)
    y = np.array([0.5, -1.0, 2.0, 1.0, -5e4, 3.0])
    assert _symlog_threshold(x, y) == 2.0
    assert _symlog_threshold(np.zeros(0), np.zeros(0)) == 1.0


def test_the_symlog_option_on_a_sweep(duffing_sweep):
    fig = nldyn.plot.bifurcation(duffing_sweep, yscale="symlog", linthresh=0.5, ylim=(-3, 3), marker_size=4)
    ax = fig.axes[0]
    assert ax.get_yscale() == "symlog" and ax.yaxis.get_transform().linthresh == 0.5
    assert ax.get_ylim() == (-3.0, 3.0)
    for bad in ({"yscale": "log"}, {"linthresh": -1.0}, {"ylim": (2, 1)}, {"marker_size": 0}):
        with pytest.raises(nldyn.InputError):
            nldyn.plot.bifurcation(duffing_sweep, **bad)


def test_branch_colours_never_repeat():
    """More periods than the eight dark branch colours: each further period gets a dark colour of its own (they
    used to cycle, so period-1 and period-9 looked alike)."""
    from nldyn.plot.branches import PERIOD_COLORS
    from nldyn.plot.palette import extended

    colours = extended(PERIOD_COLORS, 20, avoid=BASE, lightness=(0.2, 0.3))
    assert len(set(colours)) == 20 and colours[:8] == list(PERIOD_COLORS)
    lab = _lab(colours)
    distance = np.linalg.norm(lab[:, None] - lab[None], axis=2)
    np.fill_diagonal(distance, np.inf)
    assert distance.min() >= DELTA_E_MIN, distance.min()


def test_a_figure_shows_itself_as_an_image_in_a_notebook(duffing_sweep):
    """A notebook cell ending in a plot call showed ``<Figure size ... with 2 Axes>``: Jupyter draws a plain
    Figure only after pyplot set up its inline backend, which nldyn never imports. The figures give a PNG."""
    for fig in (nldyn.plot.bifurcation(duffing_sweep), nldyn.plot.regime_strip(duffing_sweep)):
        png = fig._repr_png_()
        assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 10_000


def test_figures_of_several_sweeps_can_share_the_label_colours(duffing_sweep):
    """In the report "period-1 (9 maxima)" was orange in the strip and light blue in the map: each figure coloured
    the labels it had. ``label_colors(results, base=...)`` keeps earlier colours and gives new labels others,
    and ``colors=`` draws a figure with them; a mapping missing a label present is refused, naming it."""
    first = nldyn.plot.label_colors(duffing_sweep.results)
    extra = [Legend("period-9 (9 maxima)", Regime.PERIODIC, 9, 9)]
    both = nldyn.plot.label_colors(list(duffing_sweep.results) + extra, base=first)
    assert all(both[k] == v for k, v in first.items())
    assert both["period-9 (9 maxima)"] not in first.values() and len(set(both.values())) == len(both)
    fig = nldyn.plot.regime_strip(duffing_sweep, colors=both)
    legend = {t.get_text(): matplotlib.colors.to_hex(h.get_facecolor())
              for t, h in zip(fig.legends[0].get_texts(), fig.legends[0].legend_handles)
              if isinstance(h, matplotlib.patches.Patch)}  # the hysteresis mark is a line, at the end
    assert legend == {k: v for k, v in first.items()}  # only the labels present, in the shared colours
    with pytest.raises(nldyn.InputError, match="no colour for the labels"):
        nldyn.plot.bifurcation(duffing_sweep, colors={"chaotic": "red"})
    with pytest.raises(nldyn.InputError, match="colors = "):
        nldyn.plot.regime_strip(duffing_sweep, colors={"chaotic": "not-a-colour"})


def test_a_band_of_one_value_among_hundreds_is_still_drawn_in_the_strip(duffing_sweep):
    """The regime strip could not be read where many narrow bands meet. A label at one grid value of
    300 (a third of a pixel at the strip's size) is drawn MIN_BAND = 1 % of the axis wide: its colour is on the
    rendered image, over about 1 % of the strip's width."""
    import dataclasses

    from nldyn.plot.sweeps import MIN_BAND

    sw = nldyn.sweep(duffing(), "gamma", np.linspace(0.2, 0.5, 300), seeding="fixed", transient=2, periods=4,
                     workers=1, progress=False)
    odd = 150
    results = tuple(dataclasses.replace(r, regime=Regime.CHAOTIC if n == odd else Regime.PERIODIC, period=None
                                        if n == odd else 1, cycles=None if n == odd else 1)
                    for n, r in enumerate(sw.results))
    fig = nldyn.plot.regime_strip(dataclasses.replace(sw, results=results))
    _render(fig)
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    ax = fig.axes[0]
    box = ax.get_window_extent()
    row = image[int(image.shape[0] - (box.y0 + box.y1) / 2)]  # the middle of the strip, across
    red = np.all(np.abs(row.astype(int) - [214, 39, 40]) <= 3, axis=1)
    assert MIN_BAND * box.width * 0.8 <= red.sum() <= MIN_BAND * box.width * 1.5 + 2, red.sum()


def test_the_colour_of_the_grouped_long_periods_is_far_from_every_other():
    from nldyn.plot.palette import CHAOTIC, DIVERGED, LONG_PERIODS, QUASI_PERIODIC, UNRESOLVED, delta_e

    assert min(delta_e(LONG_PERIODS, c) for c in (*BASE, QUASI_PERIODIC, CHAOTIC, UNRESOLVED, DIVERGED)) >= 40.0
