"""The compiled sums (nldyn/_sums.py) against numpy's: the same to the bit, so that the analysers' compiled statistics
(the exponent's standard error) give what their numpy versions gave."""

from __future__ import annotations

import numpy as np
import pytest

from nldyn._sums import BLOCK, mean, pairwise_sum
from nldyn.analysis.measuring import exponents
from nldyn.analysis.measuring.exponents import exponent_from_logs, running_means, standard_error, stretch_variances

# every length up to a few blocks, the edges of the block and of the 8-accumulator loop, and some long ones
LENGTHS = list(range(0, 3 * BLOCK + 20)) + [1000, 1031, 5760, 12345, 100_003, 615_241]


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e6])
def test_pairwise_sum_and_mean_equal_numpys_to_the_bit(scale):
    rng = np.random.default_rng(7)
    for n in LENGTHS:
        a = rng.standard_normal(n) * scale * 10.0 ** rng.uniform(-3, 3, n)  # magnitudes spread: order matters
        assert pairwise_sum(a, 0, n) == np.add.reduce(a), n
        if n:
            assert mean(a) == np.mean(a), n
            start = n // 3  # a range inside the array, as the stretch variances sum one
            assert pairwise_sum(a, start, n - start) == np.add.reduce(a[start:]), n


def test_a_running_sum_differs_so_the_test_can_fail():
    """The order of additions shows in the last bits: a plain running sum of these numbers is not numpy's."""
    a = np.random.default_rng(1).standard_normal(10_000) * 10.0 ** np.random.default_rng(2).uniform(-3, 3, 10_000)
    running = 0.0
    for x in a:
        running += x
    assert running != np.add.reduce(a) and pairwise_sum(a, 0, a.size) == np.add.reduce(a)


def _numpy_stretch_variances(logs, lags):
    S = np.concatenate([[0.0], np.cumsum(logs - logs.mean())])
    return np.array([np.mean((S[L:] - S[:-L]) ** 2) for L in lags])


def test_the_compiled_exponent_statistics_equal_their_numpy_formulas():
    """stretch_variances and running_means are np.mean((S[L:] - S[:-L])**2) and cumsum(logs) / (block_time k) to
    the bit, for contiguous and strided logs; an exponent's history keeps HISTORY_POINTS of them, evenly spaced, the
    last among them; the error is NaN for non-finite logs and a single block."""
    rng = np.random.default_rng(3)
    for n in [2, 3, 17, 160, 161, 5760, 122_761]:
        base = rng.standard_normal(2 * n) * 0.1 - 0.01
        for logs in (base[:n], base[::2]):
            lags = np.unique(np.round(np.geomspace(n / 160, n / 10, 5)).astype(int))
            lags = lags[lags >= 1]
            contiguous = np.ascontiguousarray(logs)
            assert np.array_equal(stretch_variances(contiguous, lags), _numpy_stretch_variances(logs, lags))
            every_time = 0.37 * np.arange(1, n + 1)
            every_mean = np.cumsum(logs) / every_time
            history, times = running_means(contiguous, 0.37, n)
            assert np.array_equal(times, every_time) and np.array_equal(history, every_mean)
            est = exponent_from_logs(logs, 0.37, 10, 2.0, "tangent")
            assert est.value == every_mean[-1] and est.error == standard_error(logs, 0.37, 10)
            kept = np.arange(min(n, exponents.HISTORY_POINTS)) * (n - 1) // max(min(n, exponents.HISTORY_POINTS) - 1, 1)
            assert np.array_equal(est.history, every_mean[kept]) and np.array_equal(est.history_time, every_time[kept])
            assert kept[-1] == n - 1 and est.history.size == min(n, exponents.HISTORY_POINTS)
    assert np.isnan(standard_error(np.array([0.1, np.inf, 0.2]), 1.0, 10))
    assert np.isnan(standard_error(np.array([0.1]), 1.0, 10))
