"""Does a set of section points lie on a closed curve? (evidence for a quasi-periodic torus section)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def closed_curve_ratio(points: np.ndarray) -> float:
    """Length of the path through the points ordered by angle about their centroid, divided by the
    perimeter of their convex hull (first two coordinates, each scaled to unit range).

    About 1 for points dense on a star-shaped closed curve (a torus section); much larger for a cloud
    (chaos), where consecutive angles jump in radius. ``points`` (n, dim), n >= 8; inf if degenerate.
    """
    P = np.asarray(points, dtype=float)[:, :2]
    if P.shape[0] < 8:
        return np.inf
    span = np.ptp(P, axis=0)
    if np.any(span <= 0):
        return np.inf
    Z = (P - P.mean(axis=0)) / span
    order = np.argsort(np.arctan2(Z[:, 1], Z[:, 0]))
    path = Z[order]
    length = np.sum(np.linalg.norm(np.diff(np.vstack([path, path[:1]]), axis=0), axis=1))
    try:
        hull = ConvexHull(Z)
    except QhullError:
        return np.inf
    return float(length / hull.area)  # in 2-D, ConvexHull.area is the perimeter
