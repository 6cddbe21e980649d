"""Is a label a numerical artefact? Re-classify with half the step and with twice the transient."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Verification:
    """Labels of the same point under the baseline numerics, with half the step (twice the steps per
    period) and with twice the transient (fixed, 2 x the periods the baseline discarded), and the largest
    exponent of each; ``stable`` is True if all three labels agree."""

    label: str
    half_step: str
    double_transient: str
    lle: float
    lle_half_step: float
    lle_double_transient: float
    steps_per_period: int

    @property
    def stable(self) -> bool:
        return self.label == self.half_step == self.double_transient

    def row(self) -> dict:
        """The columns a sweep row shows."""
        return {"label_half_step": self.half_step, "label_double_transient": self.double_transient,
                "stable": self.stable}

    def __str__(self) -> str:
        verdict = "stable" if self.stable else "NOT stable"
        return (f"label {verdict}: {self.label} (h, {self.steps_per_period} steps/period), {self.half_step} "
                f"(h/2), {self.double_transient} (2x transient); exponents {self.lle:.4g}, "
                f"{self.lle_half_step:.4g}, {self.lle_double_transient:.4g}")


def verification(base, half, longer) -> Verification:
    """Combine three Classification objects (baseline, half step, double transient)."""
    return Verification(base.label, half.label, longer.label, base.lle, half.lle, longer.lle,
                        base.steps_per_period)

