"""The reproduction: the paper's table and how results are compared with it, the quick end-to-end run of
``nldyn reproduce``, every study script's quick mode, and the 'paper' preset's figure labels."""

import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from nldyn import Regime
from nldyn.analysis.running.transient import settling_time
from nldyn.analysis.signals.periodicity import cycles_per_period, distinct_loops
from nldyn.cli import main
from nldyn.models import get
from nldyn.reproduce.paper import (
    CLAIMS,
    FIGS_5_TO_7,
    backlash_target,
    backlash_trend,
    boundaries,
    claim_evidence,
    compare,
    figure_target,
    paper_class,
    paper_label,
    score,
    shift_only,
)
from nldyn.reproduce.report import markdown_table

ROOT = Path(__file__).resolve().parents[1]
STUDIES = sorted((ROOT / "studies").glob("*.py"))


def test_paper_table_lookup():
    assert [paper_label(w) for w in (0.01, 0.1, 0.38, 0.8, 0.96, 1.0, 3.0, 5.0)] == [
        "chaotic", "chaotic", "nine-cycle", "nine-cycle", "nine-cycle", "nine-cycle", "single-cycle", "single-cycle"]
    assert paper_label(6.0) == "outside the paper's range"


def test_paper_vocabulary():
    assert paper_class(Regime.CHAOTIC, "chaotic", None, None) == "chaotic"
    assert paper_class("periodic", "9-cycle", 9, 1) == "single-cycle"  # nine coinciding loops look like one
    assert paper_class(Regime.PERIODIC, "9-cycle", 9, 5) == "nine-cycle"
    assert paper_class(Regime.PERIODIC, "1-cycle", 1, 1) == "single-cycle"
    assert paper_class(Regime.PERIODIC, "11-cycle", 11, 4) == "11-cycle"
    assert paper_class(Regime.QUASI_PERIODIC, "quasi-periodic", np.nan, np.nan) == "quasi-periodic"
    # a repeating section with a positive exponent: the paper, judging by eye, sees its loops
    assert paper_class(Regime.UNRESOLVED, "unresolved", 9, 3) == "nine-cycle"


N_WAVE = 9 * 400
T_WAVE = np.linspace(0, 2 * np.pi, N_WAVE, endpoint=False)
H_WAVE = 2 * np.pi / N_WAVE


def test_distinct_loops_and_cycles():
    """The loop rule against waveforms with known loop spreads (numerics.loop_separation = 1 %)."""
    equal = np.cos(9 * T_WAVE)  # nine identical mesh-frequency loops
    assert cycles_per_period(equal, 0.02) == 9
    loops, spread = distinct_loops(equal, H_WAVE, 0.02, 0.01)
    assert loops == 1 and spread < 1e-9
    harmonic = np.cos(T_WAVE)  # Fig. 7's single-cycle: one loop
    assert distinct_loops(harmonic, H_WAVE, 0.02, 0.01) == (1, 0.0)
    riding = np.cos(T_WAVE) + 0.3 * np.cos(9 * T_WAVE)  # Fig. 5: nine peaks on a slow wave
    assert cycles_per_period(riding, 0.02) == 9
    loops, spread = distinct_loops(riding, H_WAVE, 0.02, 0.01)
    assert loops > 1 and spread > 0.5


@pytest.mark.parametrize("eps", [0.002, 0.005, 0.02, 0.05])
def test_loop_spread_is_the_modulation_depth(eps):
    """cos 9t + eps cos t: the loops of the (x, dx/dt) portrait, each axis scaled to its range, differ by eps to
    first order (x's range is 2 + O(eps^2), the loops' heights step by up to 2 eps, the rate axis is unchanged to
    first order), so the spread is eps within 10 %; loops > 1 exactly when it exceeds 1 %."""
    x = np.cos(9 * T_WAVE) + eps * np.cos(T_WAVE)
    loops, spread = distinct_loops(x, H_WAVE, 0.02, 0.01)
    assert spread == pytest.approx(eps, rel=0.1)
    assert (loops > 1) == (spread > 0.01)


def test_small_steps_do_not_chain_into_one_loop():
    """Nine loops whose heights each step by 0.5 % (4 % in all): grouping by consecutive gaps under the separation
    would call them one loop; the leader rule sees four groups at most 1 % wide."""
    steps = np.repeat(np.arange(9) * 0.005, 400)  # height offset per mesh period
    x = np.cos(9 * T_WAVE) * (1 + steps)  # each loop a little larger than the one before
    loops, spread = distinct_loops(x, H_WAVE, 0.02, 0.01)
    assert loops >= 3 and spread > 0.03


def test_settling_time_on_a_damped_approach():
    t = np.arange(200.0)
    orbit = np.array([[1.0, 0.0], [-1.0, 0.0]])
    pts = orbit[np.arange(200) % 2] + np.exp(-0.1 * t)[:, None] * np.array([1.0, 1.0])
    expected = math.ceil(math.log(1 / 1e-3) / 0.1)  # first t with e^{-0.1 t} <= 1e-3
    assert settling_time(t, pts, orbit, 1e-3) == expected
    assert math.isnan(settling_time(t, pts + 1.0, orbit, 1e-3))


def _frame(omegas, labels, cycles, loops):
    regimes = ["periodic" if lab.endswith("-cycle") else lab for lab in labels]
    return pd.DataFrame({"Omega": omegas, "regime": regimes, "label": labels, "cycles": cycles, "loops": loops})


def test_score_and_boundaries_on_a_known_table():
    om = np.array([0.05, 0.2, 0.3, 0.5, 0.7, 0.9, 1.5, 2.5, 4.0, 4.5])
    labels = ["chaotic", "chaotic", "9-cycle", "9-cycle", "9-cycle", "9-cycle", "9-cycle", "1-cycle", "1-cycle",
              "1-cycle"]
    cycles = [None, None, 9, 9, 9, 9, 9, 1, 1, 1]
    loops = [None, None, 5, 5, 5, 5, 5, 1, 1, 1]
    df = _frame(om, labels, cycles, loops)
    s = score(df)
    # 0.3 (paper chaotic, ours nine) and 2.5 (paper nine, ours single) disagree: 8 of 10
    assert s["agreement"] == pytest.approx(0.8)
    assert s["agreement 3-5"] == 1.0 and s["agreement 0.01-0.38"] == pytest.approx(2 / 3)
    b = {row["paper"]: row for row in boundaries(df)}
    assert b[0.38]["found"] == pytest.approx(math.sqrt(0.2 * 0.3))
    assert b[3.0]["found"] == pytest.approx(math.sqrt(1.5 * 2.5))
    assert math.isnan(b[0.96]["found"]) and "same label" in b[0.96]["note"]
    assert compare(df)["agrees"].sum() == 8


def _backlash_rows(**changes):
    rows = pd.DataFrame({"backlash": [20.0, 100.0, 300.0], "regime": ["periodic", "periodic", "chaotic"],
                         "label": ["period-1 (9 maxima)", "period-1 (9 maxima)", "chaotic"],
                         "amplitude": [1.0, 2.0, 3.0], "peak": [5.0, 6.0, 9.0], "settling_time": [50.0, 80.0, np.nan],
                         "contact": ["double-sided impact"] * 3})
    for k, v in changes.items():
        rows[k] = v
    return rows


def test_backlash_trend_claims():
    rows = _backlash_rows()
    assert all(backlash_trend(rows).values())
    assert backlash_target(rows)["score"] == 1.0
    rows.loc[2, "regime"] = "periodic"
    assert not backlash_trend(rows)["fig08 chaos"]
    # single-sided impact: a larger backlash only shifts the response; the peak grows, max - min does not
    shifted = _backlash_rows(amplitude=[12.59] * 3, peak=[17.27, 57.27, 157.27], regime=["periodic"] * 3,
                             contact=["single-sided impact"] * 3)
    trend = backlash_trend(shifted)
    assert trend["fig08 larger peak"] and not trend["fig08 larger peak-to-peak"]
    assert backlash_target(shifted)["score"] == pytest.approx((0.5 + 1.0 + 0.0) / 3)  # half the amplitude claim
    assert shift_only(shifted) and not shift_only(rows)


def _figure_rows(labels, settling_fig5=120.0):
    """Responses from rest at Figs. 4-7's Omega: (regime, label, cycles, loops) per figure."""
    rows = [{"Omega": om, "regime": reg, "label": lab, "cycles": cyc, "loops": loops, "loop_spread": 0.05,
             "lle": -0.01, "lle_error": 0.001, "k01": 0.01, "settling_time": settling_fig5 if om == 0.8 else 30.0}
            for om, (reg, lab, cyc, loops) in zip((0.1, 0.8, 1.0, 5.0), labels)]
    return pd.DataFrame(rows)


def test_figure_claims():
    paper = [("chaotic", "chaotic", None, None), ("periodic", "period-1 (9 maxima)", 9, 9),
             ("periodic", "period-1 (9 maxima)", 9, 3), ("periodic", "period-1 (1 maximum)", 1, 1)]
    verdict = figure_target(_figure_rows(paper))
    assert verdict["score"] == 1.0 and verdict["fig05 nine-cycle"] == 1.0
    # nine coinciding loops at Omega = 0.8 are a single-cycle to the paper's eye; a settling after tau 150 is late
    late = figure_target(_figure_rows([paper[0], ("periodic", "period-1 (9 maxima)", 9, 1), *paper[2:]], 151.0))
    assert late["fig05 nine-cycle"] == 0.0 and late["fig05 settles"] == 0.0
    assert late["score"] == pytest.approx(3 / 5)
    evidence = claim_evidence(_figure_rows(paper), _backlash_rows())
    assert set(evidence) == {c.name for c in CLAIMS} and all(ok for ok, _ in evidence.values())
    assert "9 distinct loops, spread 5.0%" in evidence["fig05 nine-cycle"][1]
    assert evidence["fig08 larger peak"][1].startswith("max u 5 -> 6 um")


def test_paper_preset_is_the_shipped_calibrations_best_and_that_calibration_is_current():
    from nldyn.reproduce import calibration as cal

    stored = cal.load()
    assert cal.is_current(stored.summary), "model, space, grids or numerics changed: rerun nldyn calibrate"
    paper = get("curve-face-gear:paper").params()
    assert {k: paper[k] for k in cal.SPACE} == stored.summary["best"]
    searched = stored.readings["set"].value_counts()
    assert searched["whole space"] == stored.summary["evaluated"] >= cal.BUDGET - 10
    assert searched["plausible"] == stored.summary["plausible_budget"] == cal.PLAUSIBLE_BUDGET
    # the preset holds Figs. 5-7 (the rule that chose it), and the plausible reading is plausible
    named = cal.named_readings(stored).set_index("role")
    assert cal.holds(named.loc["preset 'paper'"], FIGS_5_TO_7) or stored.summary["preset_tier"].startswith("the most")
    plausible = named.loc["best plausible"]
    assert plausible["I2"] == cal.PLAUSIBLE_I2 and cal.PLAUSIBLE_K_MIN <= plausible["k"] <= cal.PLAUSIBLE_K_MAX
    assert get("curve-face-gear").params()["I2"] == 0.83


def test_shipped_holdout_score_is_reproduced_to_the_bit():
    from nldyn.reproduce import calibration as cal
    from nldyn.reproduce import calibration_tables as tables

    stored = cal.load()
    best = cal.named_readings(stored).iloc[0]
    assert best["role"] == "preset 'paper'"
    grid = "linear 400"
    frame, _ = tables.rescore([stored.summary["best"]], {grid: cal.HOLDOUT_GRIDS[grid]}, progress=False)
    assert frame.loc[0, f"score [{grid}]"] == best[f"score [holdout {grid}]"] == stored.summary["holdout"][grid]


def test_model_names():
    with pytest.raises(ValueError, match="preset = 'papr'"):
        get("curve-face-gear:papr")


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--quick", "--out", str(out), "--quiet"]) == 0
    return out


def test_reproduce_quick_writes_reports_csvs_and_figures(quick_report):
    out = quick_report
    for name in ("report.md", "report.html", "regime_table.csv", "boundaries.csv", "figures.csv", "backlash.csv",
                 "calibration_best.csv", "calibration_readings.csv", "calibration_tradeoffs.csv",
                 "calibration_claims.csv", "calibration_front.csv",
                 "calibration_ceilings.csv", "calibration_plane_k_e1.csv", "parameters.csv", "omega_sweep.csv",
                 "omega_sweep_vs_paper.csv",
                 "map_omega_backlash.csv", "basins_attractors.csv", "basins_folds.csv", "basins_events.csv",
                 "basins_along.csv", "basins_low_omega.csv"):
        assert (out / name).stat().st_size > 0, name
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    for name in ("bifurcation.png", "lyapunov.png", "regimes.png", "map_omega_backlash.png", "fig04.png",
                 "fig05.png", "fig06.png", "fig07.png", "fig08_backlash_20.png", "fig08_backlash_100.png",
                 "calibration_plane_k_e1.png", "calibration_plane_k_I2.png", "basins.png", "basins_fractions.png"):
        assert name in pngs
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    # every figure drawn is in the report (continuation_zoom.png was drawn but not shown)
    assert [p for p in pngs if f"(figures/{p})" not in md] == []
    # the regime table in the report is the CSV's
    assert markdown_table(pd.read_csv(out / "regime_table.csv")) in md
    assert markdown_table(pd.read_csv(out / "figures.csv")) in md
    # self-contained HTML: every figure of the Markdown report embedded
    assert html.count("data:image/png;base64,") == len(re.findall(r"!\[", md)) >= 10
    assert "src='figures/" not in html
    table = pd.read_csv(out / "regime_table.csv")
    assert list(table["paper"]) == ["chaotic", "nine-cycle", "nine-cycle", "single-cycle"]
    # every claim of the paper, for the three named readings, each with its verdict and evidence
    claims = pd.read_csv(out / "calibration_claims.csv")
    assert claims["claim"].tolist() == ["Omega ranges"] + [c.name for c in CLAIMS]
    for role in ("preset 'paper'", "best of the whole space", "best plausible"):
        assert claims[role].iloc[1:].str.match(r"^(holds|does not hold): \S").all(), claims[role]
    assert markdown_table(claims) in md


def test_paper_preset_figure_labels_are_stable_under_step_halving(quick_report):
    figs = pd.read_csv(quick_report / "figures.csv")
    assert list(figs["Omega"]) == [0.1, 0.8, 1.0, 5.0]
    assert (figs["label h/2"] == figs["nldyn label"]).all(), figs[["Omega", "nldyn label", "label h/2"]]
    assert (figs["label 2x transient"] == figs["nldyn label"]).all()


@pytest.mark.parametrize("script", STUDIES, ids=[p.stem for p in STUDIES])
def test_study_quick_mode_runs(script, tmp_path):
    spec = importlib.util.spec_from_file_location(script.stem, script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.__doc__ and "--quick" in module.__doc__
    o = module.main(["--quick", "--out", str(tmp_path), "--quiet"])
    assert o.tables and all((tmp_path / f"{name}.csv").exists() for name in o.tables)
    assert all(path.exists() for path, _ in o.figures.values())


def test_an_amplitude_equal_to_rounding_is_not_larger():
    """The report said Fig. 8's "larger amplitude at 2b = 100 than 20 um" holds on 12.587446085710312 against
    12.58744608571029 (the same amplitude: backlash only shifts the response). "Larger" needs more than
    TREND_RTOL (1e-6) relative."""
    rows = pd.DataFrame({"backlash": [20.0, 100.0], "regime": ["periodic", "periodic"],
                         "amplitude": [12.58744608571029, 12.587446085710312], "peak": [1.0, 1.0],
                         "settling_time": [50.0, 50.0 + 1e-9]})
    trend = backlash_trend(rows)
    assert not trend["fig08 larger peak-to-peak"]
    assert not trend["fig08 longer transient"]
