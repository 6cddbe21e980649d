"""The vector field of an autonomous flow as a function of the state and of one parameter, Newton's method on
f(u) = 0, and how the eigenvalues of an equilibrium are sorted and read.

f and df/du come from the compiled kernels (:meth:`nldyn.integrator.Integrator.derivative` and
:meth:`~nldyn.integrator.Integrator.jacobian`: the system's ``jac``, or central differences of ``rhs``), the
parameter derivative df/dlambda from central differences with the step ``numerics.param_fd_step`` max(1, |lambda|),
as the periodic orbits' ``PeriodMap.dparam`` takes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...integrator import Integrator
from ...numerics import Numerics
from ...params import ParamVector
from ...system import ForcedSystem, check_system
from ..orbits.orbit import CONVERGED
from ..orbits.shooting import relative_residual, solve


def check_flow(system: ForcedSystem, what: str) -> None:
    """InputError unless ``system`` is an autonomous flow (a forced system or a discrete map is named, with what
    to use for it instead)."""
    check_system(system)
    if system.discrete:
        raise InputError(f"{what}: system {system.name!r} is a discrete map; the equilibria here are those of a "
                         "flow du/dt = f(u). A fixed point of a map is a period-1 orbit: use periodic_orbit "
                         "(and continuation for its branch)")
    if not system.autonomous:
        raise InputError(f"{what}: system {system.name!r} is forced (it declares a period); a forced system has "
                         "periodic responses, not equilibria: use periodic_orbit (and continuation for its branch)")


class Flow:
    """f(u) = du/dt of ``system`` at ``params``, with the parameter ``param`` (a name, or None) free to vary.

    Parameters
    ----------
    system : ForcedSystem
        An autonomous flow (:func:`check_flow`).
    params : ParamVector
        The parameter point; ``param`` is replaced by the value given to each method.
    numerics : Numerics
    param : str, optional
        The continuation parameter.
    """

    def __init__(self, system: ForcedSystem, params: ParamVector, numerics: Numerics, param: str | None = None):
        self.system, self.params, self.numerics, self.param = system, params, numerics, param
        self.dim = system.dim
        self._integrators: dict[float, Integrator] = {}

    def at(self, value: float | None) -> ParamVector:
        """The parameter vector with ``param`` = value (``params`` itself for None)."""
        if value is None or self.param is None:
            return self.params
        return self.system.params(self.params, **{self.param: float(value)})

    def _integrator(self, value: float | None) -> Integrator:
        key = math.nan if value is None else float(value)
        integ = self._integrators.get(key)
        if integ is None:  # the step size is never used: only f and df/du are evaluated
            integ = Integrator(self.system, self.at(value), 1.0, None, 0.0, self.numerics)
            if len(self._integrators) > 8:  # a corrector and the difference quotients visit a few values
                self._integrators.pop(next(iter(self._integrators)))
            self._integrators[key] = integ
        return integ

    def f(self, u: np.ndarray, value: float | None = None) -> np.ndarray:
        """f(u) at parameter ``value``, shape (dim,)."""
        return self._integrator(value).derivative(0.0, u)

    def jacobian(self, u: np.ndarray, value: float | None = None) -> np.ndarray:
        """df/du at (u, value), shape (dim, dim)."""
        return self._integrator(value).jacobian(0.0, u)

    def param_step(self, value: float) -> float:
        """The central-difference step of d/dlambda at ``value``: param_fd_step max(1, |value|)."""
        return self.numerics.param_fd_step * max(1.0, abs(value))

    def dparam(self, u: np.ndarray, value: float) -> np.ndarray:
        """df/dlambda at (u, value) by central differences, shape (dim,)."""
        step = self.param_step(value)
        return (self.f(u, value + step) - self.f(u, value - step)) / (2.0 * step)

    def inside(self, value: float) -> bool:
        """Whether ``value`` and its difference steps lie in the parameter's allowed range."""
        spec = self.system.parameter(self.param)
        step = self.param_step(value) if np.isfinite(value) else 0.0
        return bool(np.isfinite(value)) and spec.lower <= value - step and value + step <= spec.upper

    @property
    def fd_step(self) -> float:
        """The step of the second and third derivatives of f (``numerics.hopf_fd_step``, or
        ``hopf_fd_step_no_jac`` for a system whose Jacobian is itself a central difference)."""
        return self.numerics.hopf_fd_step if self.system.jac is not None else self.numerics.hopf_fd_step_no_jac

    def finite(self, u: np.ndarray, F: np.ndarray) -> bool:
        """Whether u and f(u) are finite and u within ``numerics.runaway_bound``."""
        return bool(np.all(np.isfinite(F)) and np.all(np.isfinite(u))
                    and np.max(np.abs(u)) <= self.numerics.runaway_bound)


@dataclass(frozen=True)
class FlowNewton:
    """What :func:`newton` ends with: the last iterate ``u``, its residual max |f(u)| / max(1, max |u|), the residual
    of every iterate (the start first) and ``status`` ("converged", "not converged", "diverged" when f or u left the
    finite range, "singular" when df/du cannot be solved, "no descent" when no step along the Newton direction
    lowered the residual)."""

    u: np.ndarray
    residual: float
    history: tuple[float, ...]
    status: str


def newton(flow: Flow, u0: np.ndarray, value: float | None = None, *, tol: float, max_iter: int) -> FlowNewton:
    """Newton's method on f(u) = 0 from ``u0`` at parameter ``value``, with the backtracking of the periodic
    orbits' Newton: a step that does not lower the residual is halved up to ``numerics.newton_backtracks`` times."""
    u = np.array(u0, dtype=float)
    F = flow.f(u, value)
    if not flow.finite(u, F):
        return FlowNewton(u, math.inf, (math.inf,), "diverged")
    r = relative_residual(F, u)
    history = [r]
    for _ in range(max_iter):
        if r <= tol:
            return FlowNewton(u, r, tuple(history), CONVERGED)
        step = solve(flow.jacobian(u, value), -F)
        if step is None:
            return FlowNewton(u, r, tuple(history), "singular")
        for _ in range(flow.numerics.newton_backtracks + 1):
            trial = u + step
            trial_F = flow.f(trial, value)
            if flow.finite(trial, trial_F):
                trial_r = relative_residual(trial_F, trial)
                if trial_r < r:
                    break
            step = 0.5 * step
        else:
            return FlowNewton(u, r, tuple(history), "no descent")
        u, F, r = trial, trial_F, trial_r
        history.append(r)
    return FlowNewton(u, r, tuple(history), CONVERGED if r <= tol else "not converged")


def eigenvalues_of(J: np.ndarray) -> np.ndarray:
    """The eigenvalues of df/du, complex (dim,), largest real part first (ties: larger imaginary part first)."""
    lam = np.linalg.eigvals(J).astype(complex)
    return lam[np.lexsort((-lam.imag, -lam.real))]


def equilibrium_kind(eigenvalues: np.ndarray, zero_tol: float) -> str:
    """The equilibrium in words from its eigenvalues: "stable node", "stable focus", "unstable node", "unstable
    focus", "saddle", "saddle-focus" (a focus: some eigenvalue complex), or "non-hyperbolic" (an eigenvalue on the
    imaginary axis); "none" if they are not finite. A part of an eigenvalue counts as zero when it is at most
    ``zero_tol`` max(1, |eigenvalue|) in magnitude (``numerics.eigenvalue_zero_tol``)."""
    lam = np.asarray(eigenvalues, dtype=complex)
    if not np.all(np.isfinite(lam)):
        return "none"
    scale = zero_tol * np.maximum(1.0, np.abs(lam))
    if np.any(np.abs(lam.real) <= scale):
        return "non-hyperbolic"
    focus = bool(np.any(np.abs(lam.imag) > scale))
    if np.all(lam.real < 0) or np.all(lam.real > 0):
        return f"{'stable' if lam.real[0] < 0 else 'unstable'} {'focus' if focus else 'node'}"
    return "saddle-focus" if focus else "saddle"
