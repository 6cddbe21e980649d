"""Discrete maps u[n+1] = f(n, u[n], p): the shipped logistic, Hénon and standard maps held to closed forms and
published values, and a map of a user's own through every analyser (classify, exponents, periodic orbits,
continuation, sweeps with workers and checkpoints, the command line).

References and tolerances:
- logistic map x -> r x (1 - x) (May 1976, Nature 261, 459): fixed point 1 - 1/r with multiplier 2 - r, its
  2-cycle's multiplier 4 + 2 r - r^2, period doublings at r = 3 and 1 + sqrt 6 (to 1e-8 by continuation), at
  3.5441 and 3.5644 (Feigenbaum 1978, J. Stat. Phys. 19, 25), the period-3 window from its fold at 1 + sqrt 8 (to
  1e-8 by continuation; Saha & Strogatz 1995) to 3.8415,
  exponent ln 2 at r = 4 (within 3 standard errors);
- Hénon map (Hénon 1976, Commun. Math. Phys. 50, 69) at a = 1.4, b = 0.3: exponents 0.41922 and -1.62319
  (Sprott, Chaos and Time-Series Analysis, Oxford 2003, appendix A.1.2; within 3 standard errors plus the 5e-6 of
  the quoted digits); their sum is ln |b| (det J = -b) to 1e-9; its fixed point loses stability through -1 at
  a = 3 (1 - b)^2 / 4 (to 1e-8);
- standard map (Chirikov 1979, Phys. Rep. 52, 263): det J = 1, so the two exponents sum to 0 (to 1e-9); at
  K = 10 the exponent is within 3 standard errors of an independent plain-Python tangent iteration and within
  0.05 of Chirikov's large-K estimate ln(K / 2); a curve around its elliptic fixed point (pi, 0) at K = 0.5 is
  quasi-periodic.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn.errors import InputError
from nldyn.models import henon, logistic, standard_map

SQRT6 = 1.0 + math.sqrt(6.0)


@pytest.mark.parametrize("r, label", [(2.8, "period-1"), (2.95, "period-1"), (3.2, "period-2"), (3.5, "period-4"),
                                      (3.555, "period-8"), (3.835, "period-3"), (3.9, "chaotic"), (4.0, "chaotic")])
def test_the_logistic_bifurcation_diagram_is_labelled_by_its_closed_forms(r, label):
    # windows: period 1 below 3, 2 up to 1 + sqrt 6, 4 up to 3.5441, 8 up to 3.5644 (Feigenbaum 1978), the
    # period-3 window from 1 + sqrt 8 = 3.8284 to 3.8415; r = 2.95 has multiplier -0.95 (a slow, alternating approach)
    c = nldyn.classify(logistic(), {"r": r})
    assert c.label == label, c.explain()
    assert c.period_unit == "iterations" and c.cycles is None


@pytest.mark.parametrize("r", [2.5, 2.9, 3.2, 3.4])
def test_periodic_exponents_are_the_multipliers_closed_forms(r):
    c = nldyn.classify(logistic(), {"r": r})
    mu, p = (2.0 - r, 1) if r < 3 else (4.0 + 2.0 * r - r * r, 2)
    assert c.lle_method == "floquet"
    assert c.lle == pytest.approx(math.log(abs(mu)) / p, abs=1e-9)


def test_the_logistic_exponent_at_r_4_is_ln_2():
    lam = nldyn.lyapunov(logistic(), {"r": 4.0}, periods=40000, transient=100)
    assert abs(lam.value - math.log(2.0)) < 3 * lam.error
    assert lam.error < 2e-3


def test_the_logistic_period_doublings_are_located_to_1e_8_by_continuation():
    m = logistic()
    first = nldyn.continuation(m, None, "r", 2.5, 3.3)
    pd = [b for b in first.bifurcations if b.kind == "PD"]
    assert len(pd) == 1 and abs(pd[0].value - 3.0) < 1e-8
    second = nldyn.switch_branch(m, first, pd[0], stop=3.5)
    assert second.period == 2
    pd2 = [b for b in second.bifurcations if b.kind == "PD"]
    assert len(pd2) == 1 and abs(pd2[0].value - SQRT6) < 1e-8


def test_the_period_3_window_opens_at_its_fold_1_plus_sqrt_8():
    # the stable and the unstable 3-cycle are born together in a saddle-node at r = 1 + sqrt 8 (Saha & Strogatz 1995,
    # Math. Mag. 68, 42): continued down from inside the window, the branch folds back there, multiplier +1
    branch = nldyn.continuation(logistic(), None, "r", 3.835, 3.82, period=3)
    fold = [b for b in branch.bifurcations if b.kind == "SN"]
    assert len(fold) == 1 and abs(fold[0].value - (1.0 + math.sqrt(8.0))) < 1e-8
    assert branch.period_unit == "iterations" and "period 3 iterations" in str(branch)


def test_the_henon_exponents_are_the_published_ones_and_sum_to_ln_b():
    spec = nldyn.lyapunov_spectrum(henon(), {"a": 1.4, "b": 0.3}, periods=100000, transient=1000)
    for value, error, published in zip(spec.exponents, spec.errors, (0.41922, -1.62319)):
        assert abs(value - published) <= 3 * error + 5e-6, (value, error, published)
    assert spec.total == pytest.approx(math.log(0.3), abs=1e-9)


def test_the_henon_fixed_point_doubles_where_the_closed_form_says():
    b = 0.3
    branch = nldyn.continuation(henon(), {"b": b}, "a", 0.1, 0.5)
    pd = [x for x in branch.bifurcations if x.kind == "PD"]
    assert len(pd) == 1 and abs(pd[0].value - 3 * (1 - b) ** 2 / 4) < 1e-8


def test_a_henon_periodic_orbit_is_the_closed_form_fixed_point():
    a, b = 0.2, 0.3
    orbit = nldyn.periodic_orbit(henon(), {"a": a, "b": b})
    x = (-(1 - b) + math.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    np.testing.assert_allclose(orbit.state, [x, b * x], rtol=0, atol=1e-12)
    expected = np.linalg.eigvals(np.array([[-2 * a * x, 1.0], [b, 0.0]]))
    np.testing.assert_allclose(sorted(np.abs(orbit.multipliers)), sorted(np.abs(expected)), atol=1e-9)


def _plain_standard_map_exponent(K: float, n: int, u0=(0.5, 0.5)) -> float:
    """The largest exponent of the standard map by a plain Python tangent iteration (no nldyn code)."""
    theta, p = u0
    v = np.array([1.0, 0.0])
    total = 0.0
    for _ in range(n):
        c = K * math.cos(theta)
        v = np.array([(1 + c) * v[0] + v[1], c * v[0] + v[1]])
        norm = math.hypot(v[0], v[1])
        total += math.log(norm)
        v /= norm
        p = p + K * math.sin(theta)
        theta = (theta + p) % (2 * math.pi)
        p = (p + math.pi) % (2 * math.pi) - math.pi
    return total / n


def test_the_standard_map_is_area_preserving_and_its_exponent_matches_an_independent_one():
    K = 10.0
    spec = nldyn.lyapunov_spectrum(standard_map(), {"K": K}, periods=100000, transient=100)
    assert spec.total == pytest.approx(0.0, abs=1e-9)
    reference = _plain_standard_map_exponent(K, 200000)  # its own statistical error is about 2e-3
    assert abs(spec.exponents[0] - reference) < 3 * math.hypot(spec.errors[0], 2e-3)
    assert abs(spec.exponents[0] - math.log(K / 2)) < 0.05


def test_an_invariant_curve_of_the_standard_map_is_quasi_periodic():
    c = nldyn.classify(standard_map(), {"K": 0.5}, u0=(math.pi + 0.5, 0.0))
    assert c.label == "quasi-periodic", c.explain()
    chaotic = nldyn.classify(standard_map(), {"K": 10.0}, u0=(0.5, 0.5))
    assert chaotic.label == "chaotic"


@njit(cache=True)
def _user_henon(n, u, p, out):  # no Jacobian: central differences of the map
    out[0] = 1.0 - p[0] * u[0] * u[0] + u[1]
    out[1] = p[1] * u[0]


def _user_map():
    return nldyn.discrete_map("test-user-henon", _user_henon, 2, {"a": 1.4, "b": 0.3}, initial_state=(0.1, 0.1))


def test_a_users_map_without_a_jacobian_gives_the_shipped_maps_exponents():
    kw = dict(periods=20000, transient=100)
    mine = nldyn.lyapunov_spectrum(_user_map(), **kw)
    shipped = nldyn.lyapunov_spectrum(henon(), **kw)
    np.testing.assert_allclose(mine.exponents, shipped.exponents, rtol=0, atol=1e-6)  # the difference Jacobian
    assert mine.method != shipped.method


def test_a_map_sweep_is_the_same_to_the_bit_with_workers_and_after_a_resume(tmp_path):
    values = np.linspace(2.9, 3.9, 6)
    serial = nldyn.sweep(logistic(), "r", values, workers=1)
    pooled = nldyn.sweep(logistic(), "r", values, workers=2, checkpoint=tmp_path / "ck")
    resumed = nldyn.sweep(logistic(), "r", values, workers=1, checkpoint=tmp_path / "ck", resume=True)
    for other in (pooled, resumed):
        a, b = serial.to_frame(), other.to_frame()
        assert list(a["label"]) == list(b["label"])
        np.testing.assert_array_equal(a["lle"].to_numpy(), b["lle"].to_numpy())
        np.testing.assert_array_equal(a["final_x"].to_numpy(), b["final_x"].to_numpy())
    assert list(serial.to_frame()["label"])[:3] == ["period-1", "period-2", "period-2"]


def test_the_command_line_sweeps_a_shipped_map(tmp_path):
    from nldyn.cli import main

    assert main(["sweep", "--model", "henon", "--param", "a", "--range", "0.2:1.4:4", "--out", str(tmp_path),
                 "--no-plots", "--quiet"]) == 0
    import pandas as pd

    table = pd.read_csv(tmp_path / "sweep.csv")
    assert list(table["label"]) == ["period-1", "period-2", "period-4", "chaotic"]


@pytest.mark.parametrize("fields, named", [({"period": lambda p: 1.0}, "period"), ({"natural_period": lambda p: 1.0},
                                           "natural_period"), ({"discrete": "yes"}, "discrete")])
def test_a_map_with_flow_fields_is_refused_by_name(fields, named):
    with pytest.raises(InputError, match=named):
        nldyn.ForcedSystem(name="bad-map", rhs=_user_henon, dim=2, defaults={"a": 1.4, "b": 0.3},
                           **{"discrete": True, **fields})


def test_a_map_refuses_a_step_size_and_a_half_step_check():
    with pytest.raises(InputError, match="steps_per_period"):
        nldyn.classify(logistic(), steps_per_period=4)
    with pytest.raises(InputError, match="no step to halve"):
        nldyn.classify(logistic(), verify=True)


@njit(cache=True)
def _escaping(n, u, p, out):
    out[0] = u[0] * u[0] + p[0]


def test_an_escaping_map_is_a_diverged_result_not_an_exception():
    m = nldyn.discrete_map("test-escaping", _escaping, 1, {"c": 1.0})
    c = nldyn.classify(m)
    assert c.regime is nldyn.Regime.DIVERGED and c.status == "diverged"


def test_a_maps_branch_figure_counts_iterations():
    import nldyn.plot

    branch = nldyn.continuation(logistic(), None, "r", 2.5, 3.3)
    fig = nldyn.plot.branches([branch], system=logistic())
    assert any(leg.get_title().get_text() == "period-p (iterations)" for leg in fig.legends)
    assert fig.axes[0].get_ylabel().startswith("x at each iteration")
