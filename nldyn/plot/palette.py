"""The colours of response labels: one per label present, never two labels alike.

The regimes that are not periodic have fixed colours (quasi-periodic green, chaotic red, unresolved grey,
diverged black). Periodic labels take, in order of their period and then of their maxima count, the colours of
matplotlib's ``tab20`` without its greens, reds and greys (14 colours, the seven dark ones first), then as many
more as needed, each the
one farthest in CIELAB from all colours already taken (a grid of hues without green and red, four lightness
and two saturation levels). Each periodic label
therefore has its own colour however many there are, and none looks like a non-periodic regime's.

Distinct is not enough where labels sit side by side: in a legend, and in a strip where narrow bands meet. So the
colours are handed out in an order (:func:`spread`) in which each label's colour is the one farthest in CIELAB from
the previous label's: neighbours in a legend of 2, 8, 15 or 30 labels differ by ΔE ≥ 25 (tests/test_figures.py).
Beyond MAX_PERIODIC_SHOWN periodic labels the long periods (period ≥ GROUP_PERIOD) share one colour and one legend
entry, "period ≥ 8 (n labels)": thirty shades cannot be told apart, and the exact label of every point is in the
CSV.
"""

from __future__ import annotations

import colorsys

import matplotlib
import numpy as np

QUASI_PERIODIC = "#2ca02c"
CHAOTIC = "#d62728"
UNRESOLVED = "#9e9e9e"
DIVERGED = "#000000"

_TAB20 = [matplotlib.colors.to_hex(c) for c in matplotlib.colormaps["tab20"].colors]
_RESERVED = {"#2ca02c", "#98df8a", "#d62728", "#ff9896", "#7f7f7f", "#c7c7c7"}
BASE = tuple(c for c in _TAB20[0::2] + _TAB20[1::2] if c not in _RESERVED)
"""The first periodic colours: tab20 without green, red and grey (14), its dark colours first: neighbouring labels
(period-1 with 1 and with 3 maxima) got a dark and a light shade of one hue, hard to tell apart on small points."""

_AVOID = ((0.25, 0.45), (0.95, 1.0), (0.0, 0.03))  # hue fractions of green and red

MAX_PERIODIC_SHOWN = 12
"""More periodic labels than this in one figure: those of period >= GROUP_PERIOD are grouped (module docstring)."""
GROUP_PERIOD = 8
LONG_PERIODS = "#1212a1"
"""The colour of the grouped long periods: a deep ultramarine, 48.7 CIELAB from every BASE colour and every regime
colour (the farthest of a grid of dark hues; a dark violet was 21 from tab20's purple)."""


def delta_e(a: str, b: str) -> float:
    """The CIE76 colour difference of two colours (CIELAB distance; about 2.3 is just noticeable, 25 is plain)."""
    la, lb = _lab([a, b])
    return float(np.linalg.norm(la - lb))


def spread(colours: list[str], after=()) -> list[str]:
    """``colours`` reordered so that neighbours differ as much as possible, the first kept first: the order whose
    smallest CIELAB difference between consecutive colours (and between the last one and ``after[0]``, the colour
    that follows them in a legend, if given) is largest, found by swapping pairs from the greedy order (each next
    colour the one farthest from the one before) until no swap improves it. The same colours give the same order."""
    left = list(dict.fromkeys(colours))
    if len(left) <= 1:
        return left
    lab = dict(zip(left, _lab(left)))
    tail = _lab([after[0]])[0] if after else None

    def dist(a, b):
        return float(np.linalg.norm(a - b))

    def worst(order):
        gaps = [dist(lab[a], lab[b]) for a, b in zip(order, order[1:])]
        if tail is not None:
            gaps.append(dist(lab[order[-1]], tail))
        return min(gaps)

    order = [left.pop(0)]
    while left:
        prev = lab[order[-1]]
        order.append(left.pop(max(range(len(left)), key=lambda i: dist(lab[left[i]], prev))))
    best, improved = worst(order), True
    while improved:
        improved = False
        for i in range(1, len(order)):  # the first colour stays the first label's (period-1's blue)
            for j in range(i + 1, len(order)):
                order[i], order[j] = order[j], order[i]
                score = worst(order)
                if score > best + 1e-9:
                    best, improved = score, True
                else:
                    order[i], order[j] = order[j], order[i]
    return order


def periodic_colors(n: int) -> list[str]:
    """``n`` different colours for periodic labels: the :data:`BASE` ones first, then each next one the
    candidate farthest (in CIELAB) from every colour already taken and from the four regime colours."""
    return extended(BASE, n, avoid=(QUASI_PERIODIC, CHAOTIC, UNRESOLVED, DIVERGED))


def extended(first, n: int, *, avoid=(), lightness=(0.3, 0.45, 0.6, 0.75)) -> list[str]:
    """``n`` different colours: ``first`` in order, then each next one the candidate (hues every 5 degrees
    without green and red, the given HLS ``lightness`` levels, two saturations) farthest in CIELAB from every
    colour already taken and from ``avoid``."""
    out = list(first[:n])
    if len(out) == n:
        return out
    candidates = _candidates(lightness)
    lab = _lab(candidates)
    taken = _lab(out + list(avoid))
    nearest = np.min(np.linalg.norm(lab[:, None, :] - taken[None, :, :], axis=2), axis=1)
    while len(out) < n:
        k = int(np.argmax(nearest))
        out.append(candidates[k])
        nearest = np.minimum(nearest, np.linalg.norm(lab - lab[k], axis=1))
        nearest[k] = -1.0
    return out


def _candidates(lightness) -> list[str]:
    """A grid of hues (every 5 degrees, green and red left out), lightness and saturation."""
    out = []
    for h in np.arange(72) / 72:
        if any(lo <= h < hi for lo, hi in _AVOID):
            continue
        for light in lightness:
            for sat in (0.55, 0.9):
                out.append(matplotlib.colors.to_hex(colorsys.hls_to_rgb(h, light, sat)))
    return list(dict.fromkeys(out))


def _lab(colours: list[str]) -> np.ndarray:
    """CIELAB (D65) of sRGB colours, (n, 3): distances there follow what the eye sees."""
    rgb = np.array([matplotlib.colors.to_rgb(c) for c in colours])
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = linear @ np.array([[0.4124, 0.2126, 0.0193], [0.3576, 0.7152, 0.1192], [0.1805, 0.0722, 0.9505]])
    xyz /= np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.column_stack([116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])])
