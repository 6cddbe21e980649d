"""Basins of attraction and basin fractions: :func:`basins` (a grid of starts, each cell in the colour of the
attractor it ends on, the attractors drawn over it) and :func:`fractions` (the fraction of each attractor along a
parameter, with the values where something happens marked)."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .._inputs import is_real, shown
from ..analysis.deciding.regimes import Regime
from ..errors import InputError
from ..multistability.along import AttractorsAlong
from ..multistability.catalogue import DIVERGED as DIVERGED_LABEL
from ..multistability.catalogue import UNDECIDED as UNDECIDED_LABEL
from ..multistability.result import Basins, fraction_table, point_text
from .canvas import canvas, side_legend
from .palette import CHAOTIC, DIVERGED, QUASI_PERIODIC, UNRESOLVED, extended, periodic_colors
from .units import axis_label


def attractor_colors(attractors) -> list[str]:
    """One colour per attractor, all different: periodic ones from the shared periodic palette in order, the first
    quasi-periodic and the first chaotic one in their regime colours, any further non-periodic ones from the
    extended palette."""
    periodic = [a for a in attractors if a.regime is Regime.PERIODIC]
    colours = dict(zip((a.id for a in periodic), periodic_colors(len(periodic))))
    fixed = {Regime.QUASI_PERIODIC: QUASI_PERIODIC, Regime.CHAOTIC: CHAOTIC}
    others = [a for a in attractors if a.regime is not Regime.PERIODIC]
    used = set()
    spare = iter(extended([], len(others), avoid=[*colours.values(), *fixed.values(), UNRESOLVED, DIVERGED]))
    for a in others:
        colour = fixed.get(a.regime)
        if colour is None or colour in used:
            colour = next(spare)
        used.add(colour)
        colours[a.id] = colour
    return [colours[a.id] for a in attractors]


def _outcome_colors(labels: np.ndarray, attractors) -> dict[int, str]:
    colours = dict(zip((a.id for a in attractors), attractor_colors(attractors)))
    if np.any(labels == DIVERGED_LABEL):
        colours[DIVERGED_LABEL] = DIVERGED
    if np.any(labels == UNDECIDED_LABEL):
        colours[UNDECIDED_LABEL] = UNRESOLVED
    return colours


def basins(result: Basins, *, show_attractors: bool = True, ax=None) -> Figure:
    """The basins of a 2-D grid of starts: each start's cell in its attractor's colour (diverged black, undecided
    grey), the attractors' section points drawn over them (white circles with their id; a quasi-periodic or chaotic
    one as small black dots), and a legend of every outcome with its fraction.

    Parameters
    ----------
    result : Basins
        From :func:`nldyn.basins`, on a grid of two components.
    show_attractors : bool
        Draw the attractors' points (projected onto the grid's two components).
    ax : Axes, optional
        Draw into this axes; default a new figure.

    Returns
    -------
    Figure
    """
    if not isinstance(result, Basins):
        raise InputError(f"result = {shown(result)}; allowed: the Basins that nldyn.basins returns")
    if len(result.axes) != 2:
        raise InputError(f"the basins are on a grid of {len(result.axes)} component(s) "
                         f"({', '.join(result.components)}); allowed: 2 (compute a 2-D slice with "
                         "nldyn.basins(..., grid={two components}))")
    if not isinstance(show_attractors, bool):
        raise InputError(f"show_attractors = {shown(show_attractors)}; allowed: True or False")
    fig, axes, own = canvas(ax, 1, (10.0, 6.0))
    ax = axes[0]
    colours = _outcome_colors(result.labels, result.attractors)
    order = list(colours)
    codes = np.vectorize({label: k for k, label in enumerate(order)}.get)(result.labels)
    x, y = result.axes
    ax.pcolormesh(_edges(x), _edges(y), codes.T, cmap=ListedColormap([colours[k] for k in order]), vmin=-0.5,
                  vmax=len(order) - 0.5, shading="flat", rasterized=True)
    i, j = (result.state_names.index(c) for c in result.components)
    handles = []
    table = fraction_table(result.labels, result.attractors).set_index("attractor")
    for label in order:
        row = table.loc[label]
        name = row["label"] if label < 0 else f"{label}: {result.attractors[label].describe()}"
        handles.append(Patch(facecolor=colours[label], edgecolor="0.3", label=f"{name} ({row['fraction']:.1%})"))
    if show_attractors:
        for a in result.attractors:
            if a.regime is Regime.PERIODIC:
                ax.scatter(a.points[:, i], a.points[:, j], s=46, c="white", edgecolors="black", linewidths=1.0,
                           zorder=3)
                for p in a.points:  # ids alternate above and below their point, so neighbours do not touch
                    ax.annotate(str(a.id), (p[i], p[j]), xytext=(-11, -11) if a.id % 2 == 0 else (5, 4),
                                textcoords="offset points", fontsize=8, color="black", zorder=4)
            else:
                ax.scatter(a.points[:, i], a.points[:, j], s=2, c="black", zorder=3)
        handles.append(Line2D([], [], marker="o", linestyle="", markerfacecolor="white", markeredgecolor="black",
                              label="attractor (section points)"))
    ax.set_xlim(_edges(x)[[0, -1]])
    ax.set_ylim(_edges(y)[[0, -1]])
    ax.set_xlabel(axis_label(result.components[0], result.units.get(result.components[0]), " at the start"))
    ax.set_ylabel(axis_label(result.components[1], result.units.get(result.components[1]), " at the start"))
    _title(fig, ax, own, f"basins of {result.system} at {point_text(result.params, result.meta)}: {x.size} x "
           f"{y.size} starts")
    side_legend(fig, axes, own, handles, title="ends on")
    return fig


def fractions(along: AttractorsAlong, *, marks=None, ax=None) -> Figure:
    """The basin fraction of every attractor followed along the parameter, with its 95 % interval.

    Parameters
    ----------
    along : AttractorsAlong
        From :func:`nldyn.basins_continuation`.
    marks : sequence of (value, text), optional
        Parameter values to mark with a dashed line and a text at the top (e.g. the folds
        :func:`nldyn.continuation` located).
    ax : Axes, optional
        Draw into this axes; default a new figure.

    Returns
    -------
    Figure
    """
    if not isinstance(along, AttractorsAlong):
        raise InputError(f"along = {shown(along)}; allowed: the AttractorsAlong that nldyn.basins_continuation returns")
    marks = _checked_marks(marks, along.values)
    fig, axes, own = canvas(ax, 1, (10.0, 4.8))
    ax = axes[0]
    frame = along.to_frame()
    tracks = sorted(t for t in frame["track"].unique() if t >= 0)
    colours = dict(zip(tracks, periodic_colors(len(tracks))))
    colours.update({DIVERGED_LABEL: DIVERGED, UNDECIDED_LABEL: UNRESOLVED})
    handles = []
    for t in [*tracks, DIVERGED_LABEL, UNDECIDED_LABEL]:
        rows = frame[frame["track"] == t]
        if rows.empty:
            continue
        name = rows["label"].iloc[0] if t < 0 else f"track {t}: {along.attractor(t).describe()}"
        err = np.vstack([rows["fraction"] - rows["low"], rows["high"] - rows["fraction"]])
        ax.errorbar(rows[along.param], rows["fraction"], yerr=err, color=colours[t], marker="o", markersize=4,
                    linewidth=1.3, capsize=2)
        handles.append(Line2D([], [], color=colours[t], marker="o", markersize=4, label=name))
    for value, text in marks:
        ax.axvline(value, color="0.35", linestyle="--", linewidth=0.9)
        ax.annotate(text, (value, 0.5), xycoords=("data", "axes fraction"), xytext=(2, 0), textcoords="offset points",
                    fontsize=8, rotation=90, va="center", color="0.25",
                    bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel(axis_label(along.param, along.units.get(along.param)))
    ax.set_ylabel("basin fraction [–]")
    fixed = point_text(along.results[0].params, {"changed_params": [k for k in
                                                                     along.results[0].meta.get("changed_params", [])
                                                                     if k != along.param]})
    _title(fig, ax, own, f"basin fractions of {along.system} along {along.param} ({fixed})")
    ax.grid(alpha=0.3)
    side_legend(fig, axes, own, handles, title="attractor")
    return fig


def _title(fig: Figure, ax, own: bool, text: str) -> None:
    """On the plot's own figure a title across the whole figure (the legend beside the axes would cut an axes
    title short); in the caller's axes, the axes' title."""
    if own:
        fig.suptitle(text, x=0.01, ha="left", fontsize=10)
    else:
        ax.set_title(text, fontsize=10)


def _checked_marks(marks, values) -> list[tuple[float, str]]:
    """(value, text) pairs with each value inside the followed range [values[0], values[-1]]."""
    if marks is None:
        return []
    allowed = (f"a sequence of (value, text) pairs, each value a number in [{values[0]:g}, {values[-1]:g}] (the "
               "parameter range followed) and each text a string")
    try:
        out = [(float(v), t) for v, t in marks if is_real(v) and isinstance(t, str)]
        if len(out) != len(marks) or not all(values[0] <= v <= values[-1] for v, _ in out):
            raise TypeError
    except (TypeError, ValueError):
        raise InputError(f"marks = {shown(marks)}; allowed: {allowed}") from None
    return out


def _edges(values: np.ndarray) -> np.ndarray:
    inner = 0.5 * (values[1:] + values[:-1])
    return np.concatenate([[2 * values[0] - inner[0]], inner, [2 * values[-1] - inner[-1]]])
