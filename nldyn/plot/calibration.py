"""Calibration figures: a score or a found boundary over a plane of two parameters (sensitivity maps)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from .canvas import canvas, new_figure
from .units import axis_label


def _axis_values(frame: pd.DataFrame, name: str) -> np.ndarray:
    return np.unique(frame[name].to_numpy(dtype=float))


def _is_log(values: np.ndarray) -> bool:
    return bool(values.size > 2 and values.min() > 0
                and np.allclose(np.diff(np.log(values)), np.log(values[1] / values[0]), rtol=1e-2))


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around grid values: midpoints (geometric on a log axis); the outer cells end at the first
    and last value, so no cell reaches beyond the searched range."""
    v = np.log(values) if log else values
    if v.size == 1:
        e = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        e = np.concatenate([[v[0]], 0.5 * (v[1:] + v[:-1]), [v[-1]]])
    return np.exp(e) if log else e


def calibration_map(frame: pd.DataFrame, x: str, y: str, columns: list[str], *, titles: list[str] | None = None,
                    units: dict[str, str] | None = None, best: dict | None = None, ncols: int = 4,
                    score_limits: tuple[float, float] = (0.0, 1.0),
                    boundary_limits: tuple[float, float] | None = None, limits: dict | None = None,
                    score_label: str = "agreement", boundary_label: str = "Omega",
                    boundary_ticks=None, xlog: bool | None = None, ylog: bool | None = None, ax=None) -> Figure:
    """One panel per entry of ``columns`` over the grid (``x``, ``y``) of ``frame`` (one row per grid point).

    Parameters
    ----------
    frame : DataFrame
        Rows of ``nldyn.calibration.score_readings`` over the product of the x and y values.
    x, y : str
        The parameters of the plane (log axes where the values are geometrically spaced).
    columns : list of str
        Columns to draw. A column whose name starts with "boundary" is drawn on a log colour scale of the
        swept parameter; the others on ``score_limits``. Missing values (NaN: no boundary found) are white.
    titles : list of str, optional
        Panel titles (default: the column names).
    units : mapping, optional
        Units of x and y for the axis labels.
    best : mapping, optional
        A reading to mark with a cross (e.g. the calibration's best).
    score_limits, boundary_limits : (low, high)
        Colour ranges of the score panels and (log scale, default the data's range) of the boundary panels.
    limits : mapping, optional
        Column -> (low, high): a colour range for that panel alone.
    score_label, boundary_label : str
        Colour-bar labels of the score and the boundary panels.
    boundary_ticks : sequence of float, optional
        Colour-bar ticks of the boundary panels (e.g. the published boundaries).
    xlog, ylog : bool, optional
        Log axes (default: where the values are geometrically spaced).
    ax : Axes or sequence of Axes, optional
        Draw the panels into these (one per column); default a new figure of ``ncols`` panels per row.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per column with its colour bar; the reading ``best`` marked.
    """
    from matplotlib.colors import LogNorm

    xs, ys = _axis_values(frame, x), _axis_values(frame, y)
    xlog = _is_log(xs) if xlog is None else xlog
    ylog = _is_log(ys) if ylog is None else ylog
    xe, ye = _edges(xs, xlog), _edges(ys, ylog)
    rows = -(-len(columns) // ncols)
    if ax is None:
        fig = new_figure((3.3 * min(ncols, len(columns)), 2.9 * rows))
        axes = fig.subplots(rows, min(ncols, len(columns)), squeeze=False).ravel()
    else:
        fig, axes, _ = canvas(ax, len(columns), (0, 0))
    units = units or {}
    for panel, col, title in zip(axes, columns, titles or columns):
        grid = frame.pivot_table(index=y, columns=x, values=col, aggfunc="first").reindex(index=ys, columns=xs)
        z = np.ma.masked_invalid(grid.to_numpy(dtype=float))
        if col.startswith("boundary"):
            finite = z.compressed()
            span = (finite.min(), finite.max()) if finite.size else (1, 10)
            lim = (limits or {}).get(col) or boundary_limits or span
            mesh = panel.pcolormesh(xe, ye, z, shading="flat", cmap="viridis", norm=LogNorm(*lim))
            bar = fig.colorbar(mesh, ax=panel, shrink=0.85, format="%.3g", label=boundary_label)
            if boundary_ticks is not None:
                bar.set_ticks([t for t in boundary_ticks if lim[0] <= t <= lim[1]])
        else:
            lo, hi = (limits or {}).get(col) or score_limits
            mesh = panel.pcolormesh(xe, ye, z, shading="flat", cmap="magma", vmin=lo, vmax=hi)
            fig.colorbar(mesh, ax=panel, shrink=0.85, format="%.3g", label=score_label)
        panel.set_xscale("log" if xlog else "linear")
        panel.set_yscale("log" if ylog else "linear")
        panel.set_xlabel(axis_label(x, units.get(x)))
        panel.set_ylabel(axis_label(y, units.get(y)))
        panel.set_title(title, fontsize=9)
        if best is not None:
            panel.plot([best[x]], [best[y]], marker="x", color="cyan", markersize=8, mew=2)
    for panel in axes[len(columns):]:
        panel.set_visible(False)
    return fig
