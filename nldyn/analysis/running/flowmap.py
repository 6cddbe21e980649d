"""The periodic orbits of an autonomous flow as the zeros of a shooting function with the period as an unknown.

A periodic orbit of du/dt = f(u) of period T is a solution of phi_T(u) = u, where phi_T advances a state by
the time T; every point of the orbit solves it, so one more equation fixes where on the orbit ``u`` lies: the
**Poincare phase condition** (Seydel, Practical Bifurcation and Stability Analysis, 3rd ed., sec. 7.3;
Doedel, Keller & Kernevez, Int. J. Bifurcation Chaos 1, 493, 1991, for the same condition in AUTO's shooting
counterpart)

    G(u, T) = ( phi_T(u) - u ,  f(u_ref) . (u - u_ref) ) = 0,

that is, u lies on the plane through the reference state u_ref normal to the flow there. The unknowns are
y = (u, T), dim + 1 of them; the Jacobian is [[M - I, d phi/dT], [f(u_ref)^T, 0]], with M = d phi_T/du (the
monodromy matrix, integrated with the state) and d phi/dT by central differences. Newton sets u_ref to its start;
a continuation sets it to the previous point of the branch, so the condition follows the orbit.

The map is the RK4 map with ``steps_per_period`` * p fixed steps of h = T / (p steps_per_period): smooth in T, so
its fixed points and their derivatives are those of one discrete map, as for the stroboscopic map of a forced
system (:class:`~nldyn.analysis.running.periodmap.PeriodMap`), whose interface this class shares. ``p``, the
``period``, counts the orbit's returns to the section it was found through (a period doubling doubles it).

The monodromy matrix of a periodic orbit of a flow always has the multiplier 1 along f(u) (a shift along the
orbit); the others are the eigenvalues of W^T M W, W an orthonormal basis of the plane normal to f(u) (exact for
a periodic orbit, where M f(u) = f(u): M is block triangular in the basis (f/|f|, W)). Stability and the
bifurcation tests read only those dim - 1 multipliers; the trivial one, f^T M f / |f|^2, is reported as a check.
"""

from __future__ import annotations

import math

import numpy as np

from ...integrator import Integrator
from ...numerics import Numerics
from ...params import ParamVector
from ...settings import Hyperplane
from ...system import ForcedSystem
from ..signals.periodicity import difference
from .crossings import Crossings
from .periodmap import Image


class FlowPeriodMap:
    """phi_T of an autonomous ``system`` at ``params``, with the period T an unknown: the shooting function of
    its period-p orbits and its Jacobian (module docstring).

    Parameters
    ----------
    system : ForcedSystem
        An autonomous flow.
    params : ParamVector
        The parameter point; ``param`` is replaced by the value given to :meth:`image`.
    period : int
        p, the orbit's returns to ``plane`` (1 for the orbit found; 2 after a period doubling).
    steps_per_period : int or None
        RK4 steps per return (the map takes p times as many over T, whatever T); None: set by :meth:`start` from
        the first guess of T and ``run_step``.
    numerics : Numerics
    param : str, optional
        The parameter free to vary (continuation), or None.
    plane : Hyperplane, optional
        The section the orbit is found through: :meth:`start` reads a first guess of T from p returns to it,
        and :meth:`section_points` gives the orbit's returns to it.
    run_step : float, optional
        The RK4 step :meth:`start` integrates with (a run's), in the system's time unit.
    """

    def __init__(self, system: ForcedSystem, params: ParamVector, period: int, steps_per_period: int,
                 numerics: Numerics, param: str | None = None, plane: Hyperplane | None = None,
                 run_step: float | None = None):
        self.system, self.params, self.period = system, params, period
        self.steps_per_period, self.numerics, self.param, self.plane = steps_per_period, numerics, param, plane
        self.run_step = run_step
        self.angles = system.angles
        self.size = system.dim + 1
        self.period_unit = "returns to the section"
        self._integrators: dict[tuple[float, float], Integrator] = {}
        self.reference: np.ndarray | None = None
        self.normal: np.ndarray | None = None

    def at(self, value: float | None) -> ParamVector:
        """The parameter vector with ``param`` = value (``params`` itself for None)."""
        if value is None or self.param is None:
            return self.params
        return self.system.params(self.params, **{self.param: float(value)})

    @property
    def steps(self) -> int:
        return self.period * self.steps_per_period

    def integrator(self, value: float | None, T: float) -> Integrator:
        key = (math.nan if value is None else float(value), float(T))
        integ = self._integrators.get(key)
        if integ is None:
            integ = Integrator(self.system, self.at(value), T / self.steps, None, 0.0, self.numerics)
            if len(self._integrators) > 8:
                self._integrators.pop(next(iter(self._integrators)))
            self._integrators[key] = integ
        return integ

    def state_of(self, y: np.ndarray) -> np.ndarray:
        """The state part u of the unknowns y = (u, T)."""
        return np.asarray(y)[: self.system.dim]

    def time_of(self, y: np.ndarray, value: float | None = None) -> float:
        """The period T of the unknowns y = (u, T)."""
        return float(y[self.system.dim])

    def scaled(self, y: np.ndarray, ratio: int) -> np.ndarray:
        """The unknowns of the period-(p / ratio) map at the same state: T divided by ``ratio``."""
        out = np.array(y, dtype=float)
        out[self.system.dim] /= ratio
        return out

    def unknowns(self, state: np.ndarray, period_time: float) -> np.ndarray:
        """The unknowns (u, T) of a state and a period."""
        return np.append(np.asarray(state, dtype=float), float(period_time))

    def anchor(self, y: np.ndarray, value: float | None = None) -> None:
        """Put the phase condition's plane through the state of ``y``, normal to the flow there."""
        u = self.state_of(y)
        f = self.integrator(value, max(self.time_of(y), 1e-300)).derivative(0.0, u)
        self.reference, self.normal = np.array(u, dtype=float), f / max(float(np.linalg.norm(f)), 1e-300)

    def start(self, u0: np.ndarray, value: float | None = None) -> np.ndarray | None:
        """The unknowns (u, T) to start Newton from ``u0``: u the first return to ``plane`` from u0 and T the time of
        p more returns, integrating with ``run_step``; None if the returns do not come (or no plane or step)."""
        if self.plane is None or self.run_step is None:
            return None
        integ = Integrator(self.system, self.at(value), self.run_step, None, 0.0, self.numerics)
        points, times = returns(integ, self.plane, u0, self.period + 1, self.numerics)
        if times.size < self.period + 1:
            return None
        T = times[self.period] - times[0]
        if self.steps_per_period is None:  # a run that saw no return yet: the steps that keep about its step
            self.steps_per_period = max(1, round(T / (self.period * self.run_step)))
        return np.append(points[0], T)

    def image(self, y: np.ndarray, value: float | None = None, tangents: bool = True) -> Image:
        """phi_T(u) at parameter ``value``, with the monodromy matrix if ``tangents``; ``orbit`` (p, dim) the states at
        the times k T / p (the loops of the orbit, near its returns)."""
        u, T = self.state_of(y), self.time_of(y)
        d = self.system.dim
        if not (math.isfinite(T) and T > 0):
            return Image(np.full(d, np.nan), None, "non-positive period", np.full((2, d), np.nan),
                         np.full((self.period, d), np.nan))
        integ = self.integrator(value, T)
        cur = integ.cursor(u, tangents=d if tangents else 0)
        chunk = integ.advance_steps(cur, self.steps, sample_every=self.steps_per_period)
        M = cur.Y.T.copy() if tangents else None
        orbit = np.vstack([np.asarray(u, dtype=float)[None, :], chunk.samples[:-1]])
        return Image(cur.u.copy(), M, chunk.status, chunk.extent, orbit)

    def residual(self, y: np.ndarray, image: Image, value: float | None = None) -> np.ndarray:
        """G(u, T) = (phi_T(u) - u, f(u_ref) . (u - u_ref)) (the plane set by :meth:`anchor`)."""
        if self.reference is None:
            self.anchor(y, value)
        u = self.state_of(y)
        return np.append(difference(image.state, u, self.angles),
                         float(self.normal @ difference(u, self.reference, self.angles)))

    def dtime(self, y: np.ndarray, value: float | None) -> np.ndarray | None:
        """d phi_T(u) / dT by central differences (None if either side diverged)."""
        T = self.time_of(y)
        step = self.numerics.param_fd_step * T
        hi = self.image(np.append(self.state_of(y), T + step), value, False)
        lo = self.image(np.append(self.state_of(y), T - step), value, False)
        if hi.status != "ok" or lo.status != "ok":
            return None
        return difference(hi.state, lo.state, self.angles) / (2.0 * step)

    def jacobian(self, y: np.ndarray, image: Image, value: float | None = None) -> np.ndarray | None:
        """dG/dy, (dim + 1, dim + 1): [[M - I, d phi/dT], [n^T, 0]] (n the phase condition's unit normal)."""
        d_T = self.dtime(y, value)
        if d_T is None or image.monodromy is None:
            return None
        if self.reference is None:
            self.anchor(y, value)
        d = self.system.dim
        top = np.column_stack([image.monodromy - np.eye(d), d_T])
        return np.vstack([top, np.append(self.normal, 0.0)])

    def dparam(self, y: np.ndarray, value: float) -> np.ndarray | None:
        """dG/d(parameter) at (y, value) by central differences (None if either side diverged); the phase condition
        does not depend on the parameter."""
        step = self.numerics.param_fd_step * max(1.0, abs(value))
        hi, lo = self.image(y, value + step, False), self.image(y, value - step, False)
        if hi.status != "ok" or lo.status != "ok":
            return None
        return np.append(difference(hi.state, lo.state, self.angles) / (2.0 * step), 0.0)

    def reduced(self, y: np.ndarray, image: Image, value: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(A, W): A = W^T M W (dim - 1, dim - 1), whose eigenvalues are the nontrivial Floquet multipliers, and W
        (dim, dim - 1) the orthonormal basis of the plane normal to f(u)."""
        u = self.state_of(y)
        f = self.integrator(value, self.time_of(y)).derivative(0.0, u)
        W = normal_basis(f)
        return W.T @ image.monodromy @ W, W

    def trivial_multiplier(self, y: np.ndarray, image: Image, value: float | None = None) -> float:
        """f^T M f / |f|^2 at u: 1 for an exact periodic orbit of the flow (the shift along it)."""
        u = self.state_of(y)
        f = self.integrator(value, self.time_of(y)).derivative(0.0, u)
        return float(f @ image.monodromy @ f / max(float(f @ f), 1e-300))

    def section_points(self, y: np.ndarray, value: float | None = None) -> np.ndarray:
        """The orbit's first p returns to ``plane`` from u (p, dim), on the map's step; rows of NaN for returns that
        do not come (or with no plane)."""
        out = np.full((self.period, self.system.dim), np.nan)
        if self.plane is None:
            return out
        points, _ = returns(self.integrator(value, self.time_of(y)), self.plane, self.state_of(y), self.period,
                            self.numerics)
        out[: points.shape[0]] = points
        return out


    def with_period(self, period: int, period_time: float) -> FlowPeriodMap:
        """The map of the orbits of ``period`` returns, with as many steps per return as keep the step of an orbit of
        period ``period_time`` near ``run_step`` (this map's step if there is none)."""
        step = self.run_step if self.run_step is not None else period_time / self.steps
        steps = max(1, round(period_time / (period * step)))
        return FlowPeriodMap(self.system, self.params, period, steps, self.numerics, self.param, self.plane,
                             self.run_step)

    def returns_in_period(self, y: np.ndarray, value: float | None = None) -> int | None:
        """How many times the orbit through u crosses ``plane`` (in its direction) in one period T: its period in
        returns to the section (None without a plane, or if the integration fails). The period counted starts a
        fraction 0.382 of it after u, so that neither end lies on the plane when u does (nor, for an orbit with a
        symmetry, half a period later)."""
        if self.plane is None:
            return None
        integ = self.integrator(value, self.time_of(y))
        cur = integ.cursor(self.state_of(y))
        offset = integ.advance_steps(cur, round(0.382 * self.steps))
        if offset.status != "ok":
            return None
        crossings = Crossings(integ, self.plane, cur.u, cur.i)
        chunk = integ.advance_steps(cur, self.steps, record_every=1)
        if chunk.status != "ok":
            return None
        crossings.take(chunk)
        return crossings.count


def normal_basis(f: np.ndarray) -> np.ndarray:
    """An orthonormal basis (dim, dim - 1) of the plane normal to ``f`` (dim,) (the last dim - 1 left singular
    vectors of f as a column)."""
    q = np.linalg.svd(np.asarray(f, dtype=float).reshape(-1, 1), full_matrices=True)[0]
    return q[:, 1:]


def returns(integ: Integrator, plane: Hyperplane, u0: np.ndarray, count: int, numerics: Numerics
            ) -> tuple[np.ndarray, np.ndarray]:
    """The first ``count`` crossings of ``plane`` from ``u0`` on ``integ``: points (n, dim) and times (n,), fewer if
    ``numerics.section_idle_chunks`` chunks of ``numerics.section_chunk_steps`` steps in a row bring none or the
    run diverges."""
    cur = integ.cursor(u0)
    crossings = Crossings(integ, plane, cur.u, cur.i)
    idle = 0
    while crossings.count < count and idle < numerics.section_idle_chunks:
        chunk = integ.advance_steps(cur, numerics.section_chunk_steps, record_every=1)
        idle = 0 if crossings.take(chunk) else idle + 1
        if chunk.status != "ok":
            break
    return crossings.points[:count], crossings.times[:count]
