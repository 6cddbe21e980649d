"""The 0-1 test for chaos, correlation method.

Gottwald & Melbourne, "On the implementation of the 0-1 test for chaos", SIAM J. Appl. Dyn. Syst. 8 (2009)
129-145: for an observable phi_j, the translation variables p_c(n) = sum_j<=n phi_j cos(jc),
q_c(n) = sum phi_j sin(jc); the mean square displacement M_c(n) minus its oscillatory term V_osc gives
D_c(n); K_c = corr(n, D_c(n)) for n <= n_cut = N/10; K = median over random c in (pi/5, 4pi/5).
K is near 0 for regular dynamics and near 1 for chaotic dynamics.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..._inputs import positive_int, real_array
from ...errors import InputError

MIN_SAMPLES = 100
"""The test needs at least this many samples (its correlation runs over the first tenth of them)."""

MAX_FREQUENCIES = 10_000
"""The most frequencies c one test draws (each costs one pass over the series; the median settles by 100)."""


@njit(cache=True)
def mean_square_displacement(p, q, n_cut):
    """M(n) = mean_j [(p[j+n] - p[j])^2 + (q[j+n] - q[j])^2] for n = 1 .. n_cut; p, q (N,)."""
    N = p.shape[0]
    M = np.empty(n_cut)
    for n in range(1, n_cut + 1):
        acc = 0.0
        for j in range(N - n):
            dp = p[j + n] - p[j]
            dq = q[j + n] - q[j]
            acc += dp * dp + dq * dq
        M[n - 1] = acc / (N - n)
    return M


@njit(cache=True)
def correlations(phi, cs, n_cut):
    """K_c = corr(n, D_c(n)), n = 1 .. n_cut, for each frequency c in ``cs`` (0 where D_c is constant): the
    translation variables, their mean square displacement and its oscillatory term, one frequency at a time in
    one compiled loop (a numpy pass per frequency cost about 0.1 ms, the larger part of a classification's own
    Python time)."""
    N = phi.shape[0]
    mean_phi = 0.0
    for j in range(N):
        mean_phi += phi[j]
    mean_sq = (mean_phi / N) ** 2
    p, q, D = np.empty(N), np.empty(N), np.empty(n_cut)
    ks = np.empty(cs.shape[0])
    n_mean = 0.5 * (n_cut + 1)
    for i in range(cs.shape[0]):
        c = cs[i]
        sp, sq = 0.0, 0.0
        for j in range(N):
            sp += phi[j] * math.cos((j + 1) * c)
            sq += phi[j] * math.sin((j + 1) * c)
            p[j], q[j] = sp, sq
        M = mean_square_displacement(p, q, n_cut)
        oscillation = mean_sq / (1.0 - math.cos(c))
        d_mean = 0.0
        for n in range(n_cut):
            D[n] = M[n] - oscillation * (1.0 - math.cos((n + 1) * c))
            d_mean += D[n]
        d_mean /= n_cut
        sxx, syy, sxy = 0.0, 0.0, 0.0
        for n in range(n_cut):
            dx, dy = (n + 1) - n_mean, D[n] - d_mean
            sxx += dx * dx
            syy += dy * dy
            sxy += dx * dy
        ks[i] = 0.0 if syy == 0.0 else sxy / math.sqrt(sxx * syy)
    return ks


def zero_one_test(phi: np.ndarray, n_frequencies: int = 64, seed: int = 0) -> float:
    """K of the 0-1 test for chaos (correlation method, Gottwald & Melbourne 2009).

    Parameters
    ----------
    phi : array, shape (N,)
        The observable series, e.g. one state component at the sections; N >= MIN_SAMPLES (100).
    n_frequencies : int
        Random frequencies c in (pi/5, 4 pi/5) over which K_c is taken (at most MAX_FREQUENCIES).
    seed : int
        Seed of the frequencies (an integer >= 0): the same seed gives the same K.

    Returns
    -------
    float
        The median of K_c: near 0 for regular dynamics, near 1 for chaotic; 0 for a series constant to
        round-off (a fixed point of the section); NaN for fewer than 100 samples or a non-finite one.

    Raises
    ------
    InputError
        If ``phi`` is not a 1-D series of real numbers, or ``n_frequencies`` or ``seed`` is out of range.

    Examples
    --------
    >>> import numpy as np
    >>> from nldyn import zero_one_test
    >>> zero_one_test(np.sin(0.3 * np.arange(2000))) < 0.2
    True
    >>> x = np.empty(2000); x[0] = 0.3
    >>> for i in range(1999): x[i + 1] = 3.97 * x[i] * (1 - x[i])   # the logistic map, chaotic
    >>> zero_one_test(x) > 0.8
    True
    """
    phi = real_array("phi", phi, "a 1-D series of real numbers")
    if phi.ndim != 1:
        raise InputError(f"phi has shape {phi.shape}; allowed: a 1-D series of numbers")
    n_frequencies = positive_int("n_frequencies", n_frequencies)
    if n_frequencies > MAX_FREQUENCIES:
        raise InputError(f"n_frequencies = {n_frequencies}; allowed: at most {MAX_FREQUENCIES}")
    seed = positive_int("seed", seed, low=0)
    if not np.all(np.isfinite(phi)):
        return float("nan")
    N = phi.size
    if N < MIN_SAMPLES:
        return float("nan")
    if np.ptp(phi) <= 1e-12 * max(1.0, float(np.abs(phi).max())):
        return 0.0
    rng = np.random.default_rng(seed)
    cs = rng.uniform(np.pi / 5, 4 * np.pi / 5, n_frequencies)
    n_cut = N // 10
    return float(np.median(correlations(phi, cs, n_cut)))
