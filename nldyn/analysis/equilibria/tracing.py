"""The predictor-corrector of a branch of equilibria, and its folds and Hopf points located and typed.

The unknowns are x = (u, lambda): an equilibrium u of f(., lambda) and the parameter. From a point x_k with unit
tangent t_k, the predictor is x_k + ds t_k and the corrector solves, by Newton,

    f(u, lambda) = 0,    t_k . (x - x_k) = ds,

whose Jacobian is [[J, df/dlambda], [t_k]] (J = df/du, df/dlambda by central differences). The first tangent is the
null vector of [J, df/dlambda], later ones the secant through the last two points, so the branch is followed round
folds. The step control is that of the periodic orbits' continuation (``nldyn.analysis.orbits.tracing.trace``).

Bifurcations are sign changes, between two consecutive points, of test functions of the eigenvalues of J:

=====  ==================================  ======================================================================
kind   test function                       the event
=====  ==================================  ======================================================================
LP     det J = prod(lambda_i)              a real eigenvalue through 0 where the parameter turns (limit point)
BP     det J, the parameter not turning    a real eigenvalue through 0 on a passing branch (branch point)
H      prod over i < j (lambda_i+lambda_j)  a complex pair through the imaginary axis (Hopf; Kuznetsov 2004,
                                           sec. 10.2: the determinant of the bialternate product 2 J (*) I)
=====  ==================================  ======================================================================

Each is located by Illinois regula falsi on the arclength from the point before it, every trial point corrected
onto the branch, until the bracket is at most ``numerics.bifurcation_tol`` max(1, |x|) long. The Hopf product also
vanishes for a real pair +-a (a neutral saddle, not a bifurcation): such a root is dropped, as the periodic orbits'
tracer drops a real pair mu, 1/mu from its Neimark-Sacker test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..orbits.orbit import CONVERGED
from ..orbits.shooting import relative_residual, solve
from ..orbits.tracing import norm
from .branch import KINDS, EquilibriumBifurcation
from .field import Flow, eigenvalues_of, newton
from .hopf import critical_vectors, first_lyapunov, transversality


@dataclass(frozen=True)
class Point:
    """A corrected point of a branch: ``x`` (dim + 1,) state and parameter, df/du there, its residual, the Newton
    iterations it took, and the eigenvalues of df/du (largest real part first)."""

    x: np.ndarray
    jacobian: np.ndarray
    residual: float
    iterations: int
    eigenvalues: np.ndarray


class Tracer:
    """The corrector, the test functions and the locator of one branch of equilibria (one flow, one tolerance)."""

    def __init__(self, flow: Flow, tol: float):
        self.flow, self.num, self.tol = flow, flow.numerics, tol
        self.d = flow.dim

    def point(self, x: np.ndarray, residual: float, iterations: int) -> Point:
        J = self.flow.jacobian(x[:-1], x[-1])
        return Point(x, J, residual, iterations, eigenvalues_of(J))

    def extended(self, x: np.ndarray) -> np.ndarray:
        """[J, df/dlambda] (dim, dim + 1) at x."""
        return np.column_stack([self.flow.jacobian(x[:-1], x[-1]), self.flow.dparam(x[:-1], x[-1])])

    def correct(self, guess: np.ndarray, tangent: np.ndarray, anchor: np.ndarray, s: float) -> Point | None:
        """Newton on f(u, lambda) = 0, tangent . (x - anchor) = s, from ``guess``; None if it fails."""
        y = guess.copy()
        for it in range(self.num.corrector_max_iter + 1):
            if not self.flow.inside(y[-1]):
                return None
            F = self.flow.f(y[:-1], y[-1])
            if not self.flow.finite(y[:-1], F):
                return None
            h = float(tangent @ (y - anchor) - s)
            r = relative_residual(F, y[:-1])
            if r <= self.tol and abs(h) <= self.tol * norm(y):
                return self.point(y, r, it)
            if it == self.num.corrector_max_iter:
                return None
            step = solve(np.vstack([self.extended(y), tangent]), -np.append(F, h))
            if step is None:
                return None
            y = y + step
        return None

    def null_tangent(self, pt: Point, along: np.ndarray) -> np.ndarray | None:
        """The unit tangent at ``pt`` (null vector of [J, df/dlambda]), signed so that ``along`` . t >= 0; None if
        [J, df/dlambda] is not finite."""
        E = self.extended(pt.x)
        if not np.all(np.isfinite(E)):
            return None
        t = np.linalg.svd(E)[2][-1]
        return -t if along @ t < 0 else t

    @staticmethod
    def tests(lam: np.ndarray) -> dict[str, float]:
        """The test functions of the eigenvalues: fold (det J) and Hopf (the bialternate product)."""
        pairs = [lam[i] + lam[j] for i in range(lam.size) for j in range(i + 1, lam.size)]
        return {"fold": float(np.prod(lam).real), "hopf": float(np.prod(pairs).real) if pairs else 1.0}

    def locate(self, a: Point, b: Point, tangent: np.ndarray, test: str) -> tuple[Point, float, bool]:
        """The point between a and b where ``test`` changes sign: Illinois regula falsi on the arclength along
        ``tangent`` from a; returns (point, bracket, located)."""
        lo, hi = 0.0, float(tangent @ (b.x - a.x))
        f_lo, f_hi = self.tests(a.eigenvalues)[test], self.tests(b.eigenvalues)[test]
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
            f = self.tests(pt.eigenvalues)[test]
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

    def record(self, kind: str, pt: Point, crit: complex, after: int, bracket: float, located: bool
               ) -> EquilibriumBifurcation:
        """The bifurcation record of a located point, with its critical vectors (and l1 at a Hopf point)."""
        u, value, A = pt.x[:-1], float(pt.x[-1]), pt.jacobian
        nan = math.nan
        if kind == "H":
            omega = float(crit.imag)
            lyap = first_lyapunov(self.flow, u, value, A, omega)
            q, p, l1 = lyap.q, lyap.p, lyap.l1
            if not np.isfinite(l1):
                criticality = "unknown"
            elif abs(l1) <= self.num.hopf_degenerate_tol * lyap.scale:
                criticality = "degenerate"
            else:
                criticality = "supercritical" if l1 < 0 else "subcritical"
            slope = transversality(self.flow, u, value, A, q, p)
        else:
            q, p = critical_vectors(A, 0.0)
            omega, l1, criticality, slope = nan, nan, "", nan
        return EquilibriumBifurcation(kind, KINDS[kind], self.flow.param, value, u.copy(), float(crit.real),
                                      float(crit.imag), omega, q, p, l1, criticality, slope, after, float(bracket),
                                      located)

    def bifurcations(self, a: Point, b: Point, tangent: np.ndarray, after: int) -> list[EquilibriumBifurcation]:
        """The bifurcations between consecutive points a and b, located and typed."""
        ta, tb = self.tests(a.eigenvalues), self.tests(b.eigenvalues)
        found = []
        for test in ("fold", "hopf"):
            if not (np.isfinite(ta[test]) and np.isfinite(tb[test])) or (ta[test] > 0) == (tb[test] > 0) \
                    or ta[test] == 0 or tb[test] == 0:
                continue
            pt, bracket, located = self.locate(a, b, tangent, test)
            lam, value = pt.eigenvalues, pt.x[-1]
            if test == "hopf":
                i, j = min(((i, j) for i in range(lam.size) for j in range(i + 1, lam.size)),
                           key=lambda ij: abs(lam[ij[0]] + lam[ij[1]]))
                crit = lam[i] if lam[i].imag >= lam[j].imag else lam[j]
                if abs(crit.imag) <= self.num.eigenvalue_zero_tol * max(1.0, abs(crit)):
                    continue  # a real pair +-a: a neutral saddle, not a bifurcation
                kind = "H"
            else:
                crit = lam[int(np.argmin(np.abs(lam)))]
                turning = (a.x[-1] - value) * (b.x[-1] - value) >= 0  # the parameter is extremal there
                kind = "LP" if turning else "BP"
            found.append(self.record(kind, pt, complex(crit), after, bracket, located))
        return sorted(found, key=lambda bif: abs(bif.value - a.x[-1]))


def trace(tracer: Tracer, first: Point, tangent: np.ndarray, lo: float, hi: float, stop: float, ds: float,
          ds_min: float, ds_max: float, max_steps: int) -> tuple[list[Point], list[EquilibriumBifurcation], str]:
    """Follow the branch from ``first`` along ``tangent`` until the parameter passes ``stop`` (the last point is
    then corrected onto it), leaves [lo, hi], or ``max_steps`` points are taken; the step control of the periodic
    orbits' ``trace``: x1.5 after a corrector of at most 2 iterations (up to ds_max), x0.7 after 5 or more, halved
    after a failed one (the branch ends below ds_min)."""
    points, found = [first], []
    param = tracer.flow.param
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
            b = at_value(tracer, a, b, stop) or b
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
        ds = min(ds * 1.5, ds_max) if b.iterations <= 2 else (ds * 0.7 if b.iterations >= 5 else ds)
        ds = max(ds, ds_min)
    return points, found, status


def at_value(tracer: Tracer, a: Point, b: Point, value: float) -> Point | None:
    """The equilibrium at parameter ``value`` (between a's and b's), by Newton at fixed parameter from the chord."""
    w = (value - a.x[-1]) / (b.x[-1] - a.x[-1])
    guess = a.x[:-1] + w * (b.x[:-1] - a.x[:-1])
    run = newton(tracer.flow, guess, value, tol=tracer.tol, max_iter=tracer.num.corrector_max_iter)
    if run.status != CONVERGED:
        return None
    return tracer.point(np.append(run.u, value), run.residual, len(run.history) - 1)
