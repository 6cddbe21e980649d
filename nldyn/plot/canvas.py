"""Where a plot function draws: a new figure of its own, or axes the caller gives (``ax=``), and the pieces every
plot function checks the same way (``ylim``, marker size) or places the same way (its legends)."""

from __future__ import annotations

import io
import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .._inputs import is_real, shown
from ..errors import InputError


class ShownFigure(Figure):
    """A matplotlib Figure that a notebook shows as an image when it is a cell's value.

    Jupyter draws a plain ``Figure`` only once pyplot has set up its inline backend; nldyn never imports pyplot
    (its figures need no display), so without this a cell ending in ``nldyn.plot.bifurcation(sw)`` showed
    ``<Figure size 1100x700 with 2 Axes>``.
    """

    def _repr_png_(self) -> bytes:
        buffer = io.BytesIO()
        self.savefig(buffer, format="png", dpi=100)
        return buffer.getvalue()


def new_figure(figsize: tuple[float, float]) -> ShownFigure:
    """An empty figure of ``figsize`` inches with the constrained layout, shown as an image in notebooks."""
    return ShownFigure(figsize=figsize, layout="constrained")


def canvas(ax, count: int, figsize: tuple[float, float], *, across: bool = False,
           **subplots) -> tuple[Figure, list[Axes], bool]:
    """The figure and the ``count`` axes to draw into, and whether the figure is the plot function's own.

    Parameters
    ----------
    ax : None, Axes or sequence of Axes
        None: a new figure of size ``figsize`` (inches, constrained layout) with ``count`` axes, stacked (or
        side by side with ``across``). Otherwise the caller's axes: one Axes when ``count`` is 1, else a
        sequence of exactly ``count`` Axes of one figure.
    count : int
        How many panels the plot draws.
    figsize : (float, float)
        Size of a new figure, inches.
    across : bool
        Panels side by side rather than stacked.
    **subplots
        Passed to ``Figure.subplots`` for a new figure (e.g. ``width_ratios``, ``sharex``).
    """
    if ax is None:
        fig = new_figure(figsize)
        shape = (1, count) if across else (count, 1)
        return fig, list(np.ravel(fig.subplots(*shape, squeeze=False, **subplots))), True
    given = [ax] if isinstance(ax, Axes) else list(ax) if isinstance(ax, (list, tuple, np.ndarray)) else None
    panels = "an Axes" if count == 1 else f"a sequence of {count} Axes of one figure (one per panel)"
    if given is None or len(given) != count or not all(isinstance(a, Axes) for a in given) \
            or len({id(a.figure) for a in given}) != 1:
        raise InputError(f"ax = {shown(ax)}; allowed: None (a new figure) or {panels}")
    return given[0].figure, given, False


def checked_ylim(ylim) -> tuple[float, float] | None:
    """``ylim`` as (low, high), or an InputError naming it."""
    if ylim is None:
        return None
    if not (isinstance(ylim, (tuple, list)) and len(ylim) == 2 and all(map(is_real, ylim)) and ylim[0] < ylim[1]):
        raise InputError(f"ylim = {shown(ylim)}; allowed: None or (low, high), finite, low < high")
    return float(ylim[0]), float(ylim[1])


def checked_size(name: str, value) -> float | None:
    """A marker size or line width: None (the default) or a positive number."""
    if value is not None and not (is_real(value) and value > 0):
        raise InputError(f"{name} = {shown(value)}; allowed: None or a positive number")
    return None if value is None else float(value)


def side_legend(fig: Figure, axes: list[Axes], own: bool, handles: list, *, title: str, where: str = "upper") -> None:
    """A legend right of the panels. On the plot's own figure, outside the axes in as many columns as its
    entries need to fit the figure's height (8-point entries take about 13 points each); in the caller's
    axes, just right of the last one (its figure's layout keeps it in view if it is constrained)."""
    style = {"fontsize": 8, "title": title, "title_fontsize": 8}
    if own:
        rows = max(1, int((fig.get_figheight() * 72 - 36) // 13))
        fig.legend(handles=handles, loc=f"outside right {where}", ncols=max(1, math.ceil(len(handles) / rows)),
                   **style)
    else:
        anchor = (1.01, 1.0) if where == "upper" else (1.01, 0.0)
        axes[-1].legend(handles=handles, loc=f"{where} left", bbox_to_anchor=anchor, borderaxespad=0, **style)
