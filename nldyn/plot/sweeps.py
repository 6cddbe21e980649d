"""Sweep figures: bifurcation diagram, regime strip, exponent against the parameter, 2-D regime map.
Colours follow the label everywhere (:func:`label_colors`)."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from .._inputs import choice, component, is_integer, is_real, shown
from ..analysis.regimes import Regime
from ..errors import InputError
from ..sweeps.result import Sweep
from .palette import CHAOTIC, DIVERGED, QUASI_PERIODIC, UNRESOLVED, periodic_colors
from .units import axis_label

_FIXED = {Regime.QUASI_PERIODIC: QUASI_PERIODIC, Regime.CHAOTIC: CHAOTIC, Regime.UNRESOLVED: UNRESOLVED,
          Regime.DIVERGED: DIVERGED}
_REGIME_ORDER = list(Regime)


def label_colors(results) -> dict[str, str]:
    """A colour per display label of ``results`` (objects with ``regime``, ``period``, ``cycles`` and
    ``label``, e.g. classifications), never the same for two labels: periodic responses in order of their
    period, then maxima count (:func:`nldyn.plot.palette.periodic_colors`), then quasi-periodic green, chaotic
    red, unresolved grey, diverged black."""
    keys = {}
    for r in results:
        period = getattr(r, "period", None)
        keys[r.label] = (_REGIME_ORDER.index(r.regime), period if period is not None else -1,
                         r.cycles if r.cycles is not None else -1, r.label)
    ordered = sorted(keys.items(), key=lambda kv: kv[1])
    periodic = [label for label, (order, *_) in ordered if _REGIME_ORDER[order] not in _FIXED]
    shades = dict(zip(periodic, periodic_colors(len(periodic))))
    return {label: shades.get(label) or _FIXED[_REGIME_ORDER[order]] for label, (order, *_) in ordered}


def _colors_of(sw: Sweep, frame=None) -> dict[str, str]:
    """The colours of the labels present (in ``frame`` if given, else in the whole sweep)."""
    if frame is None:
        return label_colors(sw.results)
    present = set(frame["label"])
    return label_colors([r for r in sw.results if r.label in present])


def _checked(sw, dims: int = 1) -> Sweep:
    """``sw`` if it is a Sweep of at least ``dims`` swept parameters, else an InputError naming it."""
    if not isinstance(sw, Sweep):
        raise InputError(f"sw = {shown(sw)}; allowed: a Sweep (the result of nldyn.sweep)")
    if len(sw.axes) < dims:
        raise InputError("a regime map needs a 2-D sweep: sw has one swept parameter (give param2 and values2)")
    return sw


def _directions(sw: Sweep, direction: str | None) -> list[str]:
    present = sorted({t.direction for t in sw.tasks}, key=["up", "down", "fixed"].index)
    if direction is None:
        return present
    return [choice("direction", direction, tuple(present))]


def _legend(fig: Figure, colors: dict[str, str]) -> None:
    """The label legend right of the axes, in as many columns as its entries need to fit the figure's height
    (8-point entries take about 13 points each)."""
    handles = [Patch(color=c, label=lab) for lab, c in colors.items()]
    rows = max(1, int((fig.get_figheight() * 72 - 36) // 13))
    fig.legend(handles=handles, loc="outside right upper", fontsize=8, title="label",
               ncols=max(1, math.ceil(len(handles) / rows)))


def _xaxis(ax, axis, sw: Sweep) -> None:
    if axis.log:
        ax.set_xscale("log")
    ax.set_xlabel(axis_label(axis.name, sw.units.get(axis.name)))


def _checked_bands(bands) -> list[tuple[float, float, str]]:
    """``bands`` as a list of (low, high, text), or an InputError naming it."""
    if bands is None:
        return []
    allowed = "None or a sequence of (low, high, text), low < high, finite"
    if not isinstance(bands, (list, tuple)):
        raise InputError(f"bands = {shown(bands)}; allowed: {allowed}")
    out = []
    for band in bands:
        if not (isinstance(band, (list, tuple)) and len(band) == 3 and is_real(band[0]) and is_real(band[1])
                and band[0] < band[1] and isinstance(band[2], str)):
            raise InputError(f"bands entry {shown(band)}; allowed: {allowed}")
        out.append((float(band[0]), float(band[1]), band[2]))
    return out


def _draw_bands(ax, bands, shade: bool) -> None:
    """Reference ranges along x (e.g. a paper's regimes): dashed boundaries, the text at the top inside the axes,
    and (with ``shade``) alternating light backgrounds."""
    for n, (low, high, text) in enumerate(bands):
        if shade:
            ax.axvspan(low, high, color="0.5", alpha=0.06 if n % 2 else 0.13, lw=0, zorder=0)
        for edge in (low, high):
            ax.axvline(edge, color="0.2", lw=0.8, ls="--", zorder=4)
        mid = (low * high) ** 0.5 if ax.get_xscale() == "log" else 0.5 * (low + high)
        # inside the axes, below its title; every other one lower, so that narrow neighbours do not collide
        ax.text(mid, 0.97 - 0.11 * (n % 2), text, transform=ax.get_xaxis_transform(), ha="center", va="top",
                fontsize=7, color="0.15", zorder=5, bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                                                         "alpha": 0.8})


def _title(sw: Sweep, what: str) -> str:
    return f"{sw.system}: {what}"


def bifurcation(sw: Sweep, coordinate: int | str | None = None, direction: str | None = None, branches=None, *,
                 ylim: tuple[float, float] | None = None, marker_size: float | None = None, bands=None) -> Figure:
    """Section points of one state component against the first swept parameter, coloured by label.

    Parameters
    ----------
    sw : Sweep
        The result of :func:`nldyn.sweep`.
    coordinate : int or str, optional
        The state component (index or name) plotted; default the sweep's ``coordinate``.
    direction : {"up", "down", "fixed"}, optional
        One panel for this direction only; default one panel per direction present.
    branches : Branch or sequence of Branch, optional
        Continued in the first swept parameter: drawn over every panel as :func:`nldyn.plot.branches` draws
        them (section points of the same component, stable solid, unstable dashed, a colour per period,
        bifurcations marked), with their own legends.
    ylim : (float, float), optional
        The vertical range shown (points outside are clipped), e.g. to keep a large swing from flattening the
        rest; default: all points.
    marker_size : float, optional
        Size of the section points (default 3, or 2 beyond 5000 points).
    bands : sequence of (low, high, text), optional
        Reference ranges of the swept parameter (e.g. a paper's regimes), shaded and named at the top of each
        panel.

    Returns
    -------
    Figure
        One panel per direction; axes labelled with the declared units; a legend of the labels present, each
        its own colour (:func:`label_colors`).
    """
    dirs = _directions(_checked(sw), direction)
    reference = _checked_bands(bands)
    if ylim is not None and not (isinstance(ylim, (tuple, list)) and len(ylim) == 2 and all(map(is_real, ylim))
                                 and ylim[0] < ylim[1]):
        raise InputError(f"ylim = {shown(ylim)}; allowed: None or (low, high), finite, low < high")
    if marker_size is not None and not (is_real(marker_size) and marker_size > 0):
        raise InputError(f"marker_size = {shown(marker_size)}; allowed: None or a positive number")
    k = sw.coordinate if coordinate is None else component("coordinate", coordinate, sw.state_names)
    colors = _colors_of(sw)
    overlay = None
    if branches is not None:
        from .branches import _as_list

        overlay = _as_list(branches)
        if overlay[0].param != sw.axes[0].name or overlay[0].state_names != sw.state_names:
            raise InputError(f"branches in {overlay[0].param!r} of states {overlay[0].state_names}; allowed: branches "
                             f"in the swept {sw.axes[0].name!r} of the sweep's system (states {sw.state_names})")
    fig = Figure(figsize=(11, 3.2 * len(dirs) + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(dirs), 1, sharex=True, squeeze=False)[:, 0])
    handles = None
    for ax, d in zip(axes, dirs):
        x, y, labels = sw.section_points(k, d)
        size = marker_size or (3.0 if x.size < 5000 else 2.0)
        # over branches: larger points with a dark rim, so that they stand out on a line of their colour
        dots = {"ms": size, "mew": 0} if overlay is None else {"ms": size + 2.5, "mew": 0.4, "mec": "0.15", "zorder": 3}
        for lab, c in colors.items():
            sel = labels == lab
            if sel.any():
                ax.plot(x[sel], y[sel], ls="none", marker=".", color=c, rasterized=True, **dots)
        if overlay is not None:
            from .branches import draw_branches

            handles = draw_branches(ax, overlay, k, "section", lw=1.1, zorder=2)
        ax.set_ylabel(axis_label(sw.state_names[k], sw.units.get(sw.state_names[k]), " at the full-period section"))
        ax.set_title(f"sweep {d}" if d != "fixed" else "fixed initial condition", fontsize=9)
        if ylim is not None:
            ax.set_ylim(*ylim)
        _xaxis(ax, sw.axes[0], sw)
        _draw_bands(ax, reference, shade=True)
    _legend(fig, colors)
    if handles is not None:
        period_handles, kind_handles = handles
        fig.legend(handles=period_handles + kind_handles, loc="outside right lower", fontsize=8,
                   title="branches: period-p\n(forcing periods)", title_fontsize=8)
    fig.suptitle(_title(sw, "bifurcation diagram" + (" and continued branches" if overlay else "")))
    return fig


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    v = np.log(values) if log else values
    if v.size == 1:
        mid = np.array([v[0] - 0.5, v[0] + 0.5]) if not log else np.array([v[0] - 0.05, v[0] + 0.05])
    else:
        inner = 0.5 * (v[1:] + v[:-1])
        mid = np.concatenate([[2 * v[0] - inner[0]], inner, [2 * v[-1] - inner[-1]]])
    return np.exp(mid) if log else mid


def _codes(labels, colors: dict[str, str]) -> np.ndarray:
    index = {lab: i for i, lab in enumerate(colors)}
    return np.array([index[lab] for lab in labels], dtype=float)


def regime_strip(sw: Sweep, *, bands=None) -> Figure:
    """The label along the first swept parameter, one strip per (direction, initial condition); a cross
    marks values where the up and down sweeps end on different attractors (hysteresis).

    ``bands`` (a sequence of (low, high, text)): reference ranges of the parameter, e.g. a paper's regimes,
    drawn as dashed boundaries across the strips and named at their top."""
    df = _checked(sw).to_frame()
    reference = _checked_bands(bands)
    colors = _colors_of(sw, df)
    cmap = ListedColormap(list(colors.values()))
    groups = list(df.groupby(["direction", "ic"], sort=False))
    fig = Figure(figsize=(11, 0.7 * len(groups) + 1.4), layout="constrained")
    ax = fig.subplots()
    axis = sw.axes[0]
    edges = _edges(axis.array(), axis.log)
    for row, (_, g) in enumerate(groups):
        g = g.sort_values(axis.name)
        pos = np.searchsorted(axis.array(), g[axis.name].to_numpy())
        codes = np.full(axis.size, np.nan)
        codes[pos] = _codes(g["label"], colors)
        ax.pcolormesh(edges, [row, row + 0.8], codes[None, :], cmap=cmap, vmin=-0.5, vmax=len(colors) - 0.5)
        hyst = g[g["hysteresis"]]
        if len(hyst):
            ax.plot(hyst[axis.name], np.full(len(hyst), row + 0.4), "kx", ms=4,
                    label="up and down differ" if row == 0 else None)
    if df["hysteresis"].any():
        ax.legend(loc="lower right", fontsize=8)
    ax.set_yticks([r + 0.4 for r in range(len(groups))], [f"{d}, ic {ic}" for (d, ic), _ in groups])
    ax.set_ylabel("sweep direction,\ninitial condition", fontsize=8)
    _xaxis(ax, axis, sw)
    _draw_bands(ax, reference, shade=False)
    _legend(fig, colors)
    fig.suptitle(_title(sw, "regimes along " + axis.name))
    return fig


def exponent(sw: Sweep) -> Figure:
    """Largest Lyapunov exponent (per unit time, with its standard error) against the first swept
    parameter, one series per direction."""
    df = _checked(sw).to_frame()
    axis = sw.axes[0]
    fig = Figure(figsize=(11, 3.8), layout="constrained")
    ax = fig.subplots()
    for d, g in df.groupby("direction", sort=False):
        g = g[g["ic"] == 0].sort_values(axis.name)
        lam = g["lle"]
        ax.errorbar(g[axis.name], lam, yerr=g["lle_error"], fmt=".-", ms=3, lw=0.7, capsize=0, label=f"sweep {d}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("largest Lyapunov exponent [1/time unit]")
    _xaxis(ax, axis, sw)
    ax.legend(fontsize=8)
    fig.suptitle(_title(sw, "largest Lyapunov exponent"))
    return fig


def regime_map(sw: Sweep, direction: str | None = None, ic: int = 0) -> Figure:
    """2-D regime map (first axis horizontal, second vertical), one panel per direction."""
    _checked(sw, dims=2)
    ics = int(sw.to_frame()["ic"].max()) + 1
    if not is_integer(ic) or not 0 <= ic < ics:
        raise InputError(f"ic = {shown(ic)}; allowed: an initial condition of the sweep, 0 .. {ics - 1}")
    df = sw.to_frame()
    df = df[df["ic"] == ic]
    dirs = _directions(sw, direction)
    colors = _colors_of(sw, df)
    cmap = ListedColormap(list(colors.values()))
    ax1, ax2 = sw.axes
    fig = Figure(figsize=(5.5 * len(dirs) + 1.8, 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(dirs), squeeze=False)[0])
    for ax, d in zip(axes, dirs):
        g = df[df["direction"] == d]
        grid = np.full((ax2.size, ax1.size), np.nan)
        i = np.searchsorted(ax2.array(), g[ax2.name].to_numpy())
        j = np.searchsorted(ax1.array(), g[ax1.name].to_numpy())
        grid[i, j] = _codes(g["label"], colors)
        ax.pcolormesh(_edges(ax1.array(), ax1.log), _edges(ax2.array(), ax2.log), grid, cmap=cmap,
                      vmin=-0.5, vmax=len(colors) - 0.5)
        _xaxis(ax, ax1, sw)
        if ax2.log:
            ax.set_yscale("log")
        ax.set_ylabel(axis_label(ax2.name, sw.units.get(ax2.name)))
        ax.set_title(f"sweep {d}" if d != "fixed" else "fixed initial condition", fontsize=9)
    _legend(fig, colors)
    fig.suptitle(_title(sw, f"regime map {ax1.name} x {ax2.name}"))
    return fig
