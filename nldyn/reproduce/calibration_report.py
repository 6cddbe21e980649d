"""The report's section on the calibration of what the paper leaves unstated."""

from __future__ import annotations

import math

from ..calibration.space import make_space
from ..models.curve_face_gear import PRESETS
from . import calibration as cal
from .report import Report


def _pct(x: float) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.1%}"


def calibration_section(rep: Report, tables: dict, figures: dict, calib: dict) -> None:
    """The report's calibration section: how the search was made, its best reading, and the details."""
    stored, best_row = calib["stored"], tables["calibration_best"].iloc[0]
    s = stored.summary
    best = s["best"]
    values = ", ".join(f"{k} = {v:g}" for k, v in best.items())
    rep.heading("Calibration of what the paper leaves unstated")
    source = ("searched in this run (--recalibrate)" if calib.get("recalibrated") else
              "the search stored with the package (nldyn/reproduce/data, written by nldyn calibrate --model "
              "curve-face-gear)")
    reuse = (f" (a resumed run: {s['points_computed']} points computed, {s['points_from_checkpoint']} taken from its "
             "checkpoint; the search from scratch takes about 15 minutes on 2 cores, docs/performance.md)"
             if s.get("points_from_checkpoint") else "")
    current = ("made with today's model, space, grids and numerics (fingerprint matches)" if calib["current"] else
               "STALE: made with other inputs than today's (fingerprint differs); rerun with --recalibrate")
    rep.text(f"Search space: {'; '.join(make_space(cal.gear(), cal.SPACE, 'Omega').describe())}; every other "
             f"quantity at Table 1. Each reading is scored on 48 log-spaced plus 48 linearly spaced Omega values on "
             f"[0.01, 5] (fixed initial condition; the score is the mean of the two grids' agreement); the search "
             f"scored its {cal.HOLDOUT_TOP} best on 400-point log and linear grids that share only their end points "
             f"with the search grids, and this run re-scores the best {len(tables['calibration_best'])}. "
             f"{s['evaluated']} readings, budget {s['budget']}, seed {s['seed']}, {s['wall_time_s'] / 60:.1f} min on "
             f"{s['where']}{reuse}. Source: {source}; {current}.")
    gap, margin = s["search_score"] - s["holdout_score"], s.get("overfit_margin", 0.10)
    verdict = (f"OVERFIT: the held-out agreement is {gap:.3f} below the search score (more than {margin:.2f})"
               if s["overfit"] else
               f"no overfitting (the held-out agreement is within {margin:.2f} of the search score)")
    readings = stored.readings
    has_holdout = "holdout score" in readings
    tied = readings[readings["holdout score"] == s["holdout_score"]] if has_holdout else readings.iloc[:0]
    spread = ", ".join(f"{k} {tied[k].min():.4g}-{tied[k].max():.4g}" for k in best if tied[k].nunique() > 1)
    preset = PRESETS["paper"]
    same = all(math.isclose(preset.get(k, math.nan), v, rel_tol=0, abs_tol=0) for k, v in best.items())
    rep.bullets([
        f"Best held-out reading (reading {s['best_reading']}): {values}. The preset 'paper' is "
        + ("this reading." if same else "NOT this reading (the stored calibration is newer than the preset)."),
        f"Search score {_pct(s['search_score'])}; held-out {_pct(s['holdout_score'])} "
        f"({', '.join(f'{g} {_pct(v)}' for g, v in s['holdout'].items())}): {verdict}.",
        (f"{len(tied)} readings tie on this held-out score; they differ in {spread}: the data do not pin those "
         "values closer." if spread else "No other held-out reading ties with it."),
        "Ceiling while 0.01-0.38 stays periodic (as every exponent there says): "
        + ", ".join(f"{r['grid']} {_pct(r['highest agreement with 0.01-0.38 periodic'])}"
                    for _, r in tables["calibration_ceilings"].iterrows()) + ".",
        "Boundary 3 (nine-cycle | single-cycle) under the best reading: "
        + ", ".join(f"{g} grid {best_row[f'boundary 3 [{g}]']:.3g}" for g in calib["grids"]) + ".",
    ])
    _detail(rep, tables, figures, calib)


def _detail(rep: Report, tables: dict, figures: dict, calib: dict) -> None:
    """The re-scored readings, the trade-offs, the physics, the mu check, ceilings and sensitivity maps."""
    rep.heading("The best readings, re-scored in this run", 3)
    rep.text("Each re-scored on " + ("the search grids (--quick)" if calib["quick"] else "the held-out grids")
             + "; 'same as stored' compares the re-score with the stored held-out score "
             "to the bit.")
    rep.table(tables["calibration_best"], "calibration_best.csv")
    rep.heading("Trade-offs between the paper's ranges", 3)
    rep.text("The readings that no other reading beats on all four ranges at once (agreement per range, mean of the "
             "two search grids), best overall first: a reading that wins one range loses another.")
    rep.table(tables["calibration_tradeoffs"].head(15), "calibration_tradeoffs.csv")
    rep.heading("What the best reading means physically", 3)
    phys = tables["calibration_physical"]
    rep.text("The inertial torque I2 beta2 grows as k I2 Omega^2 (beta2 is proportional to k omega1^2 for small k, "
             "and omega1 = Omega omega0 / z1). Under the table-1 preset (k = 0.1, I2 = 0.83) it swamps the load "
             "torque at every Omega of the paper; the sensitivity map over k x I2 shows the nine-cycle range "
             "0.96-3 only along a ridge of small k I2. The mesh force (right-hand side of eq. 18, in um of static "
             "deflection) over one shaft half-turn:")
    rep.table(phys, "calibration_physical.csv")
    mu = tables["calibration_mu_check"].iloc[0]
    rep.heading("The mu formula: a check, not a search dimension", 3)
    rep.text(f"The best reading with the printed mu = arctan(r / r') instead of atan2: labels {mu['labels']} "
             f"(agreement {_pct(mu['score'])}). The printed formula jumps by pi where r' changes sign, cos alpha_m "
             "turns negative on half the cycle, the mesh stiffness with it, and the response runs away.")
    rep.table(tables["calibration_mu_check"], "calibration_mu_check.csv")
    rep.heading("Ceilings", 3)
    rep.table(tables["calibration_ceilings"], "calibration_ceilings.csv")
    rep.heading("Sensitivity maps", 3)
    for name in sorted(k for k in figures if k.startswith("calibration_plane_")):
        rep.figure(*figures[name])
    rep.text("Every reading evaluated by the search, with its scores per grid and range, boundaries and label "
             "counts: calibration_readings.csv; the maps' data: calibration_plane_*.csv.")
