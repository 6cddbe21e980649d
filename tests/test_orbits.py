"""Periodic orbits and continuation against closed forms and published values: the hardening Duffing
S-curve against harmonic balance, the damped Mathieu tongue against Hill's determinant, the Duffing period-doubling
cascade against Feigenbaum's delta, Liouville's formula for the Floquet multipliers, the monodromy matrix against
finite differences of the map, quadratic convergence of Newton, and refused or failed inputs.

Kernels: the shipped duffing() and curve_face_gear("paper") at a fixed reading (READING) and one user system, the
damped Mathieu equation of tests/_reference_systems.py. Every number quoted below was measured on this code (RK4,
fixed step).
"""

import dataclasses
import math
import pickle

import numpy as np
import pytest
from _reference_systems import mathieu, van_der_pol
from scipy.optimize import brentq

import nldyn
from nldyn import InputError
from nldyn.analysis.running.periodmap import PeriodMap
from nldyn.models import curve_face_gear

HARD = dict(delta=0.1, alpha=1.0, beta=0.05, gamma=0.5)  # hardening Duffing, as in tests/test_sweeps.py
FEIGENBAUM_DELTA = 4.669201609  # Feigenbaum (1978), J. Stat. Phys. 19, 25
SMALL_STEP = 1e-5  # finite-difference step of the map, times max(1, |u_j|)
ROUNDING_FLOOR = 1e-12  # residuals at or below this are rounding (see test_newton_converges_quadratically)
GEAR_STEPS = 4 * 2304  # 4x the gear's default steps per period: det M within 1e-8 of Liouville (see tests 4 and 5)
READING = {"k": 0.0001861, "e1": 1.229, "I2": 0.03012, "alpha_u": 20.03, "inertia_sign": -1.0, "speed_coupling": 1.0,
           "radius_convention": 1.0}
"""The gear reading every number below was measured at (the 'paper' preset of 2026-12-15, before the calibration
scored the figure claims): folds and period doublings on Omega = 2.8-3.4. Fixed here so that a new calibration
cannot move these tests' references."""


@pytest.fixture(scope="module")
def paper_gear():
    return curve_face_gear("paper")


@pytest.fixture(scope="module")
def orbits(duff, paper_gear):
    """Converged periodic orbits at the default steps per period: (system, orbit) by name."""
    found = {
        "hard duffing, lower orbit": (duff, nldyn.periodic_orbit(duff, dict(HARD, omega=1.2))),
        "hard duffing, upper orbit": (duff, nldyn.periodic_orbit(duff, dict(HARD, omega=1.2), u0=(4.0, 0.0))),
        "double-well duffing, period 2": (duff, nldyn.periodic_orbit(duff, dict(gamma=0.28), period=2)),
        "gear, Omega 0.8": (paper_gear, nldyn.periodic_orbit(paper_gear, dict(READING, Omega=0.8),
                                                                 steps_per_period=GEAR_STEPS)),
        "gear, Omega 1.5": (paper_gear, nldyn.periodic_orbit(paper_gear, dict(READING, Omega=1.5),
                                                                 steps_per_period=GEAR_STEPS)),
    }
    for name, (_, orbit) in found.items():
        assert orbit.status == "converged", name
    return found


@pytest.fixture(scope="module")
def cascade(duff):
    """The double-well Duffing's period-1 branch over gamma 0.2 .. 0.3, with its first period doubling."""
    branch = nldyn.continuation(duff, None, "gamma", 0.2, 0.3, u0=(1.0, 0.0), ds=0.01)
    assert [b.kind for b in branch.bifurcations] == ["PD"]
    return branch


def _map(system, orbit) -> PeriodMap:
    return PeriodMap(system, orbit.params, orbit.period, orbit.steps_per_period, nldyn.DEFAULT_NUMERICS)


# --- 1. hardening Duffing: the S-curve and its folds ---------------------------------------------------------------
def _harmonic_balance_discriminant(w: float) -> float:
    """Discriminant of the cubic in z = A^2 of first-order harmonic balance for x'' + d x' + a x + b x^3 = g cos(w t)
    (Nayfeh & Mook 1979, Nonlinear Oscillations, eq. 4.1.17: [(a - w^2 + 3/4 b A^2)^2 + (d w)^2] A^2 = g^2). The cubic
    is negative at z <= 0, so all its real roots are positive: three amplitudes where this is > 0, one where < 0."""
    d, a, b, g = HARD["delta"], HARD["alpha"], HARD["beta"], HARD["gamma"]
    s = a - w * w
    c3, c2, c1, c0 = 9 / 16 * b * b, 1.5 * b * s, s * s + (d * w) ** 2, -g * g
    return 18 * c3 * c2 * c1 * c0 - 4 * c2**3 * c0 + c2 * c2 * c1 * c1 - 4 * c3 * c1**3 - 27 * c3 * c3 * c0 * c0


def test_hardening_duffing_s_curve_has_two_folds_at_the_harmonic_balance_frequencies(duff):
    """Continuation in omega from 0.8 to 2 traces the S-curve: exactly two folds (SN), at omega 1.171029 and
    1.264809, against first-order harmonic balance 1.170773 and 1.262828 (brentq on the discriminant; +0.02 % and
    +0.16 %; tolerance 1 %: first-order balance drops the third harmonic, about 2 % of the fundamental at the upper
    fold, beta A^3 / 4 / (9 omega^2 - alpha) against A = 4.7). The middle branch, between the folds along the
    branch (22 of 74 points), is a saddle: real leading multiplier > 1; the upper and lower branches are stable."""
    branch = nldyn.continuation(duff, HARD, "omega", 0.8, 2.0, ds=0.05)
    assert branch.status == "reached omega = 2"
    folds = branch.bifurcations
    assert [f.kind for f in folds] == ["SN", "SN"] and all(f.located for f in folds)
    assert all(abs(f.multiplier_re - 1.0) < 1e-6 and f.multiplier_im == 0.0 for f in folds)
    assert _harmonic_balance_discriminant(0.8) < 0 < _harmonic_balance_discriminant(1.2)
    assert _harmonic_balance_discriminant(2.0) < 0
    hb = [brentq(_harmonic_balance_discriminant, 0.8, 1.2, xtol=1e-12),
          brentq(_harmonic_balance_discriminant, 1.2, 2.0, xtol=1e-12)]
    measured = sorted(f.value for f in folds)
    for m, h in zip(measured, hb):
        assert abs(m / h - 1.0) < 0.01, (m, h)
    first, last = sorted(f.after_point for f in folds)
    middle = np.zeros(len(branch), dtype=bool)
    middle[first + 1:last + 1] = True
    assert middle.sum() >= 3
    lead = branch.multipliers[:, 0]
    assert np.all(~branch.stable[middle])
    assert np.all(lead[middle].real > 1.0) and np.all(np.abs(lead[middle].imag) <= 1e-8 * np.abs(lead[middle]))
    assert np.all(branch.stable[~middle])
    assert np.all((branch.values[middle] >= measured[0]) & (branch.values[middle] <= measured[1]))


# --- 2. damped Mathieu: the principal instability tongue -----------------------------------------------------------
def _hill_determinant(eps: float, zeta: float, harmonics: int) -> float:
    """Hill's determinant of u'' + 2 zeta u' + (1 + eps cos 2t) u = 0 for solutions with multiplier -1 over the
    forcing period pi (Nayfeh & Mook 1979, ch. 5): u = sum of c_k exp(i k t) over odd |k| <= harmonics gives
    (1 - k^2 + 2 i zeta k) c_k + eps/2 (c_(k-2) + c_(k+2)) = 0. The determinant is real (c_-k = conj c_k)."""
    k = np.arange(-harmonics, harmonics + 1, 2)
    A = np.diag(1.0 - k * k + 2j * zeta * k) + 0.5 * eps * (np.eye(k.size, k=1) + np.eye(k.size, k=-1))
    return float(np.linalg.det(A).real)


def test_damped_mathieu_trivial_orbit_period_doubles_on_the_tongue_boundary():
    """The trivial orbit u = 0 at Omega = 2, zeta = 0.06, continued in eps from 0.1 to 0.4, has exactly one
    bifurcation, a period doubling, at eps = 0.2401889183 against Hill's determinant 0.2401889183 (9 odd harmonics;
    7 give the same digits; an independent DOP853 monodromy at rtol 1e-13 gives 0.24018891830): 1.6e-10 relative,
    tolerance 1e-6 (RK4's h^4 at h = pi/256 is 2e-8). One harmonic is first-order theory, eps = 4 zeta = 0.24,
    0.08 % off (within the brief's 0.5 %). The critical multiplier is -1 - 2.6e-12 (tolerance 1e-6)."""
    zeta = 0.06
    system = mathieu()
    branch = nldyn.continuation(system, dict(zeta=zeta, Omega=2.0), "eps", 0.1, 0.4, u0=(0.0, 0.0), transient=0)
    assert branch.status == "reached eps = 0.4"
    assert np.all(branch.states == 0.0)
    assert [b.kind for b in branch.bifurcations] == ["PD"]
    pd_ = branch.bifurcations[0]
    assert pd_.located
    hill = brentq(lambda e: _hill_determinant(e, zeta, 9), 0.1, 0.4, xtol=1e-15)
    assert abs(brentq(lambda e: _hill_determinant(e, zeta, 7), 0.1, 0.4, xtol=1e-15) / hill - 1.0) < 1e-12
    assert abs(pd_.value / hill - 1.0) < 1e-6
    assert abs(pd_.value / (4 * zeta) - 1.0) < 5e-3
    assert abs(complex(pd_.multiplier_re, pd_.multiplier_im) + 1.0) < 1e-6
    assert np.all(branch.stable == (branch.values < pd_.value))


# --- 3. the double-well Duffing's period-doubling cascade ----------------------------------------------------------
def test_duffing_period_doubling_cascade_approaches_feigenbaum_delta(duff):
    """Shipped duffing() defaults (delta 0.3, alpha -1, beta 1, omega 1.2; Guckenheimer & Holmes 1983, sec. 2.2),
    continued in gamma from 0.2 to 0.4 from u0 = (1, 0), switching at each first period doubling: PD of periods 1, 2,
    4, 8 at gamma 0.2655818, 0.2866932, 0.2910899, 0.2920310; interval ratios 4.8016 and 4.6720. Feigenbaum's delta
    4.6692: the last ratio is within 3 % (0.06 %) and closer than the first (2.8 %). The period-8 branch is stopped
    at gamma 0.3 and 60 points (it wanders past the next doublings)."""
    branch = nldyn.continuation(duff, None, "gamma", 0.2, 0.4, u0=(1.0, 0.0), ds=0.01)
    doublings = []
    for period in (1, 2, 4, 8):
        assert branch.period == period, branch.status
        pd_ = next(b for b in branch.bifurcations if b.kind == "PD")
        assert pd_.located and abs(pd_.multiplier_re + 1.0) < 1e-6
        doublings.append(pd_.value)
        if period < 8:
            last = period == 4
            branch = nldyn.switch_branch(duff, branch, pd_, stop=0.3 if last else None, max_steps=60 if last else 500)
    gaps = np.diff(doublings)
    assert np.all(gaps > 0)
    ratios = gaps[:-1] / gaps[1:]
    assert abs(ratios[-1] / FEIGENBAUM_DELTA - 1.0) < 0.03
    assert abs(ratios[-1] - FEIGENBAUM_DELTA) < abs(ratios[0] - FEIGENBAUM_DELTA)


# --- 4. Liouville: the product of the multipliers ------------------------------------------------------------------
def _split_steps(system, orbit) -> int:
    """RK4 steps split at a switching surface over the orbit's p periods (backlash edges of the gear)."""
    integ = _map(system, orbit).integrator(None)
    steps = orbit.period * orbit.steps_per_period
    return integ.advance_steps(integ.cursor(orbit.state, tangents=0), steps).extra_pieces


@pytest.mark.parametrize("name, params, options", [
    ("hard duffing, lower orbit", dict(HARD, omega=1.2), {}),
    ("hard duffing, upper orbit", dict(HARD, omega=1.2), dict(u0=(4.0, 0.0))),
    ("double-well duffing, period 2", dict(gamma=0.28), dict(period=2)),
    ("gear, Omega 0.8", dict(READING, Omega=0.8), {}),
    ("gear, Omega 1.5", dict(READING, Omega=1.5), {}),
])
def test_product_of_multipliers_obeys_liouville(duff, paper_gear, name, params, options):
    """det M = exp(integral of trace J dt): exp(-delta T) for Duffing, exp(-2 zeta T) for the gear (T = period_time).

    Duffing, tolerance 1e-8: the RK4 determinant error is O(h^5) per step, O(h^4) over the orbit, 16x less per
    doubling of the steps (hard lower orbit 4.4e-9, 2.9e-10, 1.8e-11 at 256, 512, 1024 steps per period; the upper
    orbit 1.4e-8 at 256). At 1024 steps: 1.8e-11, 6.4e-11 and 3.8e-10 (period 2 at gamma 0.28).

    Gear: over a step split at a backlash edge the tangents follow the variational equation with the Jacobian of
    each piece's side (no saltation for the continuous dead zone), so det M also converges like h^4: 1.3e-7,
    8.5e-9, 5.4e-10, 3.4e-11 at 2304, 4608, 9216, 18432 steps at Omega 0.8 (1.1e-8, 6.8e-10, 4.3e-11, 2.7e-12 at
    1.5); tested at 9216 with 1e-8."""
    gear = name.startswith("gear")
    system = paper_gear if gear else duff
    orbit = nldyn.periodic_orbit(system, params, steps_per_period=GEAR_STEPS if gear else 1024, **options)
    assert orbit.status == "converged"
    damping = 2.0 * orbit.params["zeta"] if gear else orbit.params["delta"]
    expected = math.exp(-damping * orbit.period_time)
    tol = 1e-8
    if gear:
        assert _split_steps(system, orbit) >= 10  # the orbit crosses the backlash edges: the split path is tested
    assert abs(np.prod(orbit.multipliers).real / expected - 1.0) < tol
    assert abs(np.linalg.det(orbit.monodromy) / expected - 1.0) < tol


# --- 5. the monodromy matrix against finite differences of the map --------------------------------------------------
@pytest.mark.parametrize("name", ["hard duffing, lower orbit", "hard duffing, upper orbit",
                                  "double-well duffing, period 2", "gear, Omega 0.8", "gear, Omega 1.5"])
def test_monodromy_matches_central_differences_of_the_map(orbits, name):
    """M against central differences of P^p (PeriodMap.image without tangents), step 1e-5 max(1, |u_j|):
    max |FD - M| / max |M| = 9.8e-11, 1.8e-10, 4.0e-9 (Duffing lower, upper, period 2) and 4.1e-8, 1.3e-8 (gear at
    Omega 0.8 and 1.5, at GEAR_STEPS; orbits across the backlash edges). Tolerance 1e-6: the difference's
    truncation and rounding are far below it, and so is what separates the two for the gear: the discrete map
    also depends on where a step is split, O(h^4) per crossing, which the variational equation leaves out
    (1.9e-6 and 1.3e-7 at the default 2304 steps). The kernel's former dead-zone tangent error was 1.6e-2."""
    system, orbit = orbits[name]
    smap = _map(system, orbit)
    M = smap.image(orbit.state).monodromy
    fd = np.empty_like(M)
    for j in range(system.dim):
        du = np.zeros(system.dim)
        du[j] = SMALL_STEP * max(1.0, abs(orbit.state[j]))
        hi, lo = smap.image(orbit.state + du, tangents=False), smap.image(orbit.state - du, tangents=False)
        assert hi.status == lo.status == "ok"
        fd[:, j] = (hi.state - lo.state) / (2.0 * du[j])
    assert np.array_equal(M, orbit.monodromy)
    assert np.abs(fd - M).max() / np.abs(M).max() < 1e-6


# --- 6. Newton converges quadratically -----------------------------------------------------------------------------
def _newton_constant(system, orbit) -> float:
    """C with r_(k+1) <= C r_k^2 near the orbit: Newton's error e_(k+1) = (M - I)^-1 (1/2) D2P[e_k, e_k] and
    e_k = (M - I)^-1 G_k give |G_(k+1)| <= 1/2 H ||(M - I)^-1||^2 |G_k|^2 (max norms, H = max_i sum_jk
    |d2P_i / du_j du_k|, by central differences of M with step 1e-5); r = |G| / s with s = max(1, |u|), so
    C = 1/2 H ||(M - I)^-1||^2 s, doubled for the change of D2P over the 3 % start offset."""
    smap, d, u = _map(system, orbit), system.dim, orbit.state
    hessian = np.empty((d, d, d))  # [i, j, k] = d2 P_i / du_j du_k
    for k in range(d):
        du = np.zeros(d)
        du[k] = SMALL_STEP * max(1.0, abs(u[k]))
        hessian[:, :, k] = (smap.image(u + du).monodromy - smap.image(u - du).monodromy) / (2.0 * du[k])
    H = np.abs(hessian).sum(axis=(1, 2)).max()
    inverse = np.abs(np.linalg.inv(orbit.monodromy - np.eye(d))).sum(axis=1).max()
    return 2.0 * 0.5 * H * inverse**2 * max(1.0, np.abs(u).max())


@pytest.mark.parametrize("name", ["hard duffing, upper orbit", "gear, Omega 0.8"])
def test_newton_converges_quadratically(orbits, name):
    """From the orbit + 3 % max(1, |u|) (1, -0.7), transient 0. Residuals: Duffing upper orbit 1.5e-2, 7.4e-4,
    1.4e-6, 6.4e-12 (r_(k+1) / r_k^2 = 3.2, 2.6, 3.1 against C = 257); gear at Omega 0.8 (GEAR_STEPS) 3.0e-2,
    4.2e-5, 1.1e-10, 1e-14 (0.046, 0.061 against C = 0.16). Pairs whose r_(k+1) is at the rounding floor
    (<= 1e-12: a residual of a map of a few thousand RK4 steps is not resolved below about 1e-13 |u|) are not
    checked; at least two are."""
    system, orbit = orbits[name]
    C = _newton_constant(system, orbit)
    scale = max(1.0, np.abs(orbit.state).max())
    start = orbit.state + 0.03 * scale * np.array([1.0, -0.7])
    again = nldyn.periodic_orbit(system, orbit.params, period=orbit.period, u0=start, transient=0,
                                 steps_per_period=orbit.steps_per_period)
    assert again.status == "converged" and np.abs(again.state - orbit.state).max() < 1e-8 * scale
    r = again.residual_history
    assert r[0] > 1e-2
    pairs = [(a, b) for a, b in zip(r[:-1], r[1:]) if b > ROUNDING_FLOOR]
    assert len(pairs) >= 2, r
    for a, b in pairs:
        assert b <= C * a * a, (r, C)


# --- 7. bad inputs: InputError naming the input, or a failure status -----------------------------------------------
@pytest.mark.parametrize("period", [0, 1.5, True])
def test_period_must_be_a_positive_integer(duff, period):
    with pytest.raises(InputError, match=r"period = .*allowed: an integer >= 1"):
        nldyn.periodic_orbit(duff, HARD, period=period)
    with pytest.raises(InputError, match=r"period = .*allowed: an integer >= 1"):
        nldyn.continuation(duff, HARD, "omega", 1.0, 1.1, period=period)


def test_continuation_parameter_and_range_are_checked(duff):
    with pytest.raises(InputError, match="param = 'omgea'; allowed: one of delta, alpha, beta, gamma, omega"):
        nldyn.continuation(duff, HARD, "omgea", 1.0, 1.1)
    with pytest.raises(InputError, match=r"parameter 'delta' = -1 is out of range; allowed: \[0, 100\]"):
        nldyn.continuation(duff, HARD, "delta", 0.1, -1.0)
    with pytest.raises(InputError, match=r"parameter 'omega' = 0 is out of range"):
        nldyn.continuation(duff, HARD, "omega", 0.0, 1.0)


@pytest.mark.parametrize("u0", [(50.0, 50.0), (1e3, 0.0)])
def test_newton_that_cannot_converge_is_a_status(duff, u0):
    """One Newton iteration from far away: (50, 50) ends 'not converged' (residual 6.6, then 0.10), (1000, 0)
    'diverged' (the first image leaves the runaway bound); neither raises."""
    orbit = nldyn.periodic_orbit(duff, dict(HARD, omega=1.2), u0=u0, transient=0, max_iter=1)
    assert orbit.status in ("not converged", "diverged") and not orbit.converged
    assert not orbit.residual <= nldyn.DEFAULT_NUMERICS.newton_tol
    assert orbit.iterations <= 1


def test_switch_branch_only_at_a_period_doubling_of_that_branch(duff, cascade):
    folds = nldyn.continuation(duff, HARD, "omega", 0.8, 2.0, ds=0.05)
    assert folds.bifurcations and folds.bifurcations[0].kind == "SN"
    with pytest.raises(InputError, match=r"switch_branch at SN .*allowed: a period doubling \(kind 'PD'\)"):
        nldyn.switch_branch(duff, folds, folds.bifurcations[0])
    pd_ = cascade.bifurcations[0]
    with pytest.raises(InputError, match="allowed: a period doubling .* of this branch"):
        nldyn.switch_branch(duff, folds, pd_)  # a period doubling of another branch
    with pytest.raises(InputError, match="switch_branch needs a Branch"):
        nldyn.switch_branch(duff, cascade, "PD")
    # an equal copy of the period doubling (pickled, or from a re-run) is that period doubling
    copy = pickle.loads(pickle.dumps(pd_))
    assert copy == pd_ and copy is not pd_
    doubled = nldyn.switch_branch(duff, cascade, copy, max_steps=3)
    assert doubled.period == 2 and len(doubled) == 3


def test_refined_labels_carry_the_orbit_and_survive_a_checkpoint(duff, tmp_path):
    """classify(refine=True), the default, attaches the Newton orbit of a periodic label: on the hardening Duffing's two
    coexisting orbits at omega = 1.2 the refined state is the one periodic_orbit finds (to 1e-9) and
    max_abs_multiplier is its |mu|. A refined sweep's frame has the orbit columns, and a resumed checkpoint gives
    the same frame to the bit (complex multipliers included)."""
    p = dict(HARD, omega=1.2)
    for u0 in ((0.0, 0.0), (4.0, 0.0)):
        c = nldyn.classify(duff, p, u0=u0, refine=True, evidence=False)
        ref = nldyn.periodic_orbit(duff, p, u0=u0)
        assert c.orbit is not None and c.orbit.status == "converged" and c.orbit.residual <= 1e-10
        assert np.allclose(c.orbit.state, ref.state, rtol=0, atol=1e-9)
        assert c.orbit.max_abs_multiplier == pytest.approx(ref.max_abs_multiplier, rel=1e-8)
        assert "periodic orbit (P^1): converged" in str(c)
        assert "periodic orbit (Newton on P^1): converged" in c.explain()
    plain = nldyn.classify(duff, p, evidence=False, refine=False)
    assert plain.orbit is None and "max_abs_multiplier" not in plain.row()
    values = np.linspace(1.0, 1.6, 4)
    args = dict(params=HARD, refine=True, workers=1, progress=False, checkpoint=tmp_path / "ck")
    first = nldyn.sweep(duff, "omega", values, **args).to_frame()
    assert {"orbit_status", "orbit_residual", "max_abs_multiplier", "multiplier_1_re", "multiplier_2_im"} <= set(first)
    assert (first["orbit_status"] == "converged").all() and (first["max_abs_multiplier"] < 1).all()
    again = nldyn.sweep(duff, "omega", values, **args, resume=True)
    assert again.meta["points_from_checkpoint"] == 4
    pd_testing = pytest.importorskip("pandas.testing")
    pd_testing.assert_frame_equal(first, again.to_frame(), check_exact=True)
    with pytest.raises(InputError, match="refine = 'yes'"):
        nldyn.classify(duff, p, refine="yes")


def test_branches_from_several_starts_are_bit_identical_in_parallel_and_after_resume(duff, tmp_path):
    """continue_branches from the hardening Duffing's two coexisting orbits at omega = 1.22: the lower branch
    reaches 1.6 without a bifurcation; the upper one turns at its fold (SN at 1.264809) and leaves the range. Two
    workers, one worker and a resumed checkpoint give the same branches to the bit; a checkpoint of other
    inputs is refused."""
    starts = [[0.0, 0.0], [4.0, 0.0]]
    kw = dict(starts=starts, ds=0.05, progress=False)
    folder = tmp_path / "branches"
    pool = nldyn.continue_branches(duff, HARD, "omega", 1.22, 1.6, workers=2, checkpoint=folder, **kw)
    serial = nldyn.continue_branches(duff, HARD, "omega", 1.22, 1.6, workers=1, **kw)
    resumed = nldyn.continue_branches(duff, HARD, "omega", 1.22, 1.6, workers=1, checkpoint=folder, resume=True, **kw)
    lower, upper = pool
    assert lower.bifurcations == () and lower.values[-1] == 1.6
    assert [b.kind for b in upper.bifurcations] == ["SN"] and upper.bifurcations[0].value == pytest.approx(1.264809,
                                                                                                          abs=1e-6)
    for a, b, c in zip(pool, serial, resumed):
        for field in ("values", "states", "multipliers", "sections", "amplitude", "residual", "arclength"):
            assert np.array_equal(getattr(a, field), getattr(b, field))
            assert np.array_equal(getattr(a, field), getattr(c, field))
        assert a.multipliers.dtype == c.multipliers.dtype == np.complex128
        assert a.bifurcations == b.bifurcations == c.bifurcations and a.status == c.status
    with pytest.raises(InputError, match="belongs to a different sweep"):
        nldyn.continue_branches(duff, HARD, "omega", 1.22, 1.5, workers=1, checkpoint=folder, resume=True, **kw)
    with pytest.raises(InputError, match="starts ="):
        nldyn.continue_branches(duff, HARD, "omega", 1.22, 1.6, starts=[1.0, 2.0], progress=False)
    with pytest.raises(InputError, match="unknown continuation option"):
        nldyn.continue_branches(duff, HARD, "omega", 1.22, 1.6, starts=starts, dss=0.1, progress=False)


def test_neimark_sacker_of_the_forced_van_der_pol_is_a_pair_on_the_unit_circle():
    """Forced van der Pol x'' - d (1 - x^2) x' + x = a cos(w t) at d = 0.2, w = 1.1: the entrained period-1 orbit,
    continued in a from 0.5 down, loses stability where a complex pair of multipliers leaves the unit circle (the
    forcing no longer locks the self-excited oscillation: a torus is born; Guckenheimer & Holmes 1983, sec. 2.1).
    Measured: NS at a = 0.336764, pair 0.878276 +- 0.478153i. Checked here: exactly one bifurcation, an NS whose
    pair has |mu| = 1 to 1e-7 (the location tolerance), and, independently, classify reads the response periodic
    just above it and quasi-periodic just below (the torus)."""
    vdp = van_der_pol()
    branch = nldyn.continuation(vdp, dict(d=0.2, a=0.5, w=1.1), "a", 0.5, 0.01, ds=0.02)
    assert [b.kind for b in branch.bifurcations] == ["NS"]
    ns = branch.bifurcations[0]
    mu = complex(ns.multiplier_re, ns.multiplier_im)
    assert abs(abs(mu) - 1.0) < 1e-7 and mu.imag > 0.1
    assert ns.value == pytest.approx(0.336764, abs=1e-5)
    above = nldyn.classify(vdp, dict(d=0.2, a=ns.value + 0.02, w=1.1), evidence=False)
    below = nldyn.classify(vdp, dict(d=0.2, a=ns.value - 0.02, w=1.1), evidence=False)
    assert above.regime is nldyn.Regime.PERIODIC and above.period == 1
    assert below.regime is nldyn.Regime.QUASI_PERIODIC, below


def test_a_system_without_jac_gets_the_same_orbit_and_multipliers(duff):
    """Without jac the monodromy's tangents use the kernel's central-difference Jacobian of rhs (about 4e-11
    relative, tests/test_exponents.py): the hardening Duffing's upper orbit at omega = 1.2 and its multipliers
    agree with the analytic-Jacobian ones to 1e-8 (measured: the same state to the bit, multipliers 2.4e-11 apart)."""
    free = dataclasses.replace(duff, jac=None, name=f"{duff.name}-without-jac")  # as in tests/test_exponents.py
    p = dict(HARD, omega=1.2)
    exact = nldyn.periodic_orbit(duff, p, u0=(4.0, 0.0))
    approx = nldyn.periodic_orbit(free, p, u0=(4.0, 0.0))
    assert approx.status == "converged"
    assert np.abs(approx.state - exact.state).max() < 1e-8 * np.abs(exact.state).max()
    assert np.abs(approx.multipliers - exact.multipliers).max() < 1e-8


@pytest.mark.parametrize("call, match", [
    (lambda s: nldyn.periodic_orbit(s, HARD, tol=10**400), r"tol = 1000.*allowed: a number in \(0, 1\)"),
    (lambda s: nldyn.periodic_orbit(s, HARD, tol=1.5), r"tol = 1.5; allowed: a number in \(0, 1\)"),
    (lambda s: nldyn.continuation(s, HARD, "omega", 1.0, 1.1, ds=10**400), r"ds = 1000.*positive finite"),
    (lambda s: nldyn.periodic_orbit(s, HARD, period=2**62, transient=0), r"period = 4611686018427387904; allowed"),
    (lambda s: nldyn.continuation(s, HARD, "omega", 1.0, 1.0), r"start = stop = 1.0"),
    (lambda s: nldyn.continuation(s, HARD, "delta", 0.1, 0.0), r"stop delta = 0.0 leaves no room"),
    (lambda s: nldyn.continuation(s, HARD, "omega", 1.0, 1.1, numerics=nldyn.Numerics(continuation_ds_min=0.03,
                                                                                      continuation_ds=0.05),
                                  ds_max=0.04),
     r"continuation_ds = 0.05; allowed: between numerics continuation_ds_min = 0.03 and ds_max = 0.04"),
    (lambda s: nldyn.Numerics(newton_tol=0.0), r"numerics newton_tol = 0.0; allowed: a number in \(0, 1\)"),
    (lambda s: nldyn.Numerics(continuation_ds_min=0.1), r"numerics continuation_ds = 0.02; allowed: between"),
    (lambda s: nldyn.continue_branches(s, HARD, "omega", 1.0, 1.1, starts=[[0.0, 0.0]], checkpoint="/dev/null",
                                       progress=False), r"checkpoint '/dev/null' is not a folder"),
])
def test_attacks_on_the_orbit_api_are_input_errors_naming_the_input(duff, call, match):
    """Inputs a hostile review tried (huge integers, tolerances >= 1, periods beyond MAX_ORBIT_PERIOD, an empty
    range, a stop on the parameter's bound, step settings that contradict each other, a checkpoint that is a
    file): each an InputError naming what was wrong, not an OverflowError, a ValueError or a silent branch."""
    with pytest.raises(InputError, match=match):
        call(duff)


def test_a_period_doubled_branch_ends_where_it_rejoins_the_orbit_it_doubled_from():
    """The gear's period-2 branch born at the period doubling at Omega = 2.8139 (READING) dies at the other
    one, at Omega = 3.3771: there it is the period-1 orbit again, taken twice. It used to go on along that orbit
    (back down to Omega = 0.95) with bifurcations that were not its own; and sign changes of a test function where
    the multipliers jump (the orbit grazing a backlash edge; critical multiplier 0.002) were reported as folds and
    period doublings. Now the branch ends at the rejoining, and every SN/PD reported has its multiplier at +-1."""
    gear = curve_face_gear(preset="paper")
    br = nldyn.continuation(gear, gear.params(READING, Omega=0.8), "Omega", 0.8, 3.5)
    pd = next(b for b in br.bifurcations if b.kind == "PD")
    assert abs(pd.value - 2.81387664) < 1e-6
    two = nldyn.switch_branch(gear, br, pd)
    assert two.status.startswith("rejoined the period-1 orbit"), two.status
    assert abs(two.values[-1] - 3.3771) < 3e-3 and two.values.min() > 2.81
    for branch in (br, two):
        for b in branch.bifurcations:
            target = -1.0 if b.kind == "PD" else 1.0
            if b.kind in ("SN", "PD", "BP"):
                assert abs(complex(b.multiplier_re, b.multiplier_im) - target) < 1e-3, b
