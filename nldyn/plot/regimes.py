"""Regime strips and regime maps of a sweep: each grid point's cell in its label's colour, narrow runs of cells kept
visible, and hysteresis marked."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from .._inputs import is_integer, shown
from ..errors import InputError
from ..sweeps.result import Sweep
from .canvas import canvas
from .curves import as_curves, draw_curves
from .labels import _colors_of, _label_legend, legend_entries
from .sweeps import MIN_BAND, _checked, _checked_bands, _directions, _draw_bands, _labelled, _title, _xaxis
from .units import axis_label


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    v = np.log(values) if log else values
    if v.size == 1:
        mid = np.array([v[0] - 0.5, v[0] + 0.5]) if not log else np.array([v[0] - 0.05, v[0] + 0.05])
    else:
        inner = 0.5 * (v[1:] + v[:-1])
        mid = np.concatenate([[2 * v[0] - inner[0]], inner, [2 * v[-1] - inner[-1]]])
    return np.exp(mid) if log else mid


def _narrow_runs(edges: np.ndarray, codes: np.ndarray, log: bool) -> list[tuple[float, float, int]]:
    """(low, high, code) of each run of equal codes narrower than MIN_BAND of the axis, widened to MIN_BAND about
    its centre (in log space on a log axis), within the axis."""
    scale = np.log10 if log else (lambda v: v)
    unscale = (lambda v: 10.0 ** v) if log else (lambda v: v)
    left, right = scale(edges[0]), scale(edges[-1])
    minimum = MIN_BAND * (right - left)
    out, start = [], 0
    for k in range(1, codes.size + 1):
        if k < codes.size and (codes[k] == codes[start] or (np.isnan(codes[k]) and np.isnan(codes[start]))):
            continue
        lo, hi = scale(edges[start]), scale(edges[k])
        if not np.isnan(codes[start]) and hi - lo < minimum:
            middle = 0.5 * (lo + hi)
            lo = min(max(middle - minimum / 2, left), right - minimum)
            out.append((float(unscale(lo)), float(unscale(lo + minimum)), int(codes[start])))
        start = k
    return out


def _codes(labels, colors: dict[str, str]) -> np.ndarray:
    index = {lab: i for i, lab in enumerate(colors)}
    return np.array([index[lab] for lab in labels], dtype=float)


def regime_strip(sw: Sweep, *, bands=None, colors=None, ax=None) -> Figure:
    """The label along the first swept parameter, one strip per (direction, initial condition).

    Parameters
    ----------
    sw : Sweep
        The result of :func:`nldyn.sweep`.
    bands : sequence of (low, high, text), optional
        Reference ranges of the parameter (e.g. a paper's regimes), drawn as dashed boundaries across the strips
        and named at their top.
    colors : mapping, optional
        Label -> colour, as for :func:`bifurcation`.
    ax : Axes, optional
        Draw into this axes; default a new figure.

    Returns
    -------
    Figure
        One strip per (direction, initial condition), coloured by label (legend: each label its own colour); a
        cross marks values where the up and down sweeps end on different attractors (hysteresis).

    Raises
    ------
    InputError
        For an argument outside the allowed values (each named in the message).
    """
    df = _labelled(_checked(sw))
    reference = _checked_bands(bands)
    colors = _colors_of(sw, df, colors)
    cmap = ListedColormap(list(colors.values()))
    groups = list(df.groupby(["direction", "ic"], sort=False))
    entries = len(legend_entries(colors)) + int(bool(df["hysteresis"].any()))
    # tall enough for the legend in one column beside the strips (13 points an entry), so that it stays clear of
    # the title however many labels there are
    fig, (ax,), own = canvas(ax, 1, (11, max(0.7 * len(groups) + 1.4, (13 * entries + 50) / 72)))
    axis = sw.axes[0]
    edges = _edges(axis.array(), axis.log)
    _xaxis(ax, axis, sw)
    palette = list(colors.values())
    for row, (_, g) in enumerate(groups):
        g = g.sort_values(axis.name)
        pos = np.searchsorted(axis.array(), g[axis.name].to_numpy())
        codes = np.full(axis.size, np.nan)
        codes[pos] = _codes(g["label"], colors)
        ax.pcolormesh(edges, [row, row + 0.8], codes[None, :], cmap=cmap, vmin=-0.5, vmax=len(colors) - 0.5)
        for lo, hi, code in _narrow_runs(edges, codes, axis.log):
            ax.add_patch(Rectangle((lo, row), hi - lo, 0.8, color=palette[code], lw=0, zorder=2))
        hyst = g[g["hysteresis"]]
        if len(hyst):
            ax.plot(hyst[axis.name], np.full(len(hyst), row + 0.4), "kx", ms=4, zorder=3,
                    label=None if ax.get_legend_handles_labels()[0] else "× up and down differ (hysteresis)")
    crosses = ax.get_legend_handles_labels()[0]
    ax.set_yticks([r + 0.4 for r in range(len(groups))], [f"{d}, ic {ic}" for (d, ic), _ in groups])
    ax.set_ylabel("sweep direction,\ninitial condition", fontsize=8)
    _draw_bands(ax, reference, shade=False)
    _label_legend(fig, [ax], own, colors, extra=crosses)  # the hysteresis mark at the end of the one legend
    if own:
        fig.suptitle(_title(sw, "regimes along " + axis.name))
    return fig


def regime_map(sw: Sweep, direction: str | None = None, ic: int = 0, *, colors=None, ax=None, curves=None) -> Figure:
    """2-D regime map: the label over the first swept parameter (horizontal) and the second (vertical).

    Parameters
    ----------
    sw : Sweep
        A 2-D result of :func:`nldyn.sweep` (``param2`` and ``values2`` given).
    direction : {"up", "down", "fixed"}, optional
        One panel for this direction only; default one panel per direction present.
    ic : int
        The initial condition shown (0 .. number of initial conditions - 1).
    colors : mapping, optional
        Label -> colour, as for :func:`bifurcation`.
    ax : Axes or sequence of Axes, optional
        Draw into these (one per direction drawn); default a new figure.
    curves : Curve or sequence of Curve, optional
        Bifurcation curves (:func:`nldyn.bifurcation_curve`) in the map's two parameters, drawn over every panel
        (fold solid, period doubling dashed, torus dash-dotted, black on a white halo; codimension-2 points marked),
        the map's limits kept.

    Returns
    -------
    Figure
        One panel per direction, cells coloured by label (legend: each label its own colour); axes labelled with
        the parameters' units.

    Raises
    ------
    InputError
        For a 1-D sweep, curves of other parameters, or an argument outside the allowed values.
    """
    df = _labelled(_checked(sw, dims=2))
    if curves is not None:
        as_curves(curves)
    ics = int(df["ic"].max()) + 1
    if not is_integer(ic) or not 0 <= ic < ics:
        raise InputError(f"ic = {shown(ic)}; allowed: an initial condition of the sweep, 0 .. {ics - 1}")
    df = df[df["ic"] == ic]
    dirs = _directions(sw, direction)
    colors = _colors_of(sw, df, colors)
    cmap = ListedColormap(list(colors.values()))
    ax1, ax2 = sw.axes
    fig, axes, own = canvas(ax, len(dirs), (5.5 * len(dirs) + 3.3, 4.6), across=True)
    for ax_d, d in zip(axes, dirs):
        g = df[df["direction"] == d]
        grid = np.full((ax2.size, ax1.size), np.nan)
        i = np.searchsorted(ax2.array(), g[ax2.name].to_numpy())
        j = np.searchsorted(ax1.array(), g[ax1.name].to_numpy())
        grid[i, j] = _codes(g["label"], colors)
        ax_d.pcolormesh(_edges(ax1.array(), ax1.log), _edges(ax2.array(), ax2.log), grid, cmap=cmap,
                        vmin=-0.5, vmax=len(colors) - 0.5)
        _xaxis(ax_d, ax1, sw)
        if ax2.log:
            ax_d.set_yscale("log")
        ax_d.set_ylabel(axis_label(ax2.name, sw.units.get(ax2.name)))
        ax_d.set_title(f"sweep {d}" if d != "fixed" else "fixed initial condition", fontsize=9)
        if curves is not None:
            handles = draw_curves(ax_d, curves, ax1.name, ax2.name)
    _label_legend(fig, axes, own, colors, extra=handles if curves is not None else ())
    if own:
        fig.suptitle(_title(sw, f"regime map {ax1.name} x {ax2.name}"))
    return fig
