"""Bifurcation curves of periodic orbits in two parameters (nldyn.bifurcation_curve) and their codimension-2 points.

References:
- damped Mathieu x'' + c x' + (1 + eps cos(Omega t)) x = 0: the boundary of its first instability tongue (Omega near
  2, a multiplier -1 of the trivial orbit: period doubling) is where the Hill determinant of the 2T-periodic
  Fourier series x = sum over odd n of a_n cos(n Omega t / 2) + b_n sin(n Omega t / 2) vanishes (Nayfeh & Mook,
  Nonlinear Oscillations, 1979, sec. 5.2.4; the determinant is built in the test, 12 harmonics: converged to
  1e-14);
- hardening Duffing x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t): first-order harmonic balance
  x = A cos(omega t - phi) gives A^2 [(alpha - omega^2 + 3/4 beta A^2)^2 + (delta omega)^2] = gamma^2 (Nayfeh & Mook
  1979, sec. 4.1); its two fold curves in (omega, gamma) meet at the cusp where F = dF/ds = d2F/ds2 = 0 (s = A^2):
  omega_c = (sqrt(3) delta + sqrt(3 delta^2 + 4 alpha)) / 2, s_c = 2 delta omega_c / (sqrt(3) 3/4 beta),
  gamma_c^2 = s_c [(3/8 beta s_c)^2 + (delta omega_c)^2] (derived in the test's docstring).
"""

import math

import numpy as np
import pytest
from numba import njit
from scipy.optimize import brentq

import nldyn
from nldyn import InputError
from nldyn.models import duffing

HARD = dict(delta=0.1, alpha=1.0, beta=0.05, gamma=0.5)  # hardening Duffing, as in tests/test_sweeps.py
C_MATHIEU = 0.1


@njit(cache=True)
def _mathieu_rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = -p[0] * u[1] - (1.0 + p[1] * math.cos(p[2] * t)) * u[0]


@njit(cache=True)
def _mathieu_jac(t, u, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -(1.0 + p[1] * math.cos(p[2] * t))
    J[1, 1] = -p[0]


def mathieu():
    return nldyn.ForcedSystem(name="damped-mathieu-test", rhs=_mathieu_rhs, jac=_mathieu_jac, dim=2,
                              period=lambda p: 2 * math.pi / p["Omega"],
                              defaults={"c": C_MATHIEU, "eps": 0.0, "Omega": 2.0},
                              bounds={"eps": (-5.0, 5.0), "Omega": (0.1, 10.0)}, initial_state=(0.1, 0.0))


def hill_determinant(eps: float, Omega: float, c: float = C_MATHIEU, harmonics: int = 12) -> float:
    """det of the real Hill matrix of the 2T-periodic solutions (odd multiples of Omega / 2)."""
    n = np.arange(1, 2 * harmonics, 2)
    k = n.size
    H = np.zeros((2 * k, 2 * k))  # rows/cols: a_1, b_1, a_3, b_3, ...
    for i, m in enumerate(n):
        w = m * Omega / 2.0
        H[2 * i, 2 * i] = 1.0 - w * w          # cos(m Omega t / 2) equation, a_m
        H[2 * i, 2 * i + 1] = c * w            # c x' gives c w b_m
        H[2 * i + 1, 2 * i + 1] = 1.0 - w * w  # sin equation, b_m
        H[2 * i + 1, 2 * i] = -c * w
        for j, nn in enumerate(n):             # eps cos(Omega t) x couples n to n +- 2
            if nn + 2 == m or nn - 2 == m:
                H[2 * i, 2 * j] += eps / 2.0
                H[2 * i + 1, 2 * j + 1] += eps / 2.0
            if m == 1 and nn == 1:             # cos(-Omega t / 2) = cos, sin(-Omega t / 2) = -sin
                H[2 * i, 2 * j] += eps / 2.0
                H[2 * i + 1, 2 * j + 1] -= eps / 2.0
    return float(np.linalg.det(H))


@pytest.fixture(scope="module")
def mathieu_curves():
    system = mathieu()
    br = nldyn.continuation(system, {"Omega": 2.0}, "eps", 0.0, 0.6, transient=200, steps_per_period=400)
    pd = next(b for b in br.bifurcations if b.kind == "PD")
    up = nldyn.bifurcation_curve(system, br, pd, "Omega", 2.3)
    down = nldyn.bifurcation_curve(system, br, pd, "Omega", 1.7)
    return br, pd, up, down


def test_mathieu_period_doubling_curve_against_the_hill_determinant(mathieu_curves):
    """At every point of both sides of the tongue (at least 5 Omega values in all), eps on the curve equals the root
    of the Hill determinant to 1e-6 (RK4 with 400 steps per period errs by about 1e-9 here)."""
    br, pd, up, down = mathieu_curves
    assert up.status == "reached Omega = 2.3" and down.status == "reached Omega = 1.7"
    checked = 0
    for curve in (up, down):
        assert curve.kind == "PD" and curve.param == "eps" and curve.param2 == "Omega"
        assert np.all(np.abs(curve.multipliers.real.min(axis=1) + 1.0) < 1e-7)
        for eps, Omega in zip(curve.values, curve.values2):
            root = brentq(hill_determinant, eps - 0.02, eps + 0.02, args=(Omega,), xtol=1e-14)
            assert abs(eps - root) <= 1e-6, (Omega, eps, root)
            checked += 1
    assert checked >= 5
    assert abs(pd.value - brentq(hill_determinant, 0.1, 0.5, args=(2.0,))) <= 1e-6


def harmonic_balance_cusp(delta: float, alpha: float, beta: float) -> tuple[float, float]:
    """(omega_c, gamma_c) of the first-order harmonic balance: with F(s) = s [(a + b s)^2 + c^2] - gamma^2, a =
    alpha - omega^2, b = 3/4 beta, c = delta omega, the cusp has F_ss = 0 (a + b s = -b s / 2) and F_s = 0
    (c^2 = 3/4 b^2 s^2): s = 2 c / (sqrt(3) b), a = -sqrt(3) c, so omega^2 - sqrt(3) delta omega - alpha = 0."""
    omega = (math.sqrt(3) * delta + math.sqrt(3 * delta ** 2 + 4 * alpha)) / 2
    b, c = 0.75 * beta, delta * omega
    s = 2 * c / (math.sqrt(3) * b)
    return omega, math.sqrt(s * ((b * s / 2) ** 2 + c ** 2))


def test_duffing_fold_curves_meet_at_the_harmonic_balance_cusp():
    """The fold of the resonance peak continued in (omega, gamma) turns at a cusp, located, within 2 % of the
    first-order harmonic balance's (omega_c, gamma_c) = (1.0904, 0.2307), and comes back as the other fold: at gamma =
    0.5 it passes the other fold the one-parameter branch located, to 5e-3 (linear interpolation between points)."""
    d = duffing()
    br = nldyn.continuation(d, HARD, "omega", 1.0, 2.5, transient=100, ds_max=0.5)
    folds = sorted(b.value for b in br.bifurcations if b.kind == "SN")
    assert len(folds) == 2
    sn = next(b for b in br.bifurcations if b.kind == "SN")
    curve = nldyn.bifurcation_curve(d, br, sn, "gamma", 0.05, ds_max=0.1)
    cusps = [pt for pt in curve.points if pt.kind == "CPC"]
    assert len(cusps) == 1 and cusps[0].located
    omega_c, gamma_c = harmonic_balance_cusp(HARD["delta"], HARD["alpha"], HARD["beta"])
    assert abs(cusps[0].value - omega_c) <= 0.02 * omega_c
    assert abs(cusps[0].value2 - gamma_c) <= 0.02 * gamma_c
    assert curve.status.startswith("left the range") and curve.values2[-1] > 0.5
    after = cusps[0].after_point + 1  # past the cusp the curve is the other fold, gamma increasing
    other = next(v for v in folds if abs(v - sn.value) > 1e-6)
    assert abs(np.interp(0.5, curve.values2[after:], curve.values[after:]) - other) <= 5e-3  # linear between points
    assert np.all(np.abs(curve.multipliers - 1.0).min(axis=1) < 1e-6)  # a multiplier +1 all along


def test_curve_results_print_and_tabulate(mathieu_curves):
    _, _, up, _ = mathieu_curves
    frame = up.to_frame()
    assert frame.columns[:3].tolist() == ["eps", "Omega", "kappa"] and len(frame) == len(up)
    assert np.isnan(up.kappa).all() and up.period == 1
    assert "period-doubling curve of 'damped-mathieu-test'" in str(up)
    assert repr(up).startswith("Curve('damped-mathieu-test', PD, period 1")
    assert up.points_frame().empty


def test_curve_inputs_are_checked(mathieu_curves):
    br, pd, _, _ = mathieu_curves
    system = mathieu()
    with pytest.raises(InputError, match="param2 = 'eps' is the branch's parameter"):
        nldyn.bifurcation_curve(system, br, pd, "eps", 0.3)
    with pytest.raises(InputError, match="param = 'Omgea'"):
        nldyn.bifurcation_curve(system, br, pd, "Omgea", 2.3)
    with pytest.raises(InputError, match="stop2 = 2.0 is the curve's first value"):
        nldyn.bifurcation_curve(system, br, pd, "Omega", 2.0)
    with pytest.raises(InputError, match="stop2"):
        nldyn.bifurcation_curve(system, br, pd, "Omega", 50.0)
    with pytest.raises(InputError, match="bounds"):
        nldyn.bifurcation_curve(system, br, pd, "Omega", 2.3, bounds=(0.3, 0.2))
    with pytest.raises(InputError, match="leave out the bifurcation"):
        nldyn.bifurcation_curve(system, br, pd, "Omega", 2.3, bounds=(0.3, 0.4))
    with pytest.raises(InputError, match="needs a Branch"):
        nldyn.bifurcation_curve(system, "branch", pd, "Omega", 2.3)
    with pytest.raises(InputError, match="max_steps"):
        nldyn.bifurcation_curve(system, br, pd, "Omega", 2.3, max_steps=0)


def test_a_curve_that_cannot_go_on_ends_with_a_status(mathieu_curves):
    """Bounds on eps that the tongue's side leaves: the curve ends there with the reason, no exception."""
    br, pd, _, _ = mathieu_curves
    curve = nldyn.bifurcation_curve(mathieu(), br, pd, "Omega", 2.3, bounds=(0.0, pd.value + 0.01))
    assert curve.status.startswith("left the range [0, ") and len(curve) >= 2


def test_figures_of_curves(mathieu_curves):
    """plot.curves puts the first parameter across and the second up; regime_map(curves=) keeps the map's limits and
    names the curve kinds in its legend."""
    _, _, up, down = mathieu_curves
    system = mathieu()
    fig = nldyn.plot.curves([up, down], system=system)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "eps" and ax.get_ylabel() == "Omega"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["period-doubling curve (PD)"]
    sw = nldyn.sweep(system, "Omega", np.linspace(1.8, 2.2, 5), param2="eps", values2=np.linspace(0.0, 0.4, 4),
                     transient=20, progress=False, workers=1, steps_per_period=64)
    fig = nldyn.plot.regime_map(sw, curves=[up, down])
    ax = fig.axes[0]
    assert ax.get_xlim()[0] >= 1.7 and ax.get_xlim()[1] <= 2.3  # the map's cells, not the curves'
    texts = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert "period-doubling curve (PD)" in texts
    with pytest.raises(InputError, match="curves = "):
        nldyn.plot.regime_map(sw, curves=["not a curve"])


def test_continue_cli_writes_the_curves(tmp_path, capsys):
    from nldyn.cli.main import main

    out = tmp_path / "duffing"
    argv = ["continue", "--model", "duffing", *[a for kv in HARD.items() for a in ("--set", f"{kv[0]}={kv[1]}")],
            "--param", "omega", "--range", "1:2.5", "--transient", "100", "--numerics", "continuation_ds_max=0.1"]
    assert main([*argv, "--param2", "gamma", "--stop2", "0.05", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.count("CPC cusp of cycles") == 2  # each fold's curve reaches the same cusp
    import pandas as pd
    curves, codim2 = pd.read_csv(out / "curves.csv"), pd.read_csv(out / "codim2.csv")
    assert set(curves["kind"]) == {"SN"} and set(codim2["kind"]) == {"CPC"}
    assert codim2["omega"].max() - codim2["omega"].min() < 1e-9
    assert (out / "curves.png").exists()
    for extra, message in ((["--stop2", "0.1"], "--stop2 needs --param2"),
                           (["--param2", "gamma"], "--param2 needs --stop2"),
                           (["--param2", "omega", "--stop2", "1"], "--param2 'omega' is --param"),
                           (["--param2", "gamma", "--stop2", "0.1", "--curves", "SN,XX"], "--curves 'SN,XX'")):
        assert main([*argv, *extra, "--out", str(tmp_path / "x")]) == 2
        assert message in capsys.readouterr().err


# --- the gear: the one-parameter branches cross the curves where they located their bifurcations ------------------
@pytest.fixture(scope="module")
def gear():
    from nldyn.models import curve_face_gear
    return curve_face_gear("paper")


def _located_on_branch(gear, curve, kind: str, start: float, u0=None) -> tuple[float, float]:
    """(Omega of the curve's last point, Omega where a one-parameter continuation at that point's backlash, on the
    curve's step grid, from ``start`` across it (from ``u0``, or from rest settled), locates its ``kind``)."""
    omega, b = float(curve.values[-1]), float(curve.values2[-1])
    stop = omega + 2 * (omega - start)
    branch = nldyn.continuation(gear, {"backlash": b}, "Omega", start, stop, u0=u0,
                                transient="auto" if u0 is None else 0, steps_per_period=curve.steps_per_period,
                                ds_max=0.5, max_steps=400)
    found = [x.value for x in branch.bifurcations if x.kind == kind and x.located]
    assert found, (kind, b, branch.status)
    return omega, min(found, key=lambda v: abs(v - omega))


def test_gear_branches_cross_the_pd_curve_where_they_locate_it(gear):
    """The period doubling ending the stable period-1 stretch below Omega = 0.38 (2b = 40 um) continued in backlash to
    33, 60 and 80 um (at 30 um the branch at fixed backlash has three period doublings within 0.02 of Omega and
    folds back: the curve nears the corner where it stops, at 23.3 um); at each, the one-parameter continuation in
    Omega locates its own period doubling within 1e-6
    of the curve's Omega (the locator's bracket is bifurcation_tol max(1, |x|) = 5e-7 in arclength here), from the
    period-1 orbit settled 0.02 above the curve, on the curve's step grid."""
    branch = nldyn.continuation(gear, None, "Omega", 0.40, 0.36, ds_max=1.0, max_steps=300)
    pd = next(b for b in branch.bifurcations if b.kind == "PD")
    assert abs(pd.value - 0.3765) < 1e-3
    for stop in (33.0, 60.0, 80.0):
        curve = nldyn.bifurcation_curve(gear, branch, pd, "backlash", stop, bounds=(0.3, 5.0), ds_max=2.0)
        assert curve.status == f"reached backlash = {stop:g}"
        omega, located = _located_on_branch(gear, curve, "PD", float(curve.values[-1]) + 0.02)  # stable there
        assert abs(located - omega) <= 1e-6, (stop, omega, located)


def test_gear_branches_cross_the_isola_fold_curve_where_they_locate_it(gear):
    """The fold near Omega = 2.41 of the large period-1 orbit of the basins at 2b = 100 um, Omega = 2.2 (started from
    one of its points, docs/basins.md) continued in backlash to 110, 130 and 150 um; at each, the one-parameter
    continuation from the curve's orbit 1e-4 inside the isola locates its own fold within 1e-6 of the curve's Omega."""
    params = {"backlash": 100.0, "Omega": 2.2}
    branch = nldyn.continuation(gear, params, "Omega", 2.2, 3.0, u0=(-80.4686, -97.0378), transient=0, ds_max=2.0,
                                max_steps=400)
    sn = next(b for b in branch.bifurcations if b.kind == "SN")
    assert abs(sn.value - 2.4134) < 1e-3
    for stop in (110.0, 130.0, 150.0):
        curve = nldyn.bifurcation_curve(gear, branch, sn, "backlash", stop, bounds=(0.3, 5.0), ds_max=2.0)
        assert curve.status == f"reached backlash = {stop:g}"
        omega = float(curve.values[-1])
        omega, located = _located_on_branch(gear, curve, "SN", omega - 1e-4, curve.states[-1])  # the isola's side
        assert abs(located - omega) <= 1e-6, (stop, omega, located)


def test_continue_curves_resumes_with_the_same_curves_and_points(tmp_path):
    """Two fold curves of Duffing (each reaches the cusp) run on 2 workers into a checkpoint, then resumed: the same
    curves, codimension-2 points included, to the bit; a rerun into the folder without resume is refused."""
    d = duffing()
    br = nldyn.continuation(d, HARD, "omega", 1.0, 2.5, transient=100, ds_max=0.5)
    folds = [b for b in br.bifurcations if b.kind == "SN"]
    starts = [(br, folds[0], 0.05), (br, folds[1], 0.05)]
    kw = dict(ds_max=0.1, progress=False, checkpoint=tmp_path / "ck")
    first = nldyn.continue_curves(d, starts, "gamma", workers=2, **kw)
    again = nldyn.continue_curves(d, starts, "gamma", workers=1, resume=True, **kw)
    for a, b in zip(first, again):
        assert np.array_equal(a.values, b.values) and np.array_equal(a.states, b.states)
        assert a.points == b.points and a.status == b.status
    assert all(any(p.kind == "CPC" for p in c.points) for c in first)
    with pytest.raises(InputError):
        nldyn.continue_curves(d, starts, "gamma", workers=1, **kw)
    with pytest.raises(InputError, match="starts = "):
        nldyn.continue_curves(d, [(br, 0.05)], "gamma")


@njit(cache=True)
def _forced_vdp_rhs(t, u, p, du):
    du[0] = u[1]
    du[1] = p[0] * (1.0 - u[0] * u[0]) * u[1] - u[0] + p[1] * math.cos(p[2] * t)


@njit(cache=True)
def _forced_vdp_jac(t, u, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -2.0 * p[0] * u[0] * u[1] - 1.0
    J[1, 1] = p[0] * (1.0 - u[0] * u[0])


def test_torus_curve_of_forced_van_der_pol_and_its_strong_resonances():
    """Forced van der Pol x'' - 0.2 (1 - x^2) x' + x = F cos(w t): its entrained period-1 orbit loses stability in a
    Neimark-Sacker bifurcation as F decreases (the torus outside the Arnold tongue). Along the NS curve in (F, w) the
    critical pair has |mu| = 1 and Re mu = kappa (to 1e-8); the 1:4 resonance is located where kappa = 0 (multipliers
    +- i, to 1e-7), the 1:1 resonances where kappa = 1; between them the curve is a neutral saddle, a real pair mu,
    1/mu (product 1 to 1e-8, |kappa| > 1)."""
    system = nldyn.ForcedSystem(name="forced-vdp-curves", rhs=_forced_vdp_rhs, jac=_forced_vdp_jac, dim=2,
                                period=lambda p: 2 * math.pi / p["w"], defaults={"mu": 0.2, "F": 1.0, "w": 1.15},
                                bounds={"F": (0, 10), "w": (0.1, 10), "mu": (0, 10)})
    br = nldyn.continuation(system, None, "F", 1.0, 0.01, transient=200)
    ns = next(b for b in br.bifurcations if b.kind == "NS")
    up = nldyn.bifurcation_curve(system, br, ns, "w", 1.4, ds_max=0.1)
    down = nldyn.bifurcation_curve(system, br, ns, "w", 0.9, ds_max=0.1)
    for curve in (up, down):
        assert curve.kind == "NS" and curve.status.startswith("reached w = ")
        for kappa, mu in zip(curve.kappa, curve.multipliers):
            if abs(kappa) < 1:
                assert np.all(np.abs(np.abs(mu) - 1.0) < 1e-8) and abs(mu[0].real - kappa) < 1e-8
            else:
                assert abs(mu[0] * mu[1] - 1.0) < 1e-8 and abs(mu.imag).max() < 1e-8
    r4 = [p for p in up.points if p.kind == "R4"]
    assert len(r4) == 1 and r4[0].located and np.abs(np.abs(r4[0].multipliers) - 1).max() < 1e-7
    assert abs(r4[0].multipliers[0].real) < 1e-7
    r1 = [p for p in down.points if p.kind == "R1"]
    assert len(r1) == 2 and all(p.located and np.abs(p.multipliers - 1.0).max() < 1e-3 for p in r1)
    assert np.any(np.abs(down.kappa) > 1)  # the neutral-saddle stretch between the two 1:1 points


def test_period_doubling_curve_of_a_flow():
    """Rossler's first period doubling (c = 2.8324 at a = 0.2) continued in (c, a) to a = 0.25: the multiplier -1
    all along, and the one-parameter continuation at a = 0.25 locates its own period doubling within 1e-6 of the
    curve's c (the two use 225 and 233 steps per return: the RK4 maps differ by about 1e-7)."""
    r = nldyn.models.rossler()
    br = nldyn.continuation(r, {"c": 2.5}, "c", 2.5, 3.2, transient=200.0)
    pd = next(b for b in br.bifurcations if b.kind == "PD")
    curve = nldyn.bifurcation_curve(r, br, pd, "a", 0.25, max_steps=100)
    assert curve.status == "reached a = 0.25" and curve.period_unit == "returns to the section"
    assert np.all(np.abs(curve.multipliers[:, 0] + 1.0) < 1e-7) and curve.multipliers.shape[1] == 2
    at = nldyn.continuation(r, {"c": 2.0, "a": 0.25}, "c", 2.0, 2.6, transient=200.0)
    located = [b.value for b in at.bifurcations if b.kind == "PD"]
    assert len(located) == 1 and abs(located[0] - curve.values[-1]) <= 1e-6


def test_a_curve_leaving_its_bounds_keeps_no_point_outside_and_an_empty_points_frame_has_columns(mathieu_curves):
    br, pd, _, _ = mathieu_curves
    hi = pd.value + 0.01
    curve = nldyn.bifurcation_curve(mathieu(), br, pd, "Omega", 2.3, bounds=(0.0, hi))
    assert curve.status.startswith("left the range") and curve.values.max() <= hi
    frame = curve.points_frame()
    assert frame.empty and {"kind", "eps", "Omega", "state_0", "multiplier_1_re"} <= set(frame.columns)
