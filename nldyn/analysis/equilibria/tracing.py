"""The predictor-corrector of a branch of equilibria, and its folds and Hopf points located and typed.

The unknowns are x = (u, lambda): an equilibrium u of f(., lambda) and the parameter. From a point x_k with unit
tangent t_k, the predictor is x_k + ds t_k and the corrector solves, by Newton,

    f(u, lambda) = 0,    t_k . (x - x_k) = ds,

whose Jacobian is [[J, df/dlambda], [t_k]] (J = df/du, df/dlambda by central differences). The first tangent is the
null vector of [J, df/dlambda], later ones the secant through the last two points, so the branch is followed round
folds. The predictor-corrector loop, its step control and the locator are the periodic orbits' own
(``nldyn.analysis.orbits.tracing``: ``trace`` and ``Locating``); this module gives them the corrector, the test
functions and the bifurcation records of equilibria.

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
from ..orbits.tracing import Locating, norm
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


class Tracer(Locating):
    """The corrector, the test functions and the locator of one branch of equilibria (one flow, one tolerance): the
    predictor-corrector and the locator are those of the periodic orbits (``nldyn.analysis.orbits.tracing``)."""

    easy_iterations = 2
    """A corrector of at most this many iterations lets the step grow (the step control of ``tracing.trace``)."""

    def __init__(self, flow: Flow, tol: float):
        self.flow, self.num, self.tol = flow, flow.numerics, tol
        self.d = flow.dim

    @property
    def param(self) -> str:
        """The continuation parameter."""
        return self.flow.param

    def at_value(self, a: Point, b: Point, value: float) -> Point | None:
        """The equilibrium at parameter ``value`` (between a's and b's), by Newton at fixed parameter from the
        chord."""
        w = (value - a.x[-1]) / (b.x[-1] - a.x[-1])
        guess = a.x[:-1] + w * (b.x[:-1] - a.x[:-1])
        run = newton(self.flow, guess, value, tol=self.tol, max_iter=self.num.corrector_max_iter)
        if run.status != CONVERGED:
            return None
        return self.point(np.append(run.u, value), run.residual, len(run.history) - 1)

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

    def test_values(self, pt: Point) -> dict[str, float]:
        """The test functions at a corrected point (what the shared locator reads)."""
        return self.tests(pt.eigenvalues)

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
