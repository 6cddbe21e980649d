"""Figures of continued branches of periodic orbits: the branch against its parameter, stable segments solid,
unstable dashed, one colour per period, bifurcations marked by kind. :func:`draw_branches` draws into an
existing axes (the overlay of :func:`nldyn.plot.bifurcation`)."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .._inputs import choice, component, shown
from ..analysis.orbits.branch import Branch
from ..analysis.orbits.continuation import KINDS
from ..errors import InputError
from ..system import check_system
from .canvas import canvas, checked_size, checked_ylim, side_legend
from .palette import BASE, extended
from .units import axis_label

#: colour of a branch by its period (period-1, period-2, period-4, ... in sorted order; beyond eight periods, more
#: dark colours, each the farthest from those taken): dark colours outside the sweep palette of
#: :func:`nldyn.plot.label_colors`, so that a branch drawn over a sweep's bifurcation diagram is never taken for
#: one of its labels.
PERIOD_COLORS = ("#000000", "#b8860b", "#008b8b", "#8b008b", "#556b2f", "#00008b", "#8b0000", "#696969")
#: marker of each bifurcation kind
KIND_MARKERS = {"SN": "o", "BP": "D", "PD": "^", "NS": "*"}
_Y = ("section", "amplitude")


def _as_list(branches) -> list[Branch]:
    items = [branches] if isinstance(branches, Branch) else list(branches) if isinstance(branches, Sequence) else None
    if not items or not all(isinstance(b, Branch) for b in items):
        raise InputError(f"branches = {shown(branches)}; allowed: a Branch or a non-empty sequence of Branch objects")
    if len({b.param for b in items}) != 1:
        raise InputError(f"branches continued in different parameters {sorted({b.param for b in items})}; allowed: "
                         "one parameter (one horizontal axis)")
    if len({b.state_names for b in items}) != 1:
        raise InputError("branches of systems with different state names; allowed: branches of one system")
    return items


def period_colors(branches) -> dict[int, str]:
    """A different colour per period present in ``branches`` (sorted periods, :data:`PERIOD_COLORS` in order,
    then more dark ones)."""
    periods = sorted({b.period for b in _as_list(branches)})
    return dict(zip(periods, extended(PERIOD_COLORS, len(periods), avoid=BASE, lightness=(0.2, 0.3))))


def _coordinate(branch: Branch, coordinate) -> int:
    if coordinate is None:
        return branch.state_names.index(branch.observable)
    return component("coordinate", coordinate, branch.state_names)


def _runs(stable: np.ndarray) -> list[tuple[int, int, bool]]:
    """(first, last, stable) of each run of points of equal stability (``last`` inclusive)."""
    n = stable.size
    cuts = [0, *(np.flatnonzero(stable[1:] != stable[:-1]) + 1).tolist(), n]
    return [(a, b - 1, bool(stable[a])) for a, b in zip(cuts[:-1], cuts[1:])]


def _switch(branch: Branch, i: int) -> float:
    """Where, in [0, 1] along the segment (i, i + 1), the stability changes: at the located bifurcation on that
    segment if there is one, else where the largest |multiplier|, linear along the segment, crosses 1."""
    on = [bif for bif in branch.bifurcations if bif.after_point == i]
    if on:
        return _where(branch, on[0])[1]
    m = branch.max_abs_multiplier
    return float(np.clip((1.0 - m[i]) / (m[i + 1] - m[i]), 0.0, 1.0)) if m[i + 1] != m[i] else 0.5


def _pieces(branch: Branch, vals: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, bool]]:
    """(x (m,), y (m, c), stable) of each run of equal stability, each extended to the point where the stability
    changes (interpolated on the segment between the runs), so consecutive pieces meet there: no gap, and the
    change drawn where it happens rather than at a branch point."""
    runs = _runs(branch.stable)
    out = []
    for r, (first, last, stable) in enumerate(runs):
        x, y = list(branch.values[first:last + 1]), list(vals[first:last + 1])
        if r > 0:  # start at the change from the previous run
            i = first - 1
            w = _switch(branch, i)
            x.insert(0, (1 - w) * branch.values[i] + w * branch.values[i + 1])
            y.insert(0, (1 - w) * vals[i] + w * vals[i + 1])
        if r < len(runs) - 1:  # end at the change to the next run
            w = _switch(branch, last)
            x.append((1 - w) * branch.values[last] + w * branch.values[last + 1])
            y.append((1 - w) * vals[last] + w * vals[last + 1])
        out.append((np.array(x), np.array(y).reshape(len(x), -1), stable))
    return out


def _curves(branch: Branch, k: int, y: str) -> np.ndarray:
    """(n, m) the plotted quantity: m = p section points of component k, or m = 1 amplitude."""
    if y == "amplitude":
        return branch.amplitude[:, None]
    return branch.sections[:, :, k]


def _where(branch: Branch, bif) -> tuple[int, float]:
    """The branch segment (i, i + 1) a bifurcation lies on and its position w in [0, 1] along it (the
    projection of (state, parameter) onto the chord: well defined at a fold, where the parameter turns)."""
    i = min(max(int(bif.after_point), 0), len(branch) - 2)
    a = np.append(branch.states[i], branch.values[i])
    b = np.append(branch.states[i + 1], branch.values[i + 1])
    x = np.append(bif.state, bif.value)
    chord = b - a
    norm2 = float(chord @ chord)
    w = float(np.clip((x - a) @ chord / norm2, 0.0, 1.0)) if norm2 > 0 else 0.0
    return i, w


def _label_x(param: str, system) -> str:
    unit = ""
    if system is not None and param in getattr(system, "parameter_names", ()):
        unit = system.parameter(param).unit
    return axis_label(param, unit)


def _label_y(branch: Branch, k: int, y: str, system) -> str:
    units = (getattr(system, "state_units", None) if system is not None else None) or ("",) * len(branch.state_names)
    if y == "amplitude":
        j = branch.state_names.index(branch.observable)
        return axis_label(f"amplitude of {branch.observable}", units[j], " (max - min over the orbit)")
    where = " at each iteration" if branch.period_unit == "iterations" else " at phase 0 of each forcing period"
    return axis_label(branch.state_names[k], units[k], where)


def draw_branches(ax, branches, coordinate=None, y: str = "section", colors: dict[int, str] | None = None,
                  lw: float = 1.4, zorder: float = 3) -> tuple[list, list]:
    """Draw ``branches`` into ``ax``; returns (period handles, bifurcation-kind handles) for a legend.

    Each branch is drawn as one line per plotted curve (y="section": the p section points of component
    ``coordinate`` of each orbit; y="amplitude": the observable's range), solid where every multiplier is
    inside the unit circle and dashed elsewhere, in the colour of its period; each bifurcation is marked on
    every curve at its located parameter (interpolated along the branch segment it lies on).
    """
    items = _as_list(branches)
    choice("y", y, _Y)
    if colors is None:  # the periods drawn (a branch that could not start has no line)
        drawn = [b for b in items if len(b)]
        colors = period_colors(drawn) if drawn else {}
    kinds = set()
    for br in items:
        if not len(br):
            continue
        k = _coordinate(br, coordinate)
        vals = _curves(br, k, y)
        color = colors.get(br.period, "k")
        for x, ys, stable in _pieces(br, vals):
            for j in range(ys.shape[1]):
                ax.plot(x, ys[:, j], color=color, lw=lw, ls="-" if stable else "--", zorder=zorder)
        if len(br) < 2:
            continue
        for bif in br.bifurcations:
            i, w = _where(br, bif)
            ys = (1 - w) * vals[i] + w * vals[i + 1]
            ax.plot(np.full(ys.size, bif.value), ys, ls="none", marker=KIND_MARKERS.get(bif.kind, "X"), ms=7,
                    mfc="white", mec="k", mew=1.2, zorder=zorder + 2)
            kinds.add(bif.kind)
    period_handles = [Line2D([], [], color=c, lw=lw, label=f"period-{p}") for p, c in colors.items()]
    # the line styles in a light grey, so that they are not read as one more period's colour
    period_handles += [Line2D([], [], color="0.65", lw=lw, ls="-", label="stable (solid)"),
                       Line2D([], [], color="0.65", lw=lw, ls="--", label="unstable (dashed)")]
    kind_handles = [Line2D([], [], ls="none", marker=KIND_MARKERS[kind], ms=7, mfc="white", mec="k", mew=1.2,
                           label=f"{kind} {KINDS[kind]}") for kind in KIND_MARKERS if kind in kinds]
    return period_handles, kind_handles


def branches(branches, coordinate=None, y: str = "section", ax=None, *, system=None,
             ylim: tuple[float, float] | None = None, line_width: float | None = None) -> Figure:
    """One or several continued branches against their parameter.

    Parameters
    ----------
    branches : Branch or sequence of Branch
        Branches of one system in one parameter (:func:`nldyn.continuation`, :func:`nldyn.switch_branch`,
        :func:`nldyn.continue_branches`), e.g. a period-doubling cascade.
    coordinate : int or str, optional
        State component shown with ``y="section"`` (default: the branches' observable).
    y : {"section", "amplitude"}
        "section": every orbit's p section points at phase 0 of each forcing period, ``sections[:, :, k]``
        (n, p) (what a sweep's bifurcation diagram plots, so a period-p branch is p lines); "amplitude":
        ``amplitude`` (n,), the observable's max - min over the orbit.
    ax : matplotlib Axes, optional
        Draw into this axes (its figure gets the legends and is returned); default: a new figure.
    system : ForcedSystem, optional
        The system the branches belong to: its parameter unit labels the horizontal axis and its
        ``state_units``, if any, the vertical one (a Branch carries names, not units).
    ylim : (float, float), optional
        The vertical range shown.
    line_width : float, optional
        Width of the branch lines, points (default 1.4).

    Returns
    -------
    Figure
        Stable segments solid, unstable dashed (the line is split where the stability changes: at the
        located bifurcation, both parts drawn up to it, so there is no gap); one colour per period, legend
        "period-p (forcing periods)" (iterations for a map); each bifurcation marked on every curve by its kind
        (SN, BP, PD, NS), in a second legend; the other parameters' values above the axes.

    Raises
    ------
    InputError
        For an argument outside the allowed values (each named in the message).
    """
    items = _as_list(branches)
    if system is not None:
        check_system(system)
    ylim = checked_ylim(ylim)
    lw = checked_size("line_width", line_width) or 1.4
    fig, (ax,), own = canvas(ax, 1, (9.5, 4.6))
    period_handles, kind_handles = draw_branches(ax, items, coordinate, y, lw=lw)
    drawn = next((b for b in items if len(b)), items[0])
    k = _coordinate(drawn, coordinate)
    ax.set_xlabel(_label_x(drawn.param, system))
    ax.set_ylabel(_label_y(drawn, k, y, system))
    ax.grid(True, lw=0.4, alpha=0.4)
    fixed = ", ".join(f"{name} = {value:.6g}" for name, value in drawn.params.items() if name != drawn.param)
    ax.set_title("\n".join(textwrap.wrap(fixed, width=115, max_lines=2, placeholder=" ...")), fontsize=8, color="0.3")
    if ylim is not None:
        ax.set_ylim(*ylim)
    side_legend(fig, [ax], own, period_handles, title=f"period-p ({drawn.period_unit})")
    if kind_handles:
        side_legend(fig, [ax], own, kind_handles, title="bifurcation", where="lower")
    empty = [b for b in items if not len(b)]
    if empty:
        ax.text(0.01, 0.01, f"{len(empty)} branch(es) without points: {empty[0].status:.70}", transform=ax.transAxes,
                fontsize=7, color="0.4")
    if own:
        fig.suptitle(f"{drawn.system}: branches of periodic orbits in {drawn.param}")
    return fig
