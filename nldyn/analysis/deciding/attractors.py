"""Are two responses at the same parameter point the same attractor? (coexistence, hysteresis)"""

from __future__ import annotations

import numpy as np

from ...numerics import Numerics
from ..signals.periodicity import difference, extent_scale
from .regimes import Regime


def same_attractor(a, b, numerics: Numerics) -> bool:
    """``a``, ``b``: classifications (``regime``, ``label``, ``period`` in full periods or None,
    ``sections`` (n, dim) full-period section points, ``extent`` (2, dim)).

    Periodic: same label and period, and every one of a's last ``period`` section points within
    ``attractor_match_tol`` x size of one of b's (the phase along the cycle does not matter). Otherwise:
    same label and extents within ``attractor_extent_tol`` x size. Two diverged runs count as the same.
    Angle components (``a.angles``) compare modulo 2 pi; their unwrapped extents, which grow with every
    turn, are not compared.
    """
    if a.label != b.label:
        return False
    if a.regime is Regime.DIVERGED:
        return True
    angles = tuple(getattr(a, "angles", ()))
    floor = numerics.size_resolution
    scale = max(extent_scale(a.extent, angles, floor), extent_scale(b.extent, angles, floor))
    p = a.period
    if p is not None and b.period == p:
        pa, pb = np.asarray(a.sections)[-p:], np.asarray(b.sections)[-p:]
        if pa.shape[0] < p or pb.shape[0] < p:
            return False
        gaps = np.abs(difference(pa[:, None, :], pb[None, :, :], angles)).max(axis=2).min(axis=1)
        return bool(gaps.max() <= numerics.attractor_match_tol * scale)
    if p is not None or b.period is not None:
        return False
    plain = [j for j in range(np.shape(a.extent)[1]) if j not in angles]
    if not plain:
        return True
    gap = np.abs(np.asarray(a.extent)[:, plain] - np.asarray(b.extent)[:, plain]).max()
    return bool(gap <= numerics.attractor_extent_tol * scale)


def group_attractors(results: list, numerics: Numerics) -> list[int]:
    """Attractor id of each result (0, 1, ... in order of first appearance): results whose
    ``same_attractor(other, numerics)`` holds with an earlier group's first member join that group."""
    firsts: list = []
    ids = []
    for r in results:
        for k, ref in enumerate(firsts):
            if r.same_attractor(ref, numerics):
                ids.append(k)
                break
        else:
            firsts.append(r)
            ids.append(len(firsts) - 1)
    return ids
