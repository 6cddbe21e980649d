"""The RK4 core against closed forms and measured convergence order."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import nldyn
from nldyn.integrator import Integrator
from nldyn.models.linear_oscillator import steady_state


def _final(system, params, u0, T, n, split=True):
    numerics = nldyn.DEFAULT_NUMERICS.replace(split_at_switches=split)
    integ = Integrator(system, params, T / n, None, numerics=numerics)
    cur = integ.cursor(u0)
    integ.advance_steps(cur, n)
    return cur.u.copy()


def _observed_order(errors, ns):
    """Least-squares slope of log(error) against log(steps)."""
    return -np.polyfit(np.log(ns), np.log(errors), 1)[0]


def test_order_smooth_system_is_four(linear):
    # Classical RK4 is 4th order (Hairer, Norsett & Wanner, Solving ODEs I, II.1); reference: DOP853 at 1e-13.
    p = linear.params(zeta=0.05, omega=0.8)
    T = 4 * 2 * math.pi / 0.8

    def f(t, y):
        return [y[1], -2 * 0.05 * y[1] - y[0] + math.cos(0.8 * t)]

    ref = solve_ivp(f, (0, T), [0.3, 0.0], rtol=1e-13, atol=1e-14, method="DOP853").y[:, -1]
    ns = np.array([64, 128, 256, 512])
    errors = [np.linalg.norm(_final(linear, p, [0.3, 0.0], T, n) - ref) for n in ns]
    assert _observed_order(errors, ns) == pytest.approx(4.0, abs=0.1)


def test_order_backlash_with_and_without_splitting(spur):
    # The dead zone makes f Lipschitz but not C1: unsplit RK4 drops to about 2nd order; splitting the
    # step at |u| = b restores 4 (measured 4.08 and 1.88; docs/numerics.md). Reference: split, 2**17 steps.
    p = spur.params(Omega=1.3, zeta=0.05, alpha=0.2, b=1.0, F_mean=0.1, e_amp=0.3)
    T, u0 = 6 * 2 * math.pi / 1.3, [0.5, 0.2]
    ref = _final(spur, p, u0, T, 2**17)
    ns = np.array([128, 256, 512, 1024, 2048])
    split = _observed_order([np.linalg.norm(_final(spur, p, u0, T, n) - ref) for n in ns], ns)
    plain = _observed_order([np.linalg.norm(_final(spur, p, u0, T, n, split=False) - ref) for n in ns], ns)
    assert split == pytest.approx(4.0, abs=0.15)
    assert plain < 3.0


def _steady_error(linear, omega, steps):
    p = linear.params(zeta=0.05, omega_n=1.0, F=1.0, omega=omega)
    traj = nldyn.simulate(linear, p, periods=400, steps_per_period=steps)
    exact = steady_state(p, traj.section_t[-50:])
    return np.abs(traj.section[-50:] - exact).max() / np.abs(exact).max()


def test_linear_oscillator_steady_state_closed_form(linear):
    # Closed form: Rao, Mechanical Vibrations, eq. 3.29; the transient e^{-zeta wn t} is gone after 400
    # periods. Off resonance 256 steps per period give < 1e-8 (measured 1.4e-9). Near resonance
    # (omega = 0.8, zeta = 0.05) the RK4 phase error is amplified: 2.1e-8 at 256, 1.3e-9 at 512 steps,
    # a ratio of 16 = 2^4 as 4th order requires.
    assert _steady_error(linear, 2.0, 256) < 1e-8
    near_256, near_512 = _steady_error(linear, 0.8, 256), _steady_error(linear, 0.8, 512)
    assert near_512 < 1e-8
    assert near_256 / near_512 == pytest.approx(16.0, rel=0.06)


def test_time_from_step_index_and_sections_land_exactly(linear):
    p = linear.params(omega=0.7)
    traj = nldyn.simulate(linear, p, periods=40, steps_per_period=64, t0=0.25)
    T = 2 * math.pi / 0.7
    assert np.array_equal(traj.section_t, 0.25 + np.arange(1, 41) * 64 * (T / 64))
    assert traj.final_time == 0.25 + 40 * 64 * (T / 64)
    assert traj.t[0] == 0.25 and traj.u.shape == (traj.t.size, 2)


def test_divergence_is_a_labelled_result(duff):
    # Softening Duffing (beta < 0) forced hard escapes to infinity.
    traj = nldyn.simulate(duff, duff.params(alpha=1.0, beta=-1.0, gamma=5.0, delta=0.1), periods=50)
    assert traj.status == "diverged"
    assert 0 < traj.diverged_at < traj.plan.period * 50


def test_trajectory_is_frozen_and_frames(linear):
    traj = nldyn.simulate(linear, periods=3, steps_per_period=16)
    with pytest.raises(AttributeError):
        traj.h = 1.0
    df = traj.to_frame()
    assert list(df.columns) == ["t", "x", "v"] and len(df) == 3 * 16 + 1
    assert len(traj.section_frame()) == 3


def test_autonomous_lorenz_needs_dt_and_duration(lor):
    traj = nldyn.simulate(lor, dt=0.01, duration=1.0, record_every=10)
    assert traj.u.shape == (11, 3) and traj.plan is None
    with pytest.raises(nldyn.InputError, match="duration"):
        nldyn.simulate(lor, periods=3)


def test_step_rule_uses_natural_period_at_low_omega(spur):
    from nldyn.integrator import plan_steps

    slow = plan_steps(spur, spur.params(Omega=0.01))
    fast = plan_steps(spur, spur.params(Omega=1.0))
    assert fast.rule == "section" and fast.steps_per_section == 256
    t_nat = 2 * math.pi / math.sqrt(1.2)
    assert slow.rule == "natural period" and slow.h <= t_nat / 32


def test_heap_scratch_kernel_equals_the_stack_kernel_to_the_bit(spur, monkeypatch):
    # Systems too large for stack scratch (nldyn/_kernels/scratch.py) get heap arrays of the same shapes:
    # the same arithmetic, so the same bits. The specialised kernel is bound here in memory with the stack rule
    # switched off, and compared with the generic kernel (run-time sized stack scratch) on a run with split steps
    # and a tangent vector (the excitation evaluated directly: the entry that compiles fastest).
    from nldyn._kernels import binding, header
    from nldyn._kernels.resolve import resolve
    from nldyn._kernels.steppers import advance_scalar
    from nldyn._kernels.tiers import entry_kernel

    p = spur.params(Omega=1.3, zeta=0.05, alpha=0.2, b=1.0, F_mean=0.1, e_amp=0.3)
    num = nldyn.DEFAULT_NUMERICS.replace(kernels="generic", tabulate_excitation=False)
    integ = Integrator(spur, p, 2 * math.pi / 1.3 / 64, 64, numerics=num)
    monkeypatch.setattr(header, "on_stack", lambda dim: False)
    heap = binding.in_memory("spur-heap", resolve(spur), binding.sizes_of(spur))
    assert "heap as vector" in binding.render("x", binding.functions_of(spur), (2, 2, 2, 1), None, cache=False)
    runs = []
    for kernel in ("generic", "heap"):
        cur = integ.cursor([0.5, 0.2], tangents=1)
        req = integ.request(cur, 64 * 30, sample_every=64, renorm_every=16)
        chosen = integ.kernels.scalar(req.key, "generic") if kernel == "generic" else entry_kernel(
            heap.integrate.entries[req.key])
        chunk = advance_scalar(chosen, req, num.execution.kernel_chunk_steps)
        assert chunk.extra_pieces > 0  # the split path ran
        runs.append((cur.u, cur.Y, cur.twin, chunk.samples, chunk.tangent_log, chunk.twin_log, chunk.extent))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
