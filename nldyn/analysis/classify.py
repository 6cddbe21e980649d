"""``nldyn.classify``: label a forced response and keep the evidence.

Order of decisions (docs/numerics.md, "How a label is decided"):
1. the run diverged                                   -> "diverged"
2. the full-period section repeats with period p       -> "<n>-cycle", n = prominent maxima of u per p periods
   (unless the largest exponent is significantly positive: then "unresolved")
3. exponent significantly positive and 0-1 test K > threshold            -> "chaotic"
4. exponent not significantly positive, the section a closed curve and K
   below the threshold                                                   -> "quasi-periodic"
   (not "indistinguishable from 0": a damped system driven at two incommensurate frequencies has a
   negative largest exponent, its second phase not being a state variable)
5. anything else (e.g. still converging, conflicting evidence)           -> "unresolved"
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..errors import InputError
from ..numerics import DEFAULT_NUMERICS, Numerics
from ..simulate import region_fractions
from ..system import ForcedSystem, ParamVector
from .chaos01 import zero_one_test
from .engine import Run, Transient
from .lyapunov import Exponent, exponent_from_logs
from .periodicity import (cycles_per_period, detect_period, distinct_loops, dominant_frequencies, extent_scale,
                          section_spread)
from .quasiperiodic import closed_curve_ratio
from .verify import Verification, verification

_WORDS = {1: "single", 2: "two", 3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight", 9: "nine",
          10: "ten", 11: "eleven", 12: "twelve"}  # fmt: skip
THRESHOLD_NAMES = ("period_tol", "max_period", "prominence", "lle_zero_sigmas", "lle_zero_floor", "k01_threshold",
                   "closed_curve_ratio", "measure_periods", "measure_min_periods", "transient_min_periods",
                   "transient_max_periods")  # fmt: skip


@dataclass(frozen=True)
class Evidence:
    """The data behind a label: section points (full period and base), exponent estimates with their
    convergence histories, the dense waveform of one response period, dominant frequencies."""

    full_sections: np.ndarray
    base_sections: np.ndarray
    tangent: Exponent | None
    twin: Exponent | None
    waveform_t: np.ndarray
    waveform: np.ndarray
    frequencies: list[tuple[float, float]]


@dataclass(frozen=True)
class Classification:
    """A response's label and why. ``lle`` (tangent method) and ``lle_twin`` per unit time, ``lle_error``
    their standard error, ``lle_per_period`` per full excitation period; ``period`` in full excitation
    periods (None if not periodic); ``cycles`` prominent maxima of u per response period; ``loops`` how
    many of those loops of the phase portrait differ visibly (1 when they lie on top of each other); ``k01`` the 0-1 test's K;
    ``section_spread`` how far the full-period section is from repeating (fraction of the attractor size,
    minimised over p <= max_period; 0 for an exact repeat); ``amplitude`` max - min of u over the window;
    ``extent`` (2, dim) the minimum and maximum of every state component over the window (NaN if
    diverged); ``contact`` the contact state for systems that describe one; ``reasons`` the decision
    trail."""

    system: str
    params: ParamVector
    label: str
    period: int | None
    cycles: int | None
    loops: int | None
    lle: float
    lle_twin: float
    lle_error: float
    lle_per_period: float
    k01: float
    section_spread: float
    closed_curve: float
    amplitude: float
    extent: np.ndarray
    transient: Transient
    contact: str | None
    region_fractions: Mapping[str, float]
    wording: str
    reasons: tuple[str, ...]
    thresholds: Mapping[str, float]
    final_state: np.ndarray
    diverged_at: float | None
    steps_per_period: int
    evidence: Evidence = field(repr=False)
    verification: Verification | None = None

    def __str__(self) -> str:
        lines = [
            f"{self.system}: {self.label}  ({self.wording})",
            f"  period {self.period} excitation periods, cycles {self.cycles} ({self.loops} distinct loops), "
            f"amplitude {self.amplitude:.6g}",
            f"  largest exponent {self.lle:.6g} +- {self.lle_error:.2g} per unit time (twin {self.lle_twin:.6g}),"
            f" {self.lle_per_period:.6g} per period",
            f"  0-1 test K = {self.k01:.3f}, section spread {self.section_spread:.3g}, "
            f"closed-curve ratio {self.closed_curve:.3g}",
            f"  transient {self.transient.periods} periods ({self.transient.mode}: {self.transient.outcome})",
        ]
        if self.contact:
            fr = ", ".join(f"{k} {v:.3f}" for k, v in self.region_fractions.items())
            lines.append(f"  contact: {self.contact} ({fr})")
        lines.append("  decided by: " + "; ".join(self.reasons))
        if self.verification is not None:
            lines.append(f"  convergence: {self.verification}")
        lines.append("  thresholds: " + ", ".join(f"{k}={v}" for k, v in self.thresholds.items()))
        return "\n".join(lines)

    def summary(self, coordinate: int = 0) -> dict:
        """The scalar results as a flat dict (one sweep row): ``amplitude`` is max - min of state component
        ``coordinate`` over the window; ``diverged_at`` NaN if the run did not diverge."""
        row = {k: getattr(self, k) for k in ("label", "period", "cycles", "loops", "lle", "lle_twin", "lle_error",
                                             "lle_per_period", "k01", "section_spread", "closed_curve",
                                             "contact", "wording")}  # fmt: skip
        row["amplitude"] = float(self.extent[1, coordinate] - self.extent[0, coordinate])
        row["diverged_at"] = float("nan") if self.diverged_at is None else self.diverged_at
        row["decided_by"] = "; ".join(self.reasons)
        row.update(transient_periods=self.transient.periods, transient_outcome=self.transient.outcome,
                   window_periods=int(self.evidence.full_sections.shape[0]))  # fmt: skip
        if self.verification is not None:
            v = self.verification
            row.update(label_half_step=v.half_step, label_double_transient=v.double_transient, stable=v.stable)
        row.update({f"fraction_{k.replace(' ', '_')}": v for k, v in self.region_fractions.items()})
        return row

    def to_frame(self) -> pd.DataFrame:
        """One row: the scalar results (:meth:`summary`) and the parameters."""
        return pd.DataFrame([{**self.summary(), **dict(self.params)}])


def wording(label: str) -> str:
    """The label in words, as papers write it: '9-cycle' -> 'nine-cycle', '1-cycle' -> 'single-cycle'."""
    head, _, tail = label.partition("-cycle")
    if tail == "" and head.isdigit() and int(head) in _WORDS and label.endswith("-cycle"):
        return f"{_WORDS[int(head)]}-cycle"
    return label


def classify(
    system: ForcedSystem,
    params: ParamVector | Mapping | None = None,
    *,
    transient: int | str = "auto",
    periods: int | None = None,
    u0=None,
    steps_per_period: int | None = None,
    numerics: Numerics = DEFAULT_NUMERICS,
    verify: bool = False,
) -> Classification:
    """Classify the response of a forced system at one parameter point (see the module docstring).

    One integration pass after the transient carries the trajectory, the base-section samples, a tangent
    vector (if the system has a Jacobian) and a twin trajectory; a periodic response is then followed for
    one more response period, recorded densely, to count its cycles. Never raises for a diverging run.

    ``verify=True`` classifies the point twice more, with half the step and with twice the transient
    (fixed), and attaches a :class:`~nldyn.analysis.verify.Verification` (``.verification.stable``).
    """
    if not isinstance(verify, bool):
        raise InputError(f"verify = {verify!r}; allowed: True or False")
    if verify:
        base = classify(system, params, transient=transient, periods=periods, u0=u0,
                        steps_per_period=steps_per_period, numerics=numerics)  # fmt: skip
        half = classify(system, params, transient=transient, periods=periods, u0=u0,
                        steps_per_period=2 * base.steps_per_period, numerics=numerics)  # fmt: skip
        longer = classify(system, params, transient=max(1, 2 * base.transient.periods), periods=periods, u0=u0,
                          steps_per_period=steps_per_period, numerics=numerics)  # fmt: skip
        return dataclasses.replace(base, verification=verification(base, half, longer))
    run = Run(system, params, u0, steps_per_period, numerics)
    tr = run.settle(transient)
    use_twin = numerics.twin_exponent or system.jac is None  # without a Jacobian the twin is the only method
    num = numerics
    T = run.plan.period
    stop = None if periods is not None else (lambda w: _settled(w, num, T))
    win = run.measure(periods, tangents=1, twin=use_twin, stop=stop) if run.status == "ok" else None
    thresholds = {k: getattr(num, k) for k in THRESHOLD_NAMES}
    if win is None or win.status != "ok":
        return _diverged(system, run, tr, thresholds)
    tangent = exponent_from_logs(win.tangent_log, win.block_time, num.lyapunov_batches, T, "tangent") \
        if win.tangent_log.size else None  # fmt: skip
    twin = exponent_from_logs(win.twin_log, win.block_time, num.lyapunov_batches, T, "twin") if use_twin else None
    main = tangent or twin
    lam, err = main.value, main.error
    zero_band = max(num.lle_zero_sigmas * (err if np.isfinite(err) else 0.0), num.lle_zero_floor)
    scale = extent_scale(win.extent)  # size of the attractor, from every step
    full = win.full
    p = detect_period(full, num.period_tol, num.max_period, scale)
    spread = 0.0 if p else section_spread(full, num.max_period, scale)
    phi = win.sections[-num.k01_max_samples :, 0]
    k01 = zero_one_test(phi, num.k01_frequencies, num.seed)
    ratio = closed_curve_ratio(full)
    reasons: list[str] = []
    cycles = loops = None
    wave_t, wave = np.empty(0), np.empty((0, system.dim))
    if p:
        reasons.append(f"full-period section repeats with period {p} (within {num.period_tol:g} of size {scale:.4g})")
        chunk = run.advance(p, record_every=1)
        wave = np.vstack([win.final_state[None, :], chunk.records[:-1]])
        wave_t = run.integ.time(np.concatenate([[chunk.record_steps[0] - 1], chunk.record_steps[:-1]]))
        cycles = cycles_per_period(wave[:, 0], num.prominence)
        loops = distinct_loops(wave[:, 0], num.prominence)
        if lam > zero_band:
            label = "unresolved"
            reasons.append(f"but the largest exponent {lam:.3g} > {zero_band:.3g} is positive")
        else:
            label = f"{cycles}-cycle"
            reasons.append(f"{cycles} prominent maxima of {system.state_names[0]} per response period")
    elif lam > zero_band and k01 > num.k01_threshold:
        label = "chaotic"
        reasons.append(f"section does not repeat (spread {spread:.3g}); exponent {lam:.3g} > {zero_band:.3g}; "
                       f"K = {k01:.2f} > {num.k01_threshold}")  # fmt: skip
    elif lam <= zero_band and ratio <= num.closed_curve_ratio and k01 < num.k01_threshold:
        label = "quasi-periodic"
        reasons.append(f"section does not repeat (spread {spread:.3g}); exponent {lam:.3g} <= {zero_band:.3g}; "
                       f"closed-curve ratio {ratio:.3g} <= {num.closed_curve_ratio}, K = {k01:.2f}")  # fmt: skip
    else:
        label = "unresolved"
        reasons.append(f"section does not repeat (spread {spread:.3g}); exponent {lam:.3g} (zero band "
                       f"{zero_band:.3g}), K = {k01:.2f}, closed-curve ratio {ratio:.3g}: no rule applies")  # fmt: skip
    fractions = region_fractions(system, win.region_counts)
    describe = system.switches.describe if system.switches else None
    evidence = Evidence(full, win.sections, tangent, twin, wave_t, wave,
                        dominant_frequencies(wave[:, 0], run.plan.h) if wave.size else [])  # fmt: skip
    return Classification(
        system=system.name, params=run.params, label=label, period=p, cycles=cycles, loops=loops,
        lle=tangent.value if tangent else np.nan, lle_twin=twin.value if twin else np.nan, lle_error=err,
        lle_per_period=lam * T, k01=k01, section_spread=spread, closed_curve=ratio,
        amplitude=float(win.extent[1, 0] - win.extent[0, 0]), extent=win.extent.copy(), transient=tr, contact=describe(fractions) if describe else None,
        region_fractions=fractions, wording=wording(label), reasons=tuple(reasons), thresholds=thresholds,
        final_state=run.cursor.u.copy(), diverged_at=None, steps_per_period=run.N, evidence=evidence,
    )  # fmt: skip


def _diverged(system: ForcedSystem, run: Run, tr: Transient, thresholds) -> Classification:
    nan = float("nan")
    empty = np.empty((0, system.dim))
    evidence = Evidence(empty, empty, None, None, np.empty(0), empty, [])
    return Classification(
        system=system.name, params=run.params, label="diverged", period=None, cycles=None, loops=None, lle=nan,
        lle_twin=nan, lle_error=nan, lle_per_period=nan, k01=nan, section_spread=nan, closed_curve=nan,
        amplitude=nan, extent=np.full((2, system.dim), nan), transient=tr, contact=None, region_fractions={}, wording="diverged",
        reasons=(_divergence_reason(run),),
        thresholds=thresholds, final_state=run.cursor.u.copy(), diverged_at=run.diverged_at, steps_per_period=run.N,
        evidence=evidence,
    )  # fmt: skip


def _divergence_reason(run: Run) -> str:
    u = run.cursor.u
    if not np.all(np.isfinite(u)):
        return (f"the state became non-finite (NaN or inf) at t = {run.diverged_at:.6g}: the right-hand side "
                "returned NaN or inf (e.g. sqrt or log of a negative number, a division by zero) or overflowed")  # fmt: skip
    return f"the state left |u| <= runaway_bound = {run.numerics.runaway_bound:g} at t = {run.diverged_at:.6g}"


def _settled(win, num: Numerics, period: float) -> bool:
    """The adaptive window's stopping rule: the full-period section repeats and the largest exponent is
    below minus its zero band, so more periods cannot change the label (periodic)."""
    logs = win.tangent_log if win.tangent_log.size else win.twin_log
    if logs.size < 2 * num.lyapunov_batches:
        return False
    ex = exponent_from_logs(logs, win.block_time, num.lyapunov_batches, period, "stop")
    band = max(num.lle_zero_sigmas * (ex.error if np.isfinite(ex.error) else np.inf), num.lle_zero_floor)
    if not ex.value < -band:
        return False
    return detect_period(win.full, num.period_tol, num.max_period, extent_scale(win.extent)) is not None

