"""Sweep figures: bifurcation diagram, regime strip, exponent against the parameter, 2-D regime map.
Colours follow the label everywhere (:func:`label_colors`)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .._inputs import choice, component, is_real, shown
from ..analysis.deciding.classification import ITERATIONS, RETURNS
from ..errors import InputError
from ..sweeps.result import Sweep
from .canvas import canvas, checked_size, checked_ylim, side_legend
from .labels import _colors_of, _label_legend, _legends
from .units import axis_label


def _checked(sw, dims: int = 1) -> Sweep:
    """``sw`` if it is a Sweep of at least ``dims`` swept parameters, else an InputError naming it."""
    if not isinstance(sw, Sweep):
        raise InputError(f"sw = {shown(sw)}; allowed: a Sweep (the result of nldyn.sweep)")
    if len(sw.axes) < dims:
        raise InputError("a regime map needs a 2-D sweep: sw has one swept parameter (give param2 and values2)")
    return sw


UNLABELLED = "#3b3b3b"
"""The colour of the section points of results without a legend (a sweep of ``poincare``)."""


def _labelled(sw: Sweep):
    """The sweep's table, if its results carry a label (``legend()``) for a regime strip or map to colour by."""
    df = sw.to_frame()
    if "label" not in df or not _legends(sw.results):
        raise InputError(f"the sweep's results ({type(sw.results[0]).__name__ if sw.results else 'none'}) carry no "
                         "label: a regime strip or map colours each point by its label; allowed: a sweep of classify, "
                         "or of an analysis whose result has a label (PointResult.legend)")
    return df


def _directions(sw: Sweep, direction: str | None) -> list[str]:
    present = sorted({t.direction for t in sw.tasks}, key=["up", "down", "fixed"].index)
    if direction is None:
        return present
    return [choice("direction", direction, tuple(present))]


MIN_BAND = 0.01
"""The narrowest a label's band is drawn in a regime strip, as a fraction of the axis: a run of grid cells narrower
than that (one value among hundreds) is widened about its centre, over its neighbours, so that it stays visible."""


def dot_size(ax, n_values: int) -> float:
    """The diameter in points of a bifurcation diagram's dots: about the spacing of ``n_values`` parameter values
    across ``ax``'s width, within [1.5, 5] (neighbouring columns touch but do not merge; a few columns get dots
    that can be seen)."""
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72
    return float(np.clip(0.9 * width_pt / max(n_values, 1), 1.5, 5.0))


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


def _symlog_threshold(x: np.ndarray, y: np.ndarray) -> float:
    """The linear range of a log-symmetric axis: the median, over the parameter values, of the largest point
    magnitude at each value. The response at most parameter values keeps a linear scale; a swing at the others,
    however far, is compressed logarithmically."""
    keep = np.isfinite(y)
    if not keep.any():
        return 1.0
    values, where = np.unique(x[keep], return_inverse=True)
    largest = np.zeros(values.size)
    np.maximum.at(largest, where, np.abs(y[keep]))
    return float(max(np.median(largest), 1e-300))


def bifurcation(sw: Sweep, coordinate: int | str | None = None, direction: str | None = None, branches=None, *,
                section: str = "period", ylim: tuple[float, float] | None = None, yscale: str = "linear",
                linthresh: float | None = None, marker_size: float | None = None, bands=None, colors=None,
                ax=None) -> Figure:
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
    section : {"period", "base"}
        "period": one point per forcing period (the full-period section, where a period-p response shows p
        points); "base": every base section (a system with several per forcing period, like the gear's 9 mesh
        periods, shows the structure within the period: 9 points for a period-1 response).
    ylim : (float, float), optional
        The vertical range shown (points outside are clipped), e.g. to keep a large swing from flattening the
        rest; default: all points.
    yscale : {"linear", "symlog"}
        "symlog": linear within +- ``linthresh`` and logarithmic beyond, so that a swing orders of magnitude
        larger stays in view without flattening the rest.
    linthresh : float, optional
        The linear range of ``yscale="symlog"``; default the median, over the parameter values, of the largest
        point magnitude at each value (the response at most values is drawn linearly).
    marker_size : float, optional
        Size of the section points (default 3, or 2 beyond 5000 points).
    bands : sequence of (low, high, text), optional
        Reference ranges of the swept parameter (e.g. a paper's regimes), shaded and named at the top of each
        panel.
    colors : mapping, optional
        Label -> colour for every label of the sweep, e.g. ``label_colors`` of the results of several sweeps, so
        that their figures give a label the same colour; default :func:`label_colors` of this sweep's labels.
    ax : Axes or sequence of Axes, optional
        Draw into these (one per direction drawn); default a new figure.

    Returns
    -------
    Figure
        One panel per direction; axes labelled with the declared units; a legend of the labels present, each
        its own colour (:func:`label_colors`).

    Raises
    ------
    InputError
        For an argument outside the allowed values (each named in the message).
    """
    dirs = _directions(_checked(sw), direction)
    reference = _checked_bands(bands)
    section = choice("section", section, ("period", "base"))
    yscale = choice("yscale", yscale, ("linear", "symlog"))
    ylim = checked_ylim(ylim)
    marker_size = checked_size("marker_size", marker_size)
    linthresh = checked_size("linthresh", linthresh)
    k = sw.coordinate if coordinate is None else component("coordinate", coordinate, sw.state_names)
    colors = _colors_of(sw, None, colors)
    unlabelled = not colors  # results without a legend (a sweep of poincare): one colour, no label legend
    if unlabelled:
        colors = {"": UNLABELLED}
    overlay = None
    if branches is not None:
        from .branches import _as_list

        overlay = _as_list(branches)
        if overlay[0].param != sw.axes[0].name or overlay[0].state_names != sw.state_names:
            raise InputError(f"branches in {overlay[0].param!r} of states {overlay[0].state_names}; allowed: branches "
                             f"in the swept {sw.axes[0].name!r} of the sweep's system (states {sw.state_names})")
    fig, axes, own = canvas(ax, len(dirs), (11, 3.2 * len(dirs) + 0.6), sharex=True)
    unit = getattr(sw.results[0], "period_unit", "") if sw.results else ""
    what = (" at the returns to the section" if unit == RETURNS else " at each iteration" if unit == ITERATIONS else
            " at the full-period section" if section == "period" else " at every base section")
    handles = None
    for ax_d, d in zip(axes, dirs):
        x, y, labels = sw.section_points(k, d, which=section)
        size = marker_size or dot_size(ax_d, np.unique(x).size)
        # over branches: a little larger and above the lines (whose dark colours are outside the label palette)
        dots = {"ms": size, "mew": 0} if overlay is None else {"ms": size + 1.5, "mew": 0, "zorder": 3}
        for lab, c in colors.items():
            sel = labels == lab
            if sel.any():
                ax_d.plot(x[sel], y[sel], ls="none", marker="o", color=c, rasterized=True, **dots)
        if overlay is not None:
            from .branches import draw_branches

            handles = draw_branches(ax_d, overlay, k, "section", lw=1.1, zorder=2)
        if yscale == "symlog":
            ax_d.set_yscale("symlog", linthresh=linthresh or _symlog_threshold(x, y), linscale=3.0)
        ax_d.set_ylabel(axis_label(sw.state_names[k], sw.units.get(sw.state_names[k]), what))
        ax_d.set_title(f"sweep {d}" if d != "fixed" else "fixed initial condition", fontsize=9)
        if ylim is not None:
            ax_d.set_ylim(*ylim)
        _xaxis(ax_d, sw.axes[0], sw)
        _draw_bands(ax_d, reference, shade=True)
    if not unlabelled:
        _label_legend(fig, axes, own, colors)
    if handles is not None:
        period_handles, kind_handles = handles
        side_legend(fig, axes, own, period_handles + kind_handles, title="branches: period-p\n(forcing periods)",
                    where="lower")
    if own:
        fig.suptitle(_title(sw, "bifurcation diagram" + (" and continued branches" if overlay else "")))
    return fig


def exponent(sw: Sweep, direction: str | None = None, *, ylim: tuple[float, float] | None = None,
             marker_size: float | None = None, ax=None) -> Figure:
    """Largest Lyapunov exponent, with its standard error, against the first swept parameter.

    Parameters
    ----------
    sw : Sweep
        The result of :func:`nldyn.sweep` (of :func:`nldyn.classify`, whose results carry ``lle``).
    direction : {"up", "down", "fixed"}, optional
        Only this direction; default one series per direction present (initial condition 0).
    ylim : (float, float), optional
        The vertical range shown.
    marker_size : float, optional
        Size of the points (default 3).
    ax : Axes, optional
        Draw into this axes; default a new figure.

    Returns
    -------
    Figure
        The exponent per unit time of the system (1/time unit) with error bars, a line at zero.

    Raises
    ------
    InputError
        For an argument outside the allowed values, or a sweep whose results have no exponent.
    """
    df = _checked(sw).to_frame()
    if "lle" not in df.columns:
        raise InputError(f"sw is a sweep of {sw.analysis!r}, whose results have no 'lle' column; allowed: a sweep "
                         "of an analysis that reports the largest exponent (nldyn.classify)")
    dirs = _directions(sw, direction)
    ylim = checked_ylim(ylim)
    size = checked_size("marker_size", marker_size) or 3.0
    axis = sw.axes[0]
    fig, (ax,), own = canvas(ax, 1, (11, 3.8))
    for d in dirs:
        g = df[(df["direction"] == d) & (df["ic"] == 0)].sort_values(axis.name)
        ax.errorbar(g[axis.name], g["lle"], yerr=g["lle_error"], fmt=".-", ms=size, lw=0.7, capsize=0,
                    label=f"sweep {d}" if d != "fixed" else "fixed initial condition")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel(axis_label("largest Lyapunov exponent", f"1/{sw.time_unit}" if sw.time_unit else "1/time unit"))
    if ylim is not None:
        ax.set_ylim(*ylim)
    _xaxis(ax, axis, sw)
    ax.legend(fontsize=8)
    if own:
        fig.suptitle(_title(sw, "largest Lyapunov exponent"))
    return fig


