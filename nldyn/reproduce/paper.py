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

import numpy as np
import pandas as pd

from ..analysis.regimes import Regime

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
    ``regime`` a :class:`~nldyn.analysis.regimes.Regime` or its value."""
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


RULE = ("chaotic -> chaotic; periodic with all loops coinciding (loops = 1) -> single-cycle; periodic with "
        "9 prominent maxima per response period and loops > 1 -> nine-cycle; another periodic response with n "
        "maxima -> n-cycle; anything else keeps nldyn's label")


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
"""Fig. 8's "larger" needs a relative difference above this: the amplitude is the same to 1e-15 at every
backlash (backlash only shifts the response), and a comparison to the last bit said "larger"."""


def backlash_trend(rows: pd.DataFrame) -> dict:
    """Fig. 8's claims on a backlash study at Omega = 0.8 (``rows``: label, amplitude, settling_time
    (tau from rest onto the periodic orbit), backlash): larger backlash -> larger amplitude and longer
    transient (comparing 2b = 20 and 100 um); too large -> chaotic (some backlash above 100 um chaotic)."""
    r = rows.set_index("backlash")
    small, large = FIG8["backlash"]

    def larger(column: str) -> bool:  # by more than rounding: 12.58744608571031 against ...029 is the same
        a, b = float(r.loc[large, column]), float(r.loc[small, column])
        return bool(a > b + TREND_RTOL * max(abs(a), abs(b)))

    return {
        "larger amplitude at 2b = 100 than 20 um": larger("amplitude"),
        "longer transient at 2b = 100 than 20 um": larger("settling_time"),
        "chaotic at some 2b > 100 um": bool((r.loc[r.index > large, "regime"] == Regime.CHAOTIC.value).any()),
    }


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
