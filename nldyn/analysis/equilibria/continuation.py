"""Pseudo-arclength continuation of equilibria of an autonomous flow in one parameter
(:func:`equilibrium_continuation`); the corrector and the test functions are in ``tracing.py``, the results in
``branch.py``."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ...errors import InputError
from ...numerics import Numerics
from ...params import ParamVector
from ...settings import run_settings
from ...system import ForcedSystem
from ..orbits.continuation import _checked_param, _checked_value, _options
from ..orbits.orbit import CONVERGED
from ..orbits.shooting import tolerance
from ..orbits.tracing import trace
from .branch import EquilibriumBifurcation, EquilibriumBranch
from .equilibrium import start_state
from .field import Flow, check_flow, newton
from .tracing import Point, Tracer


def _branch(flow: Flow, points: list[Point], found: list[EquilibriumBifurcation], status: str) -> EquilibriumBranch:
    system, d = flow.system, flow.dim
    xs = np.array([p.x for p in points]).reshape(-1, d + 1)
    steps = np.linalg.norm(np.diff(xs, axis=0), axis=1)
    return EquilibriumBranch(
        system=system.name, params=flow.params, param=flow.param, state_names=tuple(system.state_names),
        status=status, values=xs[:, -1].copy(), states=xs[:, :-1].copy(),
        eigenvalues=np.array([p.eigenvalues for p in points], dtype=complex).reshape(-1, d),
        residual=np.array([p.residual for p in points], dtype=float),
        arclength=np.concatenate([[0.0], np.cumsum(steps)]), bifurcations=tuple(found))


def equilibrium_continuation(
    system: ForcedSystem,
    params: ParamVector | Mapping | None,
    param: str,
    start: float,
    stop: float,
    *,
    u0=None,
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    max_steps: int = 500,
    tol: float | None = None,
    numerics: Numerics | None = None,
) -> EquilibriumBranch:
    """Continue the equilibrium near ``u0`` from ``param`` = start towards ``stop`` (pseudo-arclength), locating its
    folds, branch points and Hopf points.

    Parameters
    ----------
    system : ForcedSystem
        An autonomous flow (``period=None``); forced systems and discrete maps are refused (their branches:
        :func:`nldyn.continuation`).
    params : ParamVector, mapping or None
        The other parameters (None: the defaults).
    param : str
        The continuation parameter; ``start`` and ``stop`` are its first and target values.
    start, stop : float
        The first and the target value of ``param``, different, inside its allowed range (with room for the
        parameter derivative's step, ``numerics.param_fd_step`` max(1, |value|)).
    u0 : array_like (dim,), optional
        Where Newton seeks the first equilibrium at ``start`` (None: the system's initial state).
    ds, ds_min, ds_max : float, optional
        First, smallest and largest arclength step in the Euclidean norm of (state, parameter) (defaults:
        ``numerics`` ``continuation_ds``, ``continuation_ds_min``, ``continuation_ds_max``).
    max_steps : int
        Most points on the branch.
    tol : float, optional
        Newton and corrector tolerance on the relative residual max |f| / max(1, max |u|) (default
        ``numerics.newton_tol``), in (0, 1).
    numerics : Numerics, optional
        The settings (default :data:`nldyn.DEFAULT_NUMERICS`); the bifurcations are located to
        ``bifurcation_tol``, l1 uses ``hopf_fd_step`` (``hopf_fd_step_no_jac``) and ``hopf_degenerate_tol``.

    Returns
    -------
    EquilibriumBranch
        With its folds (LP), branch points (BP) and Hopf points (H, with l1) located. A branch that cannot start (no
        converged equilibrium at ``start``) has no points and says why in ``status``.

    Raises
    ------
    InputError
        For a forced system or a discrete map, ``start`` = ``stop``, a range without room for the parameter
        derivative, or another input outside what is allowed (the message names it).

    Examples
    --------
    Lorenz's origin loses stability at the pitchfork rho = 1, where C+ and C- branch off (det J changes sign and rho
    does not turn: a branch point):

    >>> import nldyn
    >>> from nldyn.models import lorenz
    >>> br = nldyn.equilibrium_continuation(lorenz(), None, "rho", 0.5, 1.5, u0=(0.0, 0.0, 0.0))
    >>> br.status, [(b.kind, round(b.value, 9)) for b in br.bifurcations]
    ('reached rho = 1.5', [('BP', 1.0)])
    >>> bool(br.stable[0]), bool(br.stable[-1]), int(br.unstable_dimension[-1])
    (True, False, 1)
    """
    check_flow(system, "equilibrium_continuation")
    param = _checked_param(system, param)
    start, stop = _checked_value(system, param, start, "start"), _checked_value(system, param, stop, "stop")
    if start == stop:
        raise InputError(f"start = stop = {start!r}; allowed: two different values of {param!r}")
    num = run_settings(None, numerics=numerics).numerics
    ds, ds_min, ds_max, max_steps = _options(num, ds, ds_min, ds_max, max_steps)
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    u = start_state(system, u0)
    base = system.params(system.coerce(params), **{param: start})
    flow = Flow(system, base, num, param)
    for name, value in (("start", start), ("stop", stop)):
        if not flow.inside(value):
            raise InputError(f"{name} {param} = {value!r} leaves no room for the parameter derivative's step "
                             f"inside {system.parameter(param).allowed()}; allowed: a {name} at least "
                             f"{num.param_fd_step:g} max(1, |value|) inside")
    tracer = Tracer(flow, tol)
    run = newton(flow, u, start, tol=tol, max_iter=num.newton_max_iter)
    if run.status != CONVERGED:
        return _branch(flow, [], [], f"no equilibrium at {param} = {start:.9g}: Newton {run.status} (residual "
                                     f"{run.residual:.3g})")
    first = tracer.point(np.append(run.u, start), run.residual, len(run.history) - 1)
    toward = np.eye(system.dim + 1)[-1] * (1.0 if stop >= start else -1.0)
    tangent = tracer.null_tangent(first, toward)
    if tangent is None:
        return _branch(flow, [], [], f"no tangent at {param} = {start:.9g} (df/du or df/d{param} not finite)")
    lo, hi = sorted((start, stop))
    points, found, status = trace(tracer, first, tangent, lo, hi, stop, ds, ds_min, ds_max, max_steps)
    return _branch(flow, points, found, status)
