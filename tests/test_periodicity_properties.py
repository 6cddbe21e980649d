"""Property tests (hypothesis) of period detection and the 0-1 test on synthetic sequences."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from nldyn.analysis.signals.chaos01 import zero_one_test
from nldyn.analysis.signals.periodicity import cycles_per_period, detect_period


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 40), reps=st.integers(3, 6), dim=st.integers(1, 3), seed=st.integers(0, 2**31 - 1),
       noise=st.floats(0.0, 0.4))
def test_period_found_with_noise_below_tolerance(n, reps, dim, seed, noise):
    rng = np.random.default_rng(seed)
    base = rng.uniform(-1, 1, (n, dim))
    while n > 1 and detect_period(base, 0.05, n - 1, 2.0) is not None:  # make the base cycle minimal
        base = rng.uniform(-1, 1, (n, dim))
    tol = 1e-6
    pts = np.tile(base, (reps, 1)) + rng.uniform(-1, 1, (n * reps, dim)) * noise * tol  # |noise| < tol / 2 per side
    assert detect_period(pts, tol, 64, scale=2.0) == n


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), count=st.integers(20, 300))
def test_random_sequences_have_no_period(seed, count):
    pts = np.random.default_rng(seed).uniform(-1, 1, (count, 2))
    assert detect_period(pts, 1e-6, 64, scale=2.0) is None


def test_cycles_counts_prominent_maxima():
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    slow = np.sin(t)
    assert cycles_per_period(slow, 0.02) == 1
    assert cycles_per_period(slow + 0.3 * np.sin(9 * t), 0.02) == 9
    assert cycles_per_period(slow + 0.001 * np.sin(40 * t), 0.02) == 1  # ripples below the prominence


def test_zero_one_test_regular_and_chaotic():
    # Gottwald & Melbourne (2009): K ~ 0 for quasi-periodic, ~ 1 for the chaotic logistic map (r = 4).
    j = np.arange(3000)
    assert abs(zero_one_test(np.cos(0.7 * j) + np.cos(0.7 * np.sqrt(2) * j), 64, 1)) < 0.2
    x = np.empty(3000)
    x[0] = 0.3
    for i in range(1, 3000):
        x[i] = 3.97 * x[i - 1] * (1 - x[i - 1])
    assert zero_one_test(x, 64, 1) > 0.9
