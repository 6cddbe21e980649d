"""Does a set of section points lie on a closed curve? (evidence for a quasi-periodic torus section)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def planar_view(points: np.ndarray, angles: tuple[int, ...] = ()) -> np.ndarray:
    """The first two coordinates of ``points`` (n, dim) as a plane curve for :func:`closed_curve_ratio`.

    If one of them is an angle theta (a component on a circle), the pair (theta, r) on the cylinder is drawn
    as the planar point (1 + r') (cos theta, sin theta), r' the other coordinate scaled to [0, 1]: a curve
    that winds once around the cylinder (a torus section of a rotating response) becomes a closed curve
    around the origin, as it is on the cylinder. If both are angles (a 2-torus), the torus is drawn as the
    annulus (1 + 0.5 (1 + cos phi)) (cos theta, sin theta). (n, 2).
    """
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] < 2:
        return P[:, :2] if P.ndim == 2 else P
    first, second = 0 in angles, 1 in angles
    if not (first or second):
        return P[:, :2]
    theta, other = (P[:, 0], P[:, 1]) if first else (P[:, 1], P[:, 0])
    if first and second:
        radius = 1.0 + 0.5 * (1.0 + np.cos(other))
    else:
        span = np.ptp(other) if other.size else 0.0
        radius = 1.0 + ((other - other.min()) / span if span > 0 else np.zeros_like(other))
    return np.column_stack([radius * np.cos(theta), radius * np.sin(theta)])


def closed_curve_ratio(points: np.ndarray) -> float:
    """Length of the path through the points ordered by angle about their centroid, divided by the
    perimeter of their convex hull (first two coordinates, each scaled to unit range).

    About 1 for points dense on a star-shaped closed curve (a torus section); much larger for a cloud
    (chaos), where consecutive angles jump in radius. ``points`` (n, dim), n >= 8; inf if degenerate.
    """
    P = np.asarray(points, dtype=float)[:, :2]
    if P.shape[0] < 8 or P.shape[1] < 2:  # a one-dimensional state (a 1-D map) has no closed curve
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
