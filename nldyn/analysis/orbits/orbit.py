"""The result types of periodic orbits: PeriodicOrbit (the fixed point of P^p Newton found, with its Floquet
multipliers) and the smaller Refinement classify attaches, and how a multiplier is read (its kind, its columns)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..._show import number
from ...params import ParamVector
from ...results import PointResult, column

CONVERGED = "converged"


def multipliers_of(monodromy: np.ndarray) -> np.ndarray:
    """The Floquet multipliers (eigenvalues of the monodromy matrix), complex (dim,), largest |mu| first
    (ties: larger real part, then larger imaginary part first)."""
    mu = np.linalg.eigvals(monodromy).astype(complex)
    order = np.lexsort((-mu.imag, -mu.real, -np.abs(mu)))
    return mu[order]


def multiplier_kind(mu: complex, real_tol: float) -> str:
    """"real, positive", "real, negative" or "complex pair" (|Im mu| above real_tol * max(1, |mu|))."""
    if abs(mu.imag) > real_tol * max(1.0, abs(mu)):
        return "complex pair"
    return "real, positive" if mu.real >= 0 else "real, negative"


@dataclass(frozen=True, repr=False)
class PeriodicOrbit(PointResult):
    """A periodic orbit found by Newton shooting on the stroboscopic map, with its Floquet multipliers.

    :func:`nldyn.periodic_orbit` returns it: Newton's method on G(u) = P^p(u) - u = 0, from the state the
    transient settles on, where P^p advances a state by p full excitation periods (from phase 0) and the
    monodromy matrix M = dP^p/du rides along the same RK4 steps. A Newton failure is a result (``status``),
    never an exception. It is a :class:`~nldyn.PointResult`, so ``periodic_orbit`` can be swept
    (``nldyn.sweep(..., analyse=nldyn.periodic_orbit)``); its columns are the scalar fields below and
    ``multiplier_<k>_re``, ``_im``, ``_abs`` (k = 1 .. dim, largest modulus first). ``classify(refine=True)``
    attaches the smaller :class:`~nldyn.analysis.orbits.orbit.Refinement` of one as ``orbit``.

    Attributes
    ----------
    system : str
        The system's name (not a column).
    params : ParamVector
        The parameter point (not a column).
    status : str
        "converged", or why not: "not converged" (``max_iter`` iterations), "diverged" (the transient or an
        image diverged), "singular" (M - I cannot be solved), "no descent" (no step along the Newton direction
        lowered the residual), "no return" (a flow whose trajectory does not return to the section),
        "equilibrium" (a flow's Newton converged onto an equilibrium, where phi_T(u) = u for every T: the orbit's
        extent is below ``numerics.size_resolution`` times max(1, max |u|)), "zero period" (its period collapsed to
        0, where phi_0(u) = u holds anywhere); the multipliers of these last two are NaN.
    period : int
        p, in full excitation (forcing) periods: ``state`` is a fixed point of P^p; for a flow, the orbit's returns
        to the section it was found through.
    period_time : float
        p T, the orbit's period in the system's time unit (a flow: the period T Newton solved for).
    residual : float
        ``max |P^p(u) - u| / max(1, max |u|)`` at ``state`` (inf if the run diverged); Newton stops at
        ``tol`` (default ``numerics.newton_tol``).
    iterations : int
        Newton iterations taken (0 if the settled state already met the tolerance).
    stable : bool
        Whether ``max_abs_multiplier`` < 1 (False if it is NaN).
    leading_kind : str
        How the leading multiplier would leave the unit circle: "real, positive" (through +1: a fold),
        "real, negative" (through -1: a period doubling) or "complex pair" (a Neimark-Sacker bifurcation);
        "none" if there are no multipliers (diverged).
    max_abs_multiplier : float
        The largest ``|multiplier|``: how close the orbit is to losing stability (1 at a bifurcation). NaN if
        the run diverged.
    amplitude : float
        The range (max - min) of the ``observable`` over the orbit.
    observable : str
        The state component whose range is ``amplitude`` (``periodic_orbit(observable=...)``).
    steps_per_period : int
        RK4 steps per full excitation period of the map (not a column).
    state : ndarray, shape (dim,)
        The fixed point of P^p at phase 0 of the excitation (t = 0 mod T), angles in [-pi, pi): the last Newton
        iterate, whatever the ``status`` (where the transient stopped if it diverged).
    multipliers : ndarray of complex, shape (dim,), or (dim - 1,) for a flow
        The Floquet multipliers (eigenvalues of ``monodromy``), largest modulus first (ties: larger real part,
        then larger imaginary part first); NaN if the run diverged. A flow's exclude the trivial multiplier 1 (they
        are the eigenvalues of the monodromy matrix restricted to the plane normal to the flow at ``state``).
    monodromy : ndarray, shape (dim, dim)
        M = dP^p/du at ``state``; NaN if the run diverged.
    residual_history : ndarray, shape (iterations + 1,)
        The residual of every Newton iterate, the start first.
    period_unit : str
        What ``period`` counts: "forcing periods", "iterations" for a discrete map, "returns to the section" for
        an autonomous flow (not a column).
    trivial_multiplier : float
        A flow's: f^T M f / |f|^2 at ``state``, the multiplier along the orbit, 1 for an exact periodic orbit (its
        distance from 1 is a check of the orbit); not among ``multipliers`` and not counted in ``stable``. NaN for
        a forced system or a map.
    final_state : ndarray, shape (dim,)
        The same as ``state``: a continuation chain of a sweep starts its next point there.
    converged : bool
        Whether ``status`` is "converged" (a property).
    restart : bool
        True if a sweep's continuation chain must restart from its initial condition after this point: Newton
        did not converge or ``final_state`` is not finite (a property).

    Examples
    --------
    Past the period doubling at gamma = 0.2656, Newton from the settled period-2 response still finds Duffing's
    period-1 orbit, now unstable through -1:

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> orb = nldyn.periodic_orbit(duffing(), {"gamma": 0.28}, transient=50)
    >>> orb.status, orb.period, round(orb.period_time, 4)
    ('converged', 1, 5.236)
    >>> bool(orb.stable), orb.leading_kind, round(orb.max_abs_multiplier, 3)
    (False, 'real, negative', 1.343)
    >>> orb.state.shape, orb.multipliers.shape, orb.monodromy.shape
    ((2,), (2,), (2, 2))
    >>> orb.residual_history.shape == (orb.iterations + 1,), bool(orb.residual < 1e-9), orb.restart
    (True, True, False)
    >>> orb
    PeriodicOrbit('duffing': period 1, converged, residual ..., max |mu| 1.343, unstable)
    """

    COMPLEX_FIELDS = ("multipliers",)  # the Floquet multipliers (results.decode keeps them complex)

    system: str = column(shown=False)
    params: ParamVector = column(shown=False)
    status: str
    period: int
    period_time: float
    residual: float
    iterations: int
    stable: bool
    leading_kind: str
    max_abs_multiplier: float
    amplitude: float
    observable: str
    steps_per_period: int = column(shown=False)
    state: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    residual_history: np.ndarray
    final_state: np.ndarray
    period_unit: str = column(shown=False, default="forcing periods")
    trivial_multiplier: float = math.nan

    EXTRA_COLUMNS = ()

    @property
    def converged(self) -> bool:
        return self.status == CONVERGED

    @property
    def restart(self) -> bool:
        return not self.converged or super().restart

    def extra_columns(self, coordinate: int | None = None) -> dict:
        return multiplier_columns(self.multipliers)

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame([self.row()])

    def _short(self) -> str:
        return (f"PeriodicOrbit({self.system!r}: period {self.period}, {self.status}, residual "
                f"{number(self.residual)}, max |mu| {number(self.max_abs_multiplier)}, "
                f"{'stable' if self.stable else 'unstable'})")

    def __str__(self) -> str:
        mu = ", ".join(_fmt_multiplier(m) for m in self.multipliers)
        head = (f"periodic orbit of {self.system!r}, period {self.period} {unit_of(self.period, self.period_unit)} "
                f"(time {self.period_time:.6g}): {self.status}")
        lines = [head,
                 f"  {'state on the orbit' if self.period_unit.startswith('returns') else 'state at phase 0 '} "
                 f"{np.array2string(self.state, precision=10)}",
                 f"  residual          {self.residual:.3g} after {self.iterations} Newton iterations "
                 f"({', '.join(f'{r:.2g}' for r in self.residual_history)})",
                 f"  multipliers       {mu}" + (f" (and the trivial {self.trivial_multiplier:.10g})"
                                                  if math.isfinite(self.trivial_multiplier) else ""),
                 f"  stability         {'stable' if self.stable else 'unstable'}: max |mu| = "
                 f"{self.max_abs_multiplier:.8g}, leading multiplier {self.leading_kind}",
                 f"  amplitude of {self.observable}   {self.amplitude:.6g} (range over the orbit)"]
        return "\n".join(lines)


def unit_of(count: int, unit: str) -> str:
    """``unit`` ("forcing periods", "iterations", "returns to the section") in the singular for a count of 1 (its
    first word loses its plural s)."""
    head, _, rest = unit.partition(" to ")
    if count != 1 or not head.endswith("s"):
        return unit
    return head[:-1] + (f" to {rest}" if rest else "")


def multiplier_columns(multipliers: np.ndarray) -> dict:
    """multiplier_<k>_re / _im / _abs columns, k = 1 .. dim, largest modulus first."""
    out = {}
    for k, m in enumerate(np.asarray(multipliers, dtype=complex), start=1):
        out[f"multiplier_{k}_re"], out[f"multiplier_{k}_im"], out[f"multiplier_{k}_abs"] = m.real, m.imag, abs(m)
    return out


def _fmt_multiplier(m: complex) -> str:
    if m.imag == 0:
        return f"{m.real:.8g}"
    return f"{m.real:.6g}{m.imag:+.6g}i (|mu| {abs(m):.8g})"


@dataclass(frozen=True)
class Refinement:
    """The periodic orbit ``classify`` checked its reading with (``refine=True``, the default): Newton on P^p from
    the window's last section point (``nldyn.analysis.deciding.orbitcheck``).

    ``period`` p, in forcing periods (for a periodic response its period; for a section that does not repeat,
    the orbit found near it, e.g. inside a torus); ``status`` "converged" or why not; ``residual`` and
    ``iterations`` of Newton; ``max_abs_multiplier`` the largest |Floquet multiplier| (1 at a bifurcation: how
    close the response is to losing stability); ``leading_kind`` how the leading multiplier would leave the
    unit circle; ``stable``; ``multipliers`` (dim,) complex, largest modulus first; ``state`` (dim,) the
    refined fixed point at phase 0; ``period_time`` the orbit's period in the system's time unit (a flow's from
    Newton) and ``trivial_multiplier`` a flow's multiplier along the orbit (NaN otherwise), neither a column. Its
    columns are ``orbit_period``, ``orbit_status``, ``orbit_residual``, ``orbit_iterations``, ``max_abs_multiplier``,
    ``orbit_leading_kind``, ``orbit_stable`` and ``multiplier_<k>_re``/``_im``/``_abs``.
    """

    status: str
    residual: float
    iterations: int
    max_abs_multiplier: float
    leading_kind: str
    stable: bool
    multipliers: np.ndarray
    state: np.ndarray
    period: int = 1
    period_time: float = math.nan
    trivial_multiplier: float = math.nan

    @classmethod
    def of(cls, orbit: PeriodicOrbit) -> Refinement:
        return cls(orbit.status, orbit.residual, orbit.iterations, orbit.max_abs_multiplier, orbit.leading_kind,
                   orbit.stable, orbit.multipliers, orbit.state, orbit.period, orbit.period_time,
                   orbit.trivial_multiplier)

    def row(self) -> dict:
        return {"orbit_period": self.period, "orbit_status": self.status, "orbit_residual": self.residual,
                "orbit_iterations": self.iterations,
                "max_abs_multiplier": self.max_abs_multiplier, "orbit_leading_kind": self.leading_kind,
                "orbit_stable": self.stable, **multiplier_columns(self.multipliers)}
