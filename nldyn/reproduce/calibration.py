"""The paper's calibration problem: which reading of what Lin, Liu & Gu (2014) leave unstated reproduces
their regime table best?

The search space (docs/reproduction.md): the eccentricity k, the STE amplitude e1, the inertia I2, the
tool pressure angle alpha_u, the sign of the inertial torque, the input-speed coupling and the radius
convention; every other parameter at Table 1. The mu formula is not searched: the printed arctan makes
the stiffness negative on half the cycle and diverges (a reported check, :func:`mu_check`). The target
is the regime table with its comparison rule (:func:`nldyn.reproduce.paper.target`), scored on a
48-point log grid and a 48-point linear grid of Omega on [0.01, 5]; the best readings are re-scored on
400-point log and linear grids that share only their end points with the search grids.

``nldyn calibrate --model curve-face-gear`` runs :func:`run` and writes the files :func:`save` lists;
the package ships them in ``nldyn/reproduce/data/`` (:func:`load_shipped`), so that ``nldyn reproduce``
re-scores the best few readings instead of searching again.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .._files import MALFORMED, atomic, read_text_own, reason, refuse_link, write_text
from ..calibration import CALIBRATION_NUMERICS, Range, calibrate, fingerprint_digest, non_dominated, score_readings
from ..calibration.api import calibration_fingerprint
from ..calibration.search import Strategy
from ..calibration.space import make_space, round_value
from ..errors import InputError
from ..models import curve_face_gear
from .paper import REGIMES, low_range_share, target

SPACE = {
    "k": Range(1e-4, 0.3, log=True),
    "e1": Range(1.0, 100.0, log=True),
    "I2": Range(0.005, 1.0, log=True),
    "alpha_u": Range(14.5, 25.0),
    "inertia_sign": (1.0, -1.0, 0.0),
    "speed_coupling": (1.0, 0.0),
    "radius_convention": (0.0, 1.0),
}
SEARCH_GRIDS = {"log": np.geomspace(0.01, 5.0, 48), "linear": np.linspace(0.01, 5.0, 48)}
HOLDOUT_GRIDS = {"log 400": np.geomspace(0.01, 5.0, 400), "linear 400": np.linspace(0.01, 5.0, 400)}
PLANES = (("k", "e1"), ("k", "I2"))
"""Sensitivity maps: agreement and boundaries over these parameter planes, the others at the best reading."""
PLANE_POINTS = 12
BUDGET = 500
SEED = 0
HOLDOUT_TOP = 5
RANGE_COLUMNS = [f"agreement {lo:g}-{hi:g}" for lo, hi, *_ in REGIMES]
DATA = Path(__file__).parent / "data"


def gear():
    """The model the calibration starts from: Table 1 with the suggested values of docs/gear_model.md for what
    the paper does not state."""
    return curve_face_gear(preset="table-1")


def fingerprint() -> dict:
    """Every input of the paper's calibration but the budget (the model, space, grids, numerics, seed)."""
    g = gear()
    held = {k: np.asarray(v, dtype=float) for k, v in HOLDOUT_GRIDS.items()}
    return calibration_fingerprint(g, g.params(), "Omega", make_space(g, SPACE, "Omega").describe(), SEARCH_GRIDS,
                                   held, CALIBRATION_NUMERICS, {}, SEED, Strategy(), target)


@dataclass(frozen=True)
class Result:
    """A calibration of the paper's problem as the report uses it (searched now or loaded from files)."""

    readings: pd.DataFrame
    planes: dict[tuple[str, str], pd.DataFrame]
    summary: dict


def run(budget: int = BUDGET, workers=None, scheduler=None, checkpoint=None, resume: bool = False,
        progress: bool = True, plane_points: int = PLANE_POINTS) -> Result:
    """Search the space, then map the sensitivity planes around the best reading (their points journalled
    in the same ``checkpoint``)."""
    g = gear()
    cal = calibrate(g, SPACE, target, SEARCH_GRIDS, param="Omega", budget=budget, holdout=HOLDOUT_GRIDS,
                    holdout_top=HOLDOUT_TOP, workers=workers, scheduler=scheduler, checkpoint=checkpoint,
                    resume=resume, seed=SEED, progress=progress)
    planes = {}
    for x, y in PLANES:
        readings = plane_readings(cal.best, x, y, plane_points)
        frame, _ = score_readings(g, readings, target, SEARCH_GRIDS, param="Omega", workers=workers,
                                  scheduler=scheduler, checkpoint=checkpoint, resume=checkpoint is not None,
                                  progress=progress, desc=f"sensitivity {x} x {y}")
        planes[(x, y)] = frame
    meta = ("budget", "seed", "where", "evaluated", "wall_time_s", "points_computed", "points_from_checkpoint",
            "nldyn_version")
    summary = {"fingerprint": fingerprint_digest(fingerprint()), "best": cal.best, "best_reading": cal.best_reading,
               "search_score": cal.search_score, "holdout_score": cal.holdout_score, "holdout": cal.holdout,
               "overfit": cal.overfit, "overfit_margin": cal.overfit_margin, **{k: cal.meta[k] for k in meta}}
    return Result(cal.to_frame(), planes, summary)


def plane_readings(best: dict, x: str, y: str, n: int) -> list[dict]:
    """Readings over the plane (x, y): ``n`` evenly spaced values of each on the space's ranges (log ranges in
    log), plus the best reading's own value of each, so that the map contains the best reading; the other
    quantities at ``best``."""
    ranges = dict(make_space(gear(), SPACE, "Omega").ranges)

    def axis(name):
        return sorted({round_value(ranges[name].decode(u)) for u in np.linspace(0, 1, n)} | {best[name]})

    return [{**best, x: a, y: b} for b in axis(y) for a in axis(x)]


def save(result: Result, folder: Path) -> list[Path]:
    """Write ``calibration_readings.csv``, ``calibration_plane_<x>_<y>.csv`` and ``calibration.json`` (each
    atomically, never through a link)."""
    folder.mkdir(parents=True, exist_ok=True)
    frames = {"calibration_readings.csv": result.readings,
              **{f"calibration_plane_{x}_{y}.csv": frame for (x, y), frame in result.planes.items()}}
    paths = []
    for name, frame in frames.items():
        paths.append(folder / name)
        with atomic(paths[-1]) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.10g")
    paths.append(folder / "calibration.json")
    write_text(paths[-1], json.dumps(result.summary, indent=1, default=float))
    return paths


def load(folder: Path = DATA) -> Result:
    """A calibration written by :func:`save` (by default the one shipped with the package); a missing or damaged
    file is an InputError naming it."""
    name = "calibration.json"
    try:
        summary = json.loads(read_text_own(folder / name, "calibration"))
        if not isinstance(summary, dict):
            raise TypeError("it is not a JSON object")
        name = "calibration_readings.csv"
        readings = pd.read_csv(refuse_link(folder / name, "calibration"))
        planes = {}
        for x, y in PLANES:
            name = f"calibration_plane_{x}_{y}.csv"
            planes[x, y] = pd.read_csv(refuse_link(folder / name, "calibration"))
    except InputError:
        raise
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError, *MALFORMED) as exc:
        raise InputError(f"the calibration file {str(folder / name)!r} is missing or damaged ({reason(exc)}); "
                         "run nldyn reproduce --recalibrate to make it again") from None
    return Result(readings, planes, summary)


def is_current(summary: dict) -> bool:
    """Whether a stored calibration was made with today's model, space, grids and numerics."""
    return summary.get("fingerprint") == fingerprint_digest(fingerprint())


def top_readings(readings: pd.DataFrame, n: int) -> pd.DataFrame:
    """The ``n`` best readings by held-out score (then search score)."""
    held = readings[readings["holdout score"].notna()] if "holdout score" in readings else readings.iloc[:0]
    pool = held if len(held) else readings
    key = ["holdout score", "score"] if len(held) else ["score"]
    return pool.sort_values(key + ["reading"], ascending=[False] * len(key) + [True], kind="stable").head(n)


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
    scored = range_scores(readings[readings["status"] == "ok"], SEARCH_GRIDS)
    return non_dominated(scored.sort_values("score", ascending=False, kind="stable"), RANGE_COLUMNS)


def ceilings(grids: dict) -> dict[str, float]:
    """Per grid, the highest agreement possible while the range 0.01-0.38 stays periodic."""
    return {name: 1.0 - low_range_share(v) for name, v in grids.items()}


def ceiling_table() -> pd.DataFrame:
    """Per grid: its size, the share of 0.01-0.38 and the highest agreement possible with that range periodic."""
    grids = {**SEARCH_GRIDS, **HOLDOUT_GRIDS}
    return pd.DataFrame([{"grid": g, "points": len(v), "share of 0.01-0.38": 1 - c,
                          "highest agreement with 0.01-0.38 periodic": c}
                         for (g, v), c in zip(grids.items(), ceilings(grids).values())])


def _describe(row) -> str:
    return ", ".join(f"{k} = {row[k]:.4g}" for k in SPACE)


def summary_table(top: pd.DataFrame, rescored: pd.DataFrame, grids: dict, quick: bool) -> pd.DataFrame:
    """The best stored readings with their search score, stored held-out score and this run's re-score on
    ``grids`` (per grid, per paper range, boundary 3); ``same as stored`` compares the re-score with the
    stored held-out score to the bit (not applicable with ``quick``, which re-scores on the search grids)."""
    rows = []
    for (_, t), (_, r) in zip(top.iterrows(), rescored.iterrows()):
        row = {"reading": int(t["reading"]), "values": _describe(t), "search score": t["score"],
               "stored held-out score": t.get("holdout score", np.nan), "re-scored": r["score"]}
        row.update({f"agreement [{g}]": r[f"score [{g}]"] for g in grids})
        row.update({c: np.mean([r[f"{c} [{g}]"] for g in grids]) for c in RANGE_COLUMNS})
        row.update({f"boundary 3 [{g}]": r[f"boundary 3 [{g}]"] for g in grids})
        row["same as stored"] = "n/a (quick)" if quick else bool(r["score"] == t.get("holdout score", np.nan))
        row["labels"] = r["labels"]
        rows.append(row)
    return pd.DataFrame(rows)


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
    """A sensitivity map's frame with the columns to draw (means over the search grids), their names and
    titles: the agreement overall and per paper range, and where the boundaries 0.38 and 3 are found."""
    bounds = {f"boundary {b}": f"boundary {b}" for b in ("0.38", "3")}
    entries = {"agreement": "score", **{c: c for c in RANGE_COLUMNS}, **bounds}
    titles = (["agreement, overall"] + [f"agreement, Omega {c.split()[-1]} ({_range_label(c)})" for c in RANGE_COLUMNS]
              + [f"Omega of {b} (white: not found)" for b in bounds])
    return grid_means(frame, entries, SEARCH_GRIDS), list(entries), titles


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
    for name, reading in (("table-1 preset", {}), ("best reading", best)):
        for omega in (1.0, 5.0):
            d = derived(g.params(Omega=omega, **reading))
            k = g.params(**reading)["k"]
            rows.append({"reading": name, "Omega": omega, "k": k,
                         "pitch radius r(theta1) / mean": f"{(1 - k) / (1 - k * k):.5f} .. {(1 + k) / (1 - k * k):.5f}",
                         "kappa min": d["kappa_min"], "kappa max": d["kappa_max_sampled"],
                         "force min [um]": d["force_min"], "force mean [um]": d["force_mean"],
                         "force max [um]": d["force_max"]})
    return pd.DataFrame(rows)
