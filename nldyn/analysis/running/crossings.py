"""Crossings of a hyperplane by a trajectory fed chunk by chunk: the streaming event section of an autonomous
run, and the statistics that place its default section.

Each crossing lies between two RK4 steps; it is located on the cubic Hermite interpolant of that step (end
values and derivatives) by bisection, in one compiled loop per chunk, and only the crossings are kept, so
memory does not grow with the duration (``nldyn.analysis.running.flow``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..._kernels.rk4 import ROOT_ITERATIONS, hermite
from ...integrator import Chunk, Integrator
from ...settings import Hyperplane


def brackets(g: np.ndarray, direction: int) -> np.ndarray:
    """Indices k where g (n,) crosses zero between k and k + 1 in ``direction`` (+1: from g < 0 to g >= 0,
    -1: from g > 0 to g <= 0, 0: either)."""
    if direction > 0:
        hit = (g[:-1] < 0) & (g[1:] >= 0)
    elif direction < 0:
        hit = (g[:-1] > 0) & (g[1:] <= 0)
    else:
        hit = g[:-1] * g[1:] < 0
    return np.nonzero(hit)[0]


@njit(cache=True)
def _bisect(normal, offset, h, ua, fa, ub, fb, points, theta):
    """For each of m steps (rows of ua, fa, ub, fb, each (m, dim)) the fraction ``theta[j]`` where its cubic
    Hermite interpolant crosses normal . u = offset, by ``ROOT_ITERATIONS`` halvings, and the point there."""
    u = np.empty(ua.shape[1])
    for j in range(ua.shape[0]):
        lo, hi = 0.0, 1.0
        g_lo = np.dot(ua[j], normal) - offset
        for _ in range(ROOT_ITERATIONS):
            mid = 0.5 * (lo + hi)
            hermite(mid, h, ua[j], fa[j], ub[j], fb[j], u)
            g_mid = np.dot(u, normal) - offset
            if (g_mid > 0.0) == (g_lo > 0.0):
                lo, g_lo = mid, g_mid
            else:
                hi = mid
        hermite(hi, h, ua[j], fa[j], ub[j], fb[j], u)
        points[j] = u
        theta[j] = hi


def locate(integ: Integrator, normal: np.ndarray, offset: float, ua: np.ndarray, ub: np.ndarray,
           ta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The crossings of normal . u = offset inside m steps from ``ua`` (m, dim) at times ``ta`` (m,) to ``ub``:
    bisection on each step's cubic Hermite interpolant (end values and derivatives), ``ROOT_ITERATIONS`` (60)
    halvings (2**-60 is below the spacing of doubles near 1, so the fraction is found to round-off). Returns
    the points (m, dim) on the interpolant and their times (m,)."""
    h = integ.h
    fa = np.array([integ.derivative(t, u) for t, u in zip(ta, ua)]).reshape(ua.shape)
    fb = np.array([integ.derivative(t + h, u) for t, u in zip(ta, ub)]).reshape(ub.shape)
    points, theta = np.empty_like(ua), np.empty(ua.shape[0])
    _bisect(normal, float(offset), h, np.ascontiguousarray(ua), fa, np.ascontiguousarray(ub), fb, points, theta)
    return points, ta + theta * h


class Crossings:
    """The crossings of ``plane`` by a trajectory fed chunk by chunk (chunks recorded at every step, each
    following the previous one). ``count`` all crossings seen, ``first_time`` and ``last_time`` of them;
    ``points`` (n, dim) and ``times`` (n,) those kept (all, or the latest ``keep`` if given)."""

    def __init__(self, integ: Integrator, plane: Hyperplane, u: np.ndarray, i: int, keep: int | None = None):
        self.integ, self.plane, self.keep = integ, plane, keep
        self.normal = np.asarray(plane.normal, dtype=float)
        self.last_u, self.last_i = np.array(u, dtype=float), int(i)
        self._points: list[np.ndarray] = [np.empty((0, integ.system.dim))]
        self._times: list[np.ndarray] = [np.empty(0)]
        self.count = 0
        self.first_time = self.last_time = math.nan

    def take(self, chunk: Chunk) -> int:
        """Locate the crossings of ``chunk``; return how many there were."""
        if chunk.records.shape[0] == 0:
            return 0
        U = np.vstack([self.last_u[None, :], chunk.records])
        steps = np.concatenate([[self.last_i], chunk.record_steps])
        self.last_u, self.last_i = U[-1].copy(), int(steps[-1])
        k = brackets(U @ self.normal - self.plane.offset, self.plane.direction)
        if k.size == 0:
            return 0
        points, times = locate(self.integ, self.normal, self.plane.offset, U[k], U[k + 1], self.integ.time(steps[k]))
        self._points.append(points)
        self._times.append(times)
        if self.count == 0:
            self.first_time = float(times[0])
        self.count += k.size
        self.last_time = float(times[-1])
        if self.keep is not None and sum(t.size for t in self._times) > self.keep:
            self._points, self._times = [self.points[-self.keep:]], [self.times[-self.keep:]]
        return int(k.size)

    @property
    def points(self) -> np.ndarray:
        return np.concatenate(self._points)

    @property
    def times(self) -> np.ndarray:
        return np.concatenate(self._times)

    def mean_return_time(self) -> float:
        return (self.last_time - self.first_time) / (self.count - 1) if self.count > 1 else math.nan


class Locator:
    """Statistics of a trajectory fed chunk by chunk, for the default section: per chunk its size, the sums
    of u and u**2 and the upward crossings of each coordinate's mean (the mean of the latest half of the
    chunks, this one included). :meth:`plane` reads the latest half of the chunks."""

    def __init__(self, u: np.ndarray):
        self.last_u = np.array(u, dtype=float)
        self.sizes: list[int] = []
        self.sums: list[np.ndarray] = []
        self.squares: list[np.ndarray] = []
        self.counts: list[np.ndarray] = []

    def take(self, chunk: Chunk) -> int:
        """Add ``chunk``; return its crossings of the most crossed coordinate's mean."""
        X = chunk.records
        if X.shape[0] == 0:
            return 0
        self.sizes.append(X.shape[0])
        self.sums.append(X.sum(axis=0))
        self.squares.append((X * X).sum(axis=0))
        g = np.vstack([self.last_u[None, :], X]) - self.mean()
        self.last_u = X[-1].copy()
        self.counts.append(np.count_nonzero((g[:-1] < 0) & (g[1:] >= 0), axis=0))
        return int(self.counts[-1].max())

    def _recent(self, values: list) -> np.ndarray:
        return np.sum(values[len(values) // 2:], axis=0)

    def mean(self) -> np.ndarray:
        return self._recent(self.sums) / self._recent(self.sizes)

    def crossings(self) -> np.ndarray:
        """Upward crossings of each coordinate's mean in the latest half of the chunks (dim,)."""
        return self._recent(self.counts)

    def plane(self, tie: float, angles: tuple[int, ...] = ()) -> Hyperplane:
        """Through the mean, normal along the most crossed coordinate that is not an angle (ties within
        ``tie`` of the most: the largest standard deviation), crossed upward."""
        if not self.sizes or not np.all(np.isfinite(self.mean())):  # a run that diverged before any statistics
            return Hyperplane(tuple(np.eye(self.last_u.size)[0]), 0.0, 1)
        mean, counts = self.mean(), self.crossings()
        std = np.sqrt(np.maximum(self._recent(self.squares) / self._recent(self.sizes) - mean * mean, 0.0))
        allowed = np.array([k not in angles for k in range(mean.size)]) if len(angles) < mean.size else \
            np.ones(mean.size, dtype=bool)
        tied = allowed & (counts >= tie * counts[allowed].max())
        k = int(np.argmax(np.where(tied, std, -np.inf)))
        normal = np.zeros(mean.size)
        normal[k] = 1.0
        return Hyperplane(tuple(normal), float(mean[k]), 1)
