"""The tables of the stored calibration in the report: scores per range and grid, ceilings, the claims each reading
keeps, signs, the Pareto front, trade-offs, the planes and the physical quantities of the best reading."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..calibration import (
    non_dominated,
    score_readings,
)
from .calibration import HOLDOUT_GRIDS, RANGE_COLUMNS, SPACE, TABLE_GRIDS, gear, pareto_front
from .paper import (
    CLAIMS,
    REGIMES,
    RULE_SHORT,
    claim_evidence,
    claims_held,
    low_range_share,
    target,
)


def rescore(readings: list[dict], grids: dict, workers=None, progress: bool = True) -> tuple[pd.DataFrame, list]:
    """Score given readings on given grids (the report's check of the stored scores)."""
    return score_readings(gear(), readings, target, grids, param="Omega", workers=workers, progress=progress,
                          desc=f"re-score {len(readings)} calibrated readings")


def grid_means(frame: pd.DataFrame, entries: dict[str, str], grids) -> pd.DataFrame:
    """``frame`` with a column per ``entries`` item (new name -> target entry): the entry's mean over ``grids``
    (names; NaN values, e.g. a boundary not found on one grid, are left out of the mean)."""
    out = frame.copy()
    for name, entry in entries.items():
        out[name] = frame[[f"{entry} [{g}]" for g in grids]].mean(axis=1)
    return out


def range_scores(frame: pd.DataFrame, grids) -> pd.DataFrame:
    """Per paper range, the mean agreement over ``grids`` (names), as columns RANGE_COLUMNS."""
    return grid_means(frame, {c: c for c in RANGE_COLUMNS}, grids)


def tradeoffs(readings: pd.DataFrame) -> pd.DataFrame:
    """The non-dominated readings over the four paper ranges (mean agreement over the search grids)."""
    scored = range_scores(readings[readings["status"] == "ok"], TABLE_GRIDS)
    return non_dominated(scored.sort_values("score", ascending=False, kind="stable"), RANGE_COLUMNS)


def ceilings(grids: dict) -> dict[str, float]:
    """Per Omega grid, the highest agreement possible while the range 0.01-0.38 stays periodic."""
    return {name: 1.0 - low_range_share(v) for name, v in grids.items()}


def ceiling_table() -> pd.DataFrame:
    """Per grid: its size, the share of 0.01-0.38 and the highest agreement possible with that range periodic."""
    grids = {**TABLE_GRIDS, **HOLDOUT_GRIDS}
    return pd.DataFrame([{"grid": g, "points": len(v), "share of 0.01-0.38": 1 - c,
                          "highest agreement with 0.01-0.38 periodic": c}
                         for (g, v), c in zip(grids.items(), ceilings(grids).values())])


def _describe(row) -> str:
    return ", ".join(f"{k} = {row[k]:.4g}" for k in SPACE)


def summary_table(named: pd.DataFrame, rescored: pd.DataFrame, grids: dict, quick: bool) -> pd.DataFrame:
    """The named readings with their search scores, stored held-out agreement and this run's re-score on the
    Omega ``grids`` (per grid, per paper range, boundary 3); ``same as stored`` compares the re-score with the
    stored held-out agreement (a share of 400-point grids, so equal labels give it to the rounding of the mean,
    1e-12; not applicable with ``quick``, which re-scores on the search grids)."""
    rows = []
    for (_, t), (_, r) in zip(named.iterrows(), rescored.iterrows()):
        table = float(np.mean([r[f"score [{g}]"] for g in grids]))
        row = {"role": t["role"], "search": t["set"], "reading": int(t["reading"]), "values": _describe(t),
               "search score": t["score"], "table agreement (search)": t["table agreement"],
               "claims held": f"{int(t['claims held'])} of {len(CLAIMS)}",
               "stored held-out agreement": t.get("holdout score", np.nan), "re-scored agreement": table}
        row.update({f"agreement [{g}]": r[f"score [{g}]"] for g in grids})
        row.update({c: np.mean([r[f"{c} [{g}]"] for g in grids]) for c in RANGE_COLUMNS})
        row.update({f"boundary 3 [{g}]": r[f"boundary 3 [{g}]"] for g in grids})
        row["same as stored"] = "n/a (quick)" if quick else bool(abs(table - t.get("holdout score", np.nan)) <= 1e-12)
        rows.append(row)
    return pd.DataFrame(rows)


def readings_evidence(frames: list[dict]) -> list[dict[str, tuple[bool, str]]]:
    """Per reading, every claim's (holds, evidence), read from its probe frames (``frames``, as :func:`rescore`
    gives them)."""
    return [claim_evidence(fr["figures"], fr["fig8"]) for fr in frames]


def claims_table(named: pd.DataFrame, evidence: list[dict], agreement: pd.DataFrame) -> pd.DataFrame:
    """Every claim of the paper (rows) for each named reading (columns by role): "holds" or "does not hold" and
    its evidence (``evidence``: :func:`readings_evidence` of the readings); the first row is the table agreement on
    the held-out (or, quick, search) grids (``agreement``: summary_table's rows)."""
    rows = [{"claim": "Omega ranges", "figure": "Sec. 4", "the paper says": "chaotic 0.01-0.38, nine-cycle 0.38-3, "
             "single-cycle 3-5", "rule": RULE_SHORT,
             **{role: f"agreement {a:.1%}" for role, a in zip(named["role"], agreement["re-scored agreement"])}}]
    for c in CLAIMS:
        rows.append({"claim": c.name, "figure": c.figure, "the paper says": c.says, "rule": c.rule,
                     **{role: f"{'holds' if ev[c.name][0] else 'does not hold'}: {ev[c.name][1]}"
                        for role, ev in zip(named["role"], evidence)}})
    return pd.DataFrame(rows)


def given_up(named: pd.DataFrame, evidence: list[dict]) -> dict[str, list[str]]:
    """Per named reading (by role), the claims it does not hold (``evidence``: :func:`readings_evidence`)."""
    return {role: [c.name for c in CLAIMS if not ev[c.name][0]] for role, ev in zip(named["role"], evidence)}


SIGN_WORDS = {1.0: "as printed", -1.0: "kinematic", 0.0: "omitted"}


def sign_table(readings: pd.DataFrame) -> pd.DataFrame:
    """Per search and sign of the inertial torque I2 beta2 (eq. 5): how many readings, and the one holding the most
    claims, then with the best table agreement (search grids): what keeping the inertial excitation costs."""
    rows = []
    ok = readings[readings["status"] == "ok"]
    for (which, sign), group in ok.groupby(["set", "inertia_sign"], sort=False):
        best = group.sort_values(["claims held", "table agreement"], ascending=False, kind="stable").iloc[0]
        rows.append({"search": which, "I2 beta2": SIGN_WORDS.get(float(sign), f"{sign:g}"), "readings": len(group),
                     "best": _describe(best), "claims held": int(best["claims held"]),
                     "table agreement (search)": best["table agreement"]})
    return pd.DataFrame(rows).sort_values(["search", "claims held", "table agreement (search)"],
                                          ascending=[False, False, False], kind="stable").reset_index(drop=True)


def front_table(readings: pd.DataFrame) -> pd.DataFrame:
    """The Pareto front over the table agreement (search grids) and the claims held, with held-out agreement where
    scored and the claims each reading holds."""
    front = pareto_front(readings)
    return pd.DataFrame({
        "search": front["set"], "reading": front["reading"].astype(int),
        "values": [_describe(r) for _, r in front.iterrows()], "table agreement (search)": front["table agreement"],
        "held-out agreement": front.get("holdout score", np.nan), "claims held": front["claims held"].astype(int),
        "holds": [", ".join(n for n, ok in claims_held(r).items() if ok) for r in front.to_dict("records")],
    }).reset_index(drop=True)


def tradeoff_table(readings: pd.DataFrame) -> pd.DataFrame:
    """:func:`tradeoffs` with the reading's values in one column, per-range agreement and boundary 3."""
    front = tradeoffs(readings)
    out = pd.DataFrame({"reading": front["reading"].astype(int), "values": [_describe(r) for _, r in front.iterrows()],
                        "score": front["score"]})
    for c in RANGE_COLUMNS:
        out[c] = front[c]
    out["boundary 3 [log]"] = front["boundary 3 [log]"]
    out["boundary 3 [linear]"] = front["boundary 3 [linear]"]
    return out.reset_index(drop=True)


def plane_columns(frame: pd.DataFrame) -> tuple[pd.DataFrame, list[str], list[str]]:
    """A sensitivity map's frame with the columns to draw (means over the table's search grids), their names and
    titles: the agreement overall and per paper range, where the boundaries 0.38 and 3 are found, and the share
    of the figure claims held."""
    bounds = {f"boundary {b}": f"boundary {b}" for b in ("0.38", "3")}
    entries = {"agreement": "score", **{c: c for c in RANGE_COLUMNS}, **bounds}
    titles = (["agreement, overall"] + [f"agreement, Omega {c.split()[-1]} ({_range_label(c)})" for c in RANGE_COLUMNS]
              + [f"Omega of {b} (white: not found)" for b in bounds])
    drawn = grid_means(frame, entries, TABLE_GRIDS).assign(**{"claims held": frame["claims held"] / len(CLAIMS)})
    return drawn, [*entries, "claims held"], [*titles, f"share of the paper's {len(CLAIMS)} figure claims held"]


def _range_label(column: str) -> str:
    lo = float(column.split()[-1].split("-")[0])
    return next(label for low, _, label, *_ in REGIMES if low == lo)


def physical_table(best: dict) -> pd.DataFrame:
    """What a reading means physically, next to the table-1 preset: the pitch-radius variation, the mesh
    stiffness variation, and the mesh force (the right-hand side of eq. 18, in um of static deflection)
    over one shaft half-turn at Omega = 1 and 5, against its mean T2 term."""
    from ..models.curve_face_gear import derived

    g = gear()
    rows = []
    for name, reading in (("table-1 preset", {}), ("preset 'paper'", best)):
        for omega in (1.0, 5.0):
            d = derived(g.params(Omega=omega, **reading))
            k = g.params(**reading)["k"]
            rows.append({"reading": name, "Omega": omega, "k": k,
                         "pitch radius r(theta1) / mean": f"{(1 - k) / (1 - k * k):.5f} .. {(1 + k) / (1 - k * k):.5f}",
                         "kappa min": d["kappa_min"], "kappa max": d["kappa_max_sampled"],
                         "force min [um]": d["force_min"], "force mean [um]": d["force_mean"],
                         "force max [um]": d["force_max"]})
    return pd.DataFrame(rows)
