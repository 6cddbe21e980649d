"""P^p as a function of the state: the map whose fixed points are the periodic orbits, with its monodromy matrix.

Newton shooting (``nldyn.analysis.orbits``) and the orbit checks of ``classify`` solve P^p(u) = u with it; a run
(:class:`~nldyn.analysis.running.engine.Run`) gives its own with ``period_map``, on its step grid and integrator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...integrator import Integrator
from ...numerics import Numerics
from ...params import ParamVector
from ...system import ForcedSystem
from ..signals.periodicity import difference


@dataclass(frozen=True)
class Image:
    """P^p(u): the state after p periods, the monodromy matrix (dim, dim) or None, the integration status, the
    extent (2, dim) of every state component over the p periods and ``orbit`` (p, dim): u, P(u), ...,
    P^(p-1)(u), the section points of the orbit when u is its fixed point."""

    state: np.ndarray
    monodromy: np.ndarray | None
    status: str
    extent: np.ndarray
    orbit: np.ndarray


class PeriodMap:
    """P^p of ``system`` at ``params`` as a function of the state, with the parameter ``param`` (a name, or None) free
    to vary: p steps of the map (p full excitation periods of a forced system, p iterations of a discrete map) from
    phase 0, with the monodromy matrix dP^p/du riding along. :meth:`~nldyn.analysis.running.engine.Run.period_map`
    gives that of a run.

    Parameters
    ----------
    system : ForcedSystem (forced, or a discrete map)
    params : ParamVector
        The parameter point; ``param`` is replaced by the value given to :meth:`image`.
    period : int
        p, full excitation periods per map iteration.
    steps_per_period : int
        Integration steps per full period (1 for a discrete map), the same at every parameter value (so the map is
        smooth in it).
    numerics : Numerics
    integrator : Integrator, optional
        The integrator of a run at ``params`` with the same step, to reuse (its excitation table included) rather
        than build again.
    """

    def __init__(self, system: ForcedSystem, params: ParamVector, period: int, steps_per_period: int,
                 numerics: Numerics, param: str | None = None, integrator: Integrator | None = None):
        self.system, self.params, self.period = system, params, period
        self.steps_per_period, self.numerics, self.param = steps_per_period, numerics, param
        self.angles = system.angles
        self.size = system.dim  # the unknowns of Newton: the state
        self.plane = None  # no section: the stroboscopic map samples at phase 0
        self._integrators: dict[float, Integrator] = {} if integrator is None else {math.nan: integrator}

    @property
    def period_unit(self) -> str:
        """What ``period`` counts: "iterations" for a discrete map, else "forcing periods"."""
        return "iterations" if self.system.discrete else "forcing periods"

    def at(self, value: float | None) -> ParamVector:
        """The parameter vector with ``param`` = value (``params`` itself for None)."""
        if value is None or self.param is None:
            return self.params
        return self.system.params(self.params, **{self.param: float(value)})

    def integrator(self, value: float | None) -> Integrator:
        key = math.nan if value is None else float(value)
        integ = self._integrators.get(key)
        if integ is None:
            p = self.at(value)
            T = self.system.full_period(p)
            integ = Integrator(self.system, p, T / self.steps_per_period, self.steps_per_period, 0.0, self.numerics)
            if len(self._integrators) > 8:  # a corrector visits a few values; keep the latest
                self._integrators.pop(next(iter(self._integrators)))
            self._integrators[key] = integ
        return integ

    def image(self, u: np.ndarray, value: float | None = None, tangents: bool = True) -> Image:
        """P^p(u) at parameter ``value``, with the monodromy matrix if ``tangents``."""
        integ = self.integrator(value)
        cur = integ.cursor(u, tangents=self.system.dim if tangents else 0)
        chunk = integ.advance_steps(cur, self.period * self.steps_per_period, sample_every=self.steps_per_period)
        M = cur.Y.T.copy() if tangents else None  # row a of Y is the image of the unit vector e_a
        orbit = np.vstack([np.asarray(u, dtype=float)[None, :], chunk.samples[:-1]])
        return Image(cur.u.copy(), M, chunk.status, chunk.extent, orbit)

    def residual(self, u: np.ndarray, image: Image, value: float | None = None) -> np.ndarray:
        """G(u) = P^p(u) - u (angle components modulo 2 pi)."""
        return difference(image.state, u, self.angles)

    def jacobian(self, u: np.ndarray, image: Image, value: float | None = None) -> np.ndarray | None:
        """dG/du = M - I (dim, dim), None without the monodromy matrix."""
        return None if image.monodromy is None else image.monodromy - np.eye(self.size)

    # The unknowns of Newton are the state itself; the methods below are those of a map whose unknowns also hold
    # the period (FlowPeriodMap), so the solvers serve both.
    def state_of(self, u: np.ndarray) -> np.ndarray:
        return np.asarray(u)

    def time_of(self, u: np.ndarray, value: float | None = None) -> float:
        """p T, the orbit's period in the system's time unit (p iterations for a discrete map)."""
        return self.period * (1.0 if self.system.discrete else self.system.full_period(self.at(value)))

    def scaled(self, u: np.ndarray, ratio: int) -> np.ndarray:
        return np.asarray(u)

    def unknowns(self, state: np.ndarray, period_time: float) -> np.ndarray:
        return np.asarray(state, dtype=float)

    def anchor(self, u: np.ndarray, value: float | None = None) -> None:
        """No phase condition: a forced orbit starts at phase 0 of the excitation."""

    def start(self, u0: np.ndarray, value: float | None = None) -> np.ndarray:
        return np.asarray(u0, dtype=float)

    def reduced(self, u: np.ndarray, image: Image, value: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(M, I): every multiplier of the monodromy matrix counts."""
        return image.monodromy, np.eye(self.size)

    def trivial_multiplier(self, u: np.ndarray, image: Image, value: float | None = None) -> float:
        return math.nan

    def section_points(self, u: np.ndarray, value: float | None = None) -> np.ndarray:
        """The p full-period section points of the orbit through ``u`` (p, dim), u first."""
        return self.image(u, value, tangents=False).orbit

    def dparam(self, u: np.ndarray, value: float) -> np.ndarray | None:
        """dG/d(parameter) at (u, value) by central differences (None if either side diverged)."""
        step = self.numerics.param_fd_step * max(1.0, abs(value))
        hi, lo = self.image(u, value + step, False), self.image(u, value - step, False)
        if hi.status != "ok" or lo.status != "ok":
            return None
        return difference(hi.state, lo.state, self.angles) / (2.0 * step)
