"""How long a response takes to settle onto its periodic orbit (the paper's "settles after tau = 100")."""

from __future__ import annotations

import numpy as np

from ..signals.periodicity import difference


def settling_time(times: np.ndarray, points: np.ndarray, orbit: np.ndarray, tol: float,
                  angles: tuple[int, ...] = ()) -> float:
    """First sample time after which every sample lies within ``tol`` (max-norm) of some point of
    ``orbit``. ``times`` (n,), ``points`` (n, dim) stroboscopic samples from the start of the run;
    ``orbit`` (m, dim) the samples of one period of the settled orbit at the same phases; ``angles`` the
    columns compared modulo 2 pi. NaN if the last sample is still farther than ``tol``."""
    P = np.asarray(points, dtype=float)
    orbit = np.asarray(orbit, dtype=float)
    if P.shape[0] == 0 or orbit.shape[0] == 0:
        return float("nan")
    gaps = np.abs(difference(P[:, None, :], orbit[None, :, :], angles)).max(axis=2).min(axis=1)
    far = np.nonzero(gaps > tol)[0]
    if far.size == 0:
        return float(times[0])
    if far[-1] + 1 >= P.shape[0]:
        return float("nan")
    return float(times[far[-1] + 1])
