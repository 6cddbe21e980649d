"""Calibration: search the unstated quantities of a model for the reading that reproduces a published
table best (:func:`calibrate`, :class:`Calibration`, :class:`Range`), and score given readings
(:func:`score_readings`). The generic core: it never imports a model."""

from .api import CALIBRATION_NUMERICS, calibrate, fingerprint_digest, score_readings
from .evaluate import Probe, compact_study
from .result import Calibration, non_dominated
from .search import Strategy
from .space import Range

__all__ = ["CALIBRATION_NUMERICS", "Calibration", "Probe", "Range", "Strategy", "calibrate", "compact_study",
           "fingerprint_digest", "non_dominated", "score_readings"]
