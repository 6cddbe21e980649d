"""What Lin, Liu & Gu (2014) report, and how a classification is compared with it (``docs/gear_model.md``).

The paper labels regimes by eye from plots: "chaotic", "nine-cycle" (nine peaks per cycle, a
high-frequency wave on a low-frequency wave, nine ellipses in the phase portrait) and "single-cycle" (like
a simple harmonic). Its "n-cycle" counts peaks per cycle, not forcing periods: the paper's nine-cycle
repeats after one excitation period. nldyn's label leads with the period in forcing periods and counts the
prominent maxima per response period second ("period-1 (9 maxima)"); it also counts how many of those
loops are visibly different (``loops``). A response is put in the paper's vocabulary by
:func:`paper_class` (and :func:`paper_words` gives the bare "n-cycle"); the rule is fixed here, printed in
the report, and never tuned per reading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..analysis.deciding.regimes import Regime

REGIMES = (
    # (Omega from, Omega to, the paper's label, figure, the paper's description)
    (0.01, 0.38, "chaotic", "Fig. 4 (Omega = 0.1)",
     "complex closed phase curve, small high-frequency oscillations at peaks and troughs"),
    (0.38, 0.96, "nine-cycle", "Fig. 5 (Omega = 0.8)",
     "high-frequency wave on a low-frequency wave, nine peaks per cycle, nine ellipses"),
    (0.96, 3.0, "nine-cycle", "Fig. 6 (Omega = 1)", "nine-cycle, but irregular within each cycle"),
    (3.0, 5.0, "single-cycle", "Fig. 7 (Omega = 5)", "single-cycle, like a simple harmonic"),
)
BOUNDARIES = (0.38, 0.96, 3.0)
FIGURES = {"fig04": 0.1, "fig05": 0.8, "fig06": 1.0, "fig07": 5.0}
FIG8 = {"omega": 0.8, "backlash": (20.0, 100.0)}  # total backlash 2b [um]
PAPER_NINE = 9  # "nine peaks in a cycle": z1 / gcd(z1, n1) mesh periods per excitation period


def in_regime(omega, low: float, high: float):
    """Whether ``omega`` (a number or an array) lies in the paper's range [low, high): a boundary value
    belongs to the higher range, the last range includes its upper end."""
    omega = np.asarray(omega, dtype=float)
    return (omega >= low) & ((omega <= high) if high == REGIMES[-1][1] else (omega < high))


def paper_label(omega: float) -> str:
    """The paper's label at ``omega``."""
    for low, high, label, _, _ in REGIMES:
        if in_regime(omega, low, high):
            return label
    return "outside the paper's range"


def paper_class(regime, label: str, cycles, loops) -> str:
    """nldyn's result in the paper's vocabulary: chaotic stays "chaotic"; a response whose full-period
    section repeats (its cycles are counted; the paper judges by eye, whatever the exponent) with all
    loops coinciding (``loops == 1``) is a "single-cycle"; one with nine prominent maxima and visibly
    different loops is a "nine-cycle"; any other periodic response is "<n>-cycle" in the paper's sense
    (n peaks per cycle, e.g. "11-cycle"), and anything else keeps nldyn's label ("quasi-periodic", ...).
    ``regime`` a :class:`~nldyn.analysis.deciding.regimes.Regime` or its value."""
    if Regime(regime) is Regime.CHAOTIC:
        return "chaotic"
    if _missing(cycles):
        return label
    if int(loops) == 1:
        return "single-cycle"
    if int(cycles) == PAPER_NINE:
        return "nine-cycle"
    return paper_words(cycles)


def paper_words(cycles) -> str:
    """The paper's "n-cycle" (n peaks per response cycle) for ``cycles`` maxima; "" for a response whose
    maxima were not counted (not periodic)."""
    return "" if _missing(cycles) else f"{int(cycles)}-cycle"


def _missing(cycles) -> bool:
    return cycles is None or (isinstance(cycles, float) and math.isnan(cycles)) or bool(pd.isna(cycles))


RULE = ("chaotic -> chaotic; periodic with all loops coinciding (loops = 1: no two loops of the phase portrait "
        "more than loop_separation = 1 % of its extent apart) -> single-cycle; periodic with 9 prominent maxima per "
        "response period and loops > 1 -> nine-cycle; another periodic response with n maxima -> n-cycle; anything "
        "else keeps nldyn's label")


RULE_SHORT = "paper_class of each Omega from rest against the paper's range (docs/reproduction.md)"


def compare(df: pd.DataFrame, param: str = "Omega") -> pd.DataFrame:
    """``df`` with the columns ``paper`` (the paper's label), ``ours`` (paper_class) and ``agrees``."""
    out = df.copy()
    out["paper"] = [paper_label(w) for w in out[param]]
    out["ours"] = [paper_class(*r) for r in zip(out["regime"], out["label"], out["cycles"], out["loops"])]
    out["paper_words"] = [paper_words(c) for c in out["cycles"]]
    out["agrees"] = out["paper"] == out["ours"]
    return out


def score(df: pd.DataFrame, param: str = "Omega") -> dict:
    """Fraction of the rows whose class agrees with the paper, overall and per paper range."""
    cmp = compare(df, param)
    out = {"agreement": float(cmp["agrees"].mean()) if len(cmp) else math.nan}
    for low, high, _, _, _ in REGIMES:
        sel = in_regime(cmp[param], low, high)
        out[f"agreement {low:g}-{high:g}"] = float(cmp.loc[sel, "agrees"].mean()) if sel.any() else math.nan
    return out


def boundaries(df: pd.DataFrame, param: str = "Omega") -> list[dict]:
    """For each of the paper's boundaries, where this classification puts it.

    Between the paper's ranges left and right of a boundary (from the previous to the next boundary), the
    split of the sorted grid that makes the most rows agree (left rows in the left class, right rows in the
    right class) is chosen; it is reported as the geometric mean of the two grid values around it. "not
    found" if no row there is in either class; "same label" if the two ranges have the same label.
    """
    cmp = compare(df, param).sort_values(param)
    edges = (REGIMES[0][0],) + BOUNDARIES + (REGIMES[-1][1],)
    out = []
    for k, b in enumerate(BOUNDARIES):
        left, right = REGIMES[k][2], REGIMES[k + 1][2]
        window = cmp[(cmp[param] >= edges[k]) & (cmp[param] <= edges[k + 2])]
        row = {"paper": b, "left": left, "right": right, "found": math.nan, "rows agreeing": 0,
               "rows": len(window), "note": ""}
        if left == right:
            row["note"] = "same label on both sides: not separable by label"
        else:
            x = window[param].to_numpy()
            is_left = (window["ours"] == left).to_numpy()
            is_right = (window["ours"] == right).to_numpy()
            if not (is_left.any() or is_right.any()):
                row["note"] = f"no {left} and no {right} response found"
            else:
                counts = [is_left[:s].sum() + is_right[s:].sum() for s in range(len(x) + 1)]
                s = int(np.argmax(counts))
                row["rows agreeing"] = int(counts[s])
                if 0 < s < len(x):
                    row["found"] = float(math.sqrt(x[s - 1] * x[s]))
                else:
                    row["note"] = "all rows on one side"
        out.append(row)
    return out


TREND_RTOL = 1e-6
"""Fig. 8's "larger" needs a relative difference above this: under single-sided contact the peak-to-peak
amplitude is the same to 1e-15 at every backlash (backlash only shifts the response), and a comparison to the
last bit said "larger"."""
SETTLED_BY = 100.0
"""Fig. 5: "after dimensionless time 100, the response tends to be stabilized"."""
SETTLING_READING = 1.5
"""A time read by eye off a figure's axis: the claim holds if the response settles from rest by SETTLING_READING x
SETTLED_BY (tau 150); a later settling is what a reader would call "after 200"."""


@dataclass(frozen=True)
class Claim:
    """One checkable sentence of the paper: ``name`` (the column of its verdict), the ``figure``, what the paper
    ``says``, the ``rule`` that checks it and the ``probe`` (grid) whose frame it is read from."""

    name: str
    figure: str
    says: str
    rule: str
    probe: str


FIGURE_CLAIMS = tuple(
    Claim(f"{fig} {label}", f"Fig. {int(fig[3:])}", f"Omega = {FIGURES[fig]:g} is a {label} response",
          f"paper_class of the response from rest at Omega = {FIGURES[fig]:g} is {label!r}", "figures")
    for fig, label in (("fig04", "chaotic"), ("fig05", "nine-cycle"), ("fig06", "nine-cycle"),
                       ("fig07", "single-cycle"))
) + (Claim("fig05 settles", "Fig. 5", "after dimensionless time 100, the response tends to be stabilized",
           f"the settling time from rest at Omega = 0.8 is at most {SETTLING_READING:g} x {SETTLED_BY:g}", "figures"),)
BACKLASH_CLAIMS = (
    Claim("fig08 larger peak", "Fig. 8", "a larger backlash gives a larger amplitude (reading: peak displacement)",
          "max u over the window at 2b = 100 um above that at 20 um (Omega = 0.8, from rest)", "fig8"),
    Claim("fig08 larger peak-to-peak", "Fig. 8", "a larger backlash gives a larger amplitude (reading: "
          "peak-to-peak, max u - min u; half of it compares the same way)",
          "max u - min u at 2b = 100 um above that at 20 um", "fig8"),
    Claim("fig08 longer transient", "Fig. 8", "a larger backlash gives a longer transient",
          "the settling time from rest at 2b = 100 um above that at 20 um", "fig8"),
    Claim("fig08 chaos", "Fig. 8", "a too large backlash makes the response chaotic",
          "some 2b > 100 um of the study chaotic (Omega = 0.8, from rest)", "fig8"),
)
CLAIMS = FIGURE_CLAIMS + BACKLASH_CLAIMS
"""Every checkable claim of the paper beside its Omega table, with its rule (:func:`figure_target`,
:func:`backlash_target`)."""
FIGS_5_TO_7 = ("fig05 nine-cycle", "fig06 nine-cycle", "fig07 single-cycle")
"""The claims the ``paper`` preset must hold: Figs. 5-7's labels."""
FIG8_BACKLASH = (20.0, 100.0, 150.0, 200.0, 300.0, 400.0)
"""The total backlash 2b [um] of the calibration's Fig. 8 probe (at Omega = 0.8)."""


def figure_target(df: pd.DataFrame) -> dict:
    """Figs. 4-7's claims on a frame of the responses from rest at FIGURES' Omega values (columns Omega, regime,
    label, cycles, loops, settling_time): each claim 1.0 (holds) or 0.0, and ``score`` the share held."""
    r = df.set_index("Omega")
    out = {}
    for claim in FIGURE_CLAIMS[:4]:
        row = r.loc[FIGURES[claim.name.split()[0]]]
        out[claim.name] = float(paper_class(row["regime"], row["label"], row["cycles"], row["loops"])
                                == claim.name.split(" ", 1)[1])
    settling = float(r.loc[FIGURES["fig05"], "settling_time"])
    out["fig05 settles"] = float(math.isfinite(settling) and settling <= SETTLING_READING * SETTLED_BY)
    out["fig05 settling time"] = settling
    return {"score": float(np.mean([out[c.name] for c in FIGURE_CLAIMS])), **out}


def backlash_trend(rows: pd.DataFrame) -> dict:
    """Fig. 8's claims on a backlash study at Omega = 0.8 (``rows``: backlash [um, total 2b], regime, amplitude
    (max - min), peak (max), settling_time (tau from rest onto the periodic orbit)): the two readings of a larger
    amplitude and a longer transient comparing 2b = 20 and 100 um, chaos at some 2b > 100 um; each True or False."""
    r = rows.set_index("backlash")
    small, large = FIG8["backlash"]

    def larger(column: str) -> bool:  # by more than rounding: 12.58744608571031 against ...029 is the same
        a, b = float(r.loc[large, column]), float(r.loc[small, column])
        return bool(a > b + TREND_RTOL * max(abs(a), abs(b)))

    return {
        "fig08 larger peak": larger("peak"),
        "fig08 larger peak-to-peak": larger("amplitude"),
        "fig08 longer transient": larger("settling_time"),
        "fig08 chaos": bool((r.loc[r.index > large, "regime"] == Regime.CHAOTIC.value).any()),
    }


def backlash_target(df: pd.DataFrame) -> dict:
    """Fig. 8's claims as a calibration target: each 1.0 or 0.0; ``score`` the mean of the amplitude claim (each
    reading half), the transient and the chaos claims."""
    held = {k: float(v) for k, v in backlash_trend(df).items()}
    amplitude = 0.5 * (held["fig08 larger peak"] + held["fig08 larger peak-to-peak"])
    return {"score": (amplitude + held["fig08 longer transient"] + held["fig08 chaos"]) / 3.0, **held}


def claim_evidence(figures: pd.DataFrame, backlash: pd.DataFrame) -> dict[str, tuple[bool, str]]:
    """Per claim of CLAIMS: whether it holds and the numbers it was read from (:func:`figure_evidence`,
    :func:`backlash_evidence`)."""
    return {**figure_evidence(figures), **backlash_evidence(backlash)}


def exponent_words(row) -> str:
    """A response's exponent as the report says it (``row``: a classification's row): the orbit's Floquet value,
    or the window's estimate +- its standard error."""
    if row.get("lle_method") == "floquet":
        return f"{row['lle']:.3g} (Floquet multipliers of its orbit)"
    return f"{row['lle']:.3g} +- {row['lle_error']:.1g}"


def figure_evidence(figures: pd.DataFrame) -> dict[str, tuple[bool, str]]:
    """Figs. 4-7's claims, each (holds, evidence), from the responses from rest at their Omega (``figures``: Omega,
    regime, label, cycles, loops, loop_spread, lle, lle_error, k01, settling_time)."""
    held = figure_target(figures)
    f = figures.set_index("Omega")
    out = {}
    for claim in FIGURE_CLAIMS[:4]:
        r = f.loc[FIGURES[claim.name.split()[0]]]
        loops = 0 if _missing(r["cycles"]) else int(r["loops"])
        shape = f", {loops} distinct loop{'' if loops == 1 else 's'}, spread {r['loop_spread']:.1%}" if loops else ""
        words = paper_class(r["regime"], r["label"], r["cycles"], r["loops"])
        out[claim.name] = (held[claim.name] == 1.0, f"{words}: {r['label']}{shape}; exponent {exponent_words(r)}, "
                           f"K = {r['k01']:.2f}")
    out["fig05 settles"] = (held["fig05 settles"] == 1.0,
                            f"settles by tau = {f.loc[FIGURES['fig05'], 'settling_time']:.0f}")
    return out


def backlash_evidence(backlash: pd.DataFrame) -> dict[str, tuple[bool, str]]:
    """Fig. 8's claims, each (holds, evidence), from the backlash study at Omega = 0.8 (``backlash``: backlash,
    regime, label, amplitude, peak, settling_time)."""
    held = backlash_trend(backlash)
    b = backlash.set_index("backlash")
    small, large = FIG8["backlash"]

    def change(column, unit, fmt):
        return f"{b.loc[small, column]:{fmt}} -> {b.loc[large, column]:{fmt}}{unit} (2b = {small:g} -> {large:g} um)"

    above = b[b.index > large]
    return {
        "fig08 larger peak": (held["fig08 larger peak"], "max u " + change("peak", " um", ".4g")),
        "fig08 larger peak-to-peak": (held["fig08 larger peak-to-peak"],
                                      "max u - min u " + change("amplitude", " um", ".4g")),
        "fig08 longer transient": (held["fig08 longer transient"],
                                   "settling tau " + change("settling_time", "", ".0f")),
        "fig08 chaos": (held["fig08 chaos"], "; ".join(f"{x:g} um: {r['label']}" for x, r in above.iterrows())),
    }


def shift_only(backlash: pd.DataFrame) -> bool:
    """Whether the backlash study is in single-sided impact at every backlash: then a larger backlash only shifts
    the response (the tooth never reaches the back flank), so its peak grows by the change of b and its
    peak-to-peak amplitude and shape stay the same."""
    return bool(len(backlash)) and bool((backlash["contact"] == "single-sided impact").all())


def claims_held(row, grid_suffix: bool = True) -> dict[str, bool]:
    """Per claim of CLAIMS, whether ``row`` (a calibration reading's row, entries ``"<claim> [<probe>]"``, or a
    mapping claim -> 0/1 with ``grid_suffix`` False) holds it."""
    def value(c):
        return row.get(f"{c.name} [{c.probe}]" if grid_suffix else c.name, math.nan)
    return {c.name: bool(value(c) == 1.0) for c in CLAIMS}


def target(df: pd.DataFrame, param: str = "Omega") -> dict:
    """The paper's regime table as a calibration target (:func:`nldyn.calibrate`): ``score`` is the
    fraction of rows agreeing with the paper; also the agreement per paper range and where each boundary
    is found (NaN when it is not)."""
    out = score(df, param)
    result = {"score": out.pop("agreement"), **out}
    for b in boundaries(df, param):
        result[f"boundary {b['paper']:g}"] = b["found"]
    return result


def low_range_share(omegas) -> float:
    """The share of ``omegas`` in the paper's chaotic range 0.01-0.38. With periodic responses there (as
    every reading's exponents say), 1 - this share is the highest agreement possible on that grid."""
    low, high = REGIMES[0][0], REGIMES[0][1]
    return float(np.mean(in_regime(omegas, low, high)))
