"""Systems that are not shipped, read right: angle coordinates, the observable, labels that lead with the period.

The forced damped pendulum theta'' + c theta' + sin theta = F cos(w t), state (theta, omega), theta an angle:
- c = 0.2, w = 0.67, F = 1.2: the largest exponent is +0.124 +- 0.002 per unit time; with the
  unwrapped angle as the observable the 0-1 test read a drifting series and the label was "unresolved";
- Baker & Gollub, Chaotic Dynamics: an Introduction, 2nd ed. (1996), ch. 3, (1/q, w_D) = (0.5, 2/3): a
  period-2 libration at g = 1.07, a running (rotating) period-1 orbit at g = 1.35, a running period-2 orbit
  at g = 1.45 (after the period doubling of the running orbit) and the chaotic attractor at g = 1.5.
"""

import math

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn.analysis.deciding.regimes import Regime, display_label
from nldyn.analysis.signals.periodicity import detect_period, difference, rotations, wrap
from nldyn.analysis.signals.quasiperiodic import closed_curve_ratio, planar_view
from nldyn.reproduce.paper import compare, paper_words


@njit(cache=True)
def _pendulum_rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = -p[0] * u[1] - math.sin(u[0]) + p[1] * math.cos(p[2] * t)


@njit(cache=True)
def _pendulum_jac(t, u, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -math.cos(u[0])
    J[1, 1] = -p[0]


def _pendulum_period(p):
    return 2.0 * math.pi / p["w"]


def pendulum(angles=(0,)):
    return nldyn.ForcedSystem(name="pendulum", rhs=_pendulum_rhs, jac=_pendulum_jac, dim=2,
                              defaults={"c": 0.2, "F": 1.2, "w": 0.67}, period=_pendulum_period,
                              state_names=("theta", "omega"), state_units=("rad", "rad/time"), angles=angles)


BAKER_GOLLUB = {"c": 0.5, "w": 2.0 / 3.0}


def test_forced_pendulum_of_the_issue_is_chaotic_once_theta_is_an_angle():
    c = nldyn.classify(pendulum(), {"F": 1.2})
    assert c.observable == "omega"  # the first component that is not an angle
    assert c.regime is Regime.CHAOTIC and c.label == "chaotic"
    # measured: +0.124 +- 0.002 (tangent; the angle declaration cannot change the exponent)
    assert c.lle == pytest.approx(0.124, abs=0.006) and c.k01 > 0.9


@pytest.mark.parametrize("g, period, turns_per_period", [(1.07, 2, 0), (1.35, 1, 1), (1.45, 2, 1)])
def test_baker_gollub_orbits_periodic_with_their_rotations(g, period, turns_per_period):
    system = pendulum()
    c = nldyn.classify(system, {**BAKER_GOLLUB, "F": g})
    assert c.regime is Regime.PERIODIC and c.period == period
    assert abs(c.rotations) == turns_per_period * period
    assert c.label.startswith(f"period-{period} (")
    # independent check on a plain simulation from the final state: after p periods omega repeats and theta
    # has advanced by the counted whole turns
    tr = nldyn.simulate(system, {**BAKER_GOLLUB, "F": g}, u0=c.final_state, periods=4 * period)
    sec = tr.section
    assert abs(sec[-1, 1] - sec[-1 - period, 1]) < 1e-6 * 2 * math.pi
    assert (sec[-1, 0] - sec[-1 - period, 0]) / (2 * math.pi) == pytest.approx(c.rotations, abs=1e-6)
    # the stored section points are wrapped into [-pi, pi)
    assert np.all(np.abs(c.sections[:, 0]) <= math.pi)


def test_a_running_orbit_without_the_angle_declared_never_repeats():
    # the failure mode the declaration removes: the unwrapped angle grows by 2 pi per period
    c = nldyn.classify(pendulum(angles=()), {**BAKER_GOLLUB, "F": 1.35}, periods=100)
    assert c.regime is not Regime.PERIODIC and c.observable == "theta"


def test_baker_gollub_chaotic_attractor():
    c = nldyn.classify(pendulum(), {**BAKER_GOLLUB, "F": 1.5})
    assert c.regime is Regime.CHAOTIC and c.lle > 0


def test_sweep_takes_the_observable_and_reads_amplitudes_from_it():
    system = pendulum()
    sw = nldyn.sweep(system, "F", [1.35, 1.45], params=BAKER_GOLLUB, seeding="fixed", workers=1, progress=False,
                     observable="omega")
    df = sw.to_frame()
    assert list(df["period"]) == [1, 2] and list(df["observable"]) == ["omega", "omega"]
    for res, amp in zip(sw.results, df["amplitude"]):
        assert amp == res.extent[1, 1] - res.extent[0, 1]  # the range of omega, not of the unwrapped angle
    # the same orbit reached from initial states 2 pi apart is one attractor (sections compare modulo 2 pi)
    two = nldyn.sweep(system, "F", [1.45], params=BAKER_GOLLUB, seeding="fixed", workers=1, progress=False,
                      initial_conditions=np.array([[0.0, 0.0], [2 * math.pi, 0.0]]))
    assert list(two.to_frame()["attractor"]) == [0, 0] and list(two.to_frame()["coexisting"]) == [1, 1]


def test_the_observable_by_name_or_index_and_refusals():
    duff = nldyn.models.duffing()
    a = nldyn.classify(duff, {"gamma": 0.28}, observable=1)
    b = nldyn.classify(duff, {"gamma": 0.28}, observable=duff.state_names[1])
    assert a.observable == b.observable == duff.state_names[1] and a.amplitude == b.amplitude
    assert a.amplitude == a.extent[1, 1] - a.extent[0, 1]
    with pytest.raises(nldyn.InputError, match="observable = 2 for system 'duffing'; allowed: an index in"):
        nldyn.classify(duff, observable=2)
    with pytest.raises(nldyn.InputError, match="observable = 'z'"):
        nldyn.classify(duff, observable="z")
    with pytest.raises(nldyn.InputError, match="observable = 1.5; allowed"):
        nldyn.classify(duff, observable=1.5)
    for bad, match in ((0, "angles = 0; allowed: a tuple"), ((2,), "angles = 2"), ((0, "theta"), "twice")):
        with pytest.raises(nldyn.InputError, match=match):
            pendulum(angles=bad)
    assert pendulum(angles=("theta",)).angles == (0,)


def test_periodicity_modulo_two_pi():
    # a period-2 running orbit's section: theta advances by 2 pi per period, omega alternates
    theta = np.arange(20) * 2 * math.pi + np.where(np.arange(20) % 2, 0.3, -0.2)
    pts = np.column_stack([theta, np.where(np.arange(20) % 2, 1.0, 2.0)])
    assert detect_period(pts, 1e-9, 8, 1.0) is None  # as plain numbers it never repeats
    assert detect_period(pts, 1e-9, 8, 1.0, angles=(0,)) == 2
    assert np.allclose(difference(pts[1:], pts[:-1], (0,))[:, 0], np.where(np.arange(1, 20) % 2, 0.5, -0.5))
    w = wrap(np.array([[math.pi, 0.0], [-math.pi, 0.0], [7.0, 0.0]]), (0,))
    assert w[:, 0] == pytest.approx([-math.pi, -math.pi, 7.0 - 2 * math.pi])
    assert rotations(np.array([0.1, 0.0]), np.array([0.1 - 4 * math.pi, 0.0]), (0,)) == -2
    assert rotations(np.zeros(2), np.ones(2), ()) is None


def test_a_curve_winding_around_the_cylinder_is_a_closed_curve():
    # omega = 1 + 0.3 sin(theta) over theta in [-pi, pi): a torus section of a rotating response
    theta = np.linspace(-math.pi, math.pi, 200, endpoint=False)
    pts = np.column_stack([theta, 1.0 + 0.3 * np.sin(theta)])
    assert closed_curve_ratio(planar_view(pts, (0,))) < 1.05
    assert closed_curve_ratio(planar_view(pts, ())) > 1.6 or not np.isfinite(closed_curve_ratio(pts))


def test_labels_lead_with_the_period():
    assert display_label(Regime.PERIODIC, 1, 9) == "period-1 (9 maxima)"
    assert display_label(Regime.PERIODIC, 2, 1) == "period-2 (1 maximum)"
    assert display_label(Regime.CHAOTIC, None, None) == "chaotic"
    assert display_label(Regime.UNRESOLVED, 2, 3) == "unresolved"
    # once: Ueda's x'' + 0.05 x' + x^3 = 10 cos t was printed "3-cycle" although its period is 1
    ueda = nldyn.models.duffing()
    c = nldyn.classify(ueda, {"delta": 0.05, "alpha": 0.0, "beta": 1.0, "gamma": 10.0, "omega": 1.0})
    assert c.period == 1 and c.label == f"period-1 ({c.cycles} maxima)" and c.cycles == 3
    # the paper's vocabulary is a column of its own in the reproduction's comparison
    df = compare(c.to_frame().assign(Omega=0.8))
    assert df.loc[0, "paper_words"] == "3-cycle" and paper_words(None) == ""


def test_an_angle_is_never_the_observable_and_rows_describe_the_observable():
    system = pendulum()
    with pytest.raises(nldyn.InputError, match="observable = 'theta' is an angle"):
        nldyn.classify(system, {**BAKER_GOLLUB, "F": 1.35}, observable="theta")
    with pytest.raises(nldyn.InputError, match="every component is an angle"):
        nldyn.classify(pendulum(angles=(0, 1)), {**BAKER_GOLLUB, "F": 1.35})
    c = nldyn.classify(system, {**BAKER_GOLLUB, "F": 1.35})
    # a row's amplitude is the observable's (omega), not the unwrapped angle's (about 2 pi per period)
    assert c.row()["amplitude"] == c.amplitude == c.extent[1, 1] - c.extent[0, 1]
    assert c.to_frame().loc[0, "amplitude"] == c.amplitude
    # a one-period window of a forced system is a result (a sweep's warm-up runs exactly this)
    assert nldyn.classify(system, {**BAKER_GOLLUB, "F": 1.35}, transient=1, periods=1).period is None
    assert "2 maxima of omega" in str(c) or "1 maximum of omega" in str(c)
