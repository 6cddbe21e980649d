"""The predictor-corrector of a branch of periodic orbits, and its bifurcations located and typed.

The unknowns are x = (u, lambda): a fixed point u of P^p and the parameter. From a point x_k with unit
tangent t_k, the predictor is x_k + ds t_k and the corrector solves, by Newton,

    P^p(u) - u = 0,    t_k . (x - x_k) = ds,

whose Jacobian is [[M - I, dG/dlambda], [t_k]] (M the monodromy matrix, dG/dlambda by central differences).
The tangent after the first point is the secant through the last two points, so the branch is followed
through folds, where lambda turns back, and its unstable segments are traced too. The step grows after an
easy corrector and is halved after a failed one.

Bifurcations are sign changes, between two consecutive points, of test functions of the Floquet multipliers:

=====  ====================================  ====================================================
kind   test function                         the event
=====  ====================================  ====================================================
SN     det(M - I) = prod(mu - 1)             a multiplier through +1 where lambda turns (fold)
BP     det(M - I), lambda not turning        a multiplier through +1 on a passing branch (branch point)
PD     det(M + I) = prod(mu + 1)             a multiplier through -1 (period doubling)
NS     prod over i < j of (mu_i mu_j - 1)    a complex pair through the unit circle (Neimark-Sacker)
=====  ====================================  ====================================================

Each is located by regula falsi (Illinois) on the arclength from the point before it, every trial point
corrected onto the branch, until the bracket is shorter than ``numerics.bifurcation_tol`` times
max(1, |x|). The NS product also vanishes for a real pair mu, 1/mu (a neutral saddle, not a bifurcation):
such a root is dropped.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ...numerics import Numerics
from ..running.flowmap import FlowPeriodMap
from ..running.periodmap import Image, PeriodMap
from ..signals.periodicity import wrap
from .orbit import CONVERGED, multiplier_kind, multipliers_of
from .shooting import newton, relative_residual, solve

KINDS = {"SN": "fold (saddle-node)", "BP": "branch point", "PD": "period doubling", "NS": "Neimark-Sacker"}


@dataclass(frozen=True)
class Bifurcation:
    """A bifurcation located on a branch of periodic orbits.

    The continuation (:func:`nldyn.continuation`, :func:`nldyn.switch_branch`) detects a bifurcation as a sign
    change, between two consecutive points, of a test function of the Floquet multipliers, and locates it by
    regula falsi on the arclength, every trial point corrected onto the branch (``nldyn.analysis.orbits.tracing``);
    ``Branch.bifurcations`` holds them in branch order. A period doubling is where :func:`nldyn.switch_branch`
    starts the period-2p branch. ``row`` gives its table row (``Branch.bifurcation_frame``); ``print`` it
    for one line.

    Attributes
    ----------
    kind : str
        "SN" (fold, saddle-node: a multiplier through +1 where the parameter turns back), "BP" (branch point: a
        multiplier through +1 on a passing branch), "PD" (period doubling: a multiplier through -1) or "NS"
        (Neimark-Sacker: a complex pair through the unit circle).
    name : str
        ``kind`` in words: "fold (saddle-node)", "branch point", "period doubling" or "Neimark-Sacker".
    param : str
        The continuation parameter (the name of ``value``'s column in ``row``).
    value : float
        The parameter's value at the bifurcation (that of the corrected point ending the final bracket on the
        side where the test function is smaller).
    state : ndarray, shape (dim,)
        The orbit's fixed point there, at phase 0 of the excitation, angles in [-pi, pi).
    multiplier_re : float
        Real part of the critical multiplier: the one nearest +1 (SN, BP) or -1 (PD), or the member of the
        crossing pair with Im >= 0 (NS).
    multiplier_im : float
        Its imaginary part (0 for a real multiplier).
    after_point : int
        The index of the branch point it follows: it lies between points ``after_point`` and
        ``after_point + 1`` of the branch's arrays.
    bracket : float
        The length, in arclength, of the bracket it was located to (0 if a test function vanished exactly).
    located : bool
        True if the bracket was shrunk below ``numerics.bifurcation_tol`` times ``max(1, max |x|)`` (x the state
        and parameter); False if it could not be (a corrector failed, or the trials ran out): ``value``,
        ``state`` and the multiplier are then those of the closest corrected point, less accurate.
    period : int
        The period of the branch, in forcing periods (a flow: returns to its section).
    period_time : float
        The orbit's period there in the system's time unit (p T; a flow: the period Newton solved for).

    Examples
    --------
    Duffing's period-1 branch doubles its period at gamma = 0.2656:

    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> br = nldyn.continuation(duffing(), {"gamma": 0.25}, "gamma", 0.25, 0.28, transient=50)
    >>> pd = next(b for b in br.bifurcations if b.kind == "PD")
    >>> pd.name, pd.param, round(pd.value, 4), pd.period, pd.located
    ('period doubling', 'gamma', 0.2656, 1, True)
    >>> round(pd.multiplier_re, 6), round(pd.multiplier_im, 6), pd.state.shape
    (-1.0, 0.0, (2,))
    >>> float(br.values[pd.after_point]) < pd.value < float(br.values[pd.after_point + 1])
    True
    >>> print(pd)
    PD period doubling at gamma = 0.2655... (period 1), multiplier -1+0i
    >>> list(pd.row())
    ['kind', 'name', 'gamma', 'period', 'period_time', 'multiplier_re', 'multiplier_im', 'multiplier_abs',
     'after_point', 'bracket', 'located', 'state_0', 'state_1']
    """

    kind: str
    name: str
    param: str
    value: float
    state: np.ndarray
    multiplier_re: float
    multiplier_im: float
    after_point: int
    bracket: float
    located: bool
    period: int
    period_time: float = math.nan

    def __eq__(self, other) -> bool:
        """Field by field, the state by value (the generated comparison asked numpy for one truth value of the
        state arrays, so a copy of a bifurcation, pickled or from a re-run, raised ValueError in switch_branch)."""
        if not isinstance(other, Bifurcation):
            return NotImplemented
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name)) if f.name == "state"
                   else getattr(self, f.name) == getattr(other, f.name) for f in dataclasses.fields(self))

    def row(self) -> dict:
        return {"kind": self.kind, "name": self.name, self.param: self.value, "period": self.period,
                "period_time": self.period_time, "multiplier_re": self.multiplier_re,
                "multiplier_im": self.multiplier_im,
                "multiplier_abs": abs(complex(self.multiplier_re, self.multiplier_im)),
                "after_point": self.after_point, "bracket": self.bracket, "located": self.located,
                **{f"state_{k}": float(x) for k, x in enumerate(self.state)}}

    def __str__(self) -> str:
        mu = complex(self.multiplier_re, self.multiplier_im)
        where = f"{self.param} = {self.value:.9g}"
        return (f"{self.kind} {self.name} at {where} (period {self.period}), multiplier "
                f"{mu.real:.6g}{mu.imag:+.6g}i" + ("" if self.located else " [not located to tolerance]"))


@dataclass(frozen=True)
class Point:
    """A corrected point of a branch: ``x`` the unknowns and the parameter (the state, a flow's period, then the
    parameter), the image of its map, its residual, the Newton iterations it took, and its Floquet multipliers
    (computed once, read by the test functions, the locator and the branch's table; a flow's without the trivial
    one)."""

    x: np.ndarray
    image: Image
    residual: float
    iterations: int
    multipliers: np.ndarray


def has_room(system, param: str, value: float, num: Numerics) -> bool:
    """Whether ``param`` = ``value`` lies within the parameter's allowed range with room for the central difference
    of ``numerics.param_fd_step`` max(1, |value|)."""
    spec = system.parameter(param)
    step = num.param_fd_step * max(1.0, abs(value))
    return bool(np.isfinite(value)) and spec.lower <= value - step and value + step <= spec.upper


def norm(x: np.ndarray) -> float:
    return max(1.0, float(np.max(np.abs(x))))


class Locating:
    """The locator a branch's tracer shares with the others (the periodic orbits', the curves', the equilibria's):
    Illinois regula falsi on the arclength between two corrected points, on the tracer's ``test_values`` and its
    ``correct``, to ``numerics.bifurcation_tol`` (its ``num``)."""

    def locate(self, a: Point, b: Point, tangent: np.ndarray, test: str) -> tuple[Point, float, bool]:
        """The point between a and b (b at arclength ``s_b`` along ``tangent`` from a) where ``test`` changes
        sign: Illinois regula falsi on the arclength; returns (point, bracket, located)."""
        lo, hi = 0.0, float(tangent @ (b.x - a.x))
        f_lo, f_hi = self.test_values(a)[test], self.test_values(b)[test]
        best_lo, best_hi = a, b
        want = self.num.bifurcation_tol * norm(a.x)
        side = 0
        for _ in range(60):
            if hi - lo <= want:
                break
            s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            if not lo < s < hi:
                s = 0.5 * (lo + hi)
            pt = self.correct(a.x + s * tangent, tangent, a.x, s)
            if pt is None:
                break
            f = self.test_values(pt)[test]
            if f == 0.0:
                return pt, 0.0, True
            if (f > 0) == (f_hi > 0):
                hi, f_hi, best_hi = s, f, pt
                if side == 1:
                    f_lo *= 0.5
                side = 1
            else:
                lo, f_lo, best_lo = s, f, pt
                if side == -1:
                    f_hi *= 0.5
                side = -1
        closer = best_lo if abs(f_lo) <= abs(f_hi) else best_hi
        return closer, hi - lo, hi - lo <= want



class Tracer(Locating):
    """The corrector, the test functions and the locator of one branch (one map, one tolerance)."""

    easy_iterations = 2
    """A corrector that converged in at most this many iterations lets the step grow (by 1.5; 3 more shrink it by
    0.7): Newton with the exact monodromy converges quadratically."""

    def __init__(self, smap: PeriodMap | FlowPeriodMap, num: Numerics, tol: float):
        self.smap, self.num, self.tol = smap, num, tol
        self.d = smap.size  # the unknowns besides the parameter

    def point(self, x: np.ndarray, image: Image, residual: float, iterations: int) -> Point:
        """The :class:`Point` at ``x`` with its multipliers (those of the map's reduced monodromy)."""
        return Point(x, image, residual, iterations,
                     multipliers_of(self.smap.reduced(x[:-1], image, x[-1])[0]))

    def of_newton(self, run, value: float) -> Point:
        """The point of a converged :func:`~nldyn.analysis.orbits.shooting.newton` run at parameter ``value``."""
        return self.point(np.append(run.u, value), run.image, run.residual, len(run.history) - 1)

    def inside(self, value: float) -> bool:
        """Whether a corrector may visit this parameter value (within the parameter's allowed range, with room
        for the central difference)."""
        return has_room(self.smap.system, self.smap.param, value, self.num)

    def jacobian(self, x: np.ndarray, img: Image) -> np.ndarray | None:
        """[dG/dy, dG/dlambda] (d, d + 1) at x (y the unknowns: [M - I, dG/dlambda] for a forced orbit), or None
        if a derivative diverged."""
        g_lam = self.smap.dparam(x[:-1], x[-1])
        g_y = self.smap.jacobian(x[:-1], img, x[-1])
        if g_lam is None or g_y is None:
            return None
        return np.column_stack([g_y, g_lam])

    def correct(self, guess: np.ndarray, tangent: np.ndarray, anchor: np.ndarray, s: float) -> Point | None:
        """Newton on G(y, lambda) = 0 (P^p(u) - u = 0, or a flow's shooting function with its phase condition
        through ``anchor``), tangent . (x - anchor) = s, from ``guess``; None if it fails."""
        self.smap.anchor(anchor[:-1], anchor[-1])
        y = guess.copy()
        for it in range(self.num.corrector_max_iter + 1):
            if not self.inside(y[-1]):
                return None
            img = self.smap.image(y[:-1], y[-1])
            if img.status != "ok":
                return None
            G = self.smap.residual(y[:-1], img, y[-1])
            h = float(tangent @ (y - anchor) - s)
            r = relative_residual(G, y[:-1])
            if r <= self.tol and abs(h) <= self.tol * norm(y):
                return self.point(y, img, r, it)
            if it == self.num.corrector_max_iter:
                return None
            J = self.jacobian(y, img)
            step = None if J is None else solve(np.vstack([J, tangent]), -np.append(G, h))
            if step is None:
                return None
            y = y + step
        return None

    def null_tangent(self, pt: Point, along: np.ndarray | None = None) -> np.ndarray | None:
        """The unit tangent of the branch at ``pt`` (null vector of [M - I, dG/dlambda]); its sign makes
        ``along`` . t >= 0 (``along`` None: lambda increasing)."""
        J = self.jacobian(pt.x, pt.image)
        if J is None:
            return None
        t = np.linalg.svd(J)[2][-1]
        ref = along if along is not None else np.eye(self.d + 1)[-1]
        return -t if ref @ t < 0 else t

    @staticmethod
    def tests(mu: np.ndarray) -> dict[str, float]:
        """The test functions of the multipliers: fold (+1), period doubling (-1), Neimark-Sacker (pairs)."""
        pairs = [mu[i] * mu[j] - 1.0 for i in range(mu.size) for j in range(i + 1, mu.size)]
        return {"fold": float(np.prod(mu - 1.0).real), "PD": float(np.prod(mu + 1.0).real),
                "NS": float(np.prod(pairs).real) if pairs else 1.0}

    def test_values(self, pt: Point) -> dict[str, float]:
        """The test functions at a corrected point (those of its multipliers; a curve's tracer adds its own)."""
        return self.tests(pt.multipliers)

    @property
    def param(self) -> str:
        """The continuation parameter."""
        return self.smap.param

    def at_value(self, a: Point, b: Point, value: float) -> Point | None:
        return at_value(self, a, b, value)

    def bifurcations(self, a: Point, b: Point, tangent: np.ndarray, after: int) -> list[Bifurcation]:
        """The bifurcations between consecutive points a and b, located and typed."""
        param = self.smap.param
        ta, tb = self.tests(a.multipliers), self.tests(b.multipliers)
        found = []
        for test in ("fold", "PD", "NS"):
            if not (np.isfinite(ta[test]) and np.isfinite(tb[test])) or (ta[test] > 0) == (tb[test] > 0) \
                    or ta[test] == 0 or tb[test] == 0:
                continue
            pt, bracket, located = self.locate(a, b, tangent, test)
            mu = pt.multipliers
            lam = pt.x[-1]
            if test == "NS":
                i, j = min(((i, j) for i in range(mu.size) for j in range(i + 1, mu.size)),
                           key=lambda ij: abs(mu[ij[0]] * mu[ij[1]] - 1.0))
                crit = mu[i] if mu[i].imag >= 0 else mu[j]
                if multiplier_kind(crit, self.num.multiplier_real_tol) != "complex pair":
                    continue  # a real pair mu, 1/mu: a neutral saddle, not a bifurcation
                kind = "NS"
            else:
                target = 1.0 if test == "fold" else -1.0
                crit = mu[np.argmin(np.abs(mu - target))]
                if abs(crit - target) > self.num.jump_multiplier_distance:
                    continue  # the multipliers jumped across (a grazing), no multiplier went through +-1
                turning = (a.x[-1] - lam) * (b.x[-1] - lam) >= 0  # lambda is extremal there: it turned back
                kind = "PD" if test == "PD" else ("SN" if turning else "BP")
            y = pt.x[:-1]
            state = wrap(self.smap.state_of(y), self.smap.angles)
            found.append(Bifurcation(kind, KINDS[kind], param, float(lam), state,
                                     float(crit.real), float(crit.imag), after, float(bracket), located,
                                     self.smap.period, self.smap.time_of(y, lam)))
        return sorted(found, key=lambda bif: abs(bif.value - a.x[-1]))


def trace(tracer: Tracer, first: Point, tangent: np.ndarray, lo: float, hi: float, stop: float, ds: float,
           ds_min: float, ds_max: float, max_steps: int, rejoined=None) -> tuple[list[Point], list[Bifurcation], str]:
    """Follow the branch from ``first`` along ``tangent`` until the parameter passes ``stop`` (the last
    point is then corrected onto it), leaves [lo, hi], or ``max_steps`` points are taken; or, with
    ``rejoined`` (a function of a point, and the message if it says so), when a point has rejoined another
    branch (a period-2p branch back on the period-p orbit it doubled from: its points past there would be that
    orbit taken twice, with bifurcations that are not its own)."""
    points, found = [first], []
    param = tracer.param
    status = "max_steps"
    while len(points) < max_steps:
        a = points[-1]
        b = tracer.correct(a.x + ds * tangent, tangent, a.x, ds)
        if b is None:
            ds *= 0.5
            if ds < ds_min:
                status = f"step below ds_min at {param} = {a.x[-1]:.9g} (no corrector converged)"
                break
            continue
        crossed = (b.x[-1] - stop) * (a.x[-1] - stop) <= 0 and b.x[-1] != a.x[-1]
        if crossed:  # end exactly on the stop value, on the chord from a to b
            at_stop = tracer.at_value(a, b, stop)
            b = at_stop if at_stop is not None else b
        back = rejoined(b) if rejoined is not None else None
        if back:
            points.append(b)
            status = back
            break
        found += tracer.bifurcations(a, b, tangent, len(points) - 1)
        points.append(b)
        if crossed:
            status = f"reached {param} = {stop:.9g}"
            break
        if not lo <= b.x[-1] <= hi:
            status = f"left the range [{lo:.6g}, {hi:.6g}] at {param} = {b.x[-1]:.9g}"
            break
        chord = b.x - a.x
        tangent = chord / np.linalg.norm(chord)
        easy = tracer.easy_iterations
        ds = min(ds * 1.5, ds_max) if b.iterations <= easy else (ds * 0.7 if b.iterations >= easy + 3 else ds)
        ds = max(ds, ds_min)
    return points, found, status


def at_value(tracer: Tracer, a: Point, b: Point, value: float) -> Point | None:
    """The orbit at parameter ``value`` (between a's and b's), by Newton at fixed parameter from the chord."""
    w = (value - a.x[-1]) / (b.x[-1] - a.x[-1])
    guess = a.x[:-1] + w * (b.x[:-1] - a.x[:-1])
    run = newton(tracer.smap, guess, value, tol=tracer.tol, max_iter=tracer.num.corrector_max_iter)
    if run.status != CONVERGED:
        return None
    return tracer.of_newton(run, value)
