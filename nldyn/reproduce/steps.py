"""The reproduction's steps, each usable alone (the study scripts) or together (``nldyn reproduce``).

Every step writes its CSVs to ``out`` and its figures to ``out/figures`` and returns what it found.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import plot
from .._files import atomic
from ..analysis.deciding.study import study
from ..numerics import DEFAULT_NUMERICS, Numerics
from ..sweeps import sweep
from . import calibration as cal
from . import calibration_tables as tables
from .figures import response_figure
from .paper import (
    FIG8,
    FIGURES,
    REGIMES,
    backlash_trend,
    boundaries,
    compare,
    in_regime,
    paper_class,
    paper_label,
    paper_words,
    score,
)


@dataclass
class Output:
    """Where a step writes, and what it wrote (tables by name, figures as (path, caption))."""

    out: Path
    workers: int | None = None
    progress: bool = True
    numerics: Numerics = DEFAULT_NUMERICS
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)
    figures: dict[str, tuple[Path, str]] = field(default_factory=dict)
    colors: dict[str, str] = field(default_factory=dict)

    def label_colors(self, results) -> dict[str, str]:
        """Label colours for a figure of ``results``: the labels of earlier figures keep theirs, so that a label
        has one colour in the whole report."""
        self.colors = plot.label_colors(results, base=self.colors)
        return self.colors

    def __post_init__(self):
        self.out = Path(self.out)
        (self.out / "figures").mkdir(parents=True, exist_ok=True)

    def table(self, name: str, df: pd.DataFrame) -> str:
        with atomic(self.out / f"{name}.csv") as tmp:
            df.to_csv(tmp, index=False, float_format="%.10g")
        self.tables[name] = df
        return f"{name}.csv"

    def figure(self, fig, name: str, caption: str) -> Path:
        path = self.out / "figures" / f"{name}.png"
        with atomic(path) as tmp:
            fig.savefig(tmp, dpi=100, format="png")
        self.figures[name] = (path, caption)
        return path


def regime_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per paper range: the paper's label next to what nldyn finds there."""
    cmp = compare(df)
    rows = []
    for low, high, label, fig, _ in REGIMES:
        sel = cmp[in_regime(cmp["Omega"], low, high)]
        found = ", ".join(f"{k} x{v}" for k, v in sel["label"].value_counts().items())
        rows.append({"Omega from": low, "Omega to": high, "paper": label, "paper figure": fig,
                     "nldyn labels (count)": found, "points": len(sel),
                     "agreement": float(sel["agrees"].mean()) if len(sel) else np.nan})
    return pd.DataFrame(rows)


def omega_ranges(gear, o: Output, points: int) -> dict:
    """Omega sweep on [0.01, 5], up and down, against the paper's table (tables regime_table,
    boundaries, omega_sweep_vs_paper; figures bifurcation, regimes, lyapunov)."""
    sw = sweep(gear, "Omega", np.geomspace(0.01, 5.0, points), direction="both", numerics=o.numerics,
               workers=o.workers, progress=o.progress)
    sw.save(o.out, stem="omega_sweep")
    o.tables["omega_sweep"] = sw.to_frame()
    up = sw.to_frame()
    up = up[up["direction"] == "up"].reset_index(drop=True)
    cmp = compare(up)
    o.table("omega_sweep_vs_paper", cmp[["Omega", "label", "paper_words", "cycles", "loops", "loop_spread", "lle",
                                         "lle_error", "k01", "paper", "ours", "agrees", "hysteresis", "contact"]])
    o.table("regime_table", regime_table(up))
    o.table("boundaries", pd.DataFrame(boundaries(up)))
    paper_bands = [(low, high, f"paper: {label}") for low, high, label, *_ in REGIMES]
    colors = o.label_colors(sw.results)
    o.figure(plot.bifurcation(sw, section="base", bands=paper_bands, colors=colors), "bifurcation",
             "Bifurcation diagram: u at every mesh period (9 points per excitation period: a period-1 response "
             "shows 9 points per Omega) against Omega, coloured by label; the paper's ranges shaded and named")
    o.figure(plot.regime_strip(sw, bands=paper_bands, colors=colors), "regimes",
             "Regime strip along Omega (a cross: up and down sweeps end on different attractors); dashed: the "
             "paper's range boundaries, named")
    o.figure(plot.exponent(sw), "lyapunov", "Largest Lyapunov exponent against Omega (per unit tau, +- standard "
             "error)")
    stability = label_stability(gear, o, sw.axes[0].array())
    return {"sweep": sw, "score": score(up), "where": sw.meta["where"], "stable": stability}


def continuation_step(gear, o: Output, quick: bool, sw=None) -> dict:
    """The period-1 branch over Omega on [0.3, 5] and the period-2 branches at its bounding period doublings
    (nldyn/reproduce/branches.py; tables continuation_points, continuation_bifurcations,
    continuation_stretches, continuation_boundaries; figure continuation, drawn over the Omega sweep ``sw``
    when given)."""
    from . import branches as br

    start = time.perf_counter()
    found = br.gear_branches(gear, o.numerics, quick)
    seconds = time.perf_counter() - start
    o.table("continuation_points", br.points_table(found))
    o.table("continuation_bifurcations", br.bifurcation_table(found))
    o.table("continuation_stretches", br.stretch_table(found))
    o.table("continuation_boundaries", br.boundary_table(found))
    main = [b for b in found.values() if b.period == 1 and len(b)]
    fig = (plot.bifurcation(sw, branches=main, colors=o.label_colors(sw.results)) if sw is not None
           else plot.branches(main, system=gear))
    o.figure(fig, "continuation", "The period-1 branch (pseudo-arclength continuation from Omega = 0.8; solid: "
             "stable, dashed: unstable) with its folds (SN) and period doublings (PD), over the Omega sweep's section "
             "points")
    drawn = [b for b in found.values() if len(b)]
    zoom = plot.branches(drawn, system=gear)
    zoom.axes[0].set_xlim(*br.ZOOM)
    fit_y(zoom.axes[0])
    o.figure(zoom, "continuation_zoom", f"Omega {br.ZOOM[0]:g}-{br.ZOOM[1]:g}: the period-1 branch and the period-2 "
             "branches born at its period doublings (the first points of each), by the paper's boundary 0.38")
    return {"branches": found, "seconds": seconds, "points": sum(len(b) for b in found.values())}


def fit_y(ax, margin: float = 0.1) -> None:
    """Set the y range of ``ax`` to the lines' points inside its x range (plus ``margin`` of their span), so that a
    close-up in x is one in y too."""
    lo, hi = ax.get_xlim()
    ys = [np.asarray(line.get_ydata(), dtype=float)[(np.asarray(line.get_xdata(), dtype=float) >= lo)
                                                    & (np.asarray(line.get_xdata(), dtype=float) <= hi)]
          for line in ax.lines]
    ys = np.concatenate([y[np.isfinite(y)] for y in ys]) if ys else np.empty(0)
    if ys.size:
        span = max(float(np.ptp(ys)), 1e-12 * max(1.0, float(np.abs(ys).max())))
        ax.set_ylim(float(ys.min()) - margin * span, float(ys.max()) + margin * span)


def label_stability(gear, o: Output, omegas: np.ndarray) -> float:
    """Every Omega of the grid classified from rest at h, h/2 and with twice the transient (table
    label_stability; the unstable rows also in unstable_labels). Returns the fraction of stable labels."""
    ver = sweep(gear, "Omega", omegas, seeding="fixed", verify=True, numerics=o.numerics, workers=o.workers,
                progress=o.progress)
    df = ver.to_frame()[["Omega", "label", "label_half_step", "label_double_transient", "stable", "lle", "lle_error",
                         "k01"]]
    o.table("label_stability", df)
    o.table("unstable_labels", df[~df["stable"]])
    return float(df["stable"].mean())


def figure_points(gear, o: Output, names=tuple(FIGURES), verify: bool = True) -> list[dict]:
    """Figs. 4-7 (table figures; one figure per point, drawn from the classified run itself)."""
    rows = []
    for name in names:
        omega = FIGURES[name]
        st = study(gear, gear.params(Omega=omega), numerics=o.numerics, verify=verify)
        c, v = st.classification, st.classification.verification
        rows.append({"figure": name, "Omega": omega, "paper": paper_label(omega), "nldyn label": c.label,
                     "paper terms": paper_class(c.regime, c.label, c.cycles, c.loops),
                     "paper words": paper_words(c.cycles), "cycles": c.cycles,
                     "loops": c.loops, "loop_spread": c.loop_spread, "settling_time": st.settling_time,
                     "lle": c.lle, "lle_error": c.lle_error, "lle_method": c.lle_method, "lle_twin": c.lle_twin,
                     "k01": c.k01,
                     "section_spread": c.section_spread, "transient_periods": c.transient.periods,
                     "label h/2": v.half_step if v else None, "label 2x transient": v.double_transient if v else None,
                     "stable": v.stable if v else None, "contact": c.diagnostics.get("contact")})
        title = f"{name}: Omega = {omega:g} (paper: {paper_label(omega)})"
        o.figure(response_figure(gear, st, title), name, f"{name}: Omega = {omega:g}; paper: {paper_label(omega)}")
    o.table("figures", pd.DataFrame(rows))
    return rows


def backlash_study(gear, o: Output, values) -> dict:
    """Fig. 8: each total backlash 2b in ``values`` [um] at Omega = 0.8, studied from rest (table backlash:
    classification and settling time, one integration per value), the trend claims, and the responses at
    2b = 20 and 100 um drawn from the same runs."""
    bl = sweep(gear, "backlash", sorted(set(values) | set(FIG8["backlash"])), params={"Omega": FIG8["omega"]},
               seeding="fixed", analyse=study, numerics=o.numerics, workers=o.workers, progress=o.progress)
    df = bl.to_frame()[["backlash", "regime", "label", "cycles", "loops", "loop_spread", "amplitude", "peak",
                        "settling_time", "transient_periods", "lle", "lle_error", "k01", "contact"]].copy()
    for task, st in zip(bl.tasks, bl.results):
        b = dict(task.values)["backlash"]
        if b in FIG8["backlash"]:
            fig = response_figure(gear, st, f"fig08: Omega = 0.8, 2b = {b:g} um")
            o.figure(fig, f"fig08_backlash_{b:g}", f"Omega = 0.8, total backlash 2b = {b:g} um")
    o.table("backlash", df)
    return backlash_trend(df)


def regime_map(gear, o: Output, omegas: int, backlash):
    """The 2-D map Omega x total backlash (files map_omega_backlash.*, figure map_omega_backlash)."""
    mp = sweep(gear, "Omega", np.geomspace(0.01, 5.0, omegas), param2="backlash", values2=list(backlash),
               numerics=o.numerics, workers=o.workers, progress=o.progress)
    mp.save(o.out, stem="map_omega_backlash")
    o.tables["map_omega_backlash"] = mp.to_frame()
    o.figure(plot.regime_map(mp, colors=o.label_colors(mp.results)), "map_omega_backlash",
             "Label over Omega (log) and total backlash 2b [um]")
    return mp


QUICK_THINNING = 4
"""--quick re-scores the named readings on every 4th point of the search grids (12 + 12 Omega values)."""


def calibration(o: Output, quick: bool, recalibrate: bool = False, budget: int = cal.BUDGET) -> dict:
    """The calibration of the unstated quantities: the stored search (shipped with the package, or run
    again with ``recalibrate``), its named readings re-scored on the held-out grids (every QUICK_THINNING-th point
    of the search grids with ``quick``) and on every claim, the Pareto front, the trade-offs between the paper's
    ranges, the ceilings and the sensitivity maps (tables calibration_*, figures calibration_plane_*)."""
    if recalibrate:
        stored = cal.run(budget=budget, workers=o.workers, checkpoint=o.out / "calibration" / "checkpoint",
                         resume=(o.out / "calibration" / "checkpoint").exists(), progress=o.progress,
                         plane_points=3 if quick else cal.PLANE_POINTS)
        cal.save(stored, o.out / "calibration")
    else:
        stored = cal.load()
    grids = {name: values[::QUICK_THINNING] for name, values in cal.TABLE_GRIDS.items()} if quick else cal.HOLDOUT_GRIDS
    named = cal.named_readings(stored)
    readings = [{k: float(r[k]) for k in cal.SPACE} for r in named.to_dict("records")]
    distinct = list({tuple(r.items()): r for r in readings}.values())  # the preset is often also the best
    scored, scored_frames = tables.rescore(distinct, {**grids, **cal.PROBES}, o.workers, o.progress)
    which = [distinct.index(r) for r in readings]
    rescored = scored.iloc[which].reset_index(drop=True)
    frames = [scored_frames[i] for i in which]
    best = tables.summary_table(named, rescored, grids, quick)
    o.table("calibration_best", best)
    evidence = tables.readings_evidence(frames)
    o.table("calibration_claims", tables.claims_table(named, evidence, best))
    o.table("calibration_front", tables.front_table(stored.readings))
    o.table("calibration_signs", tables.sign_table(stored.readings))
    o.table("calibration_tradeoffs", tables.tradeoff_table(stored.readings))
    o.table("calibration_ceilings", tables.ceiling_table())
    o.table("calibration_physical", tables.physical_table(stored.summary["best"]))
    mu_grid = {"log": cal.TABLE_GRIDS["log"][:: 12 if quick else 1]}
    mu, _ = tables.rescore([{**stored.summary["best"], "mu_formula": 1.0}], mu_grid, o.workers, o.progress)
    o.table("calibration_mu_check", mu[["mu_formula", "score", "labels", "status"]].assign(
        grid=f"{len(mu_grid['log'])} log-spaced Omega on [0.01, 5]", reading="best reading with the printed arctan"))
    o.table("calibration_readings", stored.readings)
    units = {"k": "-", "e1": "µm", "I2": "kg m²", "alpha_u": "°"}
    ceiling = float(np.mean(list(tables.ceilings(cal.TABLE_GRIDS).values())))  # of the mean over the grids
    for (x, y), frame in stored.planes.items():
        o.table(f"calibration_plane_{x}_{y}", frame)
        drawn, cols, titles = tables.plane_columns(frame)
        o.figure(plot.calibration_map(drawn, x, y, cols, titles=titles, units=units, best=stored.summary["best"],
                                     boundary_limits=(0.1, 5.0), limits={"agreement": (0.0, ceiling)},
                                     score_label="fraction of the grid or of the claims", boundary_label="Omega",
                                     boundary_ticks=(0.1, 0.38, 0.96, 2.0, 3.0, 5.0),
                                     xlog=cal.SPACE[x].log, ylog=cal.SPACE[y].log),
                 f"calibration_plane_{x}_{y}", f"Sensitivity over {x} x {y} (the other quantities at the preset, "
                 "cross, which the map contains): agreement with the paper overall (colour scale up to its ceiling) "
                 "and per range, mean of the 48-point log and linear grids; where the boundaries are found, mean of "
                 "the grids that find them (white: not found); the share of the figure claims held")
    return {"stored": stored, "rescored": rescored, "named": named, "grids": grids,
            "current": cal.is_current(stored.summary), "given_up": tables.given_up(named, evidence),
            "best_frames": frames[0], "quick": quick, "recalibrated": recalibrate}
