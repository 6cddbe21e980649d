"""Period detection on section points, cycles per period of a waveform, dominant frequencies.

Pure numpy; no integration. Shapes are stated per function. ``angles`` (a tuple of column indices) names
the components that live on a circle: their differences are taken modulo 2 pi (in [-pi, pi)) and their
contribution to an attractor's size is at most 2 pi, so a rotating response repeats when its angle has
advanced by whole turns.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks

TWO_PI = 2.0 * np.pi


def wrap(points: np.ndarray, angles: tuple[int, ...] = ()) -> np.ndarray:
    """A copy of ``points`` (..., dim) with the angle columns taken into [-pi, pi)."""
    out = np.array(points, dtype=float)
    if angles:
        out[..., list(angles)] = np.mod(out[..., list(angles)] + np.pi, TWO_PI) - np.pi
    return out


def difference(a: np.ndarray, b: np.ndarray, angles: tuple[int, ...] = ()) -> np.ndarray:
    """a - b (broadcast, last axis the state), angle columns modulo 2 pi into [-pi, pi)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if angles:
        d[..., list(angles)] = np.mod(d[..., list(angles)] + np.pi, TWO_PI) - np.pi
    return d


def _ranges(ranges: np.ndarray, angles: tuple[int, ...]) -> np.ndarray:
    ranges = np.array(ranges, dtype=float)
    if angles:
        ranges[list(angles)] = np.minimum(ranges[list(angles)], TWO_PI)
    return ranges


def attractor_scale(points: np.ndarray, angles: tuple[int, ...] = ()) -> float:
    """Size of a point set (n, dim): the largest coordinate range (an angle's at most 2 pi), floored at 1e-300."""
    points = np.asarray(points, dtype=float)
    if points.size == 0:
        return 1e-300
    return max(float(_ranges(np.ptp(points, axis=0), angles).max()), 1e-300)


def extent_scale(extent: np.ndarray, angles: tuple[int, ...] = (), resolution: float = 0.0) -> float:
    """Size of an attractor from the kernel's running extent (2, dim): the largest component range (an
    angle's at most 2 pi: its unwrapped range grows with every turn), and at least ``resolution`` times
    max(1, max |extent|) (``numerics.size_resolution``: a fixed point's size is the resolution of its state)."""
    size = float(_ranges(np.ptp(extent, axis=0), angles).max())
    magnitude = float(np.max(np.abs(extent))) if np.all(np.isfinite(extent)) else 0.0
    return max(size, resolution * max(1.0, magnitude), 1e-300)


def detect_period(points: np.ndarray, tol: float, max_period: int, scale: float | None = None,
                  angles: tuple[int, ...] = ()) -> int | None:
    """Smallest p <= max_period with |P[i + p] - P[i]| <= tol * scale for every i, else None.

    ``points`` (n, dim) are consecutive section points; ``scale`` defaults to their attractor_scale,
    but should be the size of the whole attractor (a 1-cycle's section points all coincide). At least
    two repetitions are required: n >= 2 p. Angle columns compare modulo 2 pi.
    """
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[0] < 2:
        return None
    scale = attractor_scale(P, angles) if scale is None else max(float(scale), 1e-300)
    limit = tol * scale
    for p in range(1, min(max_period, P.shape[0] // 2) + 1):
        if np.max(np.abs(difference(P[p:], P[:-p], angles))) <= limit:
            return p
    return None


def period_mismatch(points: np.ndarray, p: int, scale: float, angles: tuple[int, ...] = ()) -> float:
    """max |P[i + p] - P[i]| / scale: how far the points are from repeating with period p."""
    P = np.asarray(points, dtype=float)
    if P.shape[0] <= p:
        return np.inf
    return float(np.max(np.abs(difference(P[p:], P[:-p], angles))) / max(scale, 1e-300))


def section_spread(points: np.ndarray, max_period: int, scale: float, angles: tuple[int, ...] = ()) -> float:
    """Distance of the section points from repeating: min over p <= max_period of period_mismatch."""
    n = np.asarray(points).shape[0]
    return min((period_mismatch(points, p, scale, angles) for p in range(1, min(max_period, n - 1) + 1)),
               default=np.inf)


def rotations(start: np.ndarray, end: np.ndarray, angles: tuple[int, ...]) -> int | None:
    """Net whole turns of the first angle column from state ``start`` (dim,) to ``end`` (dim,) of a periodic
    response (its angle then advances by a whole number of turns); None if no angle is declared."""
    if not angles:
        return None
    k = angles[0]
    return int(round((float(end[k]) - float(start[k])) / TWO_PI))


LOOP_SAMPLES = 64
"""Points at which two loops of a phase portrait are compared (each loop resampled over its own duration)."""


def _prominent_peaks(waveform: np.ndarray, prominence: float) -> np.ndarray:
    """Where the prominent maxima of ``waveform`` (one response period, periodic; see cycles_per_period) lie,
    in time order from the global minimum: increasing indices that may pass the end (take them modulo the
    length); empty for a constant or too short waveform."""
    w = np.asarray(waveform, dtype=float)
    if w.size < 3 or float(np.ptp(w)) == 0.0:
        return np.empty(0, dtype=int)
    shift = int(np.argmin(w))  # start at the global minimum, so no peak straddles the seam
    rolled = np.concatenate([np.roll(w, -shift), [w[shift]]])
    peaks, _ = find_peaks(rolled, prominence=prominence * float(np.ptp(w)))
    return peaks + shift


def _phase_loops(waveform: np.ndarray, h: float, peaks: np.ndarray) -> np.ndarray:
    """The loops of the phase portrait (x, dx/dt) of one response period, from each prominent maximum to the
    next, each axis scaled to its range (as a figure fills its axes) and each loop resampled at LOOP_SAMPLES
    fractions of its duration: shape (len(peaks), LOOP_SAMPLES, 2)."""
    x = np.asarray(waveform, dtype=float)
    v = (np.roll(x, -1) - np.roll(x, 1)) / (2.0 * h)  # periodic central difference: O(h^2), far below a line width
    plane = np.stack([(x - x.min()) / max(float(np.ptp(x)), 1e-300), (v - v.min()) / max(float(np.ptp(v)), 1e-300)],
                     axis=1)
    ends = np.append(peaks[1:], peaks[0] + x.size)  # the last loop runs through the seam to the first maximum
    fractions = np.linspace(0.0, 1.0, LOOP_SAMPLES)
    loops = np.empty((peaks.size, LOOP_SAMPLES, 2))
    for j, (a, b) in enumerate(zip(peaks, ends)):
        where = a + fractions * (b - a)
        idx = np.arange(a, b + 1)
        for c in range(2):
            loops[j, :, c] = np.interp(where, idx, plane[idx % x.size, c])
    return loops


def distinct_loops(waveform: np.ndarray, h: float, prominence: float, separation: float) -> tuple[int, float]:
    """How many loops of a periodic response's phase portrait are visibly different, and how far apart they lie.

    The phase portrait is (x, dx/dt) of ``waveform`` (n,), one response period sampled every ``h`` time units
    (end point excluded), each axis scaled to its range as a figure scales it. A loop runs from one prominent
    maximum (see cycles_per_period) to the next. Two loops differ by the largest distance between their points
    at the same fraction of their durations. Returns

    - the number of visibly different loops: leader clustering in time order, a loop joining the first group
      whose first loop lies within ``separation`` of it (no chaining: nine loops that each step by a little
      count as several, unlike grouping by consecutive gaps);
    - the *loop spread*: the largest distance between any two loops, as a fraction of the attractor's extent
      (0 for a single loop).

    Nine equal mesh-frequency loops give (1, ~0), like a simple harmonic; nine loops riding on a slower wave
    give (> 1, their spread).
    """
    peaks = _prominent_peaks(waveform, prominence)
    if peaks.size <= 1:
        return 1, 0.0
    loops = _phase_loops(waveform, h, peaks)
    spread, leaders = 0.0, []
    for j in range(peaks.size):
        gaps = np.sqrt(((loops - loops[j]) ** 2).sum(axis=2)).max(axis=1)  # (loops,): distance from loop j
        spread = max(spread, float(gaps.max()))
        if not any(gaps[i] <= separation for i in leaders):
            leaders.append(j)
    return len(leaders), spread


def _prominent_maxima(waveform: np.ndarray, prominence: float) -> np.ndarray:
    """Values of the prominent maxima of one response period (periodic; see cycles_per_period)."""
    w = np.asarray(waveform, dtype=float)
    peaks = _prominent_peaks(w, prominence)
    if peaks.size:
        return w[peaks % w.size]
    return w[:1] if w.size < 3 or float(np.ptp(w)) == 0.0 else np.array([w.max()])


def cycles_per_period(waveform: np.ndarray, prominence: float) -> int:
    """Number of prominent maxima of one response period of a periodic signal (its loops).

    ``waveform`` (n,) samples exactly one response period (the first sample is the period's start;
    the end point is excluded). The signal is treated as periodic, so a maximum at the seam counts once.
    A maximum counts if its prominence exceeds ``prominence`` times the waveform's range.
    """
    return max(1, _prominent_maxima(waveform, prominence).size)


def dominant_frequencies(signal: np.ndarray, dt: float, count: int = 3) -> list[tuple[float, float]]:
    """The ``count`` strongest spectral lines of a (steady) signal: (frequency [cycles per time], amplitude).

    Hann window, mean removed; the frequency is refined by parabolic interpolation of the log magnitude.
    """
    x = np.asarray(signal, dtype=float)
    if x.size < 8:
        return []
    x = (x - x.mean()) * np.hanning(x.size)
    mag = np.abs(np.fft.rfft(x))
    freqs = np.fft.rfftfreq(x.size, dt)
    peaks, _ = find_peaks(mag)
    peaks = peaks[np.argsort(mag[peaks])[::-1][:count]]
    out = []
    for k in peaks:
        a, b, c = np.log(mag[k - 1] + 1e-300), np.log(mag[k] + 1e-300), np.log(mag[k + 1] + 1e-300)
        shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
        out.append((float(freqs[k] + shift * (freqs[1] - freqs[0])), float(2 * mag[k] / np.hanning(x.size).sum())))
    return out
