"""How uncertain the final state is: basin entropy, boundary basin entropy and the uncertainty exponent.

Both read only a grid of labels (any integer per cell: attractor ids, and the negative outcomes "diverged" and
"undecided", each counted as a basin of its own).

- **Basin entropy** (Daza, Wagemakers, Georgeot, Guéry-Odelin & Sanjuán, "Basin entropy: a new tool to analyze
  uncertainty in dynamical systems", Sci. Rep. 6, 31416, 2016, eqs. 1-4): the grid is cut into N boxes of
  ``box`` cells per side; in box i with label frequencies p_ij, S_i = sum_j p_ij log(1 / p_ij); the basin entropy is
  S_b = (1/N) sum_i S_i and the boundary basin entropy S_bb = (1/N_b) sum_i S_i over the N_b boxes holding more
  than one label. S_bb > log 2 is a sufficient condition for a fractal boundary (their "log 2 criterion").
- **Uncertainty exponent** (McDonald, Grebogi, Ott & Yorke, "Fractal basin boundaries", Physica D 17, 125-153,
  1985, sec. 2; Grebogi, McDonald, Ott & Yorke, Phys. Lett. A 99, 415, 1983): a start is epsilon-uncertain when
  a start displaced by epsilon along one grid axis (either way) ends elsewhere; the uncertain fraction f(epsilon)
  scales as epsilon^alpha with alpha = D - d, D the dimension of the grid and d the box-counting dimension of the
  boundary: alpha = 1 for a smooth boundary in a plane, alpha < 1 for a fractal one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._show import Shown, number
from ..errors import InputError


@dataclass(frozen=True, repr=False)
class BasinEntropy(Shown):
    """Basin entropy S_b and boundary basin entropy S_bb of a label grid (Daza et al. 2016), in nats.

    ``box``: cells per side of a box; ``boxes``: boxes counted (cells beyond the last whole box along an axis are
    left out); ``boundary_boxes``: boxes holding more than one label; ``fractal``: S_bb > log 2, the sufficient
    condition for a fractal boundary (False says only that this test does not show one).
    """

    basin_entropy: float
    boundary_entropy: float
    box: int
    boxes: int
    boundary_boxes: int

    @property
    def fractal(self) -> bool:
        return bool(self.boundary_entropy > math.log(2.0))

    def _short(self) -> str:
        verdict = "fractal boundary (S_bb > log 2)" if self.fractal else "not shown fractal by S_bb > log 2"
        return (f"BasinEntropy(S_b {number(self.basin_entropy)}, S_bb {number(self.boundary_entropy)}, boxes of "
                f"{self.box} cells: {verdict})")

    def __str__(self) -> str:
        return self._short()


@dataclass(frozen=True, repr=False)
class UncertaintyExponent(Shown):
    """The uncertainty exponent alpha of a label grid: f(epsilon) ~ epsilon^alpha (McDonald et al. 1985).

    ``cells`` (k,): the displacements epsilon tried, in grid cells; ``uncertain`` (k,): the fraction of starts
    uncertain at each; ``alpha``: the least-squares slope of log f against log epsilon; ``alpha_error``: its
    standard error; ``boundary_dimension``: D - alpha, D the grid's dimension.
    """

    alpha: float
    alpha_error: float
    boundary_dimension: float
    cells: np.ndarray
    uncertain: np.ndarray

    def _short(self) -> str:
        return (f"UncertaintyExponent(alpha {number(self.alpha)} +- {number(self.alpha_error)}, boundary dimension "
                f"{number(self.boundary_dimension)})")

    def __str__(self) -> str:
        return self._short()


def _label_grid(labels) -> np.ndarray:
    try:
        grid = np.asarray(labels)
    except ValueError:
        raise InputError("labels are ragged (rows of different lengths); allowed: a rectangular integer array, one "
                         "label per grid cell") from None
    if grid.ndim < 1 or grid.size == 0 or not np.issubdtype(grid.dtype, np.integer):
        raise InputError(f"labels of shape {grid.shape} and type {grid.dtype}; allowed: a non-empty integer array, one "
                         "label per grid cell")
    return grid


def basin_entropy(labels, box: int = 5) -> BasinEntropy:
    """S_b and S_bb of ``labels`` (a grid, any dimension) with boxes of ``box`` cells per side (Daza et al. 2016;
    they use 5). InputError if a box does not fit in the grid or is smaller than 2 cells."""
    grid = _label_grid(labels)
    if isinstance(box, bool) or not isinstance(box, (int, np.integer)) or not 2 <= box <= min(grid.shape):
        raise InputError(f"box = {box!r}; allowed: an integer from 2 to {min(grid.shape)} (the grid's shortest side)")
    box = int(box)
    whole = tuple(n // box for n in grid.shape)
    cut = grid[tuple(slice(0, w * box) for w in whole)]
    shape = [x for w in whole for x in (w, box)]
    blocks = cut.reshape(shape).transpose([*range(0, 2 * grid.ndim, 2), *range(1, 2 * grid.ndim, 2)])
    blocks = blocks.reshape(math.prod(whole), box**grid.ndim)
    entropy = np.zeros(blocks.shape[0])
    for value in np.unique(blocks):
        p = (blocks == value).mean(axis=1)
        nz = p > 0
        entropy[nz] -= p[nz] * np.log(p[nz])
    boundary = entropy > 0
    n_b = int(boundary.sum())
    return BasinEntropy(float(entropy.mean()), float(entropy[boundary].mean()) if n_b else 0.0, box,
                        int(blocks.shape[0]), n_b)


def uncertain_fraction(labels, cells: int) -> float:
    """The fraction of starts whose label differs from that of a start ``cells`` grid cells away along some axis
    (either way), among the starts whose every such neighbour is inside the grid."""
    grid = _label_grid(labels)
    k = int(cells)
    inner = tuple(slice(k, n - k) for n in grid.shape)
    centre = grid[inner]
    if centre.size == 0:
        raise InputError(f"cells = {cells}: no start has every neighbour {k} cells away inside a grid of shape "
                         f"{grid.shape}; allowed: below half the shortest side")
    differs = np.zeros(centre.shape, dtype=bool)
    for axis, n in enumerate(grid.shape):
        for shift in (-k, k):
            sl = list(inner)
            sl[axis] = slice(k + shift, n - k + shift)
            differs |= grid[tuple(sl)] != centre
    return float(differs.mean())


def uncertainty_exponent(labels, cells=None) -> UncertaintyExponent:
    """alpha from the uncertain fraction at the displacements ``cells`` (grid cells; default 1, 2, 4, ... up to an
    eighth of the shortest side, at least 3 values). Displacements at which no start is uncertain are left out of
    the fit (log 0); InputError if fewer than 2 remain (a grid with one basin has no boundary)."""
    grid = _label_grid(labels)
    if cells is None:
        if min(grid.shape) < 9:
            raise InputError(f"a grid of shape {grid.shape} is too small for the default displacements 1, 2 and 4 "
                             "cells (they need at least 9 starts per side); give cells= or a finer grid")
        top = max(4, min(grid.shape) // 8)
        cells = [2**j for j in range(int(math.log2(top)) + 1)]
    cells = np.asarray(cells)
    if cells.ndim != 1 or cells.size < 2 or not np.issubdtype(cells.dtype, np.integer) or np.any(cells < 1) \
            or np.any(np.diff(cells) <= 0):
        raise InputError(f"cells = {cells.tolist()!r}; allowed: at least 2 distinct positive integers, increasing "
                         "(displacements in grid cells)")
    f = np.array([uncertain_fraction(grid, int(k)) for k in cells])
    use = f > 0
    if use.sum() < 2:
        raise InputError("the grid has (almost) no boundary: fewer than 2 displacements leave any start uncertain, "
                         "so there is no exponent to fit")
    x, y = np.log(cells[use].astype(float)), np.log(f[use])
    A = np.vstack([x, np.ones_like(x)]).T
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    dof = max(1, x.size - 2)
    err = math.sqrt(float(resid @ resid) / dof / float(((x - x.mean()) ** 2).sum())) if x.size > 2 else math.nan
    return UncertaintyExponent(float(coef[0]), err, float(grid.ndim - coef[0]), cells.astype(np.int64), f)
