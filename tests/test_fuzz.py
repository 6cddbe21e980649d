"""Every public entry point, fuzzed with hypothesis over the types a careless or hostile user passes.

Each test starts from a cheap valid call and replaces one argument by a drawn value: None, booleans, huge and
negative integers (10**400 too), every float (nan, inf, subnormal), complex numbers, Fractions, Decimals, numpy
scalars and 0-d arrays of all of them, strings, bytes, nested lists, tuples and dicts, arbitrary objects and
callables. The only allowed outcomes are

- a result (the value was a valid one, perhaps of another type than documented: ``np.int64(3)`` periods);
- an :class:`nldyn.InputError` whose message names the argument;
- the call still running after ``BUDGET_S`` seconds: the value passed validation and started a real
  computation (``periods=10**6`` is valid), which is then stopped. Each call runs in a forked child
  (tests/_budget.py), so a killed computation leaves nothing behind; the per-call budget keeps the test inside
  CI. A hang inside validation would show as accepted here, which is why validation is also tested directly
  (test_reliability.py).

Anything else (a TypeError, an OverflowError, a numba typing error, a KeyError, ...) fails the test with the
argument and value that raised it. Examples are drawn from a fixed seed (``derandomize``), so a CI run is
reproducible; the numbers of examples are sized to keep this file under about a minute.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from _budget import run_forked, run_here
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import nldyn
from nldyn.models import duffing

BUDGET_S = 1.0
DUFF = duffing()
CHEAP = dict(transient=2, periods=4, steps_per_period=64)


def _scalars():
    plain = st.one_of(
        st.none(), st.booleans(),
        st.integers(-(2**70), 2**70), st.sampled_from([0, 1, -1, 2**63 - 1, 2**63, 2**64, 10**400, -(10**400)]),
        st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.5, 1e-300, 5e-324, 1e300, -0.0]),
        st.complex_numbers(max_magnitude=1e6), st.fractions(max_denominator=7),
        st.decimals(allow_nan=True, allow_infinity=True, places=3),
        st.text(max_size=6), st.sampled_from(["3", "0.7", "nan", "inf", "1e400", "", " ", "gamma", "x" * 200]),
        st.binary(max_size=3),
    )
    numpy_scalar = st.tuples(
        st.sampled_from([np.int8, np.int32, np.int64, np.uint64, np.float16, np.float32, np.float64,
                         np.complex128, np.bool_]),
        st.one_of(st.integers(-3, 300), st.floats(-1e3, 1e3), st.just(math.nan), st.just(math.inf)),
    ).map(lambda tv: _numpy(*tv))
    zero_d = st.one_of(st.integers(-3, 300), st.floats(allow_nan=True), st.booleans()).map(np.array)
    odd = st.sampled_from([object(), print, lambda *a: 1.0, type, Ellipsis, NotImplemented, range(3), {1, 2}])
    return st.one_of(plain, numpy_scalar, zero_d, odd)


def _numpy(kind, value):
    with np.errstate(all="ignore"):
        try:
            return kind(value)
        except (OverflowError, ValueError):
            return kind(0)


SCALARS = _scalars()
HOSTILE = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.lists(inner, max_size=3).map(tuple),
                            st.dictionaries(st.one_of(st.text(max_size=6), st.integers(-2, 5)), inner, max_size=3),
                            st.lists(st.floats(-10, 10), min_size=0, max_size=6).map(np.array),
                            st.lists(st.lists(st.floats(-10, 10), min_size=2, max_size=2), max_size=3).map(np.array)),
    max_leaves=6,
)
EXAMPLES = 30
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _short(obj, width: int = 120) -> str:
    text = " ".join((obj if isinstance(obj, str) else repr(obj)).split())
    return text if len(text) <= width else text[:width] + "..."


def _outcome(call, name: str, value, names=(), forked: bool = True):
    """Run ``call`` (in a forked child within the budget, or here if not ``forked``: constructors that compute
    nothing); fail unless it returns, runs over budget, or raises an InputError naming ``name`` (or one of
    ``names``)."""
    report = run_forked(call, BUDGET_S) if forked else run_here(call)
    if report["outcome"] != "raised":
        return report["outcome"]
    text = report["message"]
    if not report["input_error"]:
        raise AssertionError(f"{name}={_short(value)} raised {report['type']}: {_short(text)} at "
                             f"{_short(report['where'], 300)}")
    wanted = (name, name.replace("_", "-"), *names)
    if not any(w in text for w in wanted):
        raise AssertionError(f"{name}={_short(value)}: the InputError does not name it: {_short(text)}")
    return "refused"


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    """The kernels the cheap calls use, compiled before any budget runs (a cold compile takes 10-30 s)."""
    nldyn.simulate(DUFF, periods=2, steps_per_period=64)
    nldyn.classify(DUFF, **CHEAP)
    nldyn.poincare(DUFF, points=4, transient=2, steps_per_period=64)
    nldyn.lyapunov_spectrum(DUFF, periods=4, transient=2, steps_per_period=64)
    nldyn.periodic_orbit(DUFF, transient=2, steps_per_period=64)


def _fuzz(function, base: dict, *, names=(), examples: int = EXAMPLES, forked: bool = True, **extra_names):
    """Hypothesis tests of ``function(**base)`` with each keyword of ``base`` replaced in turn by drawn values;
    fails listing every argument and value whose outcome is not allowed."""
    escaped = []
    for key in sorted(base):  # every key of every call, then one assertion listing all that escaped
        check = _checker(function, base, key, names + tuple(extra_names.get(key, ())), escaped, forked)
        settings(SETTINGS, max_examples=examples)(given(value=HOSTILE)(check))()
    assert not escaped, f"{len(escaped)} inputs escaped:\n" + "\n".join(dict.fromkeys(escaped))


def _checker(function, base, key, names, escaped, forked):
    def check(value):
        kwargs = dict(base, **{key: value})
        try:
            _outcome(lambda: function(**kwargs), key, value, names=names, forked=forked)
        except AssertionError as exc:
            escaped.append(str(exc).splitlines()[0])
    return check


def test_simulate_takes_any_value_or_names_it():
    _fuzz(lambda **k: nldyn.simulate(DUFF, **k),
          dict(params=None, periods=2, steps_per_period=64, duration=None, dt=None, u0=None, t0=0.0, record=True,
               record_every=None, numerics=None, settings=None),
          params=("gamma", "omega", "delta", "alpha", "beta", "param"))


def test_classify_takes_any_value_or_names_it():
    _fuzz(lambda **k: nldyn.classify(DUFF, **k),
          dict(params=None, transient=2, periods=4, steps_per_period=64, u0=None, dt=None, section=None,
               observable=None, verify=False, refine=False, evidence=True, numerics=None, settings=None),
          params=("gamma", "omega", "delta", "alpha", "beta", "param"))


def test_sweep_takes_any_value_or_names_it(tmp_path):
    _fuzz(lambda **k: nldyn.sweep(DUFF, "omega", **k),
          dict(values=[1.0, 1.1], params=None, direction="up", seeding="continue", initial_conditions=None,
               ic_box=None, transient=2, periods=4, steps_per_period=64, observable=None, coordinate=None,
               workers=1, scheduler_timeout=10.0, checkpoint=None, resume=False, progress=False, param2=None,
               values2=None, verify=False, refine=False, numerics=None, section=None, dt=None),
          params=("gamma", "omega", "delta", "alpha", "beta", "param"), values=("omega",), values2=("param2",),
          param2=("values2",))


def test_periodic_orbit_and_continuation_take_any_value_or_name_it():
    _fuzz(lambda **k: nldyn.periodic_orbit(DUFF, **k),
          dict(params=None, period=1, u0=None, tol=None, max_iter=None, transient=2, steps_per_period=64,
               observable=None, numerics=None),
          params=("gamma", "omega", "delta", "alpha", "beta"))
    _fuzz(lambda **k: nldyn.continuation(DUFF, **k),
          dict(params=None, param="gamma", start=0.3, stop=0.31, period=1, ds=None, ds_min=None, ds_max=None,
               max_steps=2, tol=None, transient=2, steps_per_period=64, u0=None, observable=None, numerics=None),
          names=("continuation",), params=("gamma", "omega", "delta", "alpha", "beta"),
          start=("stop", "range"), stop=("start", "range"), ds=("ds_",), ds_min=("ds",), ds_max=("ds",))


def test_exponents_and_sections_take_any_value_or_name_them():
    _fuzz(lambda **k: nldyn.lyapunov_spectrum(DUFF, **k),
          dict(params=None, periods=4, transient=2, steps_per_period=64, u0=None, dt=None, duration=None,
               rtol=None, numerics=None),
          params=("gamma", "omega", "delta", "alpha", "beta"))
    _fuzz(lambda **k: nldyn.lyapunov(DUFF, **k),
          dict(method="tangent", periods=4, transient=2, steps_per_period=64, rtol=None))
    _fuzz(lambda **k: nldyn.poincare(DUFF, **k),
          dict(points=4, every="period", transient=2, steps_per_period=64, u0=None, dt=None, section=None,
               numerics=None))
    _fuzz(lambda **k: nldyn.event_section(DUFF, **k),
          dict(normal=(1.0, 0.0), offset=0.0, direction=1, dt=0.05, duration=20.0, transient=0.0, u0=None))
    _fuzz(lambda **k: nldyn.zero_one_test(**k), dict(phi=np.sin(np.arange(400) * 0.3), n_frequencies=8, seed=0))


def test_the_value_types_take_any_value_or_name_it():
    fields = {f: getattr(nldyn.DEFAULT_NUMERICS, f) for f in nldyn.DEFAULT_NUMERICS.__dataclass_fields__}
    _fuzz(lambda **k: nldyn.Numerics(**k), fields, forked=False)
    _fuzz(lambda **k: nldyn.RunSettings(**k),
          dict(u0=None, transient="auto", periods=None, steps_per_period=None, dt=None, section=None,
               observable=None), forked=False)
    _fuzz(lambda **k: nldyn.Hyperplane(**k), dict(normal=(1.0, 0.0), offset=0.0, direction=1), forked=False)
    _fuzz(lambda **k: nldyn.Range(**k), dict(low=0.1, high=1.0, log=False), forked=False)
    _fuzz(lambda **k: nldyn.Parameter(**k),
          dict(name="k", default=1.0, lower=0.0, upper=2.0, unit="N/m", description="", provenance="",
               choices=None, integer=False), forked=False)
    _fuzz(lambda **k: DUFF.params(**k), dict(gamma=0.3, omega=1.0), forked=False)


def test_a_system_takes_any_value_or_names_it():
    from nldyn.models.duffing import rhs

    _fuzz(lambda **k: nldyn.ForcedSystem(**k),
          dict(name="fuzzed", rhs=rhs, dim=2, defaults=dict(DUFF.defaults), period=DUFF.period, bounds=None,
               jac=None, excitation=None, switches=None, prepare=None, sections_per_period=None,
               natural_period=None, decay_time=None, state_names=None, initial_state=None, description="",
               time_scale=None, state_units=None, angles=()), forked=False)


def test_branches_take_any_value_or_name_it():
    _fuzz(lambda **k: nldyn.continue_branches(DUFF, **k),
          dict(params=None, param="gamma", start=0.3, stop=0.31, starts=[[0.0, 0.0]], transient=2,
               steps_per_period=64, workers=1, progress=False, checkpoint=None, resume=False, scheduler_timeout=10.0,
               max_steps=2),
          examples=EXAMPLES // 3, names=("continuation", "branch"), params=("gamma", "omega", "delta", "alpha", "beta"),
          start=("stop", "range"), stop=("start", "range"))
    branch = nldyn.continuation(DUFF, None, "gamma", 0.3, 0.31, max_steps=2, transient=2, steps_per_period=64)
    _fuzz(lambda **k: nldyn.switch_branch(DUFF, **k), dict(branch=branch, at=None, stop=None),
          examples=EXAMPLES // 3, names=("at", "branch", "bifurcation"))


def test_calibrate_takes_any_value_or_names_it():
    fast = nldyn.DEFAULT_NUMERICS.replace(measure_periods=20, transient_max_periods=40, twin_exponent=False,
                                          steps_per_section=64)
    _fuzz(lambda **k: nldyn.calibrate(DUFF, **k),
          dict(space={"delta": nldyn.Range(0.1, 0.5)}, target=lambda df: 1.0, values=[0.2, 0.25], param="gamma",
               budget=2, holdout=None, holdout_top=1, overfit_margin=0.1, numerics=fast, workers=1, checkpoint=None,
               resume=False, seed=0, progress=False),
          examples=EXAMPLES // 3, names=("calibrat",), space=("delta", "Range", "parameter"),
          values=("gamma", "parameter"), target=("score",))


def test_the_figures_take_any_value_or_name_it():
    sw = nldyn.sweep(DUFF, "omega", [1.0, 1.1], transient=2, periods=4, steps_per_period=64, workers=1,
                     progress=False)
    traj = nldyn.simulate(DUFF, periods=12, steps_per_period=64)
    branch = nldyn.continuation(DUFF, None, "gamma", 0.3, 0.31, max_steps=2, transient=2, steps_per_period=64)
    for figure, base in ((nldyn.plot.bifurcation, dict(sw=sw, coordinate=None, direction=None, branches=None)),
                         (nldyn.plot.regime_strip, dict(sw=sw)), (nldyn.plot.exponent, dict(sw=sw)),
                         (nldyn.plot.regime_map, dict(sw=sw, direction=None, ic=0)),
                         (nldyn.plot.response, dict(traj=traj, steady_periods=10, title=None)),
                         (nldyn.plot.branches, dict(branches=[branch], coordinate=None, y="section", ax=None,
                                                    system=None))):
        _fuzz(_closing(figure), base, examples=EXAMPLES // 4, names=("sweep", "Sweep", "trajectory", "Trajectory",
                                                                      "branch", "2-D", "param2"))


def _closing(figure):
    import matplotlib.pyplot as plt

    def draw(**kwargs):
        fig = figure(**kwargs)
        plt.close(fig)
    return draw
