"""Two-parameter continuation of the fold, period-doubling and torus bifurcations of periodic orbits
(:func:`bifurcation_curve`), and the codimension-2 points on the curves.

The curve is the zero set of the minimally augmented system (``augmented.py``), followed by the branch tracer of
``tracing.py`` with the second parameter as its parameter. Between consecutive points the test functions below
change sign at a codimension-2 point, which is then located by regula falsi on the arclength:

=====  ==================================================  =================================================
curve  test function (mu: the multipliers other than        event
       the critical ones)
=====  ==================================================  =================================================
SN     prod(mu + 1)                                        LPPD, fold-flip
SN     prod(mu - 1)                                        R1, a second multiplier +1 (1:1 resonance)
SN     prod over pairs (mu_i mu_j - 1), a complex pair     LPNS, fold-Neimark-Sacker
PD     prod(mu - 1)                                        LPPD, fold-flip
PD     prod(mu + 1)                                        R2, a second multiplier -1 (1:2 resonance)
PD     prod over pairs (mu_i mu_j - 1), a complex pair     PDNS, flip-Neimark-Sacker
NS     kappa - 1, kappa + 1, kappa + 1/2, kappa            R1, R2, R3, R4 (strong resonances)
NS     prod(mu - 1), prod(mu + 1)                          LPNS, PDNS
=====  ==================================================  =================================================

A cusp (CPC) of a fold curve is where the curve's projection on the parameter plane reverses (two fold curves
meet tangentially): detected when consecutive parameter chords point against each other, located where the
parameter part of the curve's tangent changes sign along the incoming direction, and ``located`` only if the whole
parameter part vanishes there (at most ``numerics.cusp_tangent_ratio`` of its size at the bracket's ends): a sharp
turn of a smooth curve, or a corner of a piecewise-smooth one, is reported as detected, not located. Not built: the
degenerate cases that need the normal-form coefficients of the codimension-1 bifurcation (generalised period
doubling GPD, Chenciner CH), which are neither detected nor located.
"""

from __future__ import annotations

import math

import numpy as np

from ..._inputs import shown
from ...errors import InputError
from ...numerics import Numerics
from ...settings import run_settings
from ...system import ForcedSystem, check_system
from ..running.flowmap import FlowPeriodMap
from ..running.periodmap import PeriodMap
from ..signals.periodicity import wrap
from .augmented import KINDS, AugmentedMap
from .branch import Branch
from .continuation import _checked_param, _checked_value, _options
from .curve import CODIM2, Codim2Point, Curve
from .shooting import tolerance
from .tracing import Bifurcation, Point, Tracer, trace

__all__ = ["bifurcation_curve"]


def _pairs(mu: np.ndarray) -> float:
    """prod over i < j of (mu_i mu_j - 1), real part (1 with fewer than two multipliers)."""
    out = complex(1.0)
    for i in range(mu.size):
        for j in range(i + 1, mu.size):
            out *= mu[i] * mu[j] - 1.0
    return float(out.real)


class CurveTracer(Tracer):
    """The tracer of a bifurcation curve: the branch tracer on the augmented map, with the codimension-2 tests."""

    easy_iterations = 3
    """The test functions' rows of the Jacobian are difference quotients: Newton converges a little slower than on a
    branch (a factor 1e-2 per iteration on the gear near grazing), so three iterations still count as easy."""

    def __init__(self, smap: AugmentedMap, num: Numerics, tol: float):
        super().__init__(smap, num, tol)
        self._previous: Point | None = None
        self._cusp: tuple[np.ndarray, np.ndarray] | None = None  # (incoming parameter direction, orientation)

    def others(self, pt: Point) -> np.ndarray:
        """The multipliers other than the critical one(s)."""
        mu = pt.multipliers
        kind = self.smap.kind
        if kind in ("SN", "PD"):
            target = 1.0 if kind == "SN" else -1.0
            return np.delete(mu, int(np.argmin(np.abs(mu - target))))
        kappa = self.smap.split(pt.x[:-1])[2]
        root = complex(kappa) + np.sqrt(complex(kappa * kappa - 1.0))
        drop = []
        for r in (root, 1.0 / root):
            order = [k for k in np.argsort(np.abs(mu - r)) if k not in drop]
            drop.append(int(order[0]))
        return np.delete(mu, drop)

    def parameter_part(self, x: np.ndarray) -> np.ndarray:
        """(lambda_1, lambda_2) of a point's x."""
        return np.array([x[self.smap.n_y], x[-1]])

    def test_values(self, pt: Point) -> dict[str, float]:
        mu = self.others(pt)
        kind = self.smap.kind
        out = {}
        if kind == "SN":
            out = {"LPPD": float(np.prod(mu + 1.0).real), "R1": float(np.prod(mu - 1.0).real), "LPNS": _pairs(mu)}
        elif kind == "PD":
            out = {"LPPD": float(np.prod(mu - 1.0).real), "R2": float(np.prod(mu + 1.0).real), "PDNS": _pairs(mu)}
        else:
            kappa = self.smap.split(pt.x[:-1])[2]
            out = {"R1": kappa - 1.0, "R2": kappa + 1.0, "R3": kappa + 0.5, "R4": kappa,
                   "LPNS": float(np.prod(mu - 1.0).real), "PDNS": float(np.prod(mu + 1.0).real)}
        if self._cusp is not None:
            incoming, along = self._cusp
            t = self.null_tangent(pt, along)
            out["CPC"] = math.nan if t is None else float(self.parameter_part(t) @ incoming)
        return out

    def _real_pair(self, pt: Point, kind: str) -> bool:
        """Whether a pair test's root is a neutral saddle (a real pair mu, 1/mu), not a pair on the unit circle."""
        mu = self.others(pt)
        pairs = [(i, j) for i in range(mu.size) for j in range(i + 1, mu.size)]
        if not pairs:
            return True
        i, j = min(pairs, key=lambda ij: abs(mu[ij[0]] * mu[ij[1]] - 1.0))
        return abs(mu[i].imag) <= self.num.multiplier_real_tol * max(1.0, abs(mu[i]))

    def bifurcations(self, a: Point, b: Point, tangent: np.ndarray, after: int) -> list:
        found = []
        ta, tb = self.test_values(a), self.test_values(b)
        for test in ta:
            fa, fb = ta[test], tb[test]
            if not (np.isfinite(fa) and np.isfinite(fb)) or fa == 0 or fb == 0 or (fa > 0) == (fb > 0):
                continue
            pt, bracket, located = self.locate(a, b, tangent, test)
            if test in ("LPNS", "PDNS") and self.smap.kind != "NS" and self._real_pair(pt, test):
                continue
            found.append(self._record(test, pt, after, bracket, located))
        if self.smap.kind == "SN":
            found += self._cusps(a, b, after)
        self._previous = a
        return sorted(found, key=lambda c: c.after_point)

    def _cusps(self, a: Point, b: Point, after: int) -> list[Codim2Point]:
        """A cusp between the point before ``a`` and ``b``: their parameter chords point against each other."""
        prev = self._previous
        if prev is None:
            return []
        incoming = self.parameter_part(a.x - prev.x)
        outgoing = self.parameter_part(b.x - a.x)
        if incoming @ outgoing >= 0:
            return []
        along = b.x - prev.x
        self._cusp = (incoming, along)
        try:
            f_a = self.test_values(a)["CPC"]
            lo, hi, where = (prev, a, after - 1) if np.isfinite(f_a) and f_a < 0 else (a, b, after)
            chord = hi.x - lo.x
            pt, bracket, located = self.locate(lo, hi, chord / np.linalg.norm(chord), "CPC")
            ends = [self.null_tangent(p, along) for p in (lo, hi, pt)]
        finally:
            self._cusp = None
        if any(t is None for t in ends):
            return []
        sizes = [float(np.linalg.norm(self.parameter_part(t))) for t in ends]
        vanishes = sizes[2] <= self.num.cusp_tangent_ratio * max(sizes[:2])
        return [self._record("CPC", pt, where, bracket, located and vanishes)]

    def _record(self, kind: str, pt: Point, after: int, bracket: float, located: bool) -> Codim2Point:
        z, value2 = pt.x[:-1], float(pt.x[-1])
        y, value1, _ = self.smap.split(z)
        return Codim2Point(kind, CODIM2[kind], self.smap.param1, value1, self.smap.param, value2,
                           wrap(self.smap.state_of(z), self.smap.angles), pt.multipliers.copy(), after,
                           float(bracket), bool(located))


def _curve(aug: AugmentedMap, points: list[Point], found: list, status: str, params) -> Curve:
    system = aug.system
    xs = np.array([p.x for p in points]).reshape(-1, aug.size + 1)
    n_mu = system.dim - 1 if system.autonomous else system.dim
    return Curve(
        system=system.name, params=params, kind=aug.kind, name=KINDS[aug.kind], param=aug.param1,
        param2=aug.param, period=aug.period, period_unit=aug.period_unit, steps_per_period=aug.steps_per_period,
        state_names=tuple(system.state_names), status=status, values=xs[:, aug.n_y].copy(),
        values2=xs[:, -1].copy(),
        states=wrap(np.array([aug.state_of(x[:-1]) for x in xs]).reshape(-1, system.dim), aug.angles),
        period_time=np.array([aug.time_of(x[:-1], x[-1]) for x in xs]),
        kappa=xs[:, aug.n_y + 1].copy() if aug.kind == "NS" else np.full(len(xs), np.nan),
        multipliers=np.array([p.multipliers for p in points], dtype=complex).reshape(-1, n_mu),
        residual=np.array([p.residual for p in points]),
        arclength=np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xs, axis=0), axis=1))]),
        points=tuple(found),
    )


def _bounds(system: ForcedSystem, param: str, bounds, name: str) -> tuple[float, float]:
    spec = system.parameter(param)
    if bounds is None:
        return spec.lower, spec.upper
    try:
        lo, hi = (float(_checked_value(system, param, v, name)) for v in bounds)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {shown(bounds)}; allowed: two values (low, high) of {param!r}") from None
    if not lo < hi:
        raise InputError(f"{name} = {shown(bounds)}; allowed: low < high")
    return lo, hi


def bifurcation_curve(
    system: ForcedSystem,
    branch: Branch,
    at: Bifurcation,
    param2: str,
    stop2: float,
    *,
    bounds=None,
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    max_steps: int = 500,
    tol: float | None = None,
    numerics=None,
) -> Curve:
    """Continue the fold, period doubling or Neimark-Sacker point ``at`` of ``branch`` in two parameters.

    The curve is the zero set of the minimally augmented system of the bifurcation (``nldyn.analysis.orbits.
    augmented``: the orbit, and the test function of a bordered system that vanishes where M - I, M + I or
    M^2 - 2 kappa M + I is singular), followed by pseudo-arclength from ``at`` with ``param2`` as the continuation
    parameter and the branch's parameter an unknown, so the curve is followed through turns in either. It ends where
    ``param2`` reaches ``stop2``, where either parameter leaves its range, or after ``max_steps`` points; the
    codimension-2 points met on the way are detected and located (``nldyn.analysis.orbits.curves``).

    Parameters
    ----------
    system : ForcedSystem
        The system ``branch`` belongs to (forced, a discrete map, or an autonomous flow).
    branch : Branch
        A branch from :func:`nldyn.continuation` or :func:`nldyn.switch_branch`.
    at : Bifurcation
        One of ``branch.bifurcations`` of kind "SN", "PD" or "NS".
    param2 : str
        The second parameter (not the branch's), taken from ``branch.params`` at the first point.
    stop2 : float
        Where the curve ends in ``param2`` (it starts towards it); its range is between the first value and
        ``stop2``.
    bounds : (float, float), optional
        The range of the branch's parameter along the curve (default: the parameter's allowed range).
    ds, ds_min, ds_max, max_steps, tol, numerics
        As in :func:`nldyn.continuation`; the arclength is in the norm of (state, both parameters[, kappa]).

    Returns
    -------
    Curve
        Its points, their orbits and multipliers, and the codimension-2 points on it; no points (and why, in
        ``status``) if the augmented system does not converge at ``at``.

    Raises
    ------
    InputError
        If ``at`` is not a fold, period doubling or Neimark-Sacker point of ``branch``, ``param2`` is the branch's
        parameter or not a continuous one, or for another input outside what is allowed.

    Examples
    --------
    Duffing's period doubling at gamma = 0.2656 (omega = 1.2), followed in omega:

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> d = duffing()
    >>> br = nldyn.continuation(d, {"gamma": 0.25}, "gamma", 0.25, 0.28, transient=50)
    >>> pd = next(b for b in br.bifurcations if b.kind == "PD")
    >>> curve = nldyn.bifurcation_curve(d, br, pd, "omega", 1.25, max_steps=20)
    >>> curve.status, round(float(curve.values[-1]), 4)
    ('reached omega = 1.25', 0.2877)
    """
    check_system(system)
    if not isinstance(branch, Branch) or not isinstance(at, Bifurcation):
        raise InputError("bifurcation_curve needs a Branch and one of its Bifurcation points (branch.bifurcations)")
    if at.kind not in KINDS or at not in branch.bifurcations:
        raise InputError(f"bifurcation_curve at {at}: allowed: a fold (SN), period doubling (PD) or Neimark-Sacker "
                         "(NS) point of this branch (a branch point BP has no curve here)")
    if system.name != branch.system:
        raise InputError(f"branch of {branch.system!r} given with system {system.name!r}")
    param2 = _checked_param(system, param2)
    if param2 == branch.param:
        raise InputError(f"param2 = {param2!r} is the branch's parameter; allowed: another parameter")
    num = run_settings(None, numerics=numerics).numerics
    ds, ds_min, ds_max, max_steps = _options(num, ds, ds_min, ds_max, max_steps)
    tol = tolerance("tol", tol, num.newton_tol, below=1.0)
    start2 = float(branch.params[param2])
    stop2 = _checked_value(system, param2, stop2, "stop2")
    if stop2 == start2:
        raise InputError(f"stop2 = {stop2!r} is the curve's first value of {param2!r}; allowed: another value")
    lo1, hi1 = _bounds(system, branch.param, bounds, "bounds")
    if not lo1 <= at.value <= hi1:
        raise InputError(f"bounds = {shown(bounds)} leave out the bifurcation at {branch.param} = {at.value:.9g}")
    params = system.params(branch.params, **{branch.param: at.value})

    def make_base(value1: float):
        p = system.params(params, **{branch.param: value1})
        if system.autonomous:
            return FlowPeriodMap(system, p, branch.period, branch.steps_per_period, num, param2,
                                 plane=branch.section)
        return PeriodMap(system, p, branch.period, branch.steps_per_period, num, param2)

    aug = AugmentedMap(make_base, at.kind, branch.param, at.value, num)
    base = aug.base(at.value)
    z0 = np.append(base.unknowns(at.state, at.period_time), at.value)
    if at.kind == "NS":
        z0 = np.append(z0, at.multiplier_re)
    x0 = np.append(z0, start2)
    tracer = CurveTracer(aug, num, tol)
    fixed = np.eye(x0.size)[-1]
    first = tracer.correct(x0, fixed, x0, 0.0)  # the augmented system at param2 = its first value
    if first is None:
        return _curve(aug, [], [], f"no curve: the augmented system did not converge at {branch.param} = "
                                   f"{at.value:.9g}, {param2} = {start2:.9g}", params)
    tangent = tracer.null_tangent(first, fixed * (1.0 if stop2 > start2 else -1.0))
    if tangent is None:
        return _curve(aug, [], [], f"no tangent at {param2} = {start2:.9g} (a derivative diverged)", params)

    def outside(point: Point) -> str | None:
        value1 = point.x[aug.n_y]
        if lo1 <= value1 <= hi1:
            return None
        return f"left the range [{lo1:.6g}, {hi1:.6g}] of {branch.param} at {branch.param} = {value1:.9g}"

    lo2, hi2 = sorted((start2, stop2))
    points, found, status = trace(tracer, first, tangent, lo2, hi2, stop2, ds, ds_min, ds_max, max_steps, outside)
    if len(points) > 1 and outside(points[-1]):
        points = points[:-1]  # the point past the bounds (the status says where it was) is not kept
    return _curve(aug, points, found, status, params)
