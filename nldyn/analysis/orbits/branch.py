"""The result of a continuation: a Branch of periodic orbits (arrays along it), its bifurcations and why it ended."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..._show import Shown, number
from ...params import ParamVector
from ...results import column
from ...settings import Hyperplane
from .orbit import multiplier_columns, unit_of
from .tracing import Bifurcation


@dataclass(frozen=True, repr=False)
class Branch(Shown):
    """A continued branch of period-p orbits, its stability and its bifurcations.

    :func:`nldyn.continuation` returns it (pseudo-arclength continuation of the fixed points of P^p in one
    parameter), as do :func:`nldyn.switch_branch` (the period-2p branch born at a period doubling) and
    :func:`nldyn.continue_branches` (one per start state, in parallel). Every array has one row per point, in
    branch order (the parameter need not be monotonic: the branch is followed through folds, unstable segments
    included). A branch that could not start has no points (``len(branch) == 0``) and says why in ``status``.
    ``to_frame`` gives one row per point, ``bifurcation_frame`` one per bifurcation; ``print`` it for a
    summary.

    Attributes
    ----------
    system : str
        The system's name.
    params : ParamVector
        The parameters at the first point: the other parameters, with ``param`` at the start value (for a
        branch from :func:`~nldyn.switch_branch`, at the period doubling's value).
    param : str
        The continuation parameter.
    period : int
        p, the period of the orbits in full excitation (forcing) periods: the points are fixed points of P^p.
    steps_per_period : int
        RK4 steps per full excitation period, the same at every point (so the map is smooth in the parameter).
    observable : str
        The state component whose range is ``amplitude``.
    state_names : tuple of str
        The names of the state components (the columns of ``to_frame``).
    status : str
        Why the branch ended: "reached <param> = <stop>", "max_steps", "step below ds_min at ..." (no corrector
        converged), "left the range [lo, hi] at ...", or, with no points, why it could not start ("no orbit at
        ...", "no tangent at ...", "no period-2p orbit found ...").
    values : ndarray, shape (n,)
        The value of ``param`` at each point.
    states : ndarray, shape (n, dim)
        The orbits' fixed points at phase 0 of the excitation (t = 0 mod T), angles in [-pi, pi).
    multipliers : ndarray of complex, shape (n, dim), or (n, dim - 1) for a flow
        The Floquet multipliers of each orbit (eigenvalues of its monodromy matrix), largest modulus first; a
        flow's without the trivial multiplier 1.
    amplitude : ndarray, shape (n,)
        The range (max - min) of the ``observable`` over each orbit.
    sections : ndarray, shape (n, p, dim)
        Each orbit's p full-period section points: the fixed point first, then its images under P (what a
        sweep's bifurcation diagram shows for a periodic response), angles in [-pi, pi). A flow's: its first p
        returns to ``section`` from the state (NaN rows for returns that do not come).
    residual : ndarray, shape (n,)
        Each point's relative residual ``max |P^p(u) - u| / max(1, max |u|)``.
    arclength : ndarray, shape (n,)
        Arclength along the branch in the (state, parameter) norm: the summed chords between consecutive
        points, 0 at the first.
    bifurcations : tuple of Bifurcation
        The bifurcations located on the branch (fold SN, branch point BP, period doubling PD, Neimark-Sacker
        NS), in branch order.
    period_unit : str
        What ``period`` counts: "forcing periods", "iterations" for a discrete map, "returns to the section" for
        an autonomous flow.
    period_time : ndarray, shape (n,)
        Each orbit's period in the system's time unit: p T for a forced system (p for a map), the period Newton
        solved for on a flow.
    section : Hyperplane or None
        A flow's: the section its first orbit was found through, which ``period`` and ``sections`` refer to
        (None for a forced system or a map).
    max_abs_multiplier : ndarray, shape (n,)
        The largest ``|multiplier|`` at each point (a property; 1 at a bifurcation).
    stable : ndarray of bool, shape (n,)
        Whether every multiplier lies inside the unit circle, at each point (a property).

    Examples
    --------
    The period-1 branch of Duffing's oscillator loses stability at the period doubling at gamma = 0.2656:

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> d = duffing()
    >>> br = nldyn.continuation(d, {"gamma": 0.25}, "gamma", 0.25, 0.28, transient=50)
    >>> br.status, br.period, float(br.values[0]), float(br.values[-1])
    ('reached gamma = 0.28', 1, 0.25, 0.28)
    >>> br.states.shape == (len(br), 2), br.multipliers.shape == (len(br), 2), br.sections.shape[1:]
    (True, True, (1, 2))
    >>> bool(br.stable[0]), bool(br.stable[-1]), [b.kind for b in br.bifurcations]
    (True, False, ['PD'])
    >>> br.to_frame().columns[:9].tolist()
    ['gamma', 'period', 'period_time', 'arclength', 'amplitude', 'norm', 'stable', 'max_abs_multiplier', 'residual']
    >>> br
    Branch('duffing', period 1: ... points, gamma 0.25 .. 0.28, PD; reached gamma = 0.28)
    >>> two = nldyn.switch_branch(d, br, br.bifurcations[0], max_steps=5)
    >>> two.period, two.sections.shape[1:], two.status
    (2, (2, 2), 'max_steps')
    """

    COMPLEX_FIELDS = ("multipliers",)  # the Floquet multipliers (results.decode keeps them complex)

    system: str = column(shown=False)
    params: ParamVector = column(shown=False)
    param: str
    period: int
    steps_per_period: int
    observable: str
    state_names: tuple[str, ...]
    status: str
    values: np.ndarray
    states: np.ndarray
    multipliers: np.ndarray
    amplitude: np.ndarray
    sections: np.ndarray
    residual: np.ndarray
    arclength: np.ndarray
    bifurcations: tuple[Bifurcation, ...]
    period_unit: str = "forcing periods"
    period_time: np.ndarray = field(default_factory=lambda: np.empty(0))
    section: Hyperplane | None = None

    @property
    def max_abs_multiplier(self) -> np.ndarray:
        return np.abs(self.multipliers).max(axis=1) if self.multipliers.size else np.empty(0)

    @property
    def stable(self) -> np.ndarray:
        """(n,) bool: every multiplier inside the unit circle."""
        return self.max_abs_multiplier < 1.0

    def __len__(self) -> int:
        return self.values.size

    def to_frame(self) -> pd.DataFrame:
        """One row per point: the parameter, arclength, amplitude, norm of the state, stability, the largest
        |multiplier|, the residual, the state components and the multipliers (re, im, abs)."""
        rows = []
        for i in range(len(self)):
            row = {self.param: self.values[i], "period": self.period, "period_time": self.period_time[i],
                   "arclength": self.arclength[i],
                   "amplitude": self.amplitude[i], "norm": float(np.linalg.norm(self.states[i])),
                   "stable": bool(self.stable[i]), "max_abs_multiplier": self.max_abs_multiplier[i],
                   "residual": self.residual[i]}
            row.update({name: self.states[i, k] for k, name in enumerate(self.state_names)})
            row.update(multiplier_columns(self.multipliers[i]))
            rows.append(row)
        return pd.DataFrame(rows)

    def bifurcation_frame(self) -> pd.DataFrame:
        return pd.DataFrame([b.row() for b in self.bifurcations])

    def __str__(self) -> str:
        if not len(self):
            return f"branch of {self.system!r}, period {self.period}: no points ({self.status})"
        st = self.stable
        lines = [f"branch of {self.system!r}, period {self.period} {unit_of(self.period, self.period_unit)}, "
                 f"{len(self)} points, {self.param} from {self.values[0]:.6g} to {self.values[-1]:.6g} "
                 f"(range {self.values.min():.6g} .. {self.values.max():.6g}), {int(st.sum())} stable, "
                 f"{int((~st).sum())} unstable; ended: {self.status}"]
        lines += [f"  {b}" for b in self.bifurcations] or ["  no bifurcation detected"]
        return "\n".join(lines)

    def _short(self) -> str:
        if not len(self):
            return f"Branch({self.system!r}, period {self.period}: no points, {self.status})"
        kinds = ", ".join(b.kind for b in self.bifurcations) or "no bifurcation"
        return (f"Branch({self.system!r}, period {self.period}: {len(self)} points, {self.param} "
                f"{number(self.values[0])} .. {number(self.values[-1])}, {kinds}; {self.status})")
