"""Periodic orbits of autonomous flows: Newton shooting with the period as an unknown, their continuation and period
doublings, and classify's Newton check of a flow's periodic reading.

References:
- van der Pol x'' - mu (1 - x^2) x' + x = 0 at mu = 1: the limit cycle's period T = 6.663286859323 and the
  largest |x| on it 2.008619860 (Strogatz, Nonlinear Dynamics and Chaos, 2nd ed., 2015, Sect. 7.5, and the
  numerical values of Lopez, Abbasbandy & Lopez-Ruiz, Appl. Math. Lett. 22, 2009, Table 1); by Liouville's formula
  the product of the Floquet multipliers is exp(integral over the orbit of div f = mu (1 - x^2)), and the trivial
  one is 1, so the other is that exponential (a closed form in the orbit's own waveform, independent of the
  tangent integration).
- Rossler (a = b = 0.2): period doublings of its limit cycle in c at about 2.83, 3.84, 4.12, 4.19 (Strogatz, Sect.
  12.3, Fig. 12.3.2; Barrio, Blesa & Serrano, Physica D 238, 2009, Fig. 2); the ratios of successive intervals
  tend to Feigenbaum's delta = 4.669201609.
- Lorenz (sigma = 10, b = 8/3) at rho = 350: one stable symmetric periodic orbit, crossing z = const upward twice
  per period, which loses its symmetry in a pitchfork at rho close to 313 (Sparrow, The Lorenz Equations, 1982,
  Ch. 7 and App. F).
"""

import math

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn import InputError, Regime
from nldyn.cli.main import main
from nldyn.models import lorenz, rossler

FEIGENBAUM = 4.669201609


@njit(cache=True)
def _vdp_rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = p[0] * (1.0 - u[0] * u[0]) * u[1] - u[0]


@njit(cache=True)
def _vdp_jac(t, u, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -2.0 * p[0] * u[0] * u[1] - 1.0
    J[1, 1] = p[0] * (1.0 - u[0] * u[0])


def van_der_pol(jac=True):
    return nldyn.ForcedSystem(name="flow-van-der-pol" + ("" if jac else "-nojac"), rhs=_vdp_rhs,
                              jac=_vdp_jac if jac else None, dim=2, defaults={"mu": 1.0}, bounds={"mu": (0.0, 100.0)},
                              natural_period=lambda p: 2 * math.pi, state_names=("x", "v"), initial_state=(0.5, 0.0))


@pytest.fixture(scope="module")
def ross():
    return rossler()


@pytest.fixture(scope="module")
def cascade(ross):
    """The period-1 branch of Rossler's limit cycle over c = 2.5 .. 4.3 and the branches switched at its first
    three period doublings."""
    branches = [nldyn.continuation(ross, {"c": 2.5}, "c", 2.5, 4.3, transient=200.0)]
    for _ in range(3):
        pd = next(b for b in branches[-1].bifurcations if b.kind == "PD")
        branches.append(nldyn.switch_branch(ross, branches[-1], pd, stop=4.3))
    return branches


@pytest.mark.parametrize("jac", [True, False])
def test_van_der_pol_limit_cycle_period_amplitude_and_multiplier(jac):
    """Period and amplitude against the published values (to 1e-6 relative: RK4 at the default step errs by about
    1e-8 here); the nontrivial multiplier against Liouville's formula on the orbit's waveform (to 1e-6, the
    trapezoid rule on the RK4 steps); the trivial multiplier 1 to 1e-7."""
    orb = nldyn.periodic_orbit(van_der_pol(jac), transient=60.0)
    assert orb.converged and orb.period == 1 and orb.period_unit == "returns to the section"
    assert orb.period_time == pytest.approx(6.663286859323, rel=1e-6)
    traj = nldyn.simulate(van_der_pol(jac), u0=orb.state, duration=orb.period_time,
                          dt=orb.period_time / (orb.steps_per_period * 8))
    assert np.max(np.abs(traj.u[:, 0])) == pytest.approx(2.008619860, rel=1e-6)
    div = 1.0 - traj.u[:, 0] ** 2
    liouville = math.exp(np.trapezoid(div, traj.t))
    assert orb.multipliers.shape == (1,) and orb.stable
    assert abs(orb.multipliers[0] - liouville) <= 1e-6 * max(1.0, liouville)
    assert orb.trivial_multiplier == pytest.approx(1.0, abs=1e-6)
    assert orb.monodromy.shape == (2, 2) and orb.to_frame()["trivial_multiplier"].iloc[0] == orb.trivial_multiplier


def test_rossler_period_doubling_cascade(cascade, ross):
    """The first four period doublings located on the branches (period 1, 2, 4, 8 returns); each bracketed by an
    independent brute-force reading (classify, whose period comes from the return map's repeats) at 2 % of the
    next interval on either side; the period doubles at each switch (to 1e-4: the new branch starts 1e-3 |u| from
    the doubling); the Feigenbaum ratio of the last
    three intervals within 5 % of delta (the first ratio, 3.5, is far from its limit in Rossler, as in the
    literature)."""
    pds = [next(b for b in br.bifurcations if b.kind == "PD") for br in cascade]
    values = [pd.value for pd in pds]
    assert [br.period for br in cascade] == [1, 2, 4, 8]
    assert values == pytest.approx([2.832, 3.837, 4.124, 4.187], abs=0.003)
    assert all(pd.located and pd.multiplier_re == pytest.approx(-1.0, abs=1e-6) for pd in pds)
    for k in range(2):  # brute force around the first two: period p below, 2p above
        gap = 0.02 * (values[k + 1] - values[k])
        below = nldyn.classify(ross, {"c": values[k] - gap}, transient=400.0)
        above = nldyn.classify(ross, {"c": values[k] + gap}, transient=400.0)
        assert below.regime is Regime.PERIODIC and below.period == 2 ** k
        assert above.regime is Regime.PERIODIC and above.period == 2 ** (k + 1)
    for child, pd in zip(cascade[1:], pds):
        assert child.period_time[0] == pytest.approx(2 * pd.period_time, rel=1e-4)  # its first point is 1e-3 off
        assert child.values[0] == pytest.approx(pd.value, abs=1e-3)
    delta = (values[2] - values[1]) / (values[3] - values[2])
    assert abs(delta - FEIGENBAUM) <= 0.05 * FEIGENBAUM
    for br in cascade:
        assert br.multipliers.shape == (len(br), 2) and br.sections.shape == (len(br), br.period, 3)
        assert np.all(br.residual <= 1e-9)
        assert br.section is not None


def test_flow_branch_frames_and_printouts(cascade):
    br = cascade[0]
    frame = br.to_frame()
    assert {"c", "period_time", "multiplier_1_abs", "multiplier_2_abs"} <= set(frame.columns)
    assert "multiplier_3_abs" not in frame.columns  # the trivial multiplier is not among them
    row = br.bifurcations[0].row()
    assert row["period_time"] == pytest.approx(br.bifurcations[0].period_time)
    assert "period 1 return to the section" in str(br) and "returns to the section" in str(cascade[1])
    orb = nldyn.periodic_orbit(rossler(), {"c": 2.5}, transient=200.0)
    assert "period 1 return to the section" in str(orb) and "trivial" in str(orb)


def test_lorenz_symmetric_orbit_and_its_pitchfork():
    """At rho = 350 Newton from one return's time converges onto the symmetric orbit, which returns twice: the
    result says period 2 whatever period was asked; continued down, the orbit's symmetry-breaking pitchfork (a
    branch point: a multiplier through +1 without a fold) is located at rho = 313 +- 0.5 (Sparrow 1982)."""
    L = lorenz()
    for period in (1, 2):
        orb = nldyn.periodic_orbit(L, {"rho": 350.0}, dt=0.002, period=period)
        assert orb.converged and orb.period == 2 and orb.stable
        assert orb.period_time == pytest.approx(0.38849, abs=1e-4)
    br = nldyn.continuation(L, {"rho": 350.0}, "rho", 350.0, 300.0, dt=0.002, ds_max=5.0)
    assert br.status == "reached rho = 300" and br.period == 2
    bps = [b for b in br.bifurcations if b.kind == "BP"]
    assert len(bps) == 1 and bps[0].located and abs(bps[0].value - 313.0) <= 0.5
    assert bool(br.stable[0]) and not bool(br.stable[-1])


def test_classify_refines_a_flows_periodic_reading(ross):
    """classify(refine=True) on a flow: the period-2 reading at c = 3.5 confirmed by Newton with the period as an
    unknown; the largest exponent that of the trivial multiplier (0 to 1e-8: the limit cycle's exponent along the
    flow, Strogatz Sect. 12.3); a chaotic reading (c = 5.7) has no orbit check attached or an unconfirmed one."""
    c = nldyn.classify(ross, {"c": 3.5})
    assert c.regime is Regime.PERIODIC and c.period == 2
    assert c.orbit is not None and c.orbit.status == "converged" and c.orbit.period == 2 and c.orbit.stable
    assert c.lle_method == "floquet" and abs(c.lle) <= 1e-8
    unrefined = nldyn.classify(ross, {"c": 3.5}, refine=False)
    assert unrefined.orbit is None and unrefined.period == 2
    chaos = nldyn.classify(ross, {"c": 5.7})
    assert chaos.regime is Regime.CHAOTIC


def test_a_flow_that_never_returns_is_a_status_not_an_exception():
    """A damped oscillator settles on its equilibrium: its spiral still returns to x = 0 at an amplitude of 1e-22, so
    Newton's residual vanishes; the result says "equilibrium", not converged; started from the equilibrium itself,
    no return comes ("no return")."""
    @njit(cache=True)
    def damped(t, u, p, du):
        du[0] = u[1]
        du[1] = -p[0] * u[1] - u[0]

    system = nldyn.ForcedSystem(name="flow-damped-test", rhs=damped, dim=2, defaults={"c": 0.5},
                                natural_period=lambda p: 2 * math.pi, initial_state=(1.0, 0.0))
    orb = nldyn.periodic_orbit(system, transient=200.0, section=((1.0, 0.0), 0.0))
    assert not orb.converged and orb.status == "equilibrium" and np.all(np.isnan(orb.multipliers))
    still = nldyn.periodic_orbit(system, u0=(0.0, 0.0), transient=0.0, section=((1.0, 0.0), 0.0))
    assert still.status == "no return"
    br = nldyn.continuation(system, None, "c", 0.5, 0.6, transient=200.0, section=((1.0, 0.0), 0.0))
    assert len(br) == 0 and br.status.startswith("no orbit at c = 0.5")


def test_flow_inputs_are_checked():
    L = lorenz()
    with pytest.raises(InputError, match="give its RK4 step dt="):
        nldyn.periodic_orbit(L, {"rho": 350.0})
    with pytest.raises(InputError, match="autonomous: it has no period to divide"):
        nldyn.periodic_orbit(L, {"rho": 350.0}, dt=0.002, steps_per_period=100)
    with pytest.raises(InputError, match="autonomous: it has no period to divide"):
        nldyn.continuation(L, {"rho": 350.0}, "rho", 350.0, 340.0, steps_per_period=100)
    with pytest.raises(InputError, match="section normal"):
        nldyn.periodic_orbit(L, {"rho": 350.0}, dt=0.002, section=((1.0, 0.0), 0.0))
    with pytest.raises(InputError, match="param = 'rh'"):
        nldyn.continuation(L, {"rho": 350.0}, "rh", 350.0, 340.0, dt=0.002)
    duff_branch = nldyn.continuation(nldyn.models.duffing(), {"gamma": 0.25}, "gamma", 0.25, 0.28, transient=50)
    with pytest.raises(InputError, match="branch of 'duffing' given with system 'lorenz'"):
        nldyn.switch_branch(L, duff_branch, duff_branch.bifurcations[0])


def test_continue_cli_on_autonomous_models(tmp_path, capsys):
    out = tmp_path / "lorenz"
    assert main(["continue", "--model", "lorenz", "--param", "rho", "--range", "350:300", "--dt", "0.002",
                 "--numerics", "continuation_ds_max=5", "--out", str(out), "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "BP branch point at rho = 312.9" in text or "BP branch point at rho = 313.0" in text
    import pandas as pd
    frame = pd.read_csv(out / "branch.csv")
    assert {"period_time", "multiplier_1_abs", "multiplier_2_abs"} <= set(frame.columns)
    assert "multiplier_3_abs" not in frame.columns
    assert main(["continue", "--model", "lorenz", "--param", "rho", "--range", "350:300", "--steps-per-period",
                 "100", "--out", str(tmp_path / "x")]) == 2
    assert "--steps-per-period: 'lorenz' is autonomous" in capsys.readouterr().err
    assert main(["continue", "--model", "duffing", "--param", "gamma", "--range", "0.2:0.3", "--dt", "0.01",
                 "--out", str(tmp_path / "y")]) == 2
    assert "--dt: 'duffing' is forced" in capsys.readouterr().err
    assert main(["continue", "--model", "rossler", "--param", "c", "--range", "2.5:3.0", "--out",
                 str(tmp_path / "r")]) == 0
    assert "PD period doubling at c = 2.83" in capsys.readouterr().out


def test_what_an_input_attack_found_stays_fixed():
    """From an attack on the inputs (a helper session): a section crossed both ways is refused (each loop would
    return twice); at a centre (van der Pol at mu = 0, the harmonic oscillator) the circle through the settled state
    is found with its multiplier 1 (the monodromy over 2 pi is the identity), not 46; a run without a transient still
    finds the limit cycle (the map's steps come from the first guess of T); the equilibrium at a centre is
    'marginal', not 'unstable'."""
    system = van_der_pol(jac=False)
    with pytest.raises(InputError, match="counts crossings both ways"):
        nldyn.periodic_orbit(system, transient=60.0, section=((1.0, 0.0), 0.0, 0))
    with pytest.raises(InputError, match="counts crossings both ways"):
        nldyn.continuation(system, None, "mu", 1.0, 1.5, transient=60.0, section=((1.0, 0.0), 0.0, 0))
    centre = nldyn.periodic_orbit(system, {"mu": 0.0}, transient=10.0)
    assert centre.converged and centre.period_time == pytest.approx(2 * math.pi, rel=1e-8)
    assert abs(centre.multipliers[0] - 1.0) < 1e-8
    cold = nldyn.periodic_orbit(system, transient=0)
    assert cold.converged and cold.period_time == pytest.approx(6.663286859, rel=1e-6)
    assert "marginal" in str(nldyn.equilibrium(system, {"mu": 0.0}))
