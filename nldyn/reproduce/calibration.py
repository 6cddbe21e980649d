"""The paper's calibration problem: which reading of what Lin, Liu & Gu (2014) leave unstated reproduces
their regime table best?

The search space (docs/reproduction.md): the eccentricity k, the STE amplitude e1, the inertia I2, the
tool pressure angle alpha_u, the sign of the inertial torque, the input-speed coupling and the radius
convention; every other parameter at Table 1. The mu formula is not searched: the printed arctan makes
the stiffness negative on half the cycle and diverges (a reported check). A reading is scored on every
claim of the paper (``nldyn.reproduce.paper.CLAIMS``): the regime table with its comparison rule
(:func:`nldyn.reproduce.paper.target`) on a 48-point log grid and a 48-point linear grid of Omega on
[0.01, 5], Figs. 4-7 from rest at their Omega (:func:`~nldyn.reproduce.paper.figure_target`) and Fig. 8's
backlash study at Omega = 0.8 (:func:`~nldyn.reproduce.paper.backlash_target`); its score is the mean of the
four. The best readings are re-scored on 400-point log and linear grids that share only their end points
with the search grids.

Three readings are reported (:func:`run`): the *preset*, the reading that holds Figs. 5-7 (and as much of
Fig. 8 as any reading does) with the highest held-out table agreement; the best reading of the whole space;
and the best *plausible* reading, found by a second search with Table 1's inertia read as 0.083 kg m^2 and
an eccentricity k >= PLAUSIBLE_K_MIN. Every reading is kept, with its Pareto front over the table agreement
and the number of claims held.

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
from ..calibration import (
    CALIBRATION_NUMERICS,
    Probe,
    Range,
    calibrate,
    compact_study,
    fingerprint_digest,
    non_dominated,
    score_readings,
)
from ..calibration.api import calibration_fingerprint, is_overfit
from ..calibration.search import Strategy
from ..calibration.space import make_space, round_value
from ..errors import InputError
from ..models import curve_face_gear
from .paper import (
    CLAIMS,
    FIG8,
    FIG8_BACKLASH,
    FIGS_5_TO_7,
    FIGURES,
    REGIMES,
    backlash_target,
    claims_held,
    figure_target,
    target,
)

SPACE = {
    "k": Range(1e-4, 0.3, log=True),
    "e1": Range(1.0, 100.0, log=True),
    "I2": Range(0.005, 1.0, log=True),
    "alpha_u": Range(14.5, 25.0),
    "inertia_sign": (1.0, -1.0, 0.0),
    "speed_coupling": (1.0, 0.0),
    "radius_convention": (0.0, 1.0),
}
TABLE_GRIDS = {"log": np.geomspace(0.01, 5.0, 48), "linear": np.linspace(0.01, 5.0, 48)}
"""The search grids of Omega on which the regime table is scored."""
SEARCH_GRIDS = {
    **TABLE_GRIDS,
    "figures": Probe("Omega", tuple(FIGURES.values()), analyse=compact_study, target=figure_target),
    "fig8": Probe("backlash", FIG8_BACKLASH, params={"Omega": FIG8["omega"]}, analyse=compact_study,
                  target=backlash_target),
}
"""Every grid a reading is scored on: the table's two Omega grids and the probes of Figs. 4-7 and Fig. 8."""
PROBES = {k: v for k, v in SEARCH_GRIDS.items() if isinstance(v, Probe)}
HOLDOUT_GRIDS = {"log 400": np.geomspace(0.01, 5.0, 400), "linear 400": np.linspace(0.01, 5.0, 400)}
PLANES = (("k", "e1"), ("k", "I2"))
"""Sensitivity maps: agreement and boundaries over these parameter planes, the others at the preset."""
PLANE_POINTS = 8
BUDGET = 500
SEED = 0
HOLDOUT_TOP = 5
PLAUSIBLE_I2 = 0.083
"""Table 1 prints I2 = 0.83 kg m^2: a radius of gyration of 223 mm for the 16.73 kg gear, three times its pitch
radius R = 71 mm, which no body of that size can have (a radius of gyration is at most the largest radius).
0.083 kg m^2 gives 70 mm, a rim-heavy gear of that size: the plausible reading takes it as the misprinted value."""
PLAUSIBLE_K_MIN = 0.05
"""The smallest eccentricity of a visibly non-circular pitch curve: the pitch radius varies by +-k about its
mean, so at k = 0.05 the largest and the smallest radius differ by 10 %, five line widths on a gear drawn 3
inches wide; at the best reading's k = 0.0002 the curve is a circle to 0.02 %, and the inertial excitation of
eq. (5), proportional to k, is gone."""
PLAUSIBLE_K_MAX = 0.12
"""The largest eccentricity that keeps the pressure angle alpha_m positive on both flanks over the whole cycle for
every alpha_u of the space (at k = 0.12 and alpha_u = 14.5 deg, alpha_m >= 0.9 deg; at alpha_u = 20 deg it turns
negative from k = 0.18 on): a flank with a negative pressure angle cannot be cut."""
PLAUSIBLE_SPACE = {**{k: v for k, v in SPACE.items() if k != "I2"},
                   "k": Range(PLAUSIBLE_K_MIN, PLAUSIBLE_K_MAX, log=True)}
PLAUSIBLE_BUDGET = 120
PRESET_CANDIDATES = 3
"""The preset is chosen on the held-out grids among this many readings that hold the preset's claims."""
FRONT_HELDOUT = 8
"""At most this many readings of the Pareto front are also scored on the held-out grids."""
RANGE_COLUMNS = [f"agreement {lo:g}-{hi:g}" for lo, hi, *_ in REGIMES]
DATA = Path(__file__).parent / "data"


def gear():
    """The model the calibration starts from: Table 1 with the suggested values of docs/gear_model.md for what
    the paper does not state."""
    return curve_face_gear(preset="table-1")


def fingerprint() -> dict:
    """Every input of the paper's calibration but the budget (the model, spaces, grids, probes, numerics, seed)."""
    g = gear()
    held = {k: np.asarray(v, dtype=float) for k, v in HOLDOUT_GRIDS.items()}
    main = calibration_fingerprint(g, g.params(), "Omega", make_space(g, SPACE, "Omega").describe(), SEARCH_GRIDS,
                                   held, CALIBRATION_NUMERICS, {}, SEED, Strategy(), target)
    plausible = calibration_fingerprint(g, g.params(I2=PLAUSIBLE_I2), "Omega",
                                        make_space(g, PLAUSIBLE_SPACE, "Omega").describe(), SEARCH_GRIDS, held,
                                        CALIBRATION_NUMERICS, {}, SEED, Strategy(), target)
    return {"search": main, "plausible": plausible, "claims": [(c.name, c.probe) for c in CLAIMS],
            "preset": {"holds": FIGS_5_TO_7, "candidates": PRESET_CANDIDATES, "plane_points": PLANE_POINTS}}


@dataclass(frozen=True)
class Result:
    """A calibration of the paper's problem as the report uses it (searched now or loaded from files)."""

    readings: pd.DataFrame
    planes: dict[tuple[str, str], pd.DataFrame]
    summary: dict


def run(budget: int = BUDGET, workers=None, scheduler=None, checkpoint=None, resume: bool = False,
        progress: bool = True, plane_points: int = PLANE_POINTS, plausible_budget: int = PLAUSIBLE_BUDGET) -> Result:
    """Search the whole space and the plausible one, choose the preset, score the Pareto front on the held-out
    grids, then map the sensitivity planes around the preset (each stage journalled in its own subfolder of
    ``checkpoint``)."""
    g = gear()

    def stage(name):
        folder = None if checkpoint is None else Path(checkpoint) / name
        return {"checkpoint": folder, "resume": folder is not None and (resume or folder.exists())}

    common = {"holdout": HOLDOUT_GRIDS, "holdout_top": HOLDOUT_TOP, "workers": workers, "scheduler": scheduler,
              "seed": SEED, "progress": progress}
    cal = calibrate(g, SPACE, target, SEARCH_GRIDS, param="Omega", budget=budget, **common, **stage("search"))
    plaus = calibrate(g, PLAUSIBLE_SPACE, target, SEARCH_GRIDS, param="Omega", params={"I2": PLAUSIBLE_I2},
                      budget=plausible_budget, **common, **stage("plausible"))
    readings = pd.concat([with_claims(cal.to_frame().assign(set="whole space")),
                          with_claims(plaus.to_frame().assign(set="plausible", I2=PLAUSIBLE_I2))], ignore_index=True)
    tier, candidates = preset_candidates(readings)
    front = pareto_front(readings)
    extra = pd.concat([candidates, front.head(FRONT_HELDOUT)]).drop_duplicates(["set", "reading"])
    extra = extra[extra["holdout score"].isna()] if "holdout score" in extra else extra
    if len(extra):
        held, _ = score_readings(g, [{k: float(r[k]) for k in SPACE} for _, r in extra.iterrows()], target,
                                 HOLDOUT_GRIDS, param="Omega", workers=workers, scheduler=scheduler,
                                 progress=progress, desc=f"held-out grids ({len(extra)} more readings)",
                                 **stage("holdout"))
        for (i, _), (_, h) in zip(extra.iterrows(), held.iterrows()):
            readings.loc[i, "holdout score"] = h["score"]
            for col in h.index:
                if " [" in col:
                    readings.loc[i, col.replace(" [", " [holdout ", 1)] = h[col]
    preset = choose_preset(readings, candidates)
    plausible = readings.loc[(readings["set"] == "plausible") & (readings["reading"] == plaus.best_reading)].iloc[0]
    whole = readings.loc[(readings["set"] == "whole space") & (readings["reading"] == cal.best_reading)].iloc[0]
    planes = {}
    for x, y in PLANES:
        frame, _ = score_readings(g, plane_readings(values_of(preset), x, y, plane_points), target, SEARCH_GRIDS,
                                  param="Omega", workers=workers, scheduler=scheduler, progress=progress,
                                  desc=f"sensitivity {x} x {y}", **stage(f"plane_{x}_{y}"))
        planes[(x, y)] = with_claims(frame)
    meta = ("budget", "seed", "where", "evaluated", "wall_time_s", "points_computed", "points_from_checkpoint",
            "nldyn_version")
    summary = {"fingerprint": fingerprint_digest(fingerprint()), "best": values_of(preset),
               "best_reading": int(preset["reading"]), "best_set": preset["set"], "preset_tier": tier,
               "search_score": float(preset["score"]), "search_table_agreement": float(preset["table agreement"]),
               "holdout_score": float(preset["holdout score"]),
               "holdout": {k: float(preset[f"score [holdout {k}]"]) for k in HOLDOUT_GRIDS},
               "whole_space": {"reading": int(whole["reading"]), "values": values_of(whole)},
               "plausible": {"reading": int(plausible["reading"]), "values": values_of(plausible)},
               "overfit": is_overfit(preset, SEARCH_GRIDS, float(preset["holdout score"]), cal.overfit_margin),
               "overfit_margin": cal.overfit_margin, **{k: cal.meta[k] for k in meta},
               "plausible_wall_time_s": plaus.meta["wall_time_s"], "plausible_budget": plausible_budget}
    return Result(readings, planes, summary)


def values_of(row) -> dict:
    """A reading's values of the whole space (the plausible search's I2 included)."""
    return {k: float(row[k]) for k in SPACE}


def with_claims(frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` (readings scored on SEARCH_GRIDS) with ``table agreement`` (the mean over the table's grids) and
    ``claims held`` (how many of CLAIMS hold)."""
    out = frame.copy()
    out["table agreement"] = out[[f"score [{g}]" for g in TABLE_GRIDS]].mean(axis=1)
    out["claims held"] = [sum(claims_held(r).values()) if r.get("status") == "ok" else np.nan
                          for r in out.to_dict("records")]
    return out


def holds(row, names) -> bool:
    """Whether ``row`` holds every claim named in ``names``."""
    held = claims_held(row)
    return all(held[n] for n in names)


PRESET_TIERS = (
    ("Figs. 5-7, a larger amplitude (either reading) and chaos at large backlash",
     lambda r: holds(r, FIGS_5_TO_7 + ("fig08 chaos",))
     and (holds(r, ("fig08 larger peak",)) or holds(r, ("fig08 larger peak-to-peak",)))),
    ("Figs. 5-7", lambda r: holds(r, FIGS_5_TO_7)),
    ("the most of Figs. 5-7", lambda r: True),
)
"""What the preset must hold, strictest first: the first tier that some reading meets is used."""


def preset_candidates(readings: pd.DataFrame) -> tuple[str, pd.DataFrame]:
    """The strictest PRESET_TIERS tier some reading meets, and its PRESET_CANDIDATES best readings by search table
    agreement (for the last tier: by the number of Figs. 5-7 held, then table agreement)."""
    ok = readings[readings["status"] == "ok"]
    for name, rule in PRESET_TIERS:
        met = ok[[bool(rule(r)) for r in ok.to_dict("records")]]
        if len(met):
            figs = [sum(claims_held(r)[n] for n in FIGS_5_TO_7) for r in met.to_dict("records")]
            met = met.assign(_figs=figs).sort_values(["_figs", "table agreement", "score"], ascending=False,
                                                     kind="stable")
            return name, met.drop(columns="_figs").head(PRESET_CANDIDATES)
    raise InputError("no reading of the calibration could be evaluated")


def choose_preset(readings: pd.DataFrame, candidates: pd.DataFrame) -> pd.Series:
    """The candidate with the highest held-out table agreement (then search score)."""
    rows = readings.loc[candidates.index]
    key = rows["holdout score"].fillna(-np.inf)
    return rows.loc[(key + 1e-9 * rows["score"].fillna(0)).idxmax()]


def pareto_front(readings: pd.DataFrame) -> pd.DataFrame:
    """The readings no other beats on both the table agreement and the number of claims held, by table agreement."""
    ok = readings[readings["status"] == "ok"].sort_values("table agreement", ascending=False, kind="stable")
    return non_dominated(ok, ["table agreement", "claims held"])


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


ROLES = ("preset 'paper'", "best of the whole space", "best plausible")
"""The readings the report shows side by side (:func:`named_readings`)."""


def named_readings(result: Result) -> pd.DataFrame:
    """The preset, the best reading of the whole space and the best plausible reading (rows of the stored
    readings, in ROLES order, with a column ``role``)."""
    s, r = result.summary, result.readings
    keys = ((s.get("best_set", "whole space"), s["best_reading"]), ("whole space", s["whole_space"]["reading"]),
            ("plausible", s["plausible"]["reading"]))
    rows = [r[(r["set"] == which) & (r["reading"] == n)].iloc[0] for which, n in keys]
    return pd.DataFrame(rows).assign(role=list(ROLES)).reset_index(drop=True)


