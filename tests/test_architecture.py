"""The typed-result architecture: an analysis of our own swept without touching sweep code
(serial, 2 workers, Dask; checkpoints), a regime rule added through the public extension point, distinct
run statuses, the exact checkpoint round trip of a typed result, one run settings object, and a figure's
point integrated once."""

import dataclasses
import functools
import math

import numpy as np
import pandas as pd
import pytest
from numba import njit

import nldyn
from nldyn import InputError, Regime, RunSettings
from nldyn.analysis.deciding.regimes import DEFAULT_RULES, Facts, decide
from nldyn.analysis.deciding.study import study
from nldyn.models import linear_oscillator
from nldyn.results import PointResult, decode, encode

FAST = nldyn.DEFAULT_NUMERICS.replace(measure_periods=30, steps_per_section=64, transient_max_periods=200)


def assert_same_row(a: dict, b: dict) -> None:
    """Rows equal to the bit, NaN equal to NaN."""
    pd.testing.assert_frame_equal(pd.DataFrame([a]), pd.DataFrame([b]), check_exact=True)


# --- a toy analysis, written as a user would, following nldyn.protocol ----------------------
@dataclasses.dataclass(frozen=True)
class Amplitude(PointResult):
    """Peak-to-peak range of x after the transient, and the number of periods it was measured over."""

    peak_to_peak: float
    periods: int
    final_state: np.ndarray


def amplitude_only(system, params, *, settings) -> Amplitude:
    traj = nldyn.simulate(system, params, settings=settings.replace(transient="auto"))
    x = traj.u[traj.t >= traj.t[-1] / 2, 0]  # the second half: the linear oscillator has settled by then
    return Amplitude(float(x.max() - x.min()), traj.section.shape[0], traj.final_state)


def _closed_form_range(p) -> float:
    """2 X of the steady state (Rao, Mechanical Vibrations, eq. 3.29)."""
    z, wn, F, w = p["zeta"], p["omega_n"], p["F"], p["omega"]
    return 2.0 * F / math.hypot(wn * wn - w * w, 2.0 * z * wn * w)


def _amplitude_sweep(**kw):
    lin = linear_oscillator()
    return nldyn.sweep(lin, "omega", [0.5, 0.9, 1.3], params={"zeta": 0.2}, analyse=amplitude_only, periods=60,
                       numerics=FAST, progress=False, **kw)


@pytest.fixture(scope="module")
def amplitude_serial():
    return _amplitude_sweep(workers=1)


def test_a_new_analysis_is_swept_and_tabulated_from_its_fields(amplitude_serial):
    df = amplitude_serial.to_frame()
    assert list(df.columns[:9]) == ["index", "omega", "direction", "ic", "chain", "step", "peak_to_peak", "periods",
                                    "seeded_from"]
    assert "label" not in df and "attractor" not in df  # no classification, no attractor grouping
    lin = linear_oscillator()
    for _, row in df.iterrows():  # steady-state range against the closed form, 1e-3 relative (64 steps/period)
        expected = _closed_form_range(lin.params(zeta=0.2, omega=row["omega"]))
        assert row["peak_to_peak"] == pytest.approx(expected, rel=1e-3)
    assert (df["periods"] == 60).all()
    assert list(df["seeded_from"]) == ["initial condition", "previous point", "previous point"]


def test_the_new_analysis_is_bit_identical_with_two_workers_and_checkpoints(amplitude_serial, tmp_path):
    pooled = _amplitude_sweep(workers=2, checkpoint=tmp_path / "cp")
    pd.testing.assert_frame_equal(amplitude_serial.to_frame(), pooled.to_frame(), check_exact=True)
    resumed = _amplitude_sweep(workers=1, checkpoint=tmp_path / "cp", resume=True)
    assert resumed.meta["points_from_checkpoint"] == 3 and resumed.meta["points_computed"] == 0
    assert all(isinstance(r, Amplitude) for r in resumed.results)
    pd.testing.assert_frame_equal(amplitude_serial.to_frame(), resumed.to_frame(), check_exact=True)


def test_the_new_analysis_runs_on_dask(amplitude_serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        on_dask = _amplitude_sweep(scheduler=cluster.scheduler_address)
    assert "dask cluster" in on_dask.meta["where"]
    pd.testing.assert_frame_equal(amplitude_serial.to_frame(), on_dask.to_frame(), check_exact=True)


def not_annotated(system, params, *, settings):
    return amplitude_only(system, params, settings=settings)


def claims_amplitude(system, params, *, settings) -> Amplitude:
    return nldyn.classify(system, params, settings=settings)


def test_analyses_that_break_the_protocol_are_refused_by_name():
    lin = linear_oscillator()
    with pytest.raises(InputError, match="not_annotated must declare its result type"):
        nldyn.sweep(lin, "omega", [0.9], analyse=not_annotated, workers=1, progress=False)
    with pytest.raises(InputError, match="claims_amplitude returned a Classification.*promises a Amplitude"):
        nldyn.sweep(lin, "omega", [0.9], analyse=claims_amplitude, numerics=FAST, workers=1, progress=False)


# --- a regime rule added through the public extension point ----------------------------------------
def _facts(**kw):
    base = dict(period=None, cycles=None, loops=None, lle=0.3, zero_band=0.01, k01=0.2, spread=0.4,
                closed_curve=3.0, coordinate="x", numerics=nldyn.DEFAULT_NUMERICS, lle_twin=0.004, twin_band=0.01)
    return Facts(**{**base, **kw})


def positive_exponent_is_chaotic(f: Facts):
    """A stricter field's rule: a significantly positive exponent is chaos, whatever the 0-1 test says."""
    if not f.period and f.lle > f.zero_band:
        return Regime.CHAOTIC, f"exponent {f.lle:.3g} > {f.zero_band:.3g} (0-1 test not required)"
    return None


def test_default_rules_leave_a_positive_exponent_with_low_k_unresolved_when_the_twin_disagrees():
    """The tangent exponent is positive, the twin's is inside its band and K is low: no default rule decides
    (with the twin agreeing, chaotic_by_exponent would)."""
    regime, reason = decide(_facts())
    assert regime is Regime.UNRESOLVED and "no rule applies" in reason


def test_a_new_rule_is_one_function_in_the_rules_tuple():
    regime, reason = decide(_facts(), (positive_exponent_is_chaotic, *DEFAULT_RULES))
    assert regime is Regime.CHAOTIC and "0-1 test not required" in reason
    assert decide(_facts(period=1, cycles=2, lle=-0.1))[0] is Regime.PERIODIC  # periodic rules still apply


def every_response_unresolved(f: Facts):
    return Regime.UNRESOLVED, "rule under test: nothing is decided"


def test_a_rule_reaches_classify_and_sweeps_with_workers(spur):
    plain = nldyn.classify(spur, numerics=FAST)
    assert plain.regime is Regime.PERIODIC
    ruled = nldyn.classify(spur, numerics=FAST, rules=(every_response_unresolved, *DEFAULT_RULES))
    assert ruled.regime is Regime.UNRESOLVED and ruled.label == "unresolved"
    assert ruled.reasons[-1] == "rule under test: nothing is decided"
    # the same run (the plain label's exponent is its orbit's Floquet value, the ruled one keeps the window's)
    assert ruled.lle_twin == plain.lle_twin and np.array_equal(ruled.final_state, plain.final_state)
    assert plain.lle_method == "floquet" and ruled.lle == plain.evidence.tangent.value
    analyse = functools.partial(nldyn.classify, rules=(every_response_unresolved, *DEFAULT_RULES))
    sw = nldyn.sweep(spur, "Omega", [0.8, 1.2], analyse=analyse, numerics=FAST, workers=2, progress=False)
    assert (sw.to_frame()["label"] == "unresolved").all()
    assert "rules=(tests" in sw.analysis or "rules=(test_architecture" in sw.analysis


def bad(f):
    return "chaotic"


def test_a_rule_that_returns_garbage_is_named():
    with pytest.raises(InputError, match="rule 'bad' returned 'chaotic'"):
        decide(_facts(), (bad,))


# --- statuses: diverged and tangent overflow are distinct ---------------------------------------------
@njit
def _steep_rhs(t, u, p, du):
    du[0] = -u[0] + math.cos(t)


@njit
def _steep_jac(t, u, p, J):
    J[0, 0] = 1e300  # wrong on purpose: the tangent overflows while the state stays bounded


@njit
def _runaway_rhs(t, u, p, du):
    du[0] = u[0] * u[0] + math.cos(t)  # blows up in finite time from u = 1


def _one_dim(name, rhs, jac=None):
    return nldyn.ForcedSystem(name=name, rhs=rhs, jac=jac, dim=1,
                              defaults={"a": nldyn.Parameter("a", 1.0, 0.0, 2.0, "-", "unused")},
                              period=lambda p: 2 * math.pi, initial_state=(1.0,), state_names=("x",))


def test_tangent_overflow_is_its_own_status_with_its_own_reason():
    c = nldyn.classify(_one_dim("steep-jacobian", _steep_rhs, _steep_jac), transient=2, numerics=FAST)
    assert c.status == "tangent overflow" and c.regime is Regime.UNRESOLVED and c.diverged_at is None
    assert "tangent vector's growth" in c.reasons[0] and "state stayed finite" in c.reasons[0]
    assert np.all(np.isfinite(c.final_state)) and c.restart


def test_divergence_is_its_own_status_with_its_own_reason():
    c = nldyn.classify(_one_dim("runaway", _runaway_rhs), transient=2, numerics=FAST)
    assert c.status == "diverged" and c.regime is Regime.DIVERGED and c.label == "diverged"
    assert c.diverged_at is not None and 0 < c.diverged_at < 2 * 2 * math.pi
    assert "runaway_bound" in c.reasons[0] or "non-finite" in c.reasons[0]
    assert "tangent" not in c.reasons[0]


# --- the typed result round trip ---------------------------------------------------------------------
def test_a_classification_survives_its_checkpoint_record_exactly(spur):
    c = nldyn.classify(spur, spur.params(Omega=1.3), numerics=FAST, verify=True)
    fields, arrays = encode(c)
    back = decode(type(c), fields, arrays, spur)
    assert back.evidence is None and c.evidence is not None  # evidence is for interactive use only
    assert_same_row(dataclasses.replace(c, evidence=None).row(), back.row())
    for name in ("sections", "extent", "final_state"):
        assert np.array_equal(getattr(c, name), getattr(back, name))
    assert back.verification == c.verification and back.transient == c.transient
    assert back.regime is c.regime and back.params == c.params


def test_table_types_come_from_the_fields(spur):
    df = nldyn.classify(spur, numerics=FAST).to_frame()
    assert str(df["period"].dtype) == "Int64" and str(df["cycles"].dtype) == "Int64"
    assert {"regime", "label", "contact", "status", "decided_by", "transient_outcome", "fraction_contact"} <= set(df)
    assert df.loc[0, "contact"] in ("no impact", "single-sided impact", "double-sided impact")


# --- one run-settings object ------------------------------------------------------------------------
def test_settings_and_keywords_say_the_same_thing_once(spur):
    s = RunSettings(transient=30, periods=40, numerics=FAST)
    a = nldyn.classify(spur, settings=s)
    b = nldyn.classify(spur, transient=30, periods=40, numerics=FAST)
    assert_same_row(a.row(), b.row())
    lam = nldyn.lyapunov(spur, settings=s)
    assert lam.value == pytest.approx(a.evidence.tangent.value, abs=0)  # the same window, the same tangent
    with pytest.raises(InputError, match="either settings= or periods="):
        nldyn.classify(spur, settings=s, periods=10)
    with pytest.raises(InputError, match="transient = -1"):
        RunSettings(transient=-1)
    with pytest.raises(InputError, match="periods = 0"):
        RunSettings(periods=0)
    with pytest.raises(InputError, match="unknown run setting"):
        s.replace(period=3)


# --- a figure's point is integrated once ---------------------------------------------------------------
def test_a_study_is_the_classification_plus_the_run_it_was_read_from(spur):
    p = spur.params(Omega=1.3)
    st = study(spur, p, numerics=FAST)
    c = nldyn.classify(spur, p, numerics=FAST)
    assert_same_row(st.classification.row(), c.row())  # recording does not change a bit
    traj = st.trajectory
    assert np.array_equal(traj.u[0], spur.initial_state) and traj.t[0] == 0.0
    assert np.array_equal(traj.final_state, c.final_state)
    assert traj.u.shape[0] <= FAST.execution.max_record_rows
    assert traj.section_t[-1] == pytest.approx(traj.final_time)
    assert 0 < st.settling_time < traj.final_time


# --- the protocol's checks (found by an attack on the new inputs) ---------------------------------------
@dataclasses.dataclass(frozen=True)
class Clashing(PointResult):
    omega: float  # the swept parameter's name: its values would be overwritten
    final_state: np.ndarray


def clashing(system, params, *, settings) -> Clashing:
    return Clashing(1.0, np.array(system.initial_state))


@dataclasses.dataclass(frozen=True)
class Complex(PointResult):
    z: complex
    final_state: np.ndarray


def complex_result(system, params, *, settings) -> Complex:
    return Complex(1j, np.array(system.initial_state))


def needs_ten_periods(system, params, *, settings) -> Amplitude:
    if settings.periods is None or settings.periods < 10:
        raise InputError(f"needs_ten_periods: periods = {settings.periods}; allowed: >= 10")
    return amplitude_only(system, params, settings=settings)


def test_result_columns_may_not_take_a_parameter_or_sweep_column_name():
    lin = linear_oscillator()
    with pytest.raises(InputError, match=r"columns \['omega'\].*reserved: index, direction"):
        nldyn.sweep(lin, "omega", [0.9], analyse=clashing, workers=1, progress=False)


def test_result_types_that_cannot_be_tabulated_or_stored_are_refused_before_any_point():
    lin = linear_oscillator()
    with pytest.raises(InputError, match="field 'z' has type <class 'complex'>"):
        nldyn.sweep(lin, "omega", [0.9], analyse=complex_result, workers=1, progress=False)


def test_run_options_bound_in_the_partial_are_refused():
    lin = linear_oscillator()
    with pytest.raises(InputError, match=r"binds the run option\(s\) \['periods'\].*give them to the sweep"):
        nldyn.sweep(lin, "omega", [0.9], analyse=functools.partial(nldyn.classify, periods=50), periods=30,
                    workers=1, progress=False)


def test_the_warm_up_before_forking_does_not_impose_its_own_settings():
    lin = linear_oscillator()
    sw = nldyn.sweep(lin, "omega", [0.5, 0.9], params={"zeta": 0.2}, analyse=needs_ten_periods, periods=60,
                     numerics=FAST, workers=2, progress=False)
    assert len(sw.to_frame()) == 2


def test_a_resume_with_another_analysis_is_refused(tmp_path):
    lin = linear_oscillator()
    args = dict(params={"zeta": 0.2}, periods=60, numerics=FAST, workers=1, progress=False)
    nldyn.sweep(lin, "omega", [0.5, 0.9], analyse=amplitude_only, checkpoint=tmp_path / "cp", **args)
    with pytest.raises(InputError, match=r"belongs to a different sweep \(differs in: settings|analysis"):
        nldyn.sweep(lin, "omega", [0.5, 0.9], analyse=needs_ten_periods, checkpoint=tmp_path / "cp", resume=True,
                    **args)


def test_an_edited_analysis_module_changes_the_fingerprint(tmp_path, monkeypatch):
    import importlib
    import sys

    from nldyn.protocol import analysis_fingerprint

    source = (tmp_path / "my_analysis.py")
    body = ("import numpy as np\nfrom test_architecture import Amplitude\n\n"
            "def peak(system, params, *, settings) -> Amplitude:\n    return Amplitude({}, 1, np.zeros(2))\n")
    source.write_text(body.format("1.0"))
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("my_analysis")
    before = analysis_fingerprint(module.peak)
    source.write_text(body.format("2.0"))
    module = importlib.reload(module)
    after = analysis_fingerprint(module.peak)
    sys.modules.pop("my_analysis", None)
    assert before["name"] == after["name"] and before["fields"] == after["fields"]
    assert before["source"] != after["source"]


def mislabels_as_diverged(f: Facts):
    return Regime.DIVERGED, "says so"


def raises(f: Facts):
    return 1 / 0


def test_rules_cannot_claim_divergence_or_raise_anonymously():
    with pytest.raises(InputError, match="rule 'mislabels_as_diverged' returned Regime.DIVERGED"):
        decide(_facts(), (mislabels_as_diverged,))
    with pytest.raises(InputError, match="rule 'raises' raised ZeroDivisionError"):
        decide(_facts(), (raises,))
    with pytest.raises(InputError, match="PERIODIC for a response whose section does not repeat"):
        decide(_facts(), (lambda f: (Regime.PERIODIC, "no"),))


def test_system_diagnostics_may_not_overwrite_classification_columns(spur):
    sw = spur.switches
    for said in ({"lle": 99.0}, {"contact": {"a": 1}}):
        bad = dataclasses.replace(spur, name="spur-bad-describe",
                                  switches=nldyn.Switches(sw.function, sw.size, sw.region_names,
                                                          functools.partial(_constant, said)))
        with pytest.raises(InputError, match="Switches.describe returned"):
            nldyn.classify(bad, transient=5, periods=10, numerics=FAST)


def _constant(value, fractions):
    return value


def test_the_shipped_result_types_pass_their_own_check():
    from nldyn.analysis.deciding.study import Study
    from nldyn.results import check_result_type

    for cls in (nldyn.Classification, Study, Amplitude):
        check_result_type(cls)  # a nested type's evidence and trajectory are neither tabulated nor stored


def test_sweeps_name_the_shipped_analysers_as_a_user_writes_them():
    import functools

    from nldyn.protocol import analysis_name, shown_name

    assert shown_name(analysis_name(functools.partial(nldyn.classify, evidence=False))) == "classify"
    assert shown_name(analysis_name(nldyn.periodic_orbit)) == "periodic_orbit"
