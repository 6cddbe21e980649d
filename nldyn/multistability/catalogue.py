"""The attractors a basin computation knows, and in which of them a section point lies.

An :class:`Attractor` is a classified response of the map at the basin's parameter point, kept as the section
points it visits: the p points of a periodic orbit (Newton-refined where classify confirmed it), or the measured
section cloud of a quasi-periodic or chaotic response. A :class:`Catalogue` holds them with a capture radius
each and answers :meth:`Catalogue.which` for a batch of section points; the tracking of a start
(nldyn/multistability/tracking.py) labels it once enough consecutive points lie in one attractor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._show import Shown, number
from ..analysis.deciding.attractors import same_attractor
from ..analysis.deciding.classification import Classification
from ..analysis.deciding.regimes import Regime
from ..analysis.running.engine import make_run
from ..analysis.signals.periodicity import difference, extent_scale
from ..numerics import Numerics

DIVERGED = -1
"""Label of a start whose trajectory diverged (left ``numerics.runaway_bound`` or became non-finite)."""
UNDECIDED = -2
"""Label of a start that no attractor captured and whose full classification did not decide its regime either
(``Regime.UNRESOLVED``): kept in the grid and in the fractions, never dropped."""
OUTCOME_NAMES = {DIVERGED: "diverged", UNDECIDED: "undecided"}
"""What the two negative labels mean."""


@dataclass(frozen=True, repr=False)
class Attractor(Shown):
    """One attractor found at the basin's parameter point.

    Attributes
    ----------
    id : int
        Its label in the basin grid (0, 1, ... in the order found).
    label : str
        The classification's label ("period-1 (9 maxima)", "chaotic", ...).
    regime : Regime
        Periodic, quasi-periodic or chaotic.
    period : int or None
        Period in map steps (forcing periods, returns or iterations) of a periodic attractor.
    points : ndarray, shape (m, dim)
        The section points it visits: a periodic orbit's p points, or the measured section points of a
        quasi-periodic or chaotic response.
    size : float
        Its size (the largest range of a state component over the classification's window; an angle's at most
        2 pi), in state units: the scale of its capture radius.
    radius : float
        The capture radius (max norm, state units): ``basin_capture_tol`` times the larger of ``size`` and the span of
        the starts (a periodic attractor: a stable fixed point has no size of its own), or ``basin_cloud_tol``
        times ``size`` (a quasi-periodic or chaotic one), and at most a third of the distance to the nearest other
        attractor's points.
    needed : int
        Consecutive section points inside ``radius`` that label a start with it.
    classification : Classification
        The full classification it was found by (its evidence, its Floquet-refined orbit in ``orbit``).
    seed : ndarray, shape (dim,)
        The start that classification began from.
    found_in_round : int
        The discovery round that found it (0: the first).
    """

    id: int
    label: str
    regime: Regime
    period: int | None
    points: np.ndarray
    size: float
    radius: float
    needed: int
    classification: Classification
    seed: np.ndarray
    found_in_round: int

    @property
    def orbit(self):
        """The Newton-refined periodic orbit (``Refinement``: its state, multipliers, stability), or None."""
        return self.classification.orbit

    @property
    def amplitude(self) -> float:
        """The peak-to-peak range of the classification's observable over its window (state units): what tells
        coexisting attractors of one label apart."""
        return float(self.classification.amplitude)

    def describe(self) -> str:
        """The label and the observable's amplitude, e.g. "period-1 (9 maxima), u amplitude 146.3"."""
        c = self.classification
        return f"{self.label}, {c.observable} amplitude {number(self.amplitude)}"

    def row(self) -> dict:
        """One table row: id, label, regime, period, the observable's amplitude, size and capture radius (state
        units), points, the orbit's status and largest |multiplier|, and the seed."""
        orbit = self.orbit
        return {"attractor": self.id, "label": self.label, "regime": str(self.regime), "period": self.period,
                "amplitude": self.amplitude, "size": self.size, "capture_radius": self.radius,
                "points": int(self.points.shape[0]),
                "orbit_status": None if orbit is None else orbit.status,
                "max_abs_multiplier": None if orbit is None else orbit.max_abs_multiplier,
                "found_in_round": self.found_in_round,
                **{f"seed_{k}": float(x) for k, x in enumerate(self.seed)}}

    def _short(self) -> str:
        m = self.points.shape[0]
        return f"Attractor({self.id}: {self.describe()}, {m} point{'s' if m != 1 else ''})"


def is_attractor(c: Classification) -> bool:
    """Whether a classification describes an attractor a start can be captured by: periodic, quasi-periodic or
    chaotic (not diverged, not unresolved)."""
    return c.regime in (Regime.PERIODIC, Regime.QUASI_PERIODIC, Regime.CHAOTIC)


def attractor_points(system, params, settings, c: Classification) -> np.ndarray:
    """The section points of the attractor ``c`` describes, (m, dim): for a periodic response the p points of its
    orbit (iterated from the Newton-refined state when classify confirmed a stable orbit, else its last p
    measured section points); otherwise every measured section point."""
    p = c.period
    if c.regime is not Regime.PERIODIC or p is None:
        return np.array(c.sections, dtype=float)
    orbit = c.orbit
    if orbit is None or orbit.status != "converged" or not orbit.stable or orbit.period != p:
        return np.array(c.sections[-p:], dtype=float)
    run = make_run(system, params, settings.replace(u0=orbit.state, transient=0))
    later = run.advance_periods(p - 1) if p > 1 else np.empty((0, system.dim))
    return np.vstack([np.asarray(orbit.state, dtype=float)[None, :], later])


class Catalogue:
    """The attractors known so far, with their capture radii; picklable (it travels to worker processes).
    ``span``: the largest range of a state component over the starts (state units), the least scale of a periodic
    attractor's capture radius."""

    def __init__(self, attractors: tuple[Attractor, ...], angles: tuple[int, ...], span: float):
        self.attractors = attractors
        self.angles = tuple(angles)
        self.span = float(span)
        self.needed = {a.id: a.needed for a in attractors}
        # every attractor's points in one array, with the owner and the radius of each, for one numpy pass
        self._points = np.vstack([a.points for a in attractors]) if attractors else np.empty((0, 0))
        self._owner = np.concatenate([np.full(a.points.shape[0], a.id) for a in attractors]) if attractors else None
        self._radius = np.concatenate([np.full(a.points.shape[0], a.radius) for a in attractors]) if attractors \
            else None

    def __len__(self) -> int:
        return len(self.attractors)

    def which(self, points: np.ndarray) -> np.ndarray:
        """For each section point (k, dim): the id of the attractor whose capture radius holds it (the nearest,
        relative to the radius, if several do), else -1. Shape (k,)."""
        points = np.asarray(points, dtype=float)
        if not self.attractors or points.shape[0] == 0:
            return np.full(points.shape[0], -1, dtype=np.int64)
        gap = difference(points[:, None, :], self._points[None, :, :], self.angles)
        ratio = np.abs(gap).max(axis=2) / self._radius
        nearest = ratio.argmin(axis=1)
        inside = ratio[np.arange(points.shape[0]), nearest] <= 1.0
        return np.where(inside, self._owner[nearest], -1).astype(np.int64)

    def match(self, c: Classification, numerics: Numerics) -> int | None:
        """The id of the known attractor ``c`` is (``same_attractor``), or None."""
        for a in self.attractors:
            if same_attractor(c, a.classification, numerics):
                return a.id
        return None

    def extended(self, found: list[tuple[Classification, np.ndarray, np.ndarray]], round_: int,
                 numerics: Numerics) -> Catalogue:
        """A catalogue with the new attractors among ``found`` (classification, seed, points; in a fixed order)
        added, those ``same_attractor`` with a known one or an earlier new one left out, and every radius set again
        (a new neighbour can shrink it)."""
        kept = [(a.classification, a.seed, a.points, a.found_in_round) for a in self.attractors]
        for c, seed, pts in found:
            if not is_attractor(c) or any(same_attractor(c, k[0], numerics) for k in kept):
                continue
            kept.append((c, seed, pts, round_))
        return Catalogue(_with_radii(kept, self.angles, self.span, numerics), self.angles, self.span)


def _with_radii(kept: list, angles: tuple[int, ...], span: float, numerics: Numerics) -> tuple[Attractor, ...]:
    """The Attractor records of ``kept`` (classification, seed, points, round) with their sizes, radii and the
    consecutive points each needs."""
    sizes = [extent_scale(c.extent, angles, numerics.size_resolution) for c, *_ in kept]
    out = []
    for i, (c, seed, pts, round_) in enumerate(kept):
        periodic = c.regime is Regime.PERIODIC and c.period is not None
        radius = numerics.basin_capture_tol * max(sizes[i], span) if periodic else numerics.basin_cloud_tol * sizes[i]
        for j, (_, _, other, _) in enumerate(kept):
            if j != i:
                gap = np.abs(difference(pts[:, None, :], other[None, :, :], angles)).max(axis=2).min()
                radius = min(radius, gap / 3.0)
        needed = numerics.basin_confirm_cycles * c.period if periodic else numerics.basin_cloud_hits
        out.append(Attractor(i, c.label, c.regime, c.period if periodic else None, pts, sizes[i],
                             max(radius, 1e-300), int(needed), c, np.asarray(seed, dtype=float), round_))
    return tuple(out)
