"""Equilibria of autonomous flows, their continuation, folds and Hopf points against closed forms: Lorenz's equilibria,
eigenvalues, pitchfork and (subcritical) Hopf point; the Hopf normal form's Hopf point, first Lyapunov coefficient and
transversality (also rotated, and without an analytic Jacobian); a fold x' = lambda - x^2; a neutral saddle not
reported as Hopf; refused inputs and branches that cannot start.

Kernels: the shipped lorenz() and the user systems below (written as a user would, period=None). Every number quoted
was measured on this code.
"""

import math

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn import InputError
from nldyn.models import duffing, logistic, lorenz

SIGMA, B = 10.0, 8.0 / 3.0  # Lorenz (1963)
RHO_HOPF = SIGMA * (SIGMA + B + 3.0) / (SIGMA - B - 1.0)  # 24.7368...: Sparrow (1982), eq. (2.5); Kuznetsov sec. 5.6
OMEGA, A_NF, B_NF = 2.0, -0.7, 0.3  # the Hopf normal form's frequency and cubic coefficients a + i b


# --- user systems -------------------------------------------------------------------------------------------------
@njit(cache=True)
def _normal_form_rhs(t, u, p, du):
    """x' = mu x - omega y + (a x - b y) r^2, y' = omega x + mu y + (b x + a y) r^2 (p: mu, omega, a, b)."""
    x, y = u[0], u[1]
    r2 = x * x + y * y
    du[0] = p[0] * x - p[1] * y + (p[2] * x - p[3] * y) * r2
    du[1] = p[1] * x + p[0] * y + (p[3] * x + p[2] * y) * r2


@njit(cache=True)
def _normal_form_jac(t, u, p, J):
    x, y = u[0], u[1]
    r2 = x * x + y * y
    fx, fy = p[2] * x - p[3] * y, p[3] * x + p[2] * y
    J[0, 0] = p[0] + p[2] * r2 + 2.0 * x * fx
    J[0, 1] = -p[1] - p[3] * r2 + 2.0 * y * fx
    J[1, 0] = p[1] + p[3] * r2 + 2.0 * x * fy
    J[1, 1] = p[0] + p[2] * r2 + 2.0 * y * fy


NF_DEFAULTS = {"mu": -0.5, "omega": OMEGA, "a": A_NF, "b": B_NF}


def normal_form(jac=True) -> nldyn.ForcedSystem:
    return nldyn.ForcedSystem(name="hopf-normal-form" + ("" if jac else "-fd"), rhs=_normal_form_rhs,
                              jac=_normal_form_jac if jac else None, dim=2, period=None, defaults=NF_DEFAULTS,
                              natural_period=lambda p: 2.0 * math.pi / p["omega"], initial_state=(0.0, 0.0))


ROTATION = np.linalg.qr(np.array([[2.0, -1.0, 0.5], [0.3, 1.0, -2.0], [1.0, 0.7, 1.5]]))[0]
"""A fixed orthogonal 3x3 matrix Q (the Q of a QR factorisation)."""


@njit(cache=True)
def _rotated_rhs(t, u, p, du):
    """v = Q (x, y, z): the normal form in (x, y) with z' = -z, seen in the rotated coordinates v."""
    w = ROTATION.T @ u
    f = np.empty(3)
    _normal_form_rhs(t, w[:2], p, f[:2])
    f[2] = -w[2]
    du[:] = ROTATION @ f


@njit(cache=True)
def _rotated_jac(t, u, p, J):
    w = ROTATION.T @ u
    inner = np.zeros((3, 3))
    _normal_form_jac(t, w[:2], p, inner[:2, :2])
    inner[2, 2] = -1.0
    J[:, :] = ROTATION @ inner @ ROTATION.T


@njit(cache=True)
def _fold_rhs(t, u, p, du):
    """x' = lambda - x^2, y' = -y."""
    du[0] = p[0] - u[0] * u[0]
    du[1] = -u[1]


@njit(cache=True)
def _saddle_rhs(t, u, p, du):
    """x' = lambda x + y, y' = x + lambda y: eigenvalues lambda +- 1 at the origin."""
    du[0] = p[0] * u[0] + u[1]
    du[1] = u[0] + p[0] * u[1]


def _flow(name, rhs, dim, defaults, jac=None):
    return nldyn.ForcedSystem(name=name, rhs=rhs, jac=jac, dim=dim, period=None, defaults=defaults,
                              natural_period=lambda p: 2.0 * math.pi, initial_state=(0.0,) * dim)


@pytest.fixture(scope="module")
def lor():
    return lorenz()


def c_plus(rho):
    c = math.sqrt(B * (rho - 1.0))
    return np.array([c, c, rho - 1.0])


@pytest.fixture(scope="module")
def lorenz_branch(lor):
    """C+ continued in rho from 2 to 30."""
    return nldyn.equilibrium_continuation(lor, None, "rho", 2.0, 30.0, u0=c_plus(2.0) * 1.01)


# --- Lorenz -------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("rho", [5.0, 28.0])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_lorenz_nontrivial_equilibria_by_newton(lor, rho, sign):
    """C+- = (+-sqrt(b (rho - 1)), +-sqrt(b (rho - 1)), rho - 1) (Lorenz 1963), from a start 10 % off, to 1e-10
    relative (measured: 0, exact to rounding); the residual below 1e-12 with tol=1e-13."""
    exact = c_plus(rho) * np.array([sign, sign, 1.0])
    eq = nldyn.equilibrium(lor, {"rho": rho}, u0=exact * 1.1, tol=1e-13)
    assert eq.status == "converged" and eq.residual < 1e-12
    assert np.max(np.abs(eq.state - exact)) <= 1e-10 * np.max(np.abs(exact))
    assert eq.kind == ("stable focus" if rho < RHO_HOPF else "saddle-focus")
    assert eq.unstable_dimension == (0 if rho < RHO_HOPF else 2) and eq.stable == (rho < RHO_HOPF)


def test_lorenz_origin_eigenvalues_against_the_closed_form(lor):
    """At the origin J = [[-sigma, sigma, 0], [rho, -1, 0], [0, 0, -b]]: eigenvalues -b and the roots of
    lambda^2 + (sigma + 1) lambda + sigma (1 - rho) = 0 (Sparrow 1982, sec. 2.1), to 1e-12 relative; a saddle with
    one unstable direction at rho = 28."""
    rho = 28.0
    eq = nldyn.equilibrium(lor, {"rho": rho}, u0=(0.0, 0.0, 0.0))
    disc = math.sqrt((SIGMA + 1.0) ** 2 - 4.0 * SIGMA * (1.0 - rho))
    exact = sorted([-B, (-(SIGMA + 1.0) + disc) / 2.0, (-(SIGMA + 1.0) - disc) / 2.0], reverse=True)
    assert np.allclose(eq.eigenvalues.real, exact, rtol=1e-12, atol=0) and np.all(eq.eigenvalues.imag == 0)
    assert (eq.kind, eq.unstable_dimension, eq.residual) == ("saddle", 1, 0.0)


def test_lorenz_hopf_point_on_c_plus_is_subcritical(lorenz_branch):
    """Continuing C+ from rho = 2 to 30 locates one Hopf point at rho_H = sigma (sigma + b + 3) / (sigma - b - 1) to
    1e-6 relative (measured: 2e-13), with omega^2 = b (rho_H + sigma) (the characteristic polynomial at rho_H has the
    roots +-i omega) to 1e-8 (measured 1e-13), and l1 > 0: subcritical (Sparrow 1982, sec. 2.4; Kuznetsov 2004,
    example 5.6). The branch is stable before it and unstable after."""
    br = lorenz_branch
    assert br.status == "reached rho = 30" and br.values[-1] == 30.0
    assert [b.kind for b in br.bifurcations] == ["H"]
    h = br.bifurcations[0]
    assert h.located and abs(h.value - RHO_HOPF) <= 1e-6 * RHO_HOPF
    assert abs(h.frequency - math.sqrt(B * (RHO_HOPF + SIGMA))) <= 1e-8 * h.frequency
    assert np.max(np.abs(h.state - c_plus(RHO_HOPF))) <= 1e-6 * RHO_HOPF
    assert h.first_lyapunov > 0 and h.criticality == "subcritical" and h.transversality > 0
    assert np.all(br.stable[br.values < h.value - 1e-6]) and not np.any(br.stable[br.values > h.value + 1e-6])
    assert np.all(br.residual <= 1e-10)


def test_lorenz_first_lyapunov_against_its_exact_second_derivative(lor, lorenz_branch):
    """Lorenz is quadratic: C = 0 and B(x, y) = (0, -(x1 y3 + x3 y1), x1 y2 + x2 y1) exactly. l1 from the exact B,
    with the record's q and p, against the finite differences of the Jacobian (``hopf_fd_step``), to 1e-7 relative
    (measured: 1e-12); q and p satisfy A q = i omega q, A^T p = -i omega p, conj(q).q = conj(p).q = 1 to 1e-10."""
    h = lorenz_branch.bifurcations[0]
    eq = nldyn.equilibrium(lor, {"rho": h.value}, u0=h.state)
    A, q, p, w = eq.jacobian, h.q, h.p, h.frequency
    assert np.max(np.abs(A @ q - 1j * w * q)) <= 1e-10 * w and np.max(np.abs(A.T @ p + 1j * w * p)) <= 1e-10 * w
    assert abs(np.vdot(q, q) - 1) <= 1e-12 and abs(np.vdot(p, q) - 1) <= 1e-12

    def Bx(x, y):
        return np.array([0.0, -(x[0] * y[2] + x[2] * y[0]), x[0] * y[1] + x[1] * y[0]])

    qb = np.conj(q)
    h11 = np.linalg.solve(A, Bx(q, qb))
    h20 = np.linalg.solve(2j * w * np.eye(3) - A, Bx(q, q))
    exact = np.real(-2.0 * np.vdot(p, Bx(q, h11)) + np.vdot(p, Bx(qb, h20))) / (2.0 * w)
    assert exact > 0 and abs(h.first_lyapunov - exact) <= 1e-7 * abs(exact)


def test_lorenz_origin_pitchfork_is_a_branch_point_and_its_neutral_saddle_is_no_hopf(lor):
    """The origin continued in rho from 0.5 to 6: det J = sigma b (rho - 1) changes sign at rho = 1 while rho does
    not turn: "BP" at 1 to 1e-6 (measured: exact to rounding). At rho = 4.644 the real eigenvalues lambda_+ and -b sum
    to zero (lambda_+ = b: rho = 1 + b (b + sigma + 1) / sigma): the Hopf product
    changes sign there but the pair is real, a neutral saddle, and is not reported."""
    br = nldyn.equilibrium_continuation(lor, None, "rho", 0.5, 6.0, u0=(0.0, 0.0, 0.0))
    assert br.status == "reached rho = 6"
    assert [b.kind for b in br.bifurcations] == ["BP"]
    bp = br.bifurcations[0]
    assert bp.located and abs(bp.value - 1.0) <= 1e-6 and abs(bp.eigenvalue_re) <= 1e-6
    assert np.max(np.abs(br.states)) <= 1e-12  # the origin all along
    neutral = 1.0 + B * (B + SIGMA + 1.0) / SIGMA
    sums = [lam[0] + lam[1] for lam in br.eigenvalues]  # lambda_+ and -b, the two largest
    assert br.values.min() < neutral < br.values.max() and np.real(sums[0]) < 0 < np.real(sums[-1])


# --- the Hopf normal form -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("jac, l1_tol", [(True, 1e-8), (False, 1e-5)])
def test_hopf_normal_form_point_l1_and_transversality(jac, l1_tol):
    """x' = mu x - omega y + (a x - b y) r^2, y' = omega x + mu y + (b x + a y) r^2, i.e. w' = (mu + i omega) w + (a + i
    b) |w|^2 w in w = x + i y. Hopf at mu = 0 to 1e-8, omega to 1e-10, transversality d Re lambda / d mu = 1 to 1e-6.
    With Kuznetsov's normalisation conj(q).q = 1 (eq. (3.20)), u = z q + conj(z q) gives w = sqrt(2) z, so c1 = 2 (a +
    i b) and l1 = Re c1 / omega = 2 a / omega (the coefficient a of Guckenheimer & Holmes, eq. (3.4.11), is l1 omega /
    2): -0.7 here, supercritical. Tolerance on l1: 1e-8 relative with the analytic jac (measured 1e-15; the forms are
    exact differences of a quadratic J), 1e-5 without it (nested differences of the kernel's difference Jacobian,
    ``hopf_fd_step_no_jac``; measured 2e-9)."""
    br = nldyn.equilibrium_continuation(normal_form(jac), None, "mu", -0.5, 0.5, u0=(0.01, -0.01))
    assert br.status == "reached mu = 0.5" and [b.kind for b in br.bifurcations] == ["H"]
    h = br.bifurcations[0]
    assert h.located and abs(h.value) <= 1e-8 and np.max(np.abs(h.state)) <= 1e-8
    assert abs(h.frequency - OMEGA) <= 1e-10 and h.eigenvalue_im == h.frequency
    assert abs(h.first_lyapunov - 2.0 * A_NF / OMEGA) <= l1_tol * abs(2.0 * A_NF / OMEGA)
    assert h.criticality == "supercritical" and abs(h.transversality - 1.0) <= 1e-6
    assert br.stable[0] and not br.stable[-1]


def test_l1_is_invariant_under_an_orthogonal_change_of_coordinates():
    """The normal form in (x, y) with z' = -z, seen through a fixed orthogonal 3x3 Q (v = Q u, v' = Q f(Q^T v)): l1
    is unchanged by an orthogonal map with conj(q).q = 1, so 2 a / omega again, to 1e-8 relative (measured 3e-10); the
    Hopf point at mu = 0 to 1e-8."""
    s = nldyn.ForcedSystem(name="rotated-hopf", rhs=_rotated_rhs, jac=_rotated_jac, dim=3, period=None,
                           defaults=NF_DEFAULTS, natural_period=lambda p: 2.0 * math.pi / p["omega"],
                           initial_state=(0.0, 0.0, 0.0))
    br = nldyn.equilibrium_continuation(s, None, "mu", -0.5, 0.5, u0=(0.01, 0.02, -0.01))
    assert [b.kind for b in br.bifurcations] == ["H"]
    h = br.bifurcations[0]
    assert abs(h.value) <= 1e-8 and abs(h.frequency - OMEGA) <= 1e-10
    assert abs(h.first_lyapunov - 2.0 * A_NF / OMEGA) <= 1e-8 * abs(2.0 * A_NF / OMEGA)
    assert h.criticality == "supercritical" and abs(h.transversality - 1.0) <= 1e-6


def test_a_degenerate_hopf_point_is_said_to_be_degenerate():
    """With a = 0 the cubic term is a pure rotation: l1 = 0 exactly, "degenerate" (|l1| <= hopf_degenerate_tol times
    its scale)."""
    s = nldyn.ForcedSystem(name="degenerate-hopf", rhs=_normal_form_rhs, jac=_normal_form_jac, dim=2, period=None,
                           defaults=dict(NF_DEFAULTS, a=0.0), natural_period=lambda p: 2.0 * math.pi,
                           initial_state=(0.0, 0.0))
    h = nldyn.equilibrium_continuation(s, None, "mu", -0.5, 0.5).bifurcations[0]
    assert h.kind == "H" and h.criticality == "degenerate" and abs(h.first_lyapunov) <= 1e-12


# --- a fold and a neutral saddle ----------------------------------------------------------------------------------
def test_fold_of_lambda_minus_x_squared():
    """x' = lambda - x^2, y' = -y: the equilibria x = +-sqrt(lambda) meet at the fold lambda = 0, x = 0 (det J =
    2 x changes sign where lambda turns): "LP" at 0 to 1e-8 (measured 7e-12), x to 1e-6; stable on x > 0, a saddle
    on x < 0."""
    s = _flow("fold-test", _fold_rhs, 2, {"lam": 1.0})
    br = nldyn.equilibrium_continuation(s, None, "lam", 1.0, -1.0, u0=(1.0, 0.0))
    assert br.status.startswith("left the range [-1, 1]") and [b.kind for b in br.bifurcations] == ["LP"]
    lp = br.bifurcations[0]
    assert lp.located and abs(lp.value) <= 1e-8 and abs(lp.state[0]) <= 1e-6 and lp.name == "limit point (fold)"
    assert np.all(br.stable[br.states[:, 0] > 1e-6]) and not np.any(br.stable[br.states[:, 0] < -1e-6])
    assert br.unstable_dimension[-1] == 1
    assert np.allclose(br.states[:, 0] ** 2, br.values, atol=1e-9)
    frame, bif = br.to_frame(), br.bifurcation_frame()
    assert len(frame) == len(br) and {"lam", *br.state_names, "eigenvalue_2_im"} <= set(frame.columns)
    assert bif["kind"].tolist() == ["LP"] and "first_lyapunov" in bif


def test_a_neutral_saddle_is_not_reported_as_hopf():
    """x' = lambda x + y, y' = x + lambda y: eigenvalues lambda +- 1, real. On lambda in [-0.5, 0.5] the Hopf product
    lambda_1 + lambda_2 = 2 lambda changes sign at 0 (a neutral saddle: +-1) and det J = lambda^2 - 1 does not:
    nothing is reported."""
    s = _flow("neutral-saddle", _saddle_rhs, 2, {"lam": -0.5})
    br = nldyn.equilibrium_continuation(s, None, "lam", -0.5, 0.5, u0=(0.0, 0.0))
    assert br.status == "reached lam = 0.5" and br.bifurcations == ()
    assert np.sum(br.eigenvalues[0]).real < 0 < np.sum(br.eigenvalues[-1]).real
    assert set(nldyn.equilibrium(s, {"lam": 0.0}, u0=(0.0, 0.0)).kind.split()) == {"saddle"}


# --- results, refused inputs and branches that cannot start -------------------------------------------------------
def test_results_print_and_tabulate(lorenz_branch, lor):
    """The readable summaries, the one-line reprs and the table rows."""
    eq = nldyn.equilibrium(lor, u0=c_plus(28.0))
    assert "saddle-focus" in str(eq) and repr(eq).startswith("Equilibrium('lorenz': converged")
    row = eq.row()
    assert row["kind"] == "saddle-focus" and row["unstable_dimension"] == 2 and "eigenvalue_3_im" in row
    assert "H Hopf at rho = 24.73684" in str(lorenz_branch) and "subcritical" in str(lorenz_branch)
    assert repr(lorenz_branch).startswith("EquilibriumBranch('lorenz': ") and "H;" in repr(lorenz_branch)
    frame = lorenz_branch.bifurcation_frame()
    assert frame.loc[0, "kind"] == "H" and frame.loc[0, "criticality"] == "subcritical"
    assert lorenz_branch.bifurcations[0] == lorenz_branch.bifurcations[0]


def test_newton_failure_is_a_result_and_a_branch_that_cannot_start_says_why():
    """x' = lambda - x^2 has no equilibrium at lambda = -1: Newton ends without converging (a status, no
    exception), and the branch from there has no points and says why."""
    s = _flow("fold-test", _fold_rhs, 2, {"lam": 1.0})
    eq = nldyn.equilibrium(s, {"lam": -1.0}, u0=(0.5, 0.0))
    assert eq.status in ("not converged", "no descent", "singular", "diverged") and not eq.converged and eq.restart
    br = nldyn.equilibrium_continuation(s, None, "lam", -1.0, 1.0, u0=(0.5, 0.0))
    assert len(br) == 0 and br.status.startswith("no equilibrium at lam = -1: Newton")
    assert "no points" in str(br) and br.to_frame().empty and br.bifurcation_frame().empty
    assert br.stable.shape == (0,)


@pytest.mark.parametrize("call, match", [
    (lambda: nldyn.equilibrium(duffing()), "forced.*periodic_orbit"),
    (lambda: nldyn.equilibrium(logistic()), "discrete map.*periodic_orbit"),
    (lambda: nldyn.equilibrium_continuation(duffing(), None, "gamma", 0.1, 0.2), "forced.*periodic_orbit"),
    (lambda: nldyn.equilibrium_continuation(logistic(), None, "r", 2.0, 3.0), "discrete map"),
    (lambda: nldyn.equilibrium("lorenz"), "system must be a ForcedSystem"),
    (lambda: nldyn.equilibrium(lorenz(), u0=(1.0, 2.0)), "u0 = "),
    (lambda: nldyn.equilibrium(lorenz(), u0=(1.0, math.nan, 2.0)), "u0 = "),
    (lambda: nldyn.equilibrium(lorenz(), u0=(True, 1.0, 1.0)), "u0 = "),
    (lambda: nldyn.equilibrium(lorenz(), u0="abc"), "u0 = "),
    (lambda: nldyn.equilibrium(lorenz(), tol="1e-9"), "tol = "),
    (lambda: nldyn.equilibrium(lorenz(), tol=0.0), "tol = "),
    (lambda: nldyn.equilibrium(lorenz(), tol=2.0), "tol = "),
    (lambda: nldyn.equilibrium(lorenz(), tol=True), "tol = "),
    (lambda: nldyn.equilibrium(lorenz(), max_iter=0), "max_iter = "),
    (lambda: nldyn.equilibrium(lorenz(), max_iter=2.5), "max_iter = "),
    (lambda: nldyn.equilibrium(lorenz(), numerics="fast"), "numerics"),
    (lambda: nldyn.equilibrium(lorenz(), {"rhoo": 3.0}), "rhoo"),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, 3, 1.0, 2.0), "param = 3"),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "nope", 1.0, 2.0), "param = 'nope'"),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 2.0, 2.0), "start = stop"),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", True, 2.0), "start = True"),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 2.0, "3"), "stop = "),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 2.0, math.inf), "stop = "),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 0.0, 2.0), "start rho = 0.0 leaves no room"),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 1.0, 2.0, u0=(0.0, 0.0)), "u0 = "),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 1.0, 2.0, ds=-0.1), "ds = "),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 1.0, 2.0, ds=1.0), "ds"),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 1.0, 2.0, max_steps=0), "max_steps = "),
    (lambda: nldyn.equilibrium_continuation(lorenz(), None, "rho", 1.0, 2.0, tol=math.nan), "tol = "),
])
def test_refused_inputs_are_input_errors_naming_the_input(call, match):
    """Every refused input is an InputError whose message names it (and, for a forced system or a map, what to use)."""
    with pytest.raises(InputError, match=match):
        call()


def test_the_new_numerics_settings_are_validated_and_leave_the_fingerprint_alone():
    """hopf_fd_step and the others are checked, and at their defaults absent from the checkpoint fingerprint
    (scope "when changed"), so digests written before them stay valid."""
    for name in ("hopf_fd_step", "hopf_fd_step_no_jac", "hopf_degenerate_tol", "eigenvalue_zero_tol"):
        with pytest.raises(InputError, match=name):
            nldyn.DEFAULT_NUMERICS.replace(**{name: -1.0})
        assert name not in nldyn.DEFAULT_NUMERICS.fingerprint(autonomous=True, orbits=True)
    assert "hopf_fd_step" in nldyn.DEFAULT_NUMERICS.replace(hopf_fd_step=1e-3).fingerprint()
    with pytest.raises(InputError, match="hopf_fd_step"):
        nldyn.DEFAULT_NUMERICS.replace(hopf_fd_step=0.0)


def test_equilibrium_is_swept_like_any_analysis(lor):
    """Equilibrium is a PointResult: nldyn.sweep(analyse=nldyn.equilibrium) tabulates it, and C+ is a stable focus
    below rho_H and a saddle-focus with a 2-dimensional unstable manifold above it."""
    sw = nldyn.sweep(lor, "rho", [20.0, 28.0], analyse=nldyn.equilibrium, initial_conditions=[tuple(c_plus(24.0))],
                     workers=1, progress=False)
    frame = sw.to_frame()
    assert frame["status"].tolist() == ["converged"] * 2
    assert frame["kind"].tolist() == ["stable focus", "saddle-focus"] and frame["unstable_dimension"].tolist() == [0, 2]


# --- the branch of limit cycles born at a Hopf point ----------------------------------------------------------------
def test_hopf_branch_of_the_normal_form_against_its_closed_form():
    """The supercritical normal form (a < 0): its cycles have radius sqrt(-mu / a) and period 2 pi / (omega - b mu / a)
    exactly (r' = mu r + a r^3, theta' = omega + b r^2), and their nontrivial multiplier is exp(-2 mu T) (the radial
    perturbation decays at rate 2 mu). Checked along the branch from the Hopf point to mu = 0.5: radius to 1e-6 and
    period to 1e-7 relative where mu >= 0.01 (closer to the Hopf point the multiplier is within 1e-3 of 1 and Newton's
    residual tolerance leaves 1e-5 in the radius), multiplier to 1e-6; every cycle stable, one return per turn."""
    nf = normal_form()
    eq = nldyn.equilibrium_continuation(nf, None, "mu", -0.5, 0.5, u0=(0.0, 0.0))
    hopf = next(b for b in eq.bifurcations if b.kind == "H")
    cycles = nldyn.hopf_branch(nf, eq, hopf, 0.5)
    assert cycles.status == "reached mu = 0.5" and cycles.period == 1 and len(cycles) >= 5
    assert cycles.values[0] > 0 and bool(cycles.stable.all())
    a, b, omega = NF_DEFAULTS["a"], NF_DEFAULTS["b"], NF_DEFAULTS["omega"]
    far = cycles.values >= 0.01
    mu = cycles.values[far]
    assert far.sum() >= 4
    np.testing.assert_allclose(cycles.amplitude[far] / 2, np.sqrt(-mu / a), rtol=1e-6)
    np.testing.assert_allclose(cycles.period_time[far], 2 * math.pi / (omega - b * mu / a), rtol=1e-7)
    np.testing.assert_allclose(cycles.multipliers[far, 0].real, np.exp(-2 * mu * cycles.period_time[far]), atol=1e-6)


def test_lorenz_subcritical_hopf_sheds_unstable_cycles_below_it(lorenz_branch, lor):
    """Lorenz's Hopf point is subcritical (Sparrow 1982, sec. 2.2): its cycles exist below rho_H and are unstable (one
    multiplier outside the unit circle); their period tends to 2 pi / omega at rho_H."""
    hopf = next(b for b in lorenz_branch.bifurcations if b.kind == "H")
    cycles = nldyn.hopf_branch(lor, lorenz_branch, hopf, 22.0, dt=0.005, max_steps=40)
    assert len(cycles) >= 5 and np.all(cycles.values < hopf.value) and not cycles.stable.any()
    assert cycles.period_time[0] == pytest.approx(2 * math.pi / hopf.frequency, rel=1e-2)
    assert np.all(cycles.residual <= 1e-9)


def test_hopf_branch_refuses_the_wrong_side_and_other_points(lorenz_branch, lor):
    hopf = next(b for b in lorenz_branch.bifurcations if b.kind == "H")
    with pytest.raises(InputError, match="exist below it; allowed: a stop on that side"):
        nldyn.hopf_branch(lor, lorenz_branch, hopf, 30.0, dt=0.005)
    other = [b for b in lorenz_branch.bifurcations if b.kind != "H"]
    if other:
        with pytest.raises(InputError, match="allowed: a Hopf point"):
            nldyn.hopf_branch(lor, lorenz_branch, other[0], 20.0, dt=0.005)
    with pytest.raises(InputError, match="needs an EquilibriumBranch"):
        nldyn.hopf_branch(lor, "branch", hopf, 20.0)
    with pytest.raises(InputError, match="stop = "):
        nldyn.hopf_branch(lor, lorenz_branch, hopf, "low", dt=0.005)
