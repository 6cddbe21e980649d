"""Branch switching at a Hopf point: the branch of limit cycles born there (:func:`hopf_branch`).

Near a Hopf point (u_H, lambda_H) with critical eigenvalues +- i omega, eigenvector q (A q = i omega q, conj(q) . q =
1) and first Lyapunov coefficient l1 (``hopf.py``), the centre manifold reduces to the normal form
z' = (beta + i omega) z + c1 z |z|^2, with beta = (d Re eigenvalue / d lambda) (lambda - lambda_H) (the
transversality) and Re c1 = l1 omega (Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., sec. 3.5 and
5.4). Its limit cycle has |z|^2 = r^2 = -beta / (l1 omega), and to first order in r the flow's cycle is

    u(t) = u_H + 2 r Re(q e^{i omega t}),   period 2 pi / omega,

on the side of lambda_H where -beta / l1 > 0 (past the Hopf point for a supercritical one, l1 < 0 and the
transversality positive; before it for a subcritical one). The first cycle is sought there with r =
``numerics.hopf_switch_amplitude`` max(1, max |u_H|): Newton on the flow's shooting function with the period an
unknown (``nldyn.analysis.running.flowmap``) from that guess, then the cycle is continued as any branch of periodic
orbits (``nldyn.analysis.orbits``), with its period doublings, folds and torus bifurcations located. Its section, for
the counts of returns, is the plane through u_H normal to the part of Im q orthogonal to Re q: the guess crosses it
once each way per turn.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import InputError
from ...numerics import Numerics
from ...settings import Hyperplane, run_settings
from ...system import ForcedSystem
from ..orbits.branch import Branch
from ..orbits.continuation import _checked_value, _options, branch_result
from ..orbits.orbit import CONVERGED
from ..orbits.shooting import solve_orbit, tolerance
from ..orbits.tracing import Tracer, norm, trace
from ..running.flow import step_size
from ..running.flowmap import FlowPeriodMap
from .branch import EquilibriumBifurcation, EquilibriumBranch
from .field import check_flow


def hopf_branch(
    system: ForcedSystem,
    branch: EquilibriumBranch,
    at: EquilibriumBifurcation,
    stop: float,
    *,
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    max_steps: int = 500,
    tol: float | None = None,
    dt: float | None = None,
    numerics: Numerics | None = None,
    observable: int | str | None = None,
) -> Branch:
    """The branch of limit cycles born at the Hopf point ``at`` of ``branch``, continued towards ``stop``.

    The first cycle comes from the Hopf normal form (module docstring: its radius ``numerics.hopf_switch_amplitude``
    max(1, max |u_H|), its parameter offset from l1 and the transversality, its period 2 pi / omega), refined by Newton
    with the period an unknown; the branch is then continued by pseudo-arclength, as :func:`nldyn.continuation`
    continues a flow's orbits. A degenerate Hopf point (l1 about 0) or one without a transversal crossing has no
    normal-form cycle to start from: the branch then has no points and says why.

    Parameters
    ----------
    system : ForcedSystem
        The autonomous flow ``branch`` belongs to.
    branch : EquilibriumBranch
        A branch from :func:`nldyn.equilibrium_continuation`.
    at : EquilibriumBifurcation
        One of ``branch.bifurcations`` of kind "H".
    stop : float
        Where the branch of cycles ends (a value of ``branch.param`` on the side where the cycles exist).
    ds, ds_min, ds_max, max_steps, tol, numerics, observable
        As in :func:`nldyn.continuation`.
    dt : float, optional
        The RK4 step of the first cycle (default: the system's natural period over
        ``numerics.autonomous_steps_per_natural_period``, as for any run of a flow); the steps per period are then
        kept along the branch.

    Returns
    -------
    Branch
        The limit cycles (period 1: one return to the plane through the Hopf point), with their period
        (``period_time``), multipliers (the trivial one left out) and bifurcations; no points (and why, in
        ``status``) if no cycle is found.

    Raises
    ------
    InputError
        If ``at`` is not a Hopf point of ``branch``, ``stop`` lies on the side without cycles, or for another input
        outside what is allowed.

    Examples
    --------
    Lorenz's Hopf point at rho = 24.7368 is subcritical: its unstable cycles exist below it.

    >>> import nldyn
    >>> from nldyn.models import lorenz
    >>> c = 8.0 / 3.0 * 19.0
    >>> eq = nldyn.equilibrium_continuation(lorenz(), None, "rho", 20.0, 26.0, u0=(c ** 0.5, c ** 0.5, 19.0),
    ...                                     ds_max=1.0)
    >>> h = next(b for b in eq.bifurcations if b.kind == "H")
    >>> cycles = nldyn.hopf_branch(lorenz(), eq, h, 24.0, dt=0.005, max_steps=5)
    >>> cycles.period, bool(cycles.values[0] < h.value), bool(cycles.stable.any())
    (1, True, False)
    """
    check_flow(system, "hopf_branch")
    if not isinstance(branch, EquilibriumBranch) or not isinstance(at, EquilibriumBifurcation):
        raise InputError("hopf_branch needs an EquilibriumBranch and one of its bifurcations (branch.bifurcations)")
    if at.kind != "H" or not any(at is b or at == b for b in branch.bifurcations):
        raise InputError(f"hopf_branch at {at}: allowed: a Hopf point (kind 'H') of this branch")
    if system.name != branch.system:
        raise InputError(f"branch of {branch.system!r} given with system {system.name!r}")
    settings = run_settings(None, numerics=numerics, observable=observable, dt=dt)
    num = settings.numerics
    ds, ds_min, ds_max, max_steps = _options(num, ds, ds_min, ds_max, max_steps)
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    stop = _checked_value(system, branch.param, stop, "stop")
    obs = system.observable_index(settings.observable)
    base = system.params(branch.params, **{branch.param: at.value})
    l1, slope, omega = at.first_lyapunov, at.transversality, at.frequency
    u_h, q = np.asarray(at.state, dtype=float), np.asarray(at.q, dtype=complex)
    plane = _section(u_h, q)
    h, _ = step_size(system, base, settings)
    T = 2.0 * math.pi / omega
    smap = FlowPeriodMap(system, base, 1, max(1, round(T / h)), num, branch.param, plane=plane, run_step=h)
    if at.criticality == "degenerate" or not (math.isfinite(l1) and math.isfinite(slope) and l1 != 0 and slope != 0):
        return branch_result(smap, [], [], f"no cycle from the Hopf point at {branch.param} = {at.value:.9g}: it is "
                                           f"{at.criticality} (l1 = {l1:.3g}, transversality {slope:.3g}), so the "
                                           "normal form gives no cycle to start from", obs)
    side = -math.copysign(1.0, l1 * slope)  # the cycles exist where -beta / l1 > 0
    if (stop - at.value) * side <= 0:
        raise InputError(f"stop = {stop!r}: the cycles born at the {at.criticality} Hopf point {branch.param} = "
                         f"{at.value:.9g} exist {'above' if side > 0 else 'below'} it; allowed: a stop on that side")
    r = num.hopf_switch_amplitude * norm(u_h)
    value = at.value - l1 * omega * r * r / slope
    guess = np.append(u_h + 2.0 * r * q.real, T)
    smap, run = solve_orbit(smap, guess, value, tol, num.newton_max_iter)
    if run.status != CONVERGED:
        return branch_result(smap, [], [], f"no cycle found {r:.3g} from the Hopf point at {branch.param} = "
                                           f"{at.value:.9g} (Newton: {run.status})", obs)
    tracer = Tracer(smap, num, tol)
    first = tracer.of_newton(run, value)
    tangent = tracer.null_tangent(first, np.eye(smap.size + 1)[-1] * side)
    if tangent is None:
        return branch_result(smap, [], [], f"no tangent at {branch.param} = {value:.9g} (a derivative diverged)", obs)
    lo, hi = sorted((value, stop))
    points, found, status = trace(tracer, first, tangent, lo, hi, stop, ds, ds_min, ds_max, max_steps)
    return branch_result(smap, points, found, status, obs)


def _section(u_h: np.ndarray, q: np.ndarray) -> Hyperplane:
    """The plane through u_H normal to the part of Im q orthogonal to Re q (crossed once upward per turn of a cycle
    near the Hopf point)."""
    a, b = q.real, q.imag
    n = b - (b @ a) / max(float(a @ a), 1e-300) * a
    n = n / float(np.max(np.abs(n)))
    return Hyperplane(tuple(float(x) for x in n), float(n @ u_h), 1)
