"""Figures, each returned as a matplotlib Figure (no pyplot state, no display needed).

:func:`response` (time response and phase portrait of a trajectory), and for sweeps
:func:`bifurcation`, :func:`regime_strip`, :func:`exponent` and :func:`regime_map`; for continued branches of
periodic orbits :func:`branches` (also overlaid on a sweep: ``bifurcation(sw, branches=...)``); for bifurcation
curves in two parameters :func:`curves` (also over a regime map: ``regime_map(sw, curves=...)``); for calibrations
:func:`calibration_map` (sensitivity maps); for basins of attraction :func:`basins` and, along a parameter,
:func:`fractions`.
"""

from .basins import basins, fractions
from .branches import branches
from .calibration import calibration_map
from .curves import curves
from .labels import label_colors
from .regimes import regime_map, regime_strip
from .response import response
from .sweeps import bifurcation, exponent

__all__ = ["basins", "bifurcation", "branches", "calibration_map", "curves", "exponent", "fractions",
           "label_colors", "regime_map", "regime_strip", "response"]
