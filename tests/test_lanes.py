"""Issue 18 (first part): the lane-batched kernel gives every point the scalar kernel's result to the bit.

Each lane performs the scalar kernel's arithmetic in its order (no fastmath), so the final state, every sample,
the extent, the contact-region counts and the split pieces of each point equal those of its own
``Integrator.advance`` exactly (np.array_equal, no tolerance). Checked on the curve-face gear (tabulated
excitation, backlash switches, split steps; each lane its own Omega and so its own h), on Duffing (excitation
evaluated in the right-hand side, each lane its own parameters), on a lane that diverges while the others go on,
and on batches smaller than the lane count.
"""

from __future__ import annotations

import numpy as np
import pytest

import nldyn
from nldyn.integrator import Integrator, plan_steps
from nldyn.lanes import LaneBatch
from nldyn.models import curve_face_gear, duffing, linear_oscillator


def _scalar_and_lanes(system, points, n_steps, sample_every, steps_per_period=None, u0=None):
    integrators = []
    for p in points:
        plan = plan_steps(system, p, steps_per_period)
        integrators.append(Integrator(system, p, plan.h, plan.steps_per_period))
    scalar = []
    for integ in integrators:
        cur = integ.cursor(u0)
        chunk = integ.advance(cur, n_steps, sample_every=sample_every)
        scalar.append((cur, chunk))
    batch = LaneBatch(integrators)
    cursors = [integ.cursor(u0) for integ in integrators]
    lanes = batch.advance(cursors, n_steps, sample_every=sample_every)
    return scalar, list(zip(cursors, lanes))


def _assert_identical(scalar, lanes):
    for (sc, sk), (lc, lk) in zip(scalar, lanes):
        assert sk.status == lk.status and sk.steps == lk.steps and sc.i == lc.i
        assert np.array_equal(sc.u, lc.u), (sc.u, lc.u)
        assert np.array_equal(sk.samples, lk.samples) and np.array_equal(sk.sample_steps, lk.sample_steps)
        assert np.array_equal(sk.extent, lk.extent)
        assert np.array_equal(sk.region_counts, lk.region_counts)
        assert sk.extra_pieces == lk.extra_pieces


def test_gear_lanes_equal_the_scalar_kernel_to_the_bit():
    """Eight Omega values of the gear (paper preset), 40 forcing periods from rest: impacts, so split steps, in
    every lane; each lane its own h (the period is 18 pi / Omega). Samples at every mesh period."""
    gear = curve_face_gear(preset="paper")
    points = [gear.params(Omega=w) for w in np.linspace(0.7, 1.4, 8)]
    n_per = 9 * 256
    scalar, lanes = _scalar_and_lanes(gear, points, 40 * n_per, 256, steps_per_period=n_per)
    assert sum(k.extra_pieces for _, k in scalar) > 0  # the split path was taken
    assert len({float(i.h) for i in LaneBatch([Integrator(gear, p, plan_steps(gear, p, n_per).h, n_per)
                                               for p in points]).items}) == 8
    _assert_identical(scalar, lanes)


def test_duffing_lanes_with_their_own_parameters_equal_the_scalar_kernel():
    d = duffing()
    points = [d.params(gamma=g, omega=w) for g, w in zip(np.linspace(0.2, 0.5, 5), np.linspace(1.0, 1.4, 5))]
    scalar, lanes = _scalar_and_lanes(d, points, 20_000, 64, steps_per_period=256)
    _assert_identical(scalar, lanes)


def test_a_lane_that_diverges_is_frozen_and_the_others_go_on():
    """Negative damping makes one linear oscillator grow past the runaway bound (1e8): its lane stops with the
    scalar kernel's status, step count and last state; the other lanes are unchanged by it."""
    lin = linear_oscillator()
    good = [lin.params(zeta=0.05, omega=w) for w in (0.5, 0.8)]
    bad = lin.params(zeta=0.0, omega=1.0, F=1e6)  # resonance without damping: past 1e8 within 40 periods
    scalar, lanes = _scalar_and_lanes(lin, [good[0], bad, good[1]], 200_000, 100, steps_per_period=256)
    assert scalar[1][1].status == "diverged" and lanes[1][1].status == "diverged"
    assert scalar[0][1].status == "ok" and lanes[2][1].status == "ok"
    _assert_identical(scalar, lanes)


def test_a_batch_refuses_points_that_cannot_share_lanes():
    gear = curve_face_gear()
    p = gear.params(Omega=1.0)
    a = Integrator(gear, p, plan_steps(gear, p, 2304).h, 2304)
    b = Integrator(gear, p, plan_steps(gear, p, 4608).h, 4608)
    with pytest.raises(nldyn.InputError, match="steps per excitation table|share"):
        LaneBatch([a, b])
    batch = LaneBatch([a, a])
    c1, c2 = a.cursor(), a.cursor(start_step=5)
    with pytest.raises(nldyn.InputError, match="same step index"):
        batch.advance([c1, c2], 10)
    with pytest.raises(nldyn.InputError, match="at most"):
        LaneBatch([a] * (a.kernels.lanes + 1))
    with pytest.raises(nldyn.InputError, match="tangent"):
        batch.advance([a.cursor(tangents=1), a.cursor(tangents=1)], 10)
