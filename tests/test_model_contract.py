"""The contract every system must meet, checked over every registered model (``nldyn.models.REGISTRY``, read at
collection: a new model is checked without touching this file), the calibrated preset, and three systems written as
a user would (a forced van der Pol oscillator with a Jacobian, a forced pendulum without, a discrete map without):
shapes, the right-hand side writes only du, the Jacobian against central differences, a positive period, a pickle
round trip, fourth-order convergence of one section point under step halving (a map: one step is the map itself, to
the bit), and the ``nldyn.maps.Map`` interface of its run: the members every analyser reads, their shapes and units."""

import math
import pickle

import numpy as np
import pytest
from _reference_systems import van_der_pol, vdp_period
from numba import njit

import nldyn
from nldyn.analysis.running.engine import make_run
from nldyn.integrator import Integrator, plan_steps
from nldyn.maps import Map, Transient, Window
from nldyn.models import REGISTRY, curve_face_gear
from nldyn.settings import run_settings


@njit(cache=True)
def pendulum_rhs(t, u, p, du):
    """Damped forced pendulum: x'' + c x' + sin x = F cos(w t)."""
    du[0] = u[1]
    du[1] = -p[0] * u[1] - math.sin(u[0]) + p[1] * math.cos(p[2] * t)


def pendulum():
    return nldyn.ForcedSystem(name="user-pendulum", rhs=pendulum_rhs, dim=2, period=vdp_period,
                              defaults={"c": 0.2, "F": 1.2, "w": 0.67})


@njit(cache=True)
def tent_step(n, u, p, out):
    """A user's map without a Jacobian: the tent map's smooth cousin x -> a sin(pi x)."""
    out[0] = p[0] * math.sin(math.pi * u[0])


def sine_map():
    return nldyn.discrete_map("user-sine-map", tent_step, 1, {"a": 0.8}, initial_state=(0.3,))


SYSTEMS = {
    **REGISTRY,
    "curve-face-gear paper": lambda: curve_face_gear("paper"),
    "user van der Pol": van_der_pol,
    "user pendulum": pendulum,
    "user sine map": sine_map,
}


@pytest.fixture(scope="module", params=list(SYSTEMS))
def system(request):
    return SYSTEMS[request.param]()


def _states(system, n=6):
    """n states the system visits (a short run from its initial state), away from switching surfaces."""
    if system.autonomous:
        traj = nldyn.simulate(system, dt=0.01, duration=3.0)
    else:
        traj = nldyn.simulate(system, periods=60 if system.discrete else 3)
    states = traj.u[np.linspace(traj.u.shape[0] // 3, traj.u.shape[0] - 1, 4 * n).astype(int)]
    if system.switches is not None:  # keep clear of the gap edges, where f is not differentiable
        g = np.empty(system.switches.size)
        p = system.params().kernel
        keep = []
        for u in states:
            system.switches.function(u, p, g)
            if np.all(np.abs(g) > 1e-3):
                keep.append(u)
        states = np.array(keep)
    assert len(states) >= n
    return states[:: len(states) // n][:n]


def _call(system, fn, t, u, p, out):
    """``fn(t, u, p, [e,] out)``, one of the system's functions, with its excitation e evaluated at t."""
    if system.excitation is not None:
        e = np.empty(system.excitation.size)
        system.excitation.function(t, p, e)
        fn(t, u, p, e, out)
    else:
        fn(t, u, p, out)
    return out


def _f(system, t, u, p):
    """f(t, u) by the system's own functions (entries it does not write stay NaN)."""
    return _call(system, system.rhs, t, u, p, np.full(system.dim, np.nan))


def test_shapes_and_a_positive_period(system):
    p = system.params()
    assert p.kernel.dtype == np.float64 and p.kernel.ndim == 1 and p.kernel.size >= len(system.defaults)
    assert len(system.initial_state) == system.dim and len(system.state_names) == system.dim
    if not system.autonomous:
        T = system.full_period(p)
        assert math.isfinite(T) and T > 0
        assert system.sections(p) >= 1


def test_rhs_writes_every_entry_of_du_and_nothing_else(system):
    p = system.params().kernel
    for u in _states(system):
        u_before, p_before = u.copy(), p.copy()
        du = _f(system, 0.3, u, p)
        assert np.all(np.isfinite(du)), "rhs left an entry of du unwritten (NaN) or non-finite"
        assert np.array_equal(u, u_before) and np.array_equal(p, p_before), "rhs wrote into u or p"


def test_jacobian_matches_central_differences(system):
    if system.jac is None:
        pytest.skip("no analytic Jacobian to check (the finite-difference one is checked in test_exponents.py)")
    p = system.params().kernel
    t = 0.3
    for u in _states(system):
        J = _call(system, system.jac, t, u, p, np.empty((system.dim, system.dim)))
        for j in range(system.dim):
            h = 1e-6 * max(1.0, abs(u[j]))
            up, um = u.copy(), u.copy()
            up[j] += h
            um[j] -= h
            column = (_f(system, t, up, p) - _f(system, t, um, p)) / (2 * h)
            # central differences: error O(h^2 f''') plus rounding O(eps |f| / h), 1e-6 relative here
            np.testing.assert_allclose(J[:, j], column, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(column).max()))


def test_pickle_round_trip_keeps_the_dynamics(system):
    back = pickle.loads(pickle.dumps(system))
    assert back.name == system.name and back.dim == system.dim
    p, q = system.params(), back.params()
    assert np.array_equal(p.kernel, q.kernel)
    u = np.asarray(system.initial_state, dtype=float) + 0.1
    assert np.array_equal(_f(system, 0.3, u, p.kernel), _f(back, 0.3, u, q.kernel))


def test_one_section_point_converges_at_fourth_order(system):
    """Errors of the state after a fixed time at N, 2N steps against 8N: their ratio is about 2^4 = 16 for
    RK4; required > 10 (a lower order, e.g. an unsplit kink, gives about 4 or less). A map has no step to
    refine: one step of its kernel is the map itself, to the bit."""
    if system.discrete:
        integ = Integrator(system, system.params(), 1.0, 1)
        for u in _states(system):
            cur = integ.cursor(u)
            integ.advance_steps(cur, 1)
            assert np.array_equal(cur.u, _f(system, 0.0, u, system.params().kernel))
        return
    if system.autonomous:
        runs = [nldyn.simulate(system, dt=0.004 / k, duration=1.0, record=False).final_state for k in (1, 2, 8)]
    else:
        p = system.params()
        base = plan_steps(system, p).steps_per_period // 4
        n = max(base - base % system.sections(p), system.sections(p) * 8)
        runs = [nldyn.simulate(system, p, periods=1, steps_per_period=k * n, record=False).final_state
                for k in (1, 2, 8)]
    e1, e2 = np.abs(runs[0] - runs[2]).max(), np.abs(runs[1] - runs[2]).max()
    assert e2 > 0 and e1 / e2 > 10, f"errors {e1:.3g}, {e2:.3g}: ratio {e1 / e2:.3g}"


def test_the_largest_exponent_is_reported_with_or_without_a_jacobian():
    """The pendulum has no Jacobian: its exponent is the twin estimate, named so (before, lle was NaN); the
    van der Pol has one: the tangent estimate, cross-checked by the twin."""
    num = nldyn.DEFAULT_NUMERICS.replace(measure_periods=60)
    free = nldyn.classify(pendulum(), transient=100, numerics=num)
    assert free.lle_method == "twin" and math.isfinite(free.lle) and free.lle == free.lle_twin
    ruled = nldyn.classify(van_der_pol(), transient=100, numerics=num)
    assert ruled.lle_method == "tangent" and math.isfinite(ruled.lle)
    assert ruled.lle == pytest.approx(ruled.lle_twin, abs=4 * ruled.lle_error + 1e-4)


def _run(system):
    return make_run(system, None, run_settings(None, dt=0.01 if system.autonomous else None,
                                               numerics=nldyn.DEFAULT_NUMERICS.replace(measure_periods=40)))


def test_its_run_is_a_map_with_every_member_the_analysers_read(system):
    run = _run(system)
    assert isinstance(run, Map)
    kind = {"forced": "forcing periods", "autonomous": "returns to the section", "discrete map": "iterations"}
    assert run.period_unit == kind[system.kind] and run.continuous is not system.discrete
    tr = run.settle()
    assert isinstance(tr, Transient) and run.status == "ok", tr
    assert run.steps_per_period >= 1 and math.isfinite(run.plan.period) and run.plan.period > 0
    assert run.renorm_every() >= 1 and 0 <= run.observable < system.dim
    win = run.measure(tangents=1, twin=True)
    assert isinstance(win, Window) and win.status == "ok"
    n, dim = win.full.shape
    assert dim == system.dim and n >= 2 and win.extent.shape == (2, dim)
    assert win.twin_log.size > 0 and np.all(np.isfinite(win.twin_log))
    assert np.array_equal(win.final_state, run.state)
    points = run.advance_periods(3)
    assert points.shape == (3, dim) and np.array_equal(points[-1], run.state) is not system.autonomous
    t, states = run.waveform(win, 1)
    assert states.ndim == 2 and states.shape[1] == dim and t.shape == states.shape[:1] and states.shape[0] >= 1
    assert run.attach(0, True) > 0 and run.attach(0, False) == 0.0


def test_its_period_map_is_what_the_run_advances(system):
    run = _run(system)
    run.settle()
    if system.autonomous:  # the shooting function's start: the next return, and the time of two more
        u = run.state
        smap = run.period_map(2)
        y = smap.start(u)
        points, times = run.returns(3)
        np.testing.assert_allclose(y[:-1], points[0], rtol=1e-9, atol=1e-9 * np.abs(points[0]).max())
        assert y[-1] == pytest.approx(times[2] - times[0], rel=1e-9)
        image = smap.image(y, tangents=True)  # T / steps is not the run's step: equal to the RK4 error
        np.testing.assert_allclose(image.state, points[2], rtol=1e-5, atol=1e-5 * np.abs(points[2]).max())
        assert image.monodromy.shape == (system.dim, system.dim) and np.all(np.isfinite(image.monodromy))
        return
    u = run.state
    image = run.period_map(2).image(u, tangents=True)
    advanced = run.advance_periods(2)[-1]
    if system.discrete:
        assert np.array_equal(image.state, advanced)
    else:  # the same map from phase 0: t = j h there, t0 + i h on the run, so equal to rounding over two periods
        np.testing.assert_allclose(image.state, advanced, rtol=1e-9, atol=1e-9 * np.abs(advanced).max())
    assert image.monodromy.shape == (system.dim, system.dim) and np.all(np.isfinite(image.monodromy))
