"""``nldyn reproduce``: the whole reproduction of Lin, Liu & Gu (2014) in one folder.

Steps (``nldyn/reproduce/steps.py``; each writes its CSVs, figures go to ``figures/``):
1. the Omega sweep of the ``paper`` preset on [0.01, 5], up and down, against the paper's table, and the
   label of every grid point checked under half the step and twice the transient; the period-1 branch
   continued over [0.3, 5] with its folds and period doublings (``nldyn/reproduce/branches.py``);
2. the counterparts of Figs. 4-7 (classification verified by step halving and transient doubling);
3. Fig. 8: the backlash study at Omega = 0.8;
4. the regime map Omega x backlash, and where the gear is multistable: its basins of attraction at 2b = 100 um and
   the attractors followed along Omega against their folds (``nldyn/reproduce/multistable.py``);
5. the calibration of the unstated quantities: the stored search (``nldyn/reproduce/data``, or run again
   with ``recalibrate``), its best readings re-scored on held-out grids, trade-offs, sensitivity maps;
6. report.md and report.html (the same content; the HTML has the figures embedded).
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .._progress import tqdm
from .._version import __version__
from ..models import curve_face_gear
from ..models.curve_face_gear import PRESET_NOTES, PRESETS
from . import steps
from .calibration_report import calibration_section
from .curves import PD_BACKLASH, crossing, curves_step, lowest_backlash
from .multistable import ALONG, LOW_RANGE, POINT, basins_step
from .paper import RULE, backlash_evidence, exponent_words, shift_only
from .report import Report

STAGES = {"omega": "Omega ranges (up and down sweeps, verified)", "continuation": "branches of periodic orbits",
          "figures": "Figs. 4-7 points", "backlash": "backlash study (Fig. 8)", "map": "Omega x backlash regime map",
          "basins": "basins of attraction", "curves": "bifurcation curves in two parameters",
          "calibration": "calibration re-scored"}
"""The stages of the reproduction, as its progress bar names them."""


@dataclass(frozen=True)
class Settings:
    """Sizes of the reproduction (``QUICK`` for tests and a first look, ``FULL`` by default)."""

    omega_points: int
    map_omegas: int
    map_backlash: tuple[float, ...]
    backlash: tuple[float, ...]
    quick: bool


FULL = Settings(omega_points=120, map_omegas=24, map_backlash=(10, 20, 40, 60, 100, 150),
                backlash=(10, 20, 40, 60, 100, 150, 200, 300, 400), quick=False)
QUICK = Settings(omega_points=10, map_omegas=5, map_backlash=(20, 100), backlash=(20, 100, 300),
                 quick=True)


def reproduce(out: str | Path = "nldyn-out/reproduce", quick: bool = False, workers=None, progress: bool = True,
              recalibrate: bool = False) -> dict:
    """Run the reproduction into ``out`` (see the module docstring). Returns the tables by name.

    ``recalibrate`` runs the calibration again (about 40 minutes on 2 cores) instead of re-scoring
    the stored one.
    """
    settings = QUICK if quick else FULL
    start = time.perf_counter()
    o = steps.Output(Path(out), workers=workers, progress=False)  # one overall bar below, not one per sweep
    gear = curve_face_gear(preset="paper")
    stages = tqdm(total=len(STAGES), disable=not progress, unit="stage", desc="reproduce",
                  bar_format="{desc}: {n}/{total} stages [{elapsed}] {postfix}")

    def stage(name: str, run):
        stages.set_postfix_str(STAGES[name])
        result = run()
        stages.update(1)
        return result

    omega = stage("omega", lambda: steps.omega_ranges(gear, o, settings.omega_points))
    branches = stage("continuation", lambda: steps.continuation_step(gear, o, settings.quick, omega["sweep"]))
    fig_rows = stage("figures", lambda: steps.figure_points(gear, o))
    trend = stage("backlash", lambda: steps.backlash_study(gear, o, settings.backlash))
    mp = stage("map", lambda: steps.regime_map(gear, o, settings.map_omegas, settings.map_backlash))
    multi = stage("basins", lambda: basins_step(gear, o, settings.quick))
    curves = stage("curves", lambda: curves_step(gear, o, settings.quick, branches, multi, mp))
    calib = stage("calibration", lambda: steps.calibration(o, settings.quick, recalibrate))
    stages.set_postfix_str("writing the report")
    stages.close()
    base = gear.params()
    o.table("parameters", pd.DataFrame([{"name": p.name, "value": base[p.name], "unit": p.unit,
                                         "provenance": p.provenance, "description": p.description}
                                        for p in gear.parameters]))
    elapsed = time.perf_counter() - start
    _report(o, settings, omega, branches, fig_rows, trend, calib, elapsed, multi, curves).write(o.out)
    return o.tables


def _report(o: steps.Output, settings: Settings, omega: dict, branches: dict, fig_rows, trend, calib: dict,
            elapsed: float, multi: dict, curves: dict) -> Report:
    t, f = o.tables, o.figures
    rep = Report("nldyn reproduction of Lin, Liu & Gu (2014): curve-face gear regimes")
    reading = ", ".join(f"{k} = {v:g}" for k, v in PRESETS["paper"].items())
    rep.text(f"nldyn {__version__} ran the reproduction with its {'quick' if settings.quick else 'default'} "
             f"settings in {elapsed:.0f} s on {omega['where']}, with the calibrated reading of what the paper leaves "
             "unstated (preset 'paper').")
    rep.table(pd.DataFrame([
        {"what": "Omega grid", "value": f"{settings.omega_points} log-spaced points on [0.01, 5], up and down"},
        {"what": "regime map", "value": f"{settings.map_omegas} Omega x {len(settings.map_backlash)} backlash values "
                                        f"({', '.join(f'{b:g}' for b in settings.map_backlash)} µm)"},
        {"what": "backlash study (Fig. 8)", "value": f"{', '.join(f'{b:g}' for b in settings.backlash)} µm"},
        {"what": "model reading", "value": f"preset 'paper': {reading}"},
        {"what": "how it was found", "value": PRESET_NOTES["paper"]},
    ]))
    rep.heading("Summary")
    rep.bullets(_claims(t["regime_table"], omega["score"], omega["stable"], t["boundaries"], fig_rows, trend,
                        t["backlash"])
                + _branch_claims(t["continuation_boundaries"]) + [_basins_claim(multi)] + _curves_claims(curves)
                + [_calibration_claim(calib)])
    rep.heading("Regime table: the paper against nldyn")
    rep.text(f"Omega grid: {settings.omega_points} log-spaced points on [0.01, 5] (up sweep). How an nldyn result "
             f"is put in the paper's terms: {RULE}. Overall agreement {omega['score']['agreement']:.1%}.")
    rep.table(t["regime_table"], "regime_table.csv")
    rep.heading("Numerical convergence of the labels", 3)
    stab = t["label_stability"]
    rep.text(f"Each Omega of the grid classified from rest at the default step, at half the step and with twice "
             f"the transient: {int(stab['stable'].sum())} of {len(stab)} labels ({omega['stable']:.1%}) are the "
             "same in all three runs. The points whose label is not stable:")
    rep.table(t["unstable_labels"] if len(t["unstable_labels"]) else pd.DataFrame({"unstable points": ["none"]}),
              "unstable_labels.csv")
    rep.heading("Boundaries", 3)
    rep.table(t["boundaries"], "boundaries.csv")
    for name in ("bifurcation", "regimes", "lyapunov"):
        rep.figure(*f[name])
    _continuation_section(rep, t, f, branches)
    rep.heading("Figs. 4-7: the paper's four responses")
    rep.text("Each point is classified at default numerics and again with half the step and with twice the "
             "transient; the panels show the exponent's convergence, the section points and the decision trail.")
    rep.table(t["figures"], "figures.csv")
    for name in ("fig04", "fig05", "fig06", "fig07"):
        rep.figure(*f[name])
    rep.heading("Fig. 8: backlash at Omega = 0.8")
    rep.table(t["backlash"], "backlash.csv")
    rep.bullets(_fig8_lines(trend, t["backlash"]))
    for name in sorted(k for k in f if k.startswith("fig08")):
        rep.figure(*f[name])
    rep.heading("Regime map Omega x backlash")
    rep.figure(*f["map_omega_backlash"])
    _basins_section(rep, t, f, multi)
    _curves_section(rep, t, f, curves)
    calibration_section(rep, t, f, calib)
    rep.heading("Parameters of the 'paper' preset, with provenance")
    rep.table(t["parameters"], "parameters.csv")
    rep.heading("Files")
    rep.bullets(sorted(p.name for p in o.out.glob("*.csv")))
    return rep


def _continuation_section(rep: Report, t: dict, f: dict, branches: dict) -> None:
    rep.heading("Periodic orbits: what bounds the regimes")
    rep.text("The period-1 orbit of Omega = 0.8 (Fig. 5's nine-cycle) is continued by pseudo-arclength down to "
             "Omega = 0.3 and up to 5 (Newton shooting on the period map, Floquet multipliers at every point, folds "
             "and period doublings located by the sign changes of det(M - I) and det(M + I)); at every period "
             f"doubling that ends a stable stretch the period-2 branch is started. {branches['points']} points in "
             f"{branches['seconds']:.0f} s. A stable stretch is a range of Omega where the period-1 response exists "
             "and attracts; where it ends, the response must jump (fold) or double its period.")
    rep.heading("The paper's boundaries against the bifurcations", 3)
    rep.table(t["continuation_boundaries"], "continuation_boundaries.csv")
    rep.heading("Stable stretches and what bounds them", 3)
    rep.table(t["continuation_stretches"], "continuation_stretches.csv")
    rep.heading("Bifurcations of the period-1 branch", 3)
    bif = t["continuation_bifurcations"]
    rep.table(bif[bif["period"] == 1], "continuation_bifurcations.csv")
    rep.figure(*f["continuation"])
    rep.figure(*f["continuation_zoom"])


def _basins_claim(multi: dict) -> str:
    b, folds = multi["basins"], multi["folds"]
    sn = folds[folds["kind"] == "SN"]["Omega"]
    below, above = sn[sn < POINT["Omega"]], sn[sn > POINT["Omega"]]
    where = (f"; those that fold are born at Omega = {below.min():.4f}-{below.max():.4f} and end at "
             f"{above.min():.4f}-{above.max():.4f}") if len(below) and len(above) else ""
    kinds = ", ".join(f"{n} x {label}" for label, n in Counter(a.label for a in b.attractors).items())
    return (f"Multistability: at 2b = {POINT['backlash']:g} um and Omega = {POINT['Omega']:g} the gear has "
            f"{len(b.attractors)} coexisting attractors ({kinds}){where}. At the "
            f"preset's own backlash, random starts across Omega = {LOW_RANGE[0]:g}-{LOW_RANGE[1]:g} find "
            f"{multi['low'].n_tracks} attractor(s).")


def _basins_section(rep: Report, t: dict, f: dict, multi: dict) -> None:
    b, along = multi["basins"], multi["along"]
    rep.heading("Basins of attraction: where the gear is multistable")
    rep.text(f"Which start ends on which attractor (nldyn.basins, docs/basins.md): {b.labels.size} starts "
             f"(u, v at tau = 0, a grid over |u|, |v| <= 1500) at 2b = {POINT['backlash']:g} um and Omega = "
             f"{POINT['Omega']:g}, computed in {multi['seconds']:.0f} s on {b.meta['where']} "
             f"({b.meta['starts_classified']} starts classified in full, the rest tracked until an attractor "
             "captured them). Every attractor is a period-1 orbit confirmed by Newton (distance to the refined orbit "
             "and its residual below), and every one is continued in Omega to the folds that end it.")
    e = b.entropy(5)
    rep.text(f"Basin entropy S_b = {e.basin_entropy:.3f}, boundary basin entropy S_bb = {e.boundary_entropy:.3f} "
             f"(boxes of 5 x 5 starts; S_bb {'>' if e.fractal else '<='} log 2 = 0.693: "
             f"{'a fractal boundary' if e.fractal else 'the test does not show a fractal boundary'}).")
    rep.table(t["basins_attractors"][["attractor", "label", "amplitude_um", "fraction_back_contact",
                                      "fraction_separated", "max_abs_multiplier", "fraction", "fraction_error",
                                      "newton_status", "distance_to_refined_um"]], "basins_attractors.csv")
    rep.figure(*f["basins"])
    rep.heading("The attractors along Omega, against the folds", 3)
    rep.text(f"At each of {along.values.size} values of Omega on {ALONG[0]:g}-{ALONG[1]:g} the basins are computed "
             f"afresh from {along.results[0].labels.size} random starts, and the attractors matched from value to "
             "value by basin enclosure (nldyn.basins_continuation). Where an attractor appears or disappears, a fold "
             "of its orbit found by nldyn.continuation lies between the two values:")
    rep.table(t["basins_events"], "basins_events.csv")
    rep.table(t["basins_folds"], "basins_folds.csv")
    rep.figure(*f["basins_fractions"])
    low = multi["low"]
    rep.text(f"At the preset's own backlash (40 um) the fractions across Omega = {LOW_RANGE[0]:g}-{LOW_RANGE[1]:g} "
             f"show {low.n_tracks} attractor(s) (basins_low_omega.csv). An earlier calibration of the model had two "
             "stable period-1 orbits there (folds at 0.6986 and 0.7904); the current reading's period-1 branch has no "
             "fold on 0.3-5, so the multistability is shown where this reading has it.")


def _curves_claims(curves: dict) -> list[str]:
    """What the curves say about the paper's regimes, in one or two sentences each."""
    lines = []
    pd_point, backlash = curves["pd"], curves["backlash"]
    pd_curves = [c for c in backlash if c.kind == "PD"]
    if pd_point is not None and pd_curves:
        at = {b: crossing(c, b) for c in pd_curves for b in (20.0, 60.0) if crossing(c, b) is not None}
        moves = ", ".join(f"Omega = {w:.4f} at 2b = {b:g} um" for b, w in sorted(at.items()))
        low = min(pd_curves, key=lambda c: c.values2.min() if len(c) else np.inf)
        end = (f"; towards smaller backlash it reaches Omega = {low.values[-1]:.4f} at 2b = {low.values2[-1]:.1f} um "
               f"({low.status})") if len(low) else ""
        lines.append(f"The paper's boundary 0.38 (chaotic below, nine-cycle above) is the period-doubling curve of the "
                     f"period-1 orbit: Omega = {pd_point.value:.4f} at the preset's 2b = 40 um; "
                     f"{moves or 'no crossing'}{end}. Below that curve the period-1 orbit is unstable: the response "
                     "there is not the nine-cycle.")
    folds = [c for c in backlash if c.kind == "SN"]
    low = lowest_backlash(folds)
    if low is not None:
        lines.append(f"The coexisting large period-1 orbits of the basins stage live on an isola bounded by two fold "
                     f"curves, which meet at 2b = {low:.1f} um: below that backlash the gear has no such orbit, so the "
                     "multistability the basins show starts there.")
    if pd_point is not None:
        lines.append("No fold or period-doubling curve of the period-1 orbit ends the paper's other regimes (0.96, "
                     f"3.0) at 2b = 40 um: its branch is stable from {pd_point.value:.4f} to 5, so those boundaries "
                     "are changes of the response's shape, not bifurcations of this orbit.")
    return lines


def _curves_section(rep: Report, t: dict, f: dict, curves: dict) -> None:
    rep.heading("Bifurcation curves in two parameters: how the boundaries move")
    rep.text("Each bifurcation an earlier stage located is continued in two parameters (nldyn.continue_curves: the "
             "minimally augmented system of the fold or period doubling, pseudo-arclength with the second parameter "
             "as the continuation parameter, docs/numerics.md \"Bifurcation curves in two parameters\"): the period "
             "doubling that ends the stable period-1 stretch below Omega = 0.38 in (Omega, 2b) towards "
             f"{PD_BACKLASH[0]:g} and {PD_BACKLASH[1]:g} um and in (Omega, e1), and the two folds of the isola the "
             f"basins stage found at 2b = 100 um. {len(curves['names'])} curves in {curves['seconds']:.0f} s. Where a "
             "curve stops before its target, its status says why; on this piecewise-smooth model a curve can stop "
             "where no corrector converges, at a point where the orbit's contact pattern changes (a corner of the "
             "curve, not a smooth bifurcation).")
    rep.table(t["curves_summary"], "curves_summary.csv")
    if len(t["curves_codim2"]):
        rep.table(t["curves_codim2"][["curve", "kind", "name", "Omega", *[c for c in ("backlash", "e1")
                                                                          if c in t["curves_codim2"]], "located"]],
                  "curves_codim2.csv")
    for name in ("map_omega_backlash_curves", "curves_omega_e1"):
        if name in f:
            rep.figure(*f[name])


def _branch_claims(bounds: pd.DataFrame) -> list[str]:
    lines = []
    def side(r, where: str) -> str:
        nearest, distance = r[f"nearest {where}"], r[f"distance {where}"]
        if nearest is None or str(nearest).startswith("none") or pd.isna(distance):
            return f"does not end {where} it in the range continued"
        return f"ends at {nearest} {where} it ({distance:+.1%})"

    for r in bounds.to_dict("records"):
        lines.append(f"Boundary {r['paper boundary']:g} against the periodic branch: a stable period-1 response "
                     f"{side(r, 'below')}, and {side(r, 'above')}.")
    return lines


def _calibration_claim(calib: dict) -> str:
    s = calib["stored"].summary
    held = ", ".join(f"{g} {v:.1%}" for g, v in s["holdout"].items())
    lost = calib["given_up"]["preset 'paper'"]
    return (f"Calibration: the preset 'paper' is the reading of {s['evaluated']} + {s.get('plausible_budget', 0)} "
            f"searched that holds {s.get('preset_tier', 'Figs. 5-7')} with the best table agreement; on grids the "
            f"search never saw it agrees with the paper on {held} of the Omega values (fixed initial condition). It "
            f"gives up: {', '.join(lost) if lost else 'nothing'}. The best plausible reading (Table 1's inertia, a "
            "visibly non-circular gear) is shown beside it in the calibration section. The numbers above come from "
            "the 120-point log grid with continuation.")


FIG8_WORDS = {"fig08 larger peak": "larger amplitude, read as the peak displacement max u",
              "fig08 larger peak-to-peak": "larger amplitude, read as the peak-to-peak max u - min u",
              "fig08 longer transient": "longer transient at 2b = 100 than 20 um",
              "fig08 chaos": "chaotic at some 2b > 100 um"}


def _fig8_lines(trend: dict, backlash: pd.DataFrame) -> list[str]:
    evidence = backlash_evidence(backlash)
    lines = [f"Fig. 8, {FIG8_WORDS[claim]}: {'holds' if ok else 'does not hold'} ({evidence[claim][1]})."
             for claim, ok in trend.items()]
    if shift_only(backlash):
        lines.append("Why: the response is in single-sided impact at every backlash of the study, so a larger "
                     "backlash only shifts it (the back flank is never reached): the peak grows with b while the "
                     "peak-to-peak amplitude, the shape and the label stay the same.")
    return lines


def _claims(regimes, overall, stable, bounds, fig_rows, trend, t_backlash) -> list[str]:
    lines = [f"Agreement with the paper's regime table: {overall['agreement']:.1%} of the 120-point log-spaced Omega "
             "grid (up sweep)."]
    lines.append(f"Labels stable under half the step and twice the transient: {stable:.1%} of the Omega grid.")
    for r in regimes.to_dict("records"):
        lines.append(f"Omega {r['Omega from']:g}-{r['Omega to']:g}, paper '{r['paper']}': nldyn finds "
                     f"{r['nldyn labels (count)'] or 'nothing'} (agreement {r['agreement']:.0%}).")
    for b in bounds.to_dict("records"):
        found = "not found" if np.isnan(b["found"]) else f"found at {b['found']:.3g}"
        note = f"; {b['note']}" if b["note"] else ""
        lines.append(f"Boundary {b['paper']:g} ({b['left']} | {b['right']}): {found}{note}.")
    for r in fig_rows:
        stable = "stable" if r["stable"] else "NOT stable"
        lines.append(f"{r['figure']} (Omega = {r['Omega']:g}): paper '{r['paper']}', nldyn '{r['nldyn label']}' "
                     f"('{r['paper terms']}'), exponent {exponent_words(r)}, K = {r['k01']:.2f}, "
                     f"label {stable} under h/2 and 2x transient.")
    return lines + _fig8_lines(trend, t_backlash)
