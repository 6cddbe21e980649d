"""The colours of response labels: one per label present, never two labels alike.

The regimes that are not periodic have fixed colours (quasi-periodic green, chaotic red, unresolved grey,
diverged black). Periodic labels take, in order of their period and then of their maxima count, the colours of
matplotlib's ``tab20`` without its greens, reds and greys (14 colours, the seven dark ones first), then as many
more as needed, each the
one farthest in CIELAB from all colours already taken (a grid of hues without green and red, four lightness
and two saturation levels). Each periodic label
therefore has its own colour however many there are, and none looks like a non-periodic regime's.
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
