"""The minimally augmented systems of the fold, period-doubling and torus bifurcations of periodic orbits: their
zero sets are the bifurcation curves in two parameters.

A codimension-1 bifurcation of a period-p orbit is where a matrix A built from the orbit's Jacobian loses rank:

======  =======================================  ==========  ==============================================
curve   A                                        corank      extra unknowns
======  =======================================  ==========  ==============================================
SN      dG/dy (M - I; a flow's shooting          1           the first parameter
        Jacobian with its phase condition)
PD      M + I                                    1           the first parameter
NS      M^2 - 2 kappa M + I                      2           the first parameter and kappa = cos(theta),
                                                             the pair of multipliers exp(+- i theta)
======  =======================================  ==========  ==============================================

The minimally augmented system (Govaerts, *Numerical Methods for Bifurcations of Dynamical Equilibria*, SIAM 2000,
ch. 4; for maps and cycles Govaerts, Kuznetsov & Dhooge, SIAM J. Sci. Comput. 27, 231, 2005, and Kuznetsov,
*Elements of Applied Bifurcation Theory*, 3rd ed., sec. 10.3) adds to G(y) = 0 (the orbit) the scalar test
functions g solving the bordered system

    [[A, B], [C^T, 0]] [V; g] = [0; I],

B and C the left and right singular vectors of A's smallest singular values at the previous point of the curve
(so the bordered matrix stays regular): g = 0 exactly where A is singular. For NS, A has corank 2 and g is the 2 x 2
block G, all four entries of which vanish there; its diagonal alone (Govaerts' choice g11 = g22 = 0) also has
solutions where A has corank 1 near a neutral saddle, so all four are kept and the system, overdetermined by two
consistent equations, is solved by Gauss-Newton (the corrector's least squares). The unknowns are z = (y, lambda_1
[, kappa]) with the second parameter lambda_2 as the continuation parameter, so the curve is followed by the same
predictor-corrector as a branch (``tracing.py``), through turns in either parameter. The derivatives of g (and of G
in lambda_1) are central differences with the step ``numerics.param_fd_step`` max(1, |z_k|), each an orbit
integrated with its tangents; M is the split-step monodromy of ``PeriodMap`` / ``FlowPeriodMap``, exact at the
switching surfaces of a piecewise-smooth system as everywhere else.
"""

from __future__ import annotations

import math

import numpy as np

from ...numerics import Numerics
from ..running.periodmap import Image

KINDS = {"SN": "fold (saddle-node) curve", "PD": "period-doubling curve", "NS": "Neimark-Sacker (torus) curve"}


class AugmentedMap:
    """The minimally augmented system of a bifurcation ``kind`` ("SN", "PD", "NS") of the orbits of ``make_base``'s
    maps, as a map the tracer continues in the second parameter (``param``), the first (``param1``) an unknown.

    Parameters
    ----------
    make_base : callable
        ``make_base(value1)``: the orbit's map (a PeriodMap or FlowPeriodMap, the second parameter free) at the first
        parameter ``value1``.
    kind : {"SN", "PD", "NS"}
    param1 : str
        The first parameter (an unknown of the curve).
    value1 : float
        Its value at the first point (where the base map is made first).
    numerics : Numerics
    """

    def __init__(self, make_base, kind: str, param1: str, value1: float, numerics: Numerics):
        self.make_base, self.kind, self.param1, self.numerics = make_base, kind, param1, numerics
        self._bases: dict[float, object] = {}
        self._phase: tuple | None = None  # a flow's phase condition (reference, normal), shared by the base maps
        first = self.base(value1)
        self.system, self.param, self.angles = first.system, first.param, first.angles
        self.period, self.period_unit, self.plane = first.period, first.period_unit, first.plane
        self.steps_per_period = first.steps_per_period
        self.n_y = first.size
        self.n_g = 2 if kind == "NS" else 1  # the corank of A
        self.n_tests = self.n_g * self.n_g  # the test functions: every entry of G
        self.size = self.n_y + 1 + (1 if kind == "NS" else 0)
        self.borders: tuple[np.ndarray, np.ndarray] | None = None
        self._anchored: np.ndarray | None = None

    # -- the base maps -----------------------------------------------------------------------------------
    def base(self, value1: float):
        """The orbit's map at the first parameter ``value1``, with the curve's phase condition (a flow's)."""
        key = float(value1)
        smap = self._bases.get(key)
        if smap is None:
            smap = self.make_base(key)
            if len(self._bases) > 8:
                self._bases.pop(next(iter(self._bases)))
            self._bases[key] = smap
        if self._phase is not None:
            smap.reference, smap.normal = self._phase
        return smap

    def split(self, z: np.ndarray) -> tuple[np.ndarray, float, float]:
        """(y, lambda_1, kappa) of the unknowns z (kappa NaN off an NS curve)."""
        z = np.asarray(z, dtype=float)
        kappa = float(z[self.n_y + 1]) if self.kind == "NS" else math.nan
        return z[: self.n_y], float(z[self.n_y]), kappa

    def state_of(self, z: np.ndarray) -> np.ndarray:
        y, value1, _ = self.split(z)
        return self.base(value1).state_of(y)

    def time_of(self, z: np.ndarray, value: float | None = None) -> float:
        y, value1, _ = self.split(z)
        return self.base(value1).time_of(y, value)

    def params_at(self, z: np.ndarray, value: float):
        """The parameter vector of the point (z, lambda_2 = ``value``)."""
        y, value1, _ = self.split(z)
        return self.base(value1).at(value)

    # -- the test matrix and its bordered test functions ---------------------------------------------------
    def _matrix(self, z: np.ndarray, image: Image, value: float) -> np.ndarray | None:
        y, value1, kappa = self.split(z)
        M = image.monodromy
        if M is None or image.status != "ok" or not np.all(np.isfinite(M)):
            return None
        if self.kind == "SN":
            return self.base(value1).jacobian(y, image, value)
        if self.kind == "PD":
            return M + np.eye(M.shape[0])
        return M @ M - 2.0 * kappa * M + np.eye(M.shape[0])

    def _bordered(self, A: np.ndarray) -> np.ndarray | None:
        """The n_g x n_g block G of the bordered system's solution with the current borders (zero where A has corank
        n_g)."""
        B, C = self.borders
        m, k = A.shape[0], self.n_g
        K = np.block([[A, B], [C.T, np.zeros((k, k))]])
        rhs = np.vstack([np.zeros((m, k)), np.eye(k)])
        if not np.all(np.isfinite(K)) or np.linalg.cond(K) > 1.0 / np.finfo(float).eps:
            return None
        return np.linalg.solve(K, rhs)[m:]

    def _tests(self, A: np.ndarray) -> np.ndarray | None:
        """The test functions the curve solves for: g (SN, PD), or every entry of the 2 x 2 G (NS: G = 0 exactly
        where A has corank 2; its diagonal alone, g11 = g22 = 0, also has solutions of corank 1 near a neutral
        saddle, which the off-diagonal entries rule out, so the NS system is overdetermined by two equations and
        consistent, solved by Gauss-Newton)."""
        G = self._bordered(A)
        return None if G is None else G.ravel()

    def set_borders(self, A: np.ndarray) -> None:
        """B, C: the left and right singular vectors of the n_g smallest singular values of A."""
        U, _, Vt = np.linalg.svd(A)
        self.borders = (U[:, -self.n_g:].copy(), Vt[-self.n_g:].T.copy())

    def tests_at(self, z: np.ndarray, value: float) -> np.ndarray | None:
        """g at (z, lambda_2 = ``value``), integrating the orbit with its tangents (None if it fails)."""
        img = self.image(z, value)
        if img.status != "ok":
            return None
        A = self._matrix(z, img, value)
        return None if A is None else self._tests(A)

    # -- the interface the tracer reads --------------------------------------------------------------------
    def anchor(self, z: np.ndarray, value: float | None = None) -> None:
        """At a new previous point: the flow's phase condition through it, and the borders from its test matrix."""
        z = np.asarray(z, dtype=float)
        if self._anchored is not None and np.array_equal(self._anchored, np.append(z, value)):
            return
        y, value1, _ = self.split(z)
        self._phase = None
        smap = self.base(value1)
        smap.anchor(y, value)
        if hasattr(smap, "reference"):
            self._phase = (smap.reference, smap.normal)
        img = self.image(z, value)
        A = self._matrix(z, img, value) if img.status == "ok" else None
        if A is not None:
            self.set_borders(A)
        self._anchored = np.append(z, value)

    def image(self, z: np.ndarray, value: float | None = None, tangents: bool = True) -> Image:
        y, value1, kappa = self.split(z)
        d = self.system.dim
        spec = self.system.parameter(self.param1)
        step = self.numerics.param_fd_step * max(1.0, abs(value1))
        if not (math.isfinite(value1) and spec.lower <= value1 - step and value1 + step <= spec.upper) or (
                self.kind == "NS" and not math.isfinite(kappa)):
            return Image(np.full(d, np.nan), None, f"{self.param1} out of range", np.full((2, d), np.nan),
                         np.full((self.period, d), np.nan))
        return self.base(value1).image(y, value, tangents)

    def residual(self, z: np.ndarray, image: Image, value: float | None = None) -> np.ndarray:
        """(G(y), g): the orbit's shooting function and the test functions (inf where they cannot be formed)."""
        y, value1, _ = self.split(z)
        G = self.base(value1).residual(y, image)
        A = self._matrix(z, image, value) if self.borders is not None else None
        g = None if A is None else self._tests(A)
        return np.append(G, np.full(self.n_tests, np.inf) if g is None else g)

    def jacobian(self, z: np.ndarray, image: Image, value: float | None = None) -> np.ndarray | None:
        """dF/dz: the orbit's rows [dG/dy, dG/dlambda_1, 0], then the rows of g by central differences in every
        unknown."""
        y, value1, kappa = self.split(z)
        smap = self.base(value1)
        G_y = smap.jacobian(y, image, value)
        G_1 = self._dG_dvalue1(z, value)
        if G_y is None or G_1 is None:
            return None
        top = np.column_stack([G_y, G_1] + ([np.zeros(G_y.shape[0])] if self.kind == "NS" else []))
        rows = np.empty((self.n_tests, self.size))
        for k in range(self.size):
            h = self.numerics.param_fd_step * max(1.0, abs(float(z[k])))
            hi, lo = np.array(z, dtype=float), np.array(z, dtype=float)
            hi[k] += h
            lo[k] -= h
            if self.kind == "NS" and k == self.size - 1:  # kappa: the same orbit, A changes analytically
                A_hi, A_lo = self._matrix(hi, image, value), self._matrix(lo, image, value)
                g_hi = None if A_hi is None else self._tests(A_hi)
                g_lo = None if A_lo is None else self._tests(A_lo)
            else:
                g_hi, g_lo = self.tests_at(hi, value), self.tests_at(lo, value)
            if g_hi is None or g_lo is None:
                return None
            rows[:, k] = (g_hi - g_lo) / (2.0 * h)
        return np.vstack([top, rows])

    def _dG_dvalue1(self, z: np.ndarray, value: float | None) -> np.ndarray | None:
        y, value1, _ = self.split(z)
        h = self.numerics.param_fd_step * max(1.0, abs(value1))
        sides = []
        for v in (value1 + h, value1 - h):
            smap = self.base(v)
            img = smap.image(y, value, False)
            if img.status != "ok":
                return None
            sides.append(smap.residual(y, img))
        return (sides[0] - sides[1]) / (2.0 * h)

    def dparam(self, z: np.ndarray, value: float) -> np.ndarray | None:
        """dF/dlambda_2 by central differences: the orbit's rows without tangents, g's with them."""
        y, value1, _ = self.split(z)
        G = self.base(value1).dparam(y, value)
        h = self.numerics.param_fd_step * max(1.0, abs(value))
        g_hi, g_lo = self.tests_at(z, value + h), self.tests_at(z, value - h)
        if G is None or g_hi is None or g_lo is None:
            return None
        return np.append(G, (g_hi - g_lo) / (2.0 * h))

    def reduced(self, z: np.ndarray, image: Image, value: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        y, value1, _ = self.split(z)
        return self.base(value1).reduced(y, image, value)
