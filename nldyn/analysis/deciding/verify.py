"""Is a label a numerical artefact? Re-classify with half the step and with twice the transient."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Verification:
    """Labels of the same point under the baseline numerics, with half the step (twice the steps per
    period) and with twice the transient (fixed, 2 x the periods the baseline discarded), and the largest
    exponent of each; ``stable`` is True if all three labels agree; ``lle_error`` the baseline's standard
    error (per unit time).

    The exponents of the three runs come from different stretches of the trajectory, so they differ by
    their statistical scatter as well as by any effect of the step or the transient. ``lle_sensitivity``
    is the largest change, ``lle_total_error`` the standard error and the sensitivity combined
    (sqrt(error^2 + sensitivity^2)): an upper estimate of the exponent's error that includes what the step
    and the transient can do. When the runs differ only statistically it is about 1.9 standard errors on
    average (it covers the true value 97 % of the time rather than 68 %)."""

    label: str
    half_step: str
    double_transient: str
    lle: float
    lle_half_step: float
    lle_double_transient: float
    steps_per_period: int
    lle_error: float = math.nan
    step_order: float = math.nan
    """The order RK4 shows over one forcing period from the final state at N, 2N and 4N steps per period (about 4
    where the right-hand side is smooth or its kinks are declared as switching surfaces; NaN if not read)."""

    @property
    def stable(self) -> bool:
        return self.label == self.half_step == self.double_transient

    @property
    def lle_sensitivity(self) -> float:
        """max |lle_x - lle| over the half-step and double-transient runs (per unit time; NaN if one is NaN)."""
        changes = (abs(self.lle_half_step - self.lle), abs(self.lle_double_transient - self.lle))
        return math.nan if any(math.isnan(c) for c in changes) else max(changes)

    @property
    def lle_total_error(self) -> float:
        """sqrt(lle_error^2 + lle_sensitivity^2), per unit time."""
        return math.hypot(self.lle_error, self.lle_sensitivity)

    def row(self) -> dict:
        """The columns a sweep row shows."""
        return {"label_half_step": self.half_step, "label_double_transient": self.double_transient,
                "stable": self.stable, "lle_sensitivity": self.lle_sensitivity,
                "lle_total_error": self.lle_total_error, "step_order": self.step_order}

    def __str__(self) -> str:
        verdict = "stable" if self.stable else "NOT stable"
        return (f"label {verdict}: {self.label} (h, {self.steps_per_period} steps/period), {self.half_step} "
                f"(h/2), {self.double_transient} (2x transient); exponents {self.lle:.4g}, "
                f"{self.lle_half_step:.4g}, {self.lle_double_transient:.4g} (largest change "
                f"{self.lle_sensitivity:.2g}, standard error {self.lle_error:.2g}); RK4 order {self.step_order:.2f} "
                "over one period (4 where smooth)")


def verification(base, half, longer, step_order: float = math.nan) -> Verification:
    """Combine three Classification objects (baseline, half step, double transient) and the observed step order."""
    return Verification(base.label, half.label, longer.label, base.lle, half.lle, longer.lle,
                        base.steps_per_period, base.lle_error, step_order)
