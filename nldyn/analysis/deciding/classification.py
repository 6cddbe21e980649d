"""The result of nldyn.classify: :class:`Classification` (the regime of one response, its evidence and why it was
decided) and :class:`Evidence` (the exponent histories and the waveform it was read from), with the names of what a
period counts on each kind of map."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..._show import number
from ...numerics import Numerics
from ...params import ParamVector
from ...results import Legend, PointResult, column
from ..measuring.exponents import Exponent
from ..orbits.orbit import Refinement
from ..running.engine import IteratedMap, Transient
from ..running.flow import FlowRun
from .printout import classification_text
from .regimes import Regime, display_label
from .verify import Verification


@dataclass(frozen=True)
class Evidence:
    """What a label was read from, kept for figures and inspection (not stored in checkpoints): the exponent
    estimates with their convergence histories, the dense waveform of one response period (times (n,), states
    (n, dim)) and its dominant frequencies."""

    tangent: Exponent | None
    twin: Exponent | None
    waveform_t: np.ndarray
    waveform: np.ndarray
    frequencies: list[tuple[float, float]]


@dataclass(frozen=True, repr=False)
class Classification(PointResult):
    """The regime of one forced response, the evidence it was read from, and why it was decided.

    :func:`nldyn.classify` returns it, and a sweep (:func:`nldyn.sweep`, whose default analysis is ``classify``)
    holds one per point in ``Sweep.results``. It is a frozen :class:`~nldyn.PointResult`: ``label``,
    ``amplitude``, ``window_periods`` and its fields (arrays and those marked "not a column" excepted) are the
    columns of ``row`` and of a sweep's table (``to_frame`` gives the one row with the parameters).
    ``print`` it for the readable summary (the label, the exponents with their errors, the 0-1 test, the
    transient and the decision trail); its ``repr`` is one line. A run that diverges or whose tangent
    overflows is a result with that ``status`` (``regime`` ``DIVERGED`` or ``UNRESOLVED``, the measured
    fields NaN or None), never an exception.

    Attributes
    ----------
    system : str
        The system's name (not a column).
    params : ParamVector
        The validated parameter point (not a column; ``to_frame`` appends the parameters).
    regime : Regime
        What the response is (:class:`~nldyn.analysis.deciding.regimes.Regime`): the first of the regime rules that
        decides, UNRESOLVED if none does, DIVERGED for a diverged run.
    period : int or None
        The response period in full excitation (forcing) periods: the smallest p <= ``numerics.max_period``
        after which the full-period section repeats (within ``numerics.period_tol`` of the attractor's size,
        seen at least twice). For an autonomous system, read through its return map, the number of returns to
        the section after which it repeats (``period_unit`` says which). None if the section does not repeat
        or the run ended early. It is set whenever the section repeats, also when ``regime`` is UNRESOLVED
        (a positive exponent, a section still converging).
    cycles : int or None
        Prominent maxima of the ``observable`` per response period (``period`` forcing periods, read from one
        more response period recorded densely after the window); a maximum counts if its prominence exceeds
        ``numerics.prominence`` times the waveform's range, one at the seam counts once. None if ``period``
        is None.
    loops : int or None
        How many loops of the phase portrait (``observable``, its rate) differ visibly: a loop runs from one
        prominent maximum to the next, and two loops differ if, with each axis scaled to its range, their points
        lie more than ``numerics.loop_separation`` apart somewhere
        (``nldyn.analysis.signals.periodicity.distinct_loops``). 1 when they coincide (nine equal mesh-frequency
        peaks, a simple harmonic). None if ``period`` is None.
    loop_spread : float
        The largest distance between two loops of the phase portrait, as a fraction of its extent (each axis
        scaled to its range): ``loops`` > 1 exactly when this exceeds ``numerics.loop_separation`` (0 for one
        loop; NaN if ``period`` is None).
    rotations : int or None
        Net whole turns of the first declared angle coordinate over one response period. None if the system
        declares no angle or ``period`` is None.
    observable : str
        Name of the state component whose maxima are counted, whose section samples enter the 0-1 test and
        whose range is the ``amplitude`` (``classify(observable=...)``; default the first component that is
        not an angle).
    lle : float
        The largest Lyapunov exponent, per unit time of the system: the best estimate there is. For a periodic
        response whose orbit Newton confirmed (``orbit``), ln max|mu| / (p T) from its Floquet multipliers, exact
        for the RK4 map; else the window's estimate, by the tangent method when the system has a Jacobian, else
        by the twin trajectory. NaN for a run that ended early.
    lle_method : str
        Which estimate ``lle`` is: "floquet", "tangent", "twin", or "none" for a run that ended early.
    lle_twin : float
        The twin-trajectory estimate, per unit time, when it was made (a cross-check of the tangent one; equal
        to ``lle`` without a Jacobian and without a confirmed orbit). NaN when it was not made
        (``numerics.twin_exponent`` False) or the run ended early.
    lle_error : float
        The standard error of ``lle``, per unit time (``nldyn.analysis.measuring.exponents.standard_error``; NaN if
        it cannot be estimated; 0 for the Floquet value). The window's estimate counts as positive above
        max(``numerics.lle_zero_sigmas`` x its error, ``numerics.lle_zero_floor``).
    lle_per_period : float
        ``lle`` per full excitation period (``lle`` x T); for an autonomous system per mean return time to
        the section. NaN for a run that ended early.
    k01 : float
        K of the 0-1 test for chaos (:func:`~nldyn.zero_one_test`) on the observable at the latest (at most
        ``numerics.k01_max_samples``) base sections: near 0 regular, near 1 chaotic. NaN if the window had
        fewer than the 100 samples the test needs, or the run ended early.
    section_spread : float
        How far the full-period section is from repeating with any period up to ``numerics.max_period``, as
        a fraction of the attractor's size: 0 for a section that repeats, still above 0 for one read as the
        orbit it approaches (``period`` set, the reason says so), NaN for a run that ended early.
    closed_curve : float
        The section's closed-curve ratio (``nldyn.analysis.signals.quasiperiodic.closed_curve_ratio``): about 1
        for points dense on a closed curve (a torus section), much larger for a cloud; inf for fewer than 8
        points or a degenerate section, NaN for a run that ended early.
    diagnostics : Mapping[str, object]
        What the system says about its switching regions (its ``Switches.describe``, e.g. the gear's
        ``{"contact": "no impact"}``), one column per name. Empty for a system without it and for a run that
        ended early.
    status : str
        "ok", "diverged" (the state left ``|u| <= numerics.runaway_bound`` or became non-finite) or "tangent
        overflow" (the tangent vector's growth over a renormalisation block was not finite while the state
        stayed finite; no exponent). ``reasons`` explains an early end.
    diverged_at : float or None
        When the run diverged, in the system's time unit (counted from the start, transient included); None
        if it did not (also for a tangent overflow).
    reasons : tuple of str
        The decision trail, in order: what the section showed, then the deciding rule's reason (or why the
        run ended early). Its column is ``decided_by``, joined by "; ".
    transient : Transient
        How the transient was discarded (``nldyn.analysis.running.engine.Transient``: ``periods``, ``time``,
        ``mode`` "fixed" or "auto", ``outcome``); columns ``transient_periods``, ``transient_time``,
        ``transient_mode``, ``transient_outcome``.
    region_fractions : Mapping[str, float]
        The share of the window's steps spent in each named switching region (columns ``fraction_<name>``).
        Empty for a system without switching surfaces and for a run that ended early.
    steps_per_period : int
        RK4 steps per full excitation period (an autonomous system: per mean return, 0 while unknown); not a
        column.
    thresholds : Mapping[str, float]
        The values of the ``numerics`` thresholds the decision used (``period_tol``, ``max_period``,
        ``prominence``, ``lle_zero_sigmas``, ...); not a column.
    extent : ndarray, shape (2, dim)
        The minimum (row 0) and maximum (row 1) of every state component over every step of the measuring
        window, angles unwrapped. NaN for a run that ended early.
    sections : ndarray, shape (n_full, dim)
        The full-period section points of the measuring window, one per forcing period (an autonomous system:
        one per return to the section), angles in [-pi, pi); what a sweep's bifurcation diagram plots.
        n_full is the ``window_periods`` column; (0, dim) for a run that ended early.
    final_state : ndarray, shape (dim,)
        The state where the run ended: after a run to the end (for a forced system at phase 0 of the
        excitation) the next point of a continuation chain starts there; else where it diverged or overflowed.
    base_sections : ndarray, shape (n_base, dim)
        One point per base section of the window (the system's sections per full period: the gear's 9 mesh
        periods per forcing period, 1 for most systems), angles in [-pi, pi); the 0-1 test reads these.
        The same as ``sections`` for an autonomous system; (0, dim) for a run that ended early.
    period_unit : str
        What ``period`` counts: "forcing periods", or "returns to the section" for an autonomous system; not a
        column.
    observable_index : int
        The index of ``observable`` in the state; not a column.
    angles : tuple of int
        The indices of the state components the system declares as angles; not a column.
    verification : Verification or None
        After ``classify(verify=True)``: the labels and exponents with half the step and with twice the
        transient (``nldyn.analysis.deciding.verify.Verification``, ``.stable`` True if the three labels agree);
        None otherwise (its columns are then absent).
    orbit : Refinement or None
        With ``classify(refine=True)`` (the default), for a forced system: the periodic orbit Newton found from
        the window's last section point, its residual and Floquet multipliers. For a periodic response the orbit
        that confirmed its reading (or, for a slow approach, the orbit approached); for a section that does not
        repeat and an exponent that is not positive, the orbit Newton converged to nearby (inside a torus, its
        multipliers are a complex pair outside the unit circle)
        (:class:`~nldyn.analysis.orbits.orbit.Refinement`; ``max_abs_multiplier`` is 1 at a bifurcation); None
        otherwise (its columns are then absent).
    evidence : Evidence or None
        The exponent estimates with their histories, the dense waveform of one response period and its
        dominant frequencies, kept for figures (``Evidence``; megabytes at low forcing frequencies).
        None after ``classify(evidence=False)``, as in sweeps; never a column, never stored in checkpoints.
    label : str
        The display label (a property, from ``regime``, ``period`` and ``cycles``): for a periodic response its
        period in forcing periods first, its maxima per response period second, "period-1 (9 maxima)",
        "period-2 (3 maxima)", "period-1 (1 maximum)"; else the regime's name ("chaotic", "quasi-periodic",
        "unresolved", "diverged").
    amplitude : float
        max - min of the ``observable`` over the measuring window (a property; NaN for a run that ended early).
        :meth:`amplitude_of` gives it for another component.
    peak : float
        max of the ``observable`` over the measuring window (a property; NaN for a run that ended early).
    restart : bool
        True if a continuation chain must restart from its initial condition after this point: the run ended
        early (``status`` not "ok") or ``final_state`` is not finite (a property).

    Examples
    --------
    Past Duffing's period doubling at gamma = 0.2656 the response repeats after two forcing periods:

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> c = nldyn.classify(duffing(), {"gamma": 0.28}, transient=50, periods=40)
    >>> c.label
    'period-2 (2 maxima)'
    >>> c.regime, c.period, c.period_unit, c.cycles
    (<Regime.PERIODIC: 'periodic'>, 2, 'forcing periods', 2)
    >>> c.status, bool(c.lle < 0), c.lle_method, c.restart
    ('ok', True, 'floquet', False)
    >>> c.sections.shape, c.extent.shape, c.final_state.shape
    ((40, 2), (2, 2), (2,))
    >>> c.reasons[-1]
    'Newton on P^2 converged: max |mu| = 0.2079 (complex pair); 2 prominent maxima of x per response period'
    >>> c.orbit.period, c.orbit.status, c.orbit.stable
    (2, 'converged', True)
    >>> print(c)
    duffing: period-2 (2 maxima)
      period 2 forcing periods, 2 maxima of x per response period (2 distinct loops, spread ...),
        amplitude ...
    ...

    A run that leaves the runaway bound is a result, not an exception:

    >>> bad = nldyn.classify(duffing(), {"alpha": 1.0, "beta": -1.0, "gamma": 1.0}, transient=5, periods=10)
    >>> bad.label, bad.status, bad.restart, bad.sections.shape
    ('diverged', 'diverged', True, (0, 2))
    """

    system: str = column(shown=False)
    params: ParamVector = column(shown=False)
    regime: Regime
    period: int | None
    cycles: int | None
    loops: int | None
    loop_spread: float
    rotations: int | None
    observable: str
    lle: float
    lle_method: str
    lle_twin: float
    lle_error: float
    lle_per_period: float
    k01: float
    section_spread: float
    closed_curve: float
    diagnostics: Mapping[str, object] = column(prefix="")
    status: str
    diverged_at: float | None
    reasons: tuple[str, ...] = column(name="decided_by", join="; ")
    transient: Transient
    region_fractions: Mapping[str, float] = column(prefix="fraction_")
    steps_per_period: int = column(shown=False)
    thresholds: Mapping[str, float] = column(shown=False)
    extent: np.ndarray
    sections: np.ndarray
    final_state: np.ndarray
    base_sections: np.ndarray
    period_unit: str = column(shown=False, default="forcing periods")
    observable_index: int = column(shown=False, default=0)
    angles: tuple[int, ...] = column(shown=False, default=())
    verification: Verification | None = column(group=True, default=None)
    orbit: Refinement | None = column(group=True, default=None)
    evidence: Evidence | None = column(shown=False, stored=False, default=None)

    EXTRA_COLUMNS = ("label", "amplitude", "peak", "window_periods")

    @property
    def label(self) -> str:
        return display_label(self.regime, self.period, self.cycles)

    def legend(self) -> Legend:
        """The label, ordered and coloured by regime, then period, then maxima (the figures' hook)."""
        return Legend(self.label, self.regime, self.period, self.cycles)

    @property
    def restart(self) -> bool:
        """A run that ended early (diverged, tangent overflow) does not seed the next point."""
        return self.status != "ok" or super().restart

    @property
    def amplitude(self) -> float:
        """max - min of the observable over the measuring window."""
        return self.amplitude_of(self.observable_index)

    @property
    def peak(self) -> float:
        """The largest value of the observable over the measuring window (its peak displacement)."""
        return self.peak_of(self.observable_index)

    def peak_of(self, coordinate: int) -> float:
        """max of state component ``coordinate`` over the measuring window (an angle unwrapped)."""
        return float(self.extent[1, coordinate])

    def amplitude_of(self, coordinate: int) -> float:
        """max - min of state component ``coordinate`` over the measuring window (an angle unwrapped)."""
        return float(self.extent[1, coordinate] - self.extent[0, coordinate])

    def extra_columns(self, coordinate: int | None = None) -> dict:
        """``amplitude`` and ``peak`` are those of ``coordinate`` if given, else of the observable."""
        k = self.observable_index if coordinate is None else coordinate
        return {"label": self.label, "amplitude": self.amplitude_of(k), "peak": self.peak_of(k),
                "window_periods": int(self.sections.shape[0])}

    def same_attractor(self, other: Classification, numerics: Numerics) -> bool:
        from .attractors import same_attractor

        return same_attractor(self, other, numerics)

    def _short(self) -> str:
        lle = "" if self.lle is None else f", lle {number(self.lle)} +- {number(self.lle_error)} per unit time"
        return f"Classification({self.system!r}: {self.label}{lle}, amplitude {number(self.amplitude)})"

    def __str__(self) -> str:
        """The label and its evidence in at most 12 lines of at most 100 columns; :meth:`explain` adds the
        thresholds and every reason in full."""
        return classification_text(self, verbose=False)

    def explain(self) -> str:
        """Everything :meth:`__str__` says, and the thresholds the decision used (``Numerics``) and the full
        decision trail, one reason per line."""
        return classification_text(self, verbose=True)

    def to_frame(self) -> pd.DataFrame:
        """One row: the columns of ``row`` and the parameters."""
        return pd.DataFrame([{**self.row(), **dict(self.params)}]).astype(self.dtypes())


FLOQUET = "floquet"
"""``Classification.lle_method`` of a periodic response whose orbit Newton confirmed: ln max|mu| / (p T)."""


ITERATIONS = IteratedMap.period_unit
"""``Classification.period_unit`` of a discrete map."""


RETURNS = FlowRun.period_unit
"""``Classification.period_unit`` of an autonomous system (a forced one counts "forcing periods", a map
"iterations")."""
