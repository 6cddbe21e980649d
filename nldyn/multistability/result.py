"""The frozen results of a basin computation: :class:`Basins` (a grid of starts) and :class:`Fractions` (random
starts), and the fraction of each outcome with its sampling error."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._show import Shown, number
from ..params import ParamVector
from .catalogue import OUTCOME_NAMES, Attractor
from .measures import BasinEntropy, UncertaintyExponent, basin_entropy, uncertainty_exponent

Z95 = 1.959963984540054
"""The two-sided 95 % quantile of the normal distribution: the Wilson intervals of the fractions."""


def outcome_name(label: int, attractors: tuple[Attractor, ...]) -> str:
    """The text of a label: the attractor's classification label, or "diverged" / "undecided"."""
    return OUTCOME_NAMES[label] if label < 0 else attractors[label].label


def grid_starts(axes, components, base_state: np.ndarray, state_names) -> np.ndarray:
    """The starts of a grid, shape (len(axes[0]), ..., dim): ``base_state`` with each of ``components`` set to its
    axis' values."""
    mesh = np.meshgrid(*axes, indexing="ij")
    out = np.broadcast_to(base_state, (*mesh[0].shape, base_state.size)).copy()
    for k, name in enumerate(components):
        out[..., state_names.index(name)] = mesh[k]
    return out


def fraction_table(labels: np.ndarray, attractors: tuple[Attractor, ...]) -> pd.DataFrame:
    """One row per outcome (every attractor, then "diverged" and "undecided" if they occur): ``count``,
    ``fraction``, its standard error sqrt(f (1 - f) / n) and the Wilson 95 % interval ``low`` - ``high`` (Wilson,
    J. Am. Stat. Assoc. 22, 209, 1927), treating the starts as independent samples of the region."""
    flat = np.asarray(labels).reshape(-1)
    n = flat.size
    rows = []
    for label in [a.id for a in attractors] + [k for k in OUTCOME_NAMES if np.any(flat == k)]:
        count = int(np.sum(flat == label))
        f = count / n
        centre = (f + Z95**2 / (2 * n)) / (1 + Z95**2 / n)
        half = Z95 * math.sqrt(f * (1 - f) / n + Z95**2 / (4 * n * n)) / (1 + Z95**2 / n)
        rows.append({"attractor": label, "label": outcome_name(label, attractors), "count": count, "fraction": f,
                     "error": math.sqrt(f * (1 - f) / n), "low": min(f, max(0.0, centre - half)),
                     "high": max(f, min(1.0, centre + half))})  # min / max: rounding at f = 0 or 1
    return pd.DataFrame(rows)


@dataclass(frozen=True, repr=False)
class _Outcomes(Shown):
    """What Basins and Fractions share: the attractors, each start's label and how it was decided."""

    system: str
    params: ParamVector
    components: tuple[str, ...]
    state_names: tuple[str, ...]
    attractors: tuple[Attractor, ...]
    labels: np.ndarray
    steps: np.ndarray
    classified: np.ndarray
    period_unit: str
    meta: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)

    @property
    def fractions(self) -> dict[str, float]:
        """Fraction of the starts in each outcome, keyed by ``"<id>: <label>"`` (attractors) or "diverged" /
        "undecided"; they sum to 1."""
        table = fraction_table(self.labels, self.attractors)
        return {(r.label if r.attractor < 0 else f"{r.attractor}: {r.label}"): r.fraction for r in table.itertuples()}

    def fractions_frame(self) -> pd.DataFrame:
        """The fraction of every outcome with its error and 95 % interval (``fraction_table``)."""
        return fraction_table(self.labels, self.attractors)

    def attractors_frame(self) -> pd.DataFrame:
        """One row per attractor (:meth:`nldyn.multistability.Attractor.row`) with its fraction."""
        table = fraction_table(self.labels, self.attractors).set_index("attractor")
        rows = [{**a.row(), "fraction": table.loc[a.id, "fraction"], "fraction_error": table.loc[a.id, "error"]}
                for a in self.attractors]
        columns = ["attractor", "label", "regime", "period", "amplitude", "size", "capture_radius", "points",
                   "orbit_status",
                   "max_abs_multiplier", "found_in_round", "fraction", "fraction_error"]
        return pd.DataFrame(rows) if rows else pd.DataFrame(columns=columns)  # every start diverged: no rows

    def _lines(self) -> list[str]:
        table = fraction_table(self.labels, self.attractors)
        lines = []
        for r in table.itertuples():
            name = r.label if r.attractor < 0 else f"{r.attractor}: {self.attractors[r.attractor].describe()}"
            lines.append(f"  {name:<50} {r.fraction:8.4f} +- {r.error:.4f}  (95 %: {r.low:.4f}-{r.high:.4f})")
        n_cls = int(np.sum(self.classified))
        tracked = ~self.classified
        mean = (f" (mean {number(float(np.mean(self.steps[tracked])))} {self.period_unit})" if np.any(tracked)
                else "")
        lines.append(f"  {self.labels.size} starts: {self.labels.size - n_cls} decided by tracking{mean}, {n_cls} "
                     "classified in full")
        return lines


@dataclass(frozen=True, repr=False)
class Basins(_Outcomes):
    """The basins of attraction on a grid of starts (:func:`nldyn.basins`).

    Attributes
    ----------
    system : str
        The system's name.
    params : ParamVector
        The parameter point.
    components : tuple of str
        The state components the grid spans, one per axis.
    state_names : tuple of str
        Every state component (the columns of ``base_state`` and of an attractor's points).
    axes : tuple of ndarray
        The grid values of each component, in its state unit.
    base_state : ndarray, shape (dim,)
        The state the starts share outside the grid's components.
    attractors : tuple of Attractor
        Every attractor found, id 0, 1, ... (:class:`~nldyn.multistability.Attractor`).
    labels : ndarray of int, shape (len(axes[0]), len(axes[1]), ...)
        The outcome of each start: an attractor id, -1 "diverged" or -2 "undecided".
    steps : ndarray of int, same shape
        Map steps (``period_unit``) a start was tracked until an attractor captured it (or it diverged).
    classified : ndarray of bool, same shape
        True where the start was classified in full (a discovery start, or one no attractor captured within
        ``numerics.basin_max_periods``).
    period_unit : str
        What a map step is ("forcing periods", "returns to the section", "iterations").
    meta : dict
        How it ran: wall time, where, stage tasks computed and reused, rounds.
    units : dict
        The unit of every state component and parameter, as the system declares them (the figures' axes).

    Examples
    --------
    >>> import numpy as np, nldyn
    >>> from nldyn.models import duffing
    >>> axis = np.linspace(-2, 2, 6)
    >>> b = nldyn.basins(duffing(), {"gamma": 0.0}, {"x": axis, "v": axis}, workers=1, progress=False)
    >>> b.labels.shape, sorted(b.fractions.values())
    ((6, 6), [0.5, 0.5])
    >>> b.to_frame().columns.tolist()
    ['x', 'v', 'attractor', 'outcome', 'steps', 'classified']
    """

    axes: tuple[np.ndarray, ...] = ()
    base_state: np.ndarray = field(default_factory=lambda: np.empty(0))

    def starts(self) -> np.ndarray:
        """Every start, shape labels.shape + (dim,)."""
        return grid_starts(self.axes, self.components, self.base_state, self.state_names)

    def entropy(self, box: int = 5) -> BasinEntropy:
        """Basin entropy S_b and boundary basin entropy S_bb with boxes of ``box`` cells (Daza et al. 2016)."""
        return basin_entropy(self.labels, box)

    def uncertainty_exponent(self, cells=None) -> UncertaintyExponent:
        """The uncertainty exponent of the grid's boundaries (McDonald et al. 1985; ``cells`` as in
        :func:`nldyn.multistability.uncertainty_exponent`)."""
        return uncertainty_exponent(self.labels, cells)

    def to_frame(self) -> pd.DataFrame:
        """One row per start: its grid components, ``attractor`` (the label), ``outcome`` (its text), ``steps`` and
        ``classified``."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        flat = self.labels.reshape(-1)
        frame = {name: mesh[k].reshape(-1) for k, name in enumerate(self.components)}
        names = {label: outcome_name(int(label), self.attractors) for label in np.unique(flat)}
        frame.update(attractor=flat, outcome=[names[v] for v in flat], steps=self.steps.reshape(-1),
                     classified=self.classified.reshape(-1))
        return pd.DataFrame(frame)

    def _short(self) -> str:
        shape = " x ".join(str(a.size) for a in self.axes)
        grid = f"{shape} grid of {', '.join(self.components)}"
        return f"Basins({self.system!r}: {grid}, {len(self.attractors)} attractors)"

    def __str__(self) -> str:
        shape = " x ".join(str(a.size) for a in self.axes)
        head = f"basins of {self.system} at {point_text(self.params, self.meta)}: {shape} grid of " \
               f"{', '.join(self.components)}"
        return "\n".join([head, *self._lines()])


@dataclass(frozen=True, repr=False)
class Fractions(_Outcomes):
    """Basin fractions from random starts (:func:`nldyn.basin_fractions`).

    Attributes
    ----------
    system : str
        The system's name.
    params : ParamVector
        The parameter point.
    components : tuple of str
        The state components drawn at random (the keys of ``box``).
    state_names : tuple of str
        Every state component (the columns of ``starts``).
    attractors : tuple of Attractor
        Every attractor found, id 0, 1, ...
    labels : ndarray of int, shape (n,)
        The outcome of each start: an attractor id, -1 "diverged" or -2 "undecided".
    steps : ndarray of int, shape (n,)
        Map steps a start was tracked until it was decided.
    classified : ndarray of bool, shape (n,)
        True where the start was classified in full.
    period_unit : str
        What a map step is.
    meta : dict
        How it ran.
    units : dict
        The unit of every state component and parameter.
    starts : ndarray, shape (n, dim)
        The starts, drawn uniformly from ``box`` with ``numerics.seed``.
    box : dict
        Component -> (low, high), the region sampled.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> f = nldyn.basin_fractions(duffing(), {"gamma": 0.0}, {"x": (-2, 2)}, n=30, workers=1, progress=False)
    >>> f.to_frame().columns.tolist()
    ['attractor', 'label', 'count', 'fraction', 'error', 'low', 'high']
    >>> int(f.to_frame()["count"].sum())
    30
    """

    starts: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))
    box: dict = field(default_factory=dict)

    def to_frame(self) -> pd.DataFrame:
        """One row per outcome: count, fraction, error and the Wilson 95 % interval (``fraction_table``)."""
        return fraction_table(self.labels, self.attractors)

    def samples_frame(self) -> pd.DataFrame:
        """One row per start: its state, ``attractor``, ``steps`` and ``classified``."""
        frame = {name: self.starts[:, k] for k, name in enumerate(self.state_names)}
        frame.update(attractor=self.labels, steps=self.steps, classified=self.classified)
        return pd.DataFrame(frame)

    def _short(self) -> str:
        return f"Fractions({self.system!r}: {self.labels.size} starts, {len(self.attractors)} attractors)"

    def __str__(self) -> str:
        box = ", ".join(f"{k} in [{number(lo)}, {number(hi)}]" for k, (lo, hi) in self.box.items())
        return "\n".join([f"basin fractions of {self.system} at {point_text(self.params, self.meta)}: {box}",
                          *self._lines()])


def point_text(params: ParamVector, meta: dict) -> str:
    """The parameter point in a line: the parameters that differ from the system's defaults (``meta``'s
    ``changed_params``), or "its defaults"."""
    names = meta.get("changed_params", list(params)[:4])
    return ", ".join(f"{k} = {number(float(params[k]))}" for k in names) or "its defaults"
