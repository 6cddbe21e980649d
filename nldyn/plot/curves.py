"""Bifurcation curves in two parameters: :func:`curves` on their own, and :func:`draw_curves` over a regime map
(``regime_map(..., curves=...)``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib import patheffects
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .._inputs import shown
from ..analysis.orbits.curve import CODIM2, Curve
from ..errors import InputError
from ..system import check_system
from .canvas import canvas
from .units import axis_label

#: line style of each curve kind (all drawn black on a white halo, so they read over any label colour)
KIND_STYLES = {"SN": "-", "PD": "--", "NS": "-."}
KIND_NAMES = {"SN": "fold curve (SN)", "PD": "period-doubling curve (PD)", "NS": "torus curve (NS)"}
#: marker of each codimension-2 point
CODIM2_MARKERS = {"CPC": "v", "LPPD": "s", "R1": "P", "R2": "X", "R3": "h", "R4": "d", "LPNS": "p", "PDNS": "*"}
_HALO = [patheffects.withStroke(linewidth=3.2, foreground="white")]


def as_curves(curves) -> list[Curve]:
    items = [curves] if isinstance(curves, Curve) else list(curves) if isinstance(curves, Sequence) else None
    if not items or not all(isinstance(c, Curve) for c in items):
        raise InputError(f"curves = {shown(curves)}; allowed: a Curve or a non-empty sequence of Curve objects")
    return items


def _xy(curve: Curve, x: str, y: str) -> tuple[np.ndarray, np.ndarray, bool]:
    """(x values, y values, swapped) of a curve in the plane (x, y)."""
    if (curve.param, curve.param2) == (x, y):
        return curve.values, curve.values2, False
    if (curve.param2, curve.param) == (x, y):
        return curve.values2, curve.values, True
    raise InputError(f"a curve in ({curve.param}, {curve.param2}) cannot be drawn in the plane ({x}, {y}); allowed: "
                     "curves of these two parameters")


def draw_curves(ax, curves, x: str, y: str) -> list:
    """Draw ``curves`` into ``ax`` (horizontal parameter ``x``, vertical ``y``), their codimension-2 points marked;
    the axes' limits are kept. Returns the legend handles (one per kind and point kind drawn)."""
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    kinds, points = [], []
    for curve in as_curves(curves):
        if not len(curve):
            continue
        xs, ys, swapped = _xy(curve, x, y)
        ax.plot(xs, ys, color="black", linestyle=KIND_STYLES[curve.kind], linewidth=1.4, path_effects=_HALO,
                zorder=4)
        kinds.append(curve.kind)
        for pt in curve.points:
            px, py = (pt.value2, pt.value) if swapped else (pt.value, pt.value2)
            ax.plot([px], [py], marker=CODIM2_MARKERS[pt.kind], color="white", markeredgecolor="black",
                    markersize=8, linestyle="none", zorder=5)
            points.append(pt.kind)
    if ax.has_data():
        ax.set_xlim(xlim)
        ax.set_ylim(ylim)
    handles = [Line2D([], [], color="black", linestyle=KIND_STYLES[k], label=KIND_NAMES[k])
               for k in KIND_STYLES if k in kinds]
    handles += [Line2D([], [], color="white", markeredgecolor="black", marker=CODIM2_MARKERS[k], linestyle="none",
                       label=f"{k}: {CODIM2[k]}") for k in CODIM2_MARKERS if k in points]
    return handles


def curves(curves, *, system=None, ax=None) -> Figure:
    """Bifurcation curves in the plane of their two parameters, with their codimension-2 points.

    Parameters
    ----------
    curves : Curve or sequence of Curve
        From :func:`nldyn.bifurcation_curve`, all in the same two parameters (either order).
    system : ForcedSystem, optional
        Their system: the axes then carry the parameters' units.
    ax : Axes, optional
        Draw into this axes; default a new figure.

    Returns
    -------
    Figure
        Horizontal: the first curve's ``param``; vertical: its ``param2``. Fold curves solid, period-doubling dashed,
        torus dash-dotted; codimension-2 points marked, one legend entry per kind.

    Raises
    ------
    InputError
        For anything but curves, curves of other parameters, or a ``system`` that is not one.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> d = duffing()
    >>> br = nldyn.continuation(d, {"gamma": 0.25}, "gamma", 0.25, 0.28, transient=50)
    >>> pd = next(b for b in br.bifurcations if b.kind == "PD")
    >>> fig = nldyn.plot.curves(nldyn.bifurcation_curve(d, br, pd, "omega", 1.25, max_steps=10), system=d)
    >>> fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()
    ('gamma', 'omega')
    """
    items = as_curves(curves)
    x, y = items[0].param, items[0].param2
    units = {}
    if system is not None:
        check_system(system)
        units = {name: system.parameter(name).unit for name in (x, y) if name in system.parameter_names}
    fig, axes, own = canvas(ax, 1, (6.4, 4.6))
    a = axes[0]
    for c in items:
        if len(c):
            xs, ys, _ = _xy(c, x, y)
            a.plot(xs, ys, alpha=0.0)  # the limits come from every curve
    a.margins(0.06)
    a.autoscale_view()
    handles = draw_curves(a, items, x, y)
    a.set_xlabel(axis_label(x, units.get(x)))
    a.set_ylabel(axis_label(y, units.get(y)))
    a.grid(alpha=0.3)
    if handles:
        a.legend(handles=handles, fontsize=8, loc="best", framealpha=0.9)
    if own:
        a.set_title(f"{items[0].system}: bifurcation curves of the period-{items[0].period} orbits", fontsize=10)
    return fig
