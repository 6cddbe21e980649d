"""The result of a two-parameter continuation: a Curve of fold, period-doubling or torus bifurcations of periodic
orbits, and the codimension-2 points met on it."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..._show import Shown, number
from ...params import ParamVector
from ...results import column
from .orbit import multiplier_columns, unit_of

CODIM2 = {
    "CPC": "cusp of cycles (two fold curves meet)",
    "LPPD": "fold-flip (multipliers +1 and -1)",
    "R1": "1:1 resonance (a double multiplier +1)",
    "R2": "1:2 resonance (a double multiplier -1)",
    "R3": "1:3 resonance (multipliers exp(+- 2 pi i / 3))",
    "R4": "1:4 resonance (multipliers +- i)",
    "LPNS": "fold-Neimark-Sacker (+1 and a pair on the unit circle)",
    "PDNS": "flip-Neimark-Sacker (-1 and a pair on the unit circle)",
}
"""The codimension-2 points a curve detects, by kind (the names of MatCont, Govaerts, Kuznetsov & Dhooge 2005)."""


@dataclass(frozen=True)
class Codim2Point:
    """A codimension-2 point met on a bifurcation curve of periodic orbits.

    :func:`nldyn.bifurcation_curve` detects each as a sign change, between two consecutive points of the curve, of a
    test function, and locates it by regula falsi on the arclength, every trial point corrected onto the curve
    (``nldyn.analysis.orbits.curves``), except the cusp, which is detected where the curve's projection on the
    parameter plane reverses and located where the parameter part of its tangent changes sign along the incoming
    direction (``located`` only if the whole parameter part vanishes there, ``numerics.cusp_tangent_ratio``).
    ``Curve.points`` holds them in curve order; ``row`` gives its table row.

    Attributes
    ----------
    kind : str
        "CPC" (cusp), "LPPD" (fold-flip), "R1", "R2", "R3", "R4" (strong resonances 1:1 .. 1:4), "LPNS"
        (fold-Neimark-Sacker) or "PDNS" (flip-Neimark-Sacker); ``CODIM2`` in this module names them.
    name : str
        ``kind`` in words.
    param, param2 : str
        The first and second parameters of the curve.
    value, value2 : float
        Their values at the point.
    state : ndarray, shape (dim,)
        The orbit's state there (a forced orbit's fixed point at phase 0).
    multipliers : ndarray of complex
        Its Floquet multipliers (a flow's without the trivial one), largest modulus first.
    after_point : int
        It lies between points ``after_point`` and ``after_point + 1`` of the curve.
    bracket : float
        The arclength bracket it was located to.
    located : bool
        Whether the bracket was shrunk below ``numerics.bifurcation_tol`` max(1, max |x|); False: the closest
        corrected point.

    Examples
    --------
    The two fold curves of hardening Duffing's resonance meet at a cusp:

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> d, p = duffing(), {"delta": 0.1, "alpha": 1.0, "beta": 0.05, "gamma": 0.5}
    >>> br = nldyn.continuation(d, p, "omega", 1.0, 2.5, transient=100, ds_max=0.5)
    >>> sn = next(b for b in br.bifurcations if b.kind == "SN")
    >>> curve = nldyn.bifurcation_curve(d, br, sn, "gamma", 0.05, ds_max=0.1)
    >>> cusp = next(pt for pt in curve.points if pt.kind == "CPC")
    >>> cusp.name, round(cusp.value, 2), round(cusp.value2, 3)
    ('cusp of cycles (two fold curves meet)', 1.09, 0.23)
    """

    kind: str
    name: str
    param: str
    value: float
    param2: str
    value2: float
    state: np.ndarray
    multipliers: np.ndarray
    after_point: int
    bracket: float
    located: bool

    def __eq__(self, other) -> bool:
        if not isinstance(other, Codim2Point):
            return NotImplemented
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name)) if f.name in ("state", "multipliers")
                   else getattr(self, f.name) == getattr(other, f.name) for f in dataclasses.fields(self))

    def row(self) -> dict:
        return {"kind": self.kind, "name": self.name, self.param: self.value, self.param2: self.value2,
                "after_point": self.after_point, "bracket": self.bracket, "located": self.located,
                **{f"state_{k}": float(x) for k, x in enumerate(self.state)}, **multiplier_columns(self.multipliers)}

    def __str__(self) -> str:
        return (f"{self.kind} {self.name} at {self.param} = {self.value:.9g}, {self.param2} = {self.value2:.9g}"
                + ("" if self.located else " [not located to tolerance]"))


@dataclass(frozen=True, repr=False)
class Curve(Shown):
    """A curve of fold (SN), period-doubling (PD) or Neimark-Sacker (NS) bifurcations of period-p orbits in two
    parameters.

    :func:`nldyn.bifurcation_curve` returns it: the minimally augmented system of the bifurcation
    (``nldyn.analysis.orbits.augmented``), continued by pseudo-arclength from a point :func:`nldyn.continuation`
    located, in the plane of the branch's parameter (``param``) and a second one (``param2``). Every array has one
    row per point, in curve order (either parameter may turn back). A curve that could not start has no points
    and says why in ``status``. ``to_frame`` gives one row per point, ``points_frame`` one per codimension-2 point;
    ``print`` it for a summary; :func:`nldyn.plot.regime_map` draws it over a label map (``curves=``).

    Attributes
    ----------
    system : str
        The system's name.
    params : ParamVector
        The parameters at the first point.
    kind : str
        "SN", "PD" or "NS".
    name : str
        ``kind`` in words.
    param, param2 : str
        The first parameter (the branch's) and the second.
    period : int
        p, the orbits' period (forcing periods; a flow's: returns to its section).
    period_unit : str
        What ``period`` counts.
    steps_per_period : int
        RK4 steps per period, the same along the curve.
    state_names : tuple of str
        The names of the state components.
    status : str
        Why the curve ended: "reached <param2> = <stop>", "max_steps", "step below ds_min at ..." (no corrector
        converged), "left the range ..." (of either parameter), or with no points why it could not start.
    values, values2 : ndarray, shape (n,)
        ``param`` and ``param2`` at each point.
    states : ndarray, shape (n, dim)
        The orbit's state at each point.
    period_time : ndarray, shape (n,)
        The orbit's period in the system's time unit at each point.
    kappa : ndarray, shape (n,)
        An NS curve's cos(theta) of the critical pair exp(+- i theta) (|kappa| > 1: a neutral saddle, a real pair mu,
        1/mu, which the curve continues into past a 1:1 or 1:2 resonance); NaN on SN and PD curves.
    multipliers : ndarray of complex, shape (n, m)
        The Floquet multipliers at each point (m = dim, a flow's dim - 1), largest modulus first.
    residual : ndarray, shape (n,)
        The relative residual of the augmented system at each point.
    arclength : ndarray, shape (n,)
        Summed chords in the norm of (state, parameters[, kappa]), 0 at the first point.
    points : tuple of Codim2Point
        The codimension-2 points detected on the curve, in curve order.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> d = duffing()
    >>> br = nldyn.continuation(d, {"gamma": 0.25}, "gamma", 0.25, 0.28, transient=50)
    >>> pd = next(b for b in br.bifurcations if b.kind == "PD")     # at gamma = 0.2656, omega = 1.2
    >>> curve = nldyn.bifurcation_curve(d, br, pd, "omega", 1.25, max_steps=20)
    >>> curve.kind, curve.param, curve.param2, curve.status
    ('PD', 'gamma', 'omega', 'reached omega = 1.25')
    >>> bool(abs(curve.values[0] - pd.value) < 1e-6), bool(curve.values[-1] > curve.values[0])
    (True, True)
    >>> curve.to_frame().columns[:5].tolist()
    ['gamma', 'omega', 'kappa', 'period', 'period_time']
    """

    COMPLEX_FIELDS = ("multipliers",)

    system: str = column(shown=False)
    params: ParamVector = column(shown=False)
    kind: str
    name: str
    param: str
    param2: str
    period: int
    period_unit: str
    steps_per_period: int
    state_names: tuple[str, ...]
    status: str
    values: np.ndarray
    values2: np.ndarray
    states: np.ndarray
    period_time: np.ndarray
    kappa: np.ndarray
    multipliers: np.ndarray
    residual: np.ndarray
    arclength: np.ndarray
    points: tuple[Codim2Point, ...]

    def __len__(self) -> int:
        return self.values.size

    def to_frame(self) -> pd.DataFrame:
        """One row per point: both parameters, kappa, the period, the state components and the multipliers."""
        rows = []
        for i in range(len(self)):
            row = {self.param: self.values[i], self.param2: self.values2[i], "kappa": self.kappa[i],
                   "period": self.period, "period_time": self.period_time[i], "arclength": self.arclength[i],
                   "residual": self.residual[i]}
            row.update({name: self.states[i, k] for k, name in enumerate(self.state_names)})
            row.update(multiplier_columns(self.multipliers[i]))
            rows.append(row)
        return pd.DataFrame(rows)

    def points_frame(self) -> pd.DataFrame:
        """One row per codimension-2 point (the columns of ``Codim2Point.row``, also when there is none)."""
        n_mu = self.multipliers.shape[1] if self.multipliers.ndim == 2 else len(self.state_names)
        columns = ["kind", "name", self.param, self.param2, "after_point", "bracket", "located",
                   *[f"state_{k}" for k in range(len(self.state_names))],
                   *multiplier_columns(np.zeros(n_mu, dtype=complex))]
        return pd.DataFrame([pt.row() for pt in self.points], columns=columns)

    def __str__(self) -> str:
        if not len(self):
            return f"{self.name} of {self.system!r}, period {self.period}: no points ({self.status})"
        lines = [f"{self.name} of {self.system!r}, period {self.period} {unit_of(self.period, self.period_unit)}, "
                 f"{len(self)} point{'s' if len(self) != 1 else ''}, {self.param} {self.values.min():.6g} .. "
                 f"{self.values.max():.6g}, {self.param2} "
                 f"{self.values2.min():.6g} .. {self.values2.max():.6g}; ended: {self.status}"]
        lines += [f"  {pt}" for pt in self.points] or ["  no codimension-2 point detected"]
        return "\n".join(lines)

    def _short(self) -> str:
        if not len(self):
            return f"Curve({self.system!r}, {self.kind}, period {self.period}: no points, {self.status})"
        kinds = ", ".join(pt.kind for pt in self.points) or "no codim-2 point"
        return (f"Curve({self.system!r}, {self.kind}, period {self.period}: {len(self)} points in ({self.param}, "
                f"{self.param2}), {self.param2} {number(self.values2[0])} .. {number(self.values2[-1])}, {kinds}; "
                f"{self.status})")
