"""The report's section on the calibration of what the paper leaves unstated."""

from __future__ import annotations

import math

from ..calibration.space import make_space
from ..models.curve_face_gear import PRESETS
from . import calibration as cal
from .report import Report


def _pct(x: float) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.1%}"


def _how_searched(rep: Report, s: dict, calib: dict) -> None:
    """The section's heading and how the search was made (space, scores, grids, budget, seed, source)."""
    rep.heading("Calibration of what the paper leaves unstated")
    source = ("searched in this run (--recalibrate)" if calib.get("recalibrated") else
              "the search stored with the package (nldyn/reproduce/data, written by nldyn calibrate --model "
              "curve-face-gear)")
    reuse = (f" (a resumed run: {s['points_computed']} points computed, {s['points_from_checkpoint']} taken from its "
             "checkpoint)" if s.get("points_from_checkpoint") else "")
    current = ("made with today's model, space, grids, claims and numerics (fingerprint matches)" if calib["current"]
               else "STALE: made with other inputs than today's (fingerprint differs); rerun with --recalibrate")
    rep.text(f"Search space: {'; '.join(make_space(cal.gear(), cal.SPACE, 'Omega').describe())}; every other "
             "quantity at Table 1. Each reading is scored on every claim of the paper: the regime table on 48 "
             "log-spaced plus 48 linearly spaced Omega values on [0.01, 5], Figs. 4-7 from rest at their Omega and "
             "Fig. 8's backlash study at Omega = 0.8 (2b = " + ", ".join(f"{b:g}" for b in cal.FIG8_BACKLASH)
             + " um); its score is the mean of the four (fixed initial condition). A second search keeps Table 1's "
             f"inertia, read as I2 = {cal.PLAUSIBLE_I2:g} kg m^2, and a visibly non-circular pitch curve, k >= "
             f"{cal.PLAUSIBLE_K_MIN:g} and <= {cal.PLAUSIBLE_K_MAX:g} (a positive pressure angle on both flanks; the "
             "plausible reading). The best readings are scored again on 400-point log "
             f"and linear grids that share only their end points with the search grids. {s['evaluated']} + "
             f"{s.get('plausible_budget', 0)} readings, seed {s['seed']}, "
             f"{(s['wall_time_s'] + s.get('plausible_wall_time_s', 0)) / 60:.1f} min on {s['where']}{reuse}. Source: "
             f"{source}; {current}.")


def calibration_section(rep: Report, tables: dict, figures: dict, calib: dict) -> None:
    """The report's calibration section: how the search was made, the three readings side by side on every claim,
    the Pareto front, and the details."""
    stored = calib["stored"]
    s = stored.summary
    best = s["best"]
    _how_searched(rep, s, calib)
    preset = PRESETS["paper"]
    same = all(math.isclose(preset.get(k, math.nan), v, rel_tol=0, abs_tol=0) for k, v in best.items())
    gap = s.get("search_table_agreement", s["search_score"]) - s["holdout_score"]
    margin = s.get("overfit_margin", 0.10)
    rep.bullets([
        f"The preset 'paper' (reading {s['best_reading']} of the {s.get('best_set', 'whole space')} search): "
        f"{', '.join(f'{k} = {v:g}' for k, v in best.items())}. It is the reading that holds "
        f"{s.get('preset_tier', 'Figs. 5-7')} with the highest held-out table agreement "
        f"({', '.join(f'{g} {_pct(v)}' for g, v in s['holdout'].items())}). The package's preset is "
        + ("this reading." if same else "NOT this reading (the stored calibration is newer than the preset)."),
        f"The best reading of the whole space (the highest combined score, chosen on the held-out grids): "
        f"{', '.join(f'{k} = {v:g}' for k, v in s['whole_space']['values'].items())}.",
        f"The best plausible reading: {', '.join(f'{k} = {v:g}' for k, v in s['plausible']['values'].items())}.",
        (f"OVERFIT: the preset's held-out table agreement is {gap:.3f} below its agreement on the search grids (more "
         f"than {margin:.2f})" if s["overfit"] else
         f"No overfitting: the preset's held-out table agreement ({_pct(s['holdout_score'])}) is within {margin:.2f} "
         f"of its agreement on the search grids ({_pct(s.get('search_table_agreement', math.nan))})."),
        "The highest agreement possible if 0.01-0.38 were all periodic (a reading that is chaotic on part of it can "
        "pass it): "
        + ", ".join(f"{r['grid']} {_pct(r['highest agreement with 0.01-0.38 periodic'])}"
                    for _, r in tables["calibration_ceilings"].iterrows()) + ".",
    ])
    rep.heading("Every claim of the paper, three readings side by side", 3)
    rep.text("Each reading's claims are read from its own runs in this report (from rest, at the calibration's "
             "numerics); 'holds' or 'does not hold', then the numbers. The rule of each claim is fixed in "
             "nldyn/reproduce/paper.py and never tuned per reading.")
    rep.table(tables["calibration_claims"], "calibration_claims.csv")
    rep.bullets([f"{role} gives up: {', '.join(lost) if lost else 'nothing'}."
                 for role, lost in calib["given_up"].items()])
    rep.heading("Pareto front: table agreement against claims held", 3)
    front = tables["calibration_front"]
    rep.text("The readings of both searches that no other reading beats on both the table agreement (search grids) "
             "and the number of claims held (readings with the same two numbers shown once), best table agreement "
             "first" + (": one reading beats every other on both, so holding the figures costs no table agreement "
                        "here." if len(front) == 1 else ": a reading holds more of the figures only by agreeing less "
                        "with the table."))
    rep.table(front, "calibration_front.csv")
    rep.heading("What keeping the inertial torque costs", 3)
    rep.text("Eq. (5)'s inertial torque I2 beta2 is the gear's non-circular excitation. Per sign of it, the reading "
             "that holds the most claims (then agrees best with the table):")
    rep.table(tables["calibration_signs"], "calibration_signs.csv")
    _detail(rep, tables, figures, calib)


def _detail(rep: Report, tables: dict, figures: dict, calib: dict) -> None:
    """The re-scored readings, the trade-offs, the physics, the mu check, ceilings and sensitivity maps."""
    rep.heading("The three readings, re-scored in this run", 3)
    rep.text("Each re-scored on " + ("every 4th point of the search grids (--quick)" if calib["quick"]
                                     else "the held-out grids")
             + "; 'same as stored' compares the re-scored table agreement with the stored held-out agreement "
             "(equal labels give it to the rounding of the mean, 1e-12).")
    rep.table(tables["calibration_best"], "calibration_best.csv")
    rep.heading("Trade-offs between the paper's ranges", 3)
    rep.text("The readings that no other reading beats on all four ranges at once (agreement per range, mean of the "
             "two search grids), best overall first: a reading that wins one range loses another.")
    rep.table(tables["calibration_tradeoffs"].head(15), "calibration_tradeoffs.csv")
    rep.heading("What the preset means physically", 3)
    phys = tables["calibration_physical"]
    rep.text("The inertial torque I2 beta2 grows as k I2 Omega^2 (beta2 is proportional to k omega1^2 for small k, "
             "and omega1 = Omega omega0 / z1) wherever it is kept (inertia_sign 1 or -1). Under the table-1 preset "
             "(k = 0.1, I2 = 0.83, the printed sign) it swamps the load torque at every Omega of the paper; the table "
             "above shows what keeping it costs. The pitch-radius and mesh-stiffness variation and the mesh force "
             "(right-hand side of eq. 18, in um of static deflection) over one shaft half-turn:")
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
