"""Basins of attraction: which start ends on which attractor (:func:`basins` on a grid, :func:`basin_fractions`
from random starts), how uncertain the boundary is (:func:`basin_entropy`, :func:`uncertainty_exponent`), and the
attractors followed across a parameter (:func:`basins_continuation`). See docs/basins.md."""

from .along import AttractorsAlong, basins_continuation
from .api import basin_fractions, basins
from .catalogue import DIVERGED, UNDECIDED, Attractor
from .measures import BasinEntropy, UncertaintyExponent, basin_entropy, uncertainty_exponent
from .result import Basins, Fractions

__all__ = ["DIVERGED", "UNDECIDED", "Attractor", "AttractorsAlong", "BasinEntropy", "Basins", "Fractions",
           "UncertaintyExponent", "basin_entropy", "basin_fractions", "basins", "basins_continuation",
           "uncertainty_exponent"]
