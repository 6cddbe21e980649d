"""One equilibrium of an autonomous flow: :func:`equilibrium` (Newton on f(u) = 0) and its result,
:class:`Equilibrium`, with the eigenvalues of the Jacobian and the equilibrium's kind in words."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..._inputs import shown
from ..._show import number
from ...errors import InputError
from ...integrator import positive_int
from ...numerics import Numerics
from ...params import ParamVector
from ...results import PointResult, column
from ...settings import RunSettings, run_settings
from ...system import ForcedSystem
from ..orbits.orbit import CONVERGED
from ..orbits.shooting import tolerance
from .field import Flow, FlowNewton, check_flow, eigenvalues_of, equilibrium_kind, newton


def eigenvalue_columns(eigenvalues: np.ndarray) -> dict:
    """eigenvalue_<k>_re / _im columns, k = 1 .. dim, largest real part first."""
    out = {}
    for k, lam in enumerate(np.asarray(eigenvalues, dtype=complex), start=1):
        out[f"eigenvalue_{k}_re"], out[f"eigenvalue_{k}_im"] = lam.real, lam.imag
    return out


def format_eigenvalue(lam: complex) -> str:
    return f"{lam.real:.8g}" if lam.imag == 0 else f"{lam.real:.8g}{lam.imag:+.8g}i"


@dataclass(frozen=True, repr=False)
class Equilibrium(PointResult):
    """An equilibrium of an autonomous flow found by Newton's method, with the eigenvalues of its Jacobian.

    :func:`nldyn.equilibrium` returns it: Newton on f(u) = 0 (du/dt = f(u)) with backtracking, from ``u0``. A Newton
    failure is a result (``status``), never an exception. It is a :class:`~nldyn.PointResult`, so ``equilibrium``
    can be swept (``nldyn.sweep(flow, ..., analyse=nldyn.equilibrium)``); its columns are the scalar fields below
    and ``eigenvalue_<k>_re``, ``_im`` (k = 1 .. dim, largest real part first).

    Attributes
    ----------
    system : str
        The system's name (not a column).
    params : ParamVector
        The parameter point (not a column).
    status : str
        "converged", or why not: "not converged" (``max_iter`` iterations), "diverged" (f or the state left the
        finite range, or |u| passed ``numerics.runaway_bound``), "singular" (df/du cannot be solved), "no descent"
        (no step along the Newton direction lowered the residual).
    residual : float
        ``max |f(u)| / max(1, max |u|)`` at ``state`` (inf if it diverged), in the system's state units per time
        unit; Newton stops at ``tol`` (default ``numerics.newton_tol``).
    iterations : int
        Newton iterations taken (0 if ``u0`` already met the tolerance).
    stable : bool
        Whether every eigenvalue has a negative real part (False if they are NaN).
    unstable_dimension : int
        How many eigenvalues have a positive real part (the dimension of the unstable manifold).
    kind : str
        In words: "stable node", "stable focus" (some eigenvalues complex), "unstable node", "unstable focus",
        "saddle", "saddle-focus", "non-hyperbolic" (an eigenvalue with |Re| at most ``numerics.eigenvalue_zero_tol``
        max(1, |eigenvalue|)), or "none" (no finite eigenvalues: diverged).
    max_real_part : float
        The largest real part of an eigenvalue, per time unit: how close the equilibrium is to losing stability
        (0 at a fold or Hopf point); NaN if it diverged.
    state : ndarray, shape (dim,)
        The equilibrium: the last Newton iterate, whatever the ``status``.
    eigenvalues : ndarray of complex, shape (dim,)
        The eigenvalues of ``jacobian``, per time unit, largest real part first (ties: larger imaginary part
        first); NaN if it diverged.
    jacobian : ndarray, shape (dim, dim)
        df/du at ``state`` (the system's ``jac``, or central differences of ``rhs``); NaN if it diverged.
    residual_history : ndarray, shape (iterations + 1,)
        The residual of every Newton iterate, the start first.
    final_state : ndarray, shape (dim,)
        The same as ``state``: a sweep's continuation chain starts its next point there.
    converged : bool
        Whether ``status`` is "converged" (a property).
    restart : bool
        True if a sweep's continuation chain must restart from its initial condition after this point: Newton did
        not converge or ``final_state`` is not finite (a property).

    Examples
    --------
    Lorenz's equilibrium C+ = (sqrt(b (rho - 1)), sqrt(b (rho - 1)), rho - 1), a saddle-focus at rho = 28:

    >>> import nldyn
    >>> from nldyn.models import lorenz
    >>> eq = nldyn.equilibrium(lorenz(), u0=(8.0, 8.0, 27.0))
    >>> eq.status, eq.kind, eq.unstable_dimension, bool(eq.stable)
    ('converged', 'saddle-focus', 2, False)
    >>> [round(float(x), 6) for x in eq.state]
    [8.485281, 8.485281, 27.0]
    >>> eq.eigenvalues.shape, eq.jacobian.shape, eq.residual_history.shape == (eq.iterations + 1,)
    ((3,), (3, 3), True)
    >>> eq
    Equilibrium('lorenz': converged, saddle-focus, residual ..., max Re 0.09396, unstable)
    >>> eq.to_frame().columns[:6].tolist()
    ['eigenvalue_1_re', 'eigenvalue_1_im', 'eigenvalue_2_re', 'eigenvalue_2_im', 'eigenvalue_3_re', 'eigenvalue_3_im']
    """

    COMPLEX_FIELDS = ("eigenvalues",)  # results.decode keeps them complex
    EXTRA_COLUMNS = ()

    system: str = column(shown=False)
    params: ParamVector = column(shown=False)
    status: str
    residual: float
    iterations: int
    stable: bool
    unstable_dimension: int
    kind: str
    max_real_part: float
    state: np.ndarray
    eigenvalues: np.ndarray
    jacobian: np.ndarray
    residual_history: np.ndarray
    final_state: np.ndarray

    @property
    def converged(self) -> bool:
        return self.status == CONVERGED

    @property
    def restart(self) -> bool:
        return not self.converged or super().restart

    def extra_columns(self, coordinate: int | None = None) -> dict:
        return eigenvalue_columns(self.eigenvalues)

    def to_frame(self) -> pd.DataFrame:
        """One row: the columns of :meth:`row`."""
        return pd.DataFrame([self.row()])

    def _short(self) -> str:
        return (f"Equilibrium({self.system!r}: {self.status}, {self.kind}, residual {number(self.residual)}, "
                f"max Re {number(self.max_real_part)}, {'stable' if self.stable else 'unstable'})")

    def _verdict(self) -> str:
        """The stability line: none for a result Newton did not converge to; "marginal" for a non-hyperbolic one,
        whose linearisation decides nothing."""
        if self.status != "converged":
            return f"{self.kind}: no verdict (Newton {self.status})"
        if self.kind == "non-hyperbolic" and self.unstable_dimension == 0:
            return "non-hyperbolic: marginal (an eigenvalue on the imaginary axis, no unstable direction)"
        return (f"{self.kind}, {'stable' if self.stable else 'unstable'} ({self.unstable_dimension} unstable "
                f"direction{'s' if self.unstable_dimension != 1 else ''})")

    def __str__(self) -> str:
        lam = ", ".join(format_eigenvalue(x) for x in self.eigenvalues)
        return "\n".join([
            f"equilibrium of {self.system!r}: {self.status}",
            f"  state        {np.array2string(self.state, precision=10)}",
            f"  residual     {self.residual:.3g} after {self.iterations} Newton iterations "
            f"({', '.join(f'{r:.2g}' for r in self.residual_history)})",
            f"  eigenvalues  {lam}",
            f"  stability    {self._verdict()}"])


def equilibrium_of(flow: Flow, run: FlowNewton, value: float | None) -> Equilibrium:
    """The :class:`Equilibrium` of a Newton run (its last iterate, whatever the status)."""
    d = flow.dim
    if run.status == "diverged":  # its Jacobian means nothing
        J, lam = np.full((d, d), np.nan), np.full(d, np.nan, dtype=complex)
    else:
        J = flow.jacobian(run.u, value)
        lam = eigenvalues_of(J) if np.all(np.isfinite(J)) else np.full(d, np.nan, dtype=complex)
    finite = bool(np.all(np.isfinite(lam)))
    return Equilibrium(
        system=flow.system.name, params=flow.at(value), status=run.status, residual=run.residual,
        iterations=len(run.history) - 1, stable=bool(finite and np.all(lam.real < 0)),
        unstable_dimension=int(np.sum(lam.real > 0)) if finite else 0,
        kind=equilibrium_kind(lam, flow.numerics.eigenvalue_zero_tol),
        max_real_part=float(lam.real[0]) if finite else float("nan"), state=run.u.copy(), eigenvalues=lam,
        jacobian=J, residual_history=np.array(run.history), final_state=run.u.copy())


def start_state(system: ForcedSystem, u0) -> np.ndarray:
    """``u0`` (None: the system's initial state) as a finite float array of shape (dim,), or an InputError naming
    it."""
    value = system.initial_state if u0 is None else u0
    entries = np.ravel(np.asarray(value, dtype=object)) if not isinstance(value, (str, bytes)) else [value]
    if any(isinstance(v, (bool, np.bool_, str, bytes)) for v in entries):
        raise InputError(f"u0 = {shown(u0)}; allowed: {system.dim} finite numbers")
    try:
        u = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"u0 = {shown(u0)}; allowed: {system.dim} finite numbers") from None
    if u.shape != (system.dim,) or not np.all(np.isfinite(u)):
        raise InputError(f"u0 = {shown(u0)}; allowed: {system.dim} finite numbers (shape ({system.dim},))")
    return u


def equilibrium(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    u0=None,
    tol: float | None = None,
    max_iter: int | None = None,
    numerics: Numerics | None = None,
    settings: RunSettings | None = None,
) -> Equilibrium:
    """The equilibrium of an autonomous flow du/dt = f(u) near ``u0``, by Newton's method, with its eigenvalues.

    Parameters
    ----------
    system : ForcedSystem
        An autonomous flow (``period=None``); forced systems and discrete maps are refused (their periodic
        orbits and fixed points: :func:`nldyn.periodic_orbit`).
    params : ParamVector, mapping or None
        The parameter point (None: the defaults).
    u0 : array_like (dim,), optional
        Where Newton starts (None: the system's initial state).
    tol : float, optional
        Newton stops at a residual max |f(u)| / max(1, max |u|) <= tol (default ``numerics.newton_tol``), in (0, 1).
    max_iter : int, optional
        Most Newton iterations (default ``numerics.newton_max_iter``); a step that does not lower the residual is
        halved up to ``numerics.newton_backtracks`` times.
    numerics : Numerics, optional
        The settings (default :data:`nldyn.DEFAULT_NUMERICS`).
    settings : RunSettings, optional
        Instead of ``u0`` and ``numerics`` (what a sweep passes; its other fields are not read).

    Returns
    -------
    Equilibrium
        Its ``status`` says whether Newton converged; a failure is a result, not an exception.

    Raises
    ------
    InputError
        For a forced system or a discrete map (the message says to use ``periodic_orbit``), or an input outside
        what is allowed (the message names it).

    Examples
    --------
    Lorenz's origin at rho = 0.5, a stable node with eigenvalues -b and the roots of
    lambda^2 + (sigma + 1) lambda + sigma (1 - rho):

    >>> import nldyn
    >>> from nldyn.models import lorenz
    >>> eq = nldyn.equilibrium(lorenz(), {"rho": 0.5}, u0=(0.1, -0.1, 0.2))
    >>> eq.status, eq.kind, [round(float(x.real), 6) for x in eq.eigenvalues]
    ('converged', 'stable node', [-0.475062, -2.666667, -10.524938])
    """
    check_flow(system, "equilibrium")
    if u0 is not None:
        start_state(system, u0)  # named as the user wrote it (booleans and strings refused)
    settings = run_settings(settings, u0=u0, numerics=numerics)
    num = settings.numerics
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    max_iter = num.newton_max_iter if max_iter is None else positive_int("max_iter", max_iter)
    start = start_state(system, settings.u0)
    flow = Flow(system, system.coerce(params), num)
    return equilibrium_of(flow, newton(flow, start, tol=tol, max_iter=max_iter), None)
