"""The lane-batched kernel gives every point the scalar kernels' result to the bit.

Each lane performs the scalar kernel's arithmetic in its order (no fastmath), so the final state, every sample,
the extent, the contact-region counts and the split pieces of each point equal those of its own
``Integrator.advance_steps`` exactly (np.array_equal, no tolerance), here on the generic kernel (the default for a short
run). Checked on the curve-face gear (tabulated excitation, backlash switches, split steps; each lane its own Omega
and so its own h), on Duffing (excitation evaluated in the right-hand side, each lane its own parameters), on a lane
that diverges while the others go on, and on batches smaller than the lane count (8 with AVX2 or AVX-512, else 4).
"""

from __future__ import annotations

import numpy as np
import pytest

import nldyn
from nldyn import lane_engine
from nldyn import lanes as lanes_module
from nldyn._kernels.header import lane_count
from nldyn.integrator import Integrator, plan_steps
from nldyn.lanes import LaneBatch, run_in_lanes
from nldyn.models import curve_face_gear, duffing, linear_oscillator

LANES = lane_count()
SPECIALISED = nldyn.DEFAULT_NUMERICS.replace(kernels="specialised")
GENERIC = nldyn.DEFAULT_NUMERICS.replace(kernels="generic")


def _scalar_and_lanes(system, points, n_steps, sample_every, steps_per_period=None, u0=None):
    integrators = []
    for p in points:
        plan = plan_steps(system, p, steps_per_period)
        integrators.append(Integrator(system, p, plan.h, plan.steps_per_period))
    scalar = []
    for integ in integrators:
        cur = integ.cursor(u0)
        chunk = integ.advance_steps(cur, n_steps, sample_every=sample_every)
        scalar.append((cur, chunk))
    batch = LaneBatch(integrators)
    cursors = [integ.cursor(u0) for integ in integrators]
    lanes = batch.advance_steps(cursors, n_steps, sample_every=sample_every)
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
    """One Omega value of the gear (paper preset) per lane, 40 forcing periods from rest: impacts, so split steps,
    in every lane; each lane its own h (the period is 18 pi / Omega). Samples at every mesh period."""
    gear = curve_face_gear(preset="paper")
    points = [gear.params(Omega=w) for w in np.linspace(0.7, 1.4, LANES)]
    n_per = 9 * 256
    scalar, lanes = _scalar_and_lanes(gear, points, 40 * n_per, 256, steps_per_period=n_per)
    assert sum(k.extra_pieces for _, k in scalar) > 0  # the split path was taken
    assert len({float(i.h) for i in LaneBatch([Integrator(gear, p, plan_steps(gear, p, n_per).h, n_per)
                                               for p in points]).items}) == LANES
    _assert_identical(scalar, lanes)


def test_duffing_lanes_with_their_own_parameters_equal_the_scalar_kernel():
    d = duffing()
    gammas, omegas = np.linspace(0.2, 0.5, LANES - 1), np.linspace(1.0, 1.4, LANES - 1)  # one lane left empty
    points = [d.params(gamma=g, omega=w) for g, w in zip(gammas, omegas)]
    scalar, lanes = _scalar_and_lanes(d, points, 20_000, 64, steps_per_period=256)
    _assert_identical(scalar, lanes)


def test_a_lane_that_diverges_is_frozen_and_the_others_go_on():
    """A softening Duffing oscillator (beta < 0) forced out of its potential well escapes to infinity, past the
    runaway bound (1e8): its lane stops with the scalar kernel's status, step count and last state; the other
    lanes are unchanged by it."""
    d = duffing()
    good = [d.params(gamma=0.3, omega=w) for w in (1.0, 1.3)]
    bad = d.params(alpha=1.0, beta=-1.0, gamma=2.0)
    scalar, lanes = _scalar_and_lanes(d, [good[0], bad, good[1]], 200_000, 100, steps_per_period=256)
    assert scalar[1][1].status == "diverged" and lanes[1][1].status == "diverged"
    assert scalar[0][1].status == "ok" and lanes[2][1].status == "ok"
    _assert_identical(scalar, lanes)


def test_a_batch_refuses_points_that_cannot_share_lanes():
    gear, lin = curve_face_gear(), linear_oscillator()
    p = gear.params(Omega=1.0)
    a = Integrator(gear, p, plan_steps(gear, p, 2304).h, 2304)
    other = Integrator(lin, lin.params(), 0.01)
    untabulated = Integrator(gear, p, plan_steps(gear, p, 2304).h, None)
    for mixed in ([a, other], [a, untabulated]):
        with pytest.raises(nldyn.InputError, match="share|one system"):
            LaneBatch(mixed)
    with pytest.raises(nldyn.InputError, match="twice"):
        LaneBatch([a, a])
    many = [Integrator(gear, p, plan_steps(gear, p, 2304).h, 2304) for _ in range(a.kernels.lanes + 1)]
    with pytest.raises(nldyn.InputError, match="at most"):
        LaneBatch(many)
    with pytest.raises(nldyn.InputError, match="cursors"):
        LaneBatch(many[:2]).advance_steps([a.cursor()], 10)


def _gear_mix(n_per_values, omegas):
    gear = curve_face_gear(preset="paper")
    points = [gear.params(Omega=w) for w in omegas]
    return gear, [Integrator(gear, p, plan_steps(gear, p, n).h, n) for p, n in zip(points, n_per_values)]


def _assert_chunks_identical(sk, lk):
    for name in ("samples", "sample_steps", "records", "record_steps", "tangent_log", "region_counts", "extent"):
        assert np.array_equal(getattr(sk, name), getattr(lk, name)), name
    assert sk.status == lk.status and sk.steps == lk.steps and sk.extra_pieces == lk.extra_pieces


def test_tangents_twin_and_records_ride_in_the_lanes_to_the_bit():
    """The classification's measuring request (one tangent vector, the twin, renormalisation every section,
    samples every section) and a dense record, on gear points with their own steps per period (2304 and 4608:
    their own tables) and their own step indices (0 and 3 periods in): every output equals the scalar kernel's."""
    n_pers = [2304, 4608, 2304, 4608, 2304, 4608, 2304, 4608][:LANES]
    gear, integrators = _gear_mix(n_pers, np.linspace(0.8, 1.3, LANES))
    starts = [0, 3 * 4608, 3 * 2304, 0, 0, 3 * 4608, 0, 2 * 2304][:LANES]
    options = dict(sample_every=256, renorm_every=256, twin_d0=1e-8, record_every=7)

    def cursors():
        out = []
        for integ, start in zip(integrators, starts):
            cur = integ.cursor(start_step=start)
            integ.attach(cur, 1, 1e-8)
            out.append(cur)
        return out

    scalar_cursors = cursors()
    scalar = [integ.advance_steps(cur, 20 * 2304, **options) for integ, cur in zip(integrators, scalar_cursors)]
    lane_cursors = cursors()
    lanes = LaneBatch(integrators).advance_steps(lane_cursors, 20 * 2304, **options)
    assert sum(k.extra_pieces for k in scalar) > 0
    for sc, sk, lc, lk in zip(scalar_cursors, scalar, lane_cursors, lanes):
        _assert_chunks_identical(sk, lk)
        assert np.array_equal(sk.twin_log, lk.twin_log)
        assert np.array_equal(sc.u, lc.u) and np.array_equal(sc.Y, lc.Y) and np.array_equal(sc.twin, lc.twin)
        assert sc.i == lc.i


def test_a_tangent_overflow_freezes_its_lane_as_the_scalar_kernel_does():
    """Tangent growth beyond float range in one renormalisation block (the gear in blocks of about 19,000 time
    units): the chaotic lanes (Omega 2.9, lambda = +0.04) overflow, the contracting one (Omega 0.5, -0.06)
    underflows to 0; each stops with "tangent overflow", its block left out of the count, its state and tangents
    as the scalar kernel leaves them."""
    gear = curve_face_gear(preset="paper")
    n_per = 9 * 64
    points = [gear.params(Omega=w) for w in (2.9, 0.5, 2.95)]
    integrators = [Integrator(gear, p, plan_steps(gear, p, n_per).h, n_per) for p in points]

    def cursors():
        return [integ.attach(integ.cursor(), 1, 1e-8) for integ in integrators]

    blocks = 1000 * n_per
    sc, lc = cursors(), cursors()
    scalar = [integ.advance_steps(cur, 2 * blocks + 1, renorm_every=blocks, twin_d0=1e-8)
              for integ, cur in zip(integrators, sc)]
    lanes = LaneBatch(integrators).advance_steps(lc, 2 * blocks + 1, renorm_every=blocks, twin_d0=1e-8)
    assert [k.status for k in scalar] == ["tangent overflow"] * 3  # Omega 0.5: underflow to 0, also not finite
    for a, b, ca, cb in zip(scalar, lanes, sc, lc):
        _assert_chunks_identical(a, b)
        assert np.array_equal(ca.u, cb.u) and np.array_equal(ca.Y, cb.Y, equal_nan=True)


def test_whole_classifications_in_lanes_equal_the_scalar_ones():
    """run_in_lanes: gear classifications (more than the lanes: the queue refills the lane of a finished task) with
    their automatic transients, adaptive windows, checks and waveforms, in the lanes and on the specialised scalar
    kernel, give the generic kernel's results, every field; a task that raises returns its error and the others
    are not disturbed."""
    gear = curve_face_gear()
    omegas = np.geomspace(0.05, 3.0, LANES + 1)

    def classify(w, numerics):
        return nldyn.classify(gear, {"Omega": float(w)}, numerics=numerics)

    scalar = [classify(w, GENERIC) for w in omegas]
    tasks = [lambda w=w: classify(w, SPECIALISED) for w in omegas] + [lambda: nldyn.classify(gear, {"Omega": -1.0})]
    results, errors = run_in_lanes(tasks)
    assert errors[:-1] == [None] * len(omegas) and isinstance(errors[-1], nldyn.InputError) and results[-1] is None
    for a, b in zip(scalar, results):
        fa, fb = a.to_frame(), b.to_frame()
        assert list(fa.columns) == list(fb.columns)
        for col in fa.columns:
            assert fa[col].equals(fb[col]), col


def test_a_gear_sweep_on_every_kernel_gives_the_same_frame_in_every_column(monkeypatch):
    """The 64-point fixed-seeding Omega sweep of the gear (default numerics: automatic transient, adaptive window,
    tangent and twin exponents, waveform) on the generic kernel, on the specialised scalar kernel, in the lanes
    of the specialised lane kernel, and in 4 of them as on a CPU of 4 lanes (faked, whatever this one has: the
    batches, the scheduler and the engine take 4; the kernel runs any lane count up to its LANES), in one process:
    every column of the four frames is equal, exactly, and the last two ran in lane calls of their width."""
    from nldyn._kernels.tiers import kernels_for
    from nldyn.sweeps import runner

    gear = curve_face_gear()
    omegas = np.geomspace(0.01, 5.0, 64)
    widths = []  # (the engine's lane count, the requests) of every lane call
    call = lane_engine.LaneEngine.call

    def counted_call(self, requests, entry):
        widths.append((self.lanes, len(requests)))
        call(self, requests, entry)

    monkeypatch.setattr(lane_engine.LaneEngine, "call", counted_call)
    frames, calls = {}, {}
    for name, kernels, lanes in (("generic", "generic", 0), ("specialised", "specialised", 0),
                                 ("lanes", "specialised", 4), ("4 lanes", "specialised", 4)):
        if name == "4 lanes":
            for module in (runner, lanes_module):
                monkeypatch.setattr(module, "lane_count", lambda: 4)
            monkeypatch.setattr(kernels_for(gear), "lanes", 4)
        numerics = nldyn.DEFAULT_NUMERICS.replace(lane_batch_lanes=lanes, kernels=kernels)
        widths.clear()
        sw = nldyn.sweep(gear, "Omega", omegas, seeding="fixed", workers=1, progress=False, numerics=numerics)
        frames[name], calls[name] = sw.to_frame(), list(widths)
    generic = frames["generic"]
    assert len(generic) == 64 and generic["label"].nunique() > 3  # periodic, multi-cycle and chaotic points
    assert calls["generic"] == calls["specialised"] == []
    assert {lanes for lanes, _ in calls["lanes"]} == {LANES} and max(n for _, n in calls["lanes"]) == LANES
    assert {lanes for lanes, _ in calls["4 lanes"]} == {4} and max(n for _, n in calls["4 lanes"]) == 4
    for name in ("specialised", "lanes", "4 lanes"):
        assert list(frames[name].columns) == list(generic.columns)
        for col in generic.columns:
            assert frames[name][col].equals(generic[col]), (name, col)


def test_batches_follow_the_lane_count_and_a_4_lane_cpu_uses_the_lanes(monkeypatch):
    """A batch runs side by side (in lanes once the lane kernel is compiled) when lanes are on and it has at least
    as many points as the CPU has lanes; its size is at most lane_batch_lanes x the lane count and gives every worker
    a batch. On a 4-lane CPU (AVX2; faked here, whatever this machine has) a 64-point sweep's batches on 2 workers
    are lane batches of 16."""
    from nldyn.execution import LANE_BATCH_LANES
    from nldyn.sweeps import runner

    num = nldyn.DEFAULT_NUMERICS.replace(lane_batch_lanes=LANE_BATCH_LANES)
    assert runner.in_lanes(num, LANES) and not runner.in_lanes(num, LANES - 1)
    assert not runner.in_lanes(num.replace(lane_batch_lanes=0), 1000)
    assert runner.batch_size(num, 10_000, 2) == num.execution.lane_batch_lanes * LANES
    assert runner.batch_size(num, 40, 2) == min(20, num.execution.lane_batch_lanes * LANES)
    assert runner.batch_size(num.replace(lane_batch_lanes=0), 40, 2) == 1
    monkeypatch.setattr(runner, "lane_count", lambda: 4)
    size = runner.batch_size(num, 64, 2)
    assert size == 16 and runner.in_lanes(num, size)


def test_a_point_whose_function_raises_costs_only_itself_in_the_lanes(monkeypatch):
    """A user's rhs that raises for one parameter value, in a lane call shared with other points: that point gets
    its own exception, and every other point of the call goes on, on its scalar kernel from where the lanes left
    it, to the same result as the generic kernel alone, every field (issue: every point of the call got the
    exception). The raise is simulated where numba would deliver it (the lane call, and the bad point's scalar
    call), so that the shared lane entries serve."""
    from nldyn._kernels import tiers

    gear = curve_face_gear()
    omegas = np.geomspace(0.3, 3.0, LANES)
    bad = gear.params({"Omega": float(omegas[1])}).kernel

    def is_bad(p):
        return np.array_equal(np.asarray(p), bad)

    real_call, real_scalar = lane_engine.LaneEngine.call, tiers.SystemKernels.scalar

    def call(self, requests, entry):
        if any(is_bad(r.integ.params.kernel) for r in requests):
            raise ValueError("the user's rhs raised")
        return real_call(self, requests, entry)

    def scalar(self, key, tier="auto"):
        kernel = real_scalar(self, key, tier)

        def checked(rest):
            if is_bad(rest[5]):
                raise ValueError("the user's rhs raised")
            return kernel(rest)
        return checked

    def classify(w, numerics):
        return nldyn.classify(gear, {"Omega": float(w)}, numerics=numerics)

    expected = [classify(w, GENERIC) for w in omegas]
    monkeypatch.setattr(lane_engine.LaneEngine, "call", call)
    monkeypatch.setattr(tiers.SystemKernels, "scalar", scalar)
    results, errors = run_in_lanes([lambda w=w: classify(w, SPECIALISED) for w in omegas])
    assert isinstance(errors[1], ValueError) and results[1] is None
    assert [e is None for n, e in enumerate(errors) if n != 1] == [True] * (LANES - 1)
    for n, (a, b) in enumerate(zip(expected, results)):
        if n == 1:
            continue
        fa, fb = a.to_frame(), b.to_frame()
        for col in fa.columns:
            assert fa[col].equals(fb[col]), (n, col)


def test_lanes_of_one_parameter_point_share_one_table_and_keep_their_bits():
    """Initial states of one gear point (a basin grid, say) in every lane: one excitation table region is read by
    all of them (engine.owner), and each lane's trajectory equals its scalar one to the bit. A new point then
    takes the sharing lanes' owner lane one by one: the readers move to a copy (the heir), and every later call
    still equals the scalar kernel (the owner's region was overwritten under the old readers otherwise)."""
    gear = curve_face_gear(preset="paper")
    p, q = gear.params(Omega=0.9), gear.params(Omega=1.2)
    n_per = 2304

    def integ(params):
        return Integrator(gear, params, plan_steps(gear, params, n_per).h, n_per)

    starts = [np.array([0.1 * k, -0.05 * k]) for k in range(LANES)]
    same = [integ(p) for _ in range(LANES)]
    engine = lane_engine.LaneEngine(same[0])
    scalar = [integ(p) for _ in range(LANES)]
    lane_cursors, scalar_cursors = [i.cursor(u) for i, u in zip(same, starts)], [
        i.cursor(u) for i, u in zip(scalar, starts)]

    def advance(lane_integs, lane_curs, scalar_integs, scalar_curs, n):
        entry = engine.entry(0, False, "specialised")
        requests = [i.request(c, n, sample_every=256) for i, c in zip(lane_integs, lane_curs)]
        while live := [r for r in requests if r.remaining > 0]:
            engine.call(live, entry)
        for r, i, c in zip(requests, scalar_integs, scalar_curs):
            _assert_chunks_identical(i.advance_steps(c, n, sample_every=256), r.finish())
            assert np.array_equal(r.cursor.u, c.u)

    advance(same, lane_cursors, scalar, scalar_cursors, 3 * n_per)
    assert set(engine.owner.tolist()) == {0} and engine.table_start.tolist() == [0] * LANES
    other, other_scalar = integ(q), integ(q)
    other_cursor, other_scalar_cursor = other.cursor(), other_scalar.cursor()
    # the new point takes lane 0 (the owner: its integrator is not in this call); the others read the heir's copy
    advance([other] + same[1:], [other_cursor] + lane_cursors[1:], [other_scalar] + scalar[1:],
            [other_scalar_cursor] + scalar_cursors[1:], 5 * n_per + 17)
    assert engine.owner[0] == 0 and set(engine.owner[1:].tolist()) == {1}


def test_requests_that_renormalise_every_few_steps_run_on_the_scalar_kernel_with_the_same_bits(monkeypatch):
    """run_in_lanes: a request that renormalises every 2 steps (below SHORTEST_LANE_INTERVAL; the gear's measuring
    window at low Omega) makes no lane call and gives the scalar kernel's chunk to the bit; the same request with
    renormalisation every section rides in the lanes."""
    gear, integrators = _gear_mix([2304] * LANES, np.linspace(0.8, 1.3, LANES))
    widths = []
    real_call = lane_engine.LaneEngine.call

    def counted(self, requests, entry):
        widths.append(len(requests))
        return real_call(self, requests, entry)

    monkeypatch.setattr(lane_engine.LaneEngine, "call", counted)
    assert 2 < lanes_module.SHORTEST_LANE_INTERVAL <= 256
    for renorm_every, lane_calls in ((2, False), (256, True)):
        options = dict(sample_every=256, renorm_every=renorm_every, twin_d0=1e-8)

        def run(integ, options=options):
            cur = integ.attach(integ.cursor(), 1, 1e-8)
            return cur, integ.advance_steps(cur, 3 * 2304, **options)

        expected = [run(integ) for integ in integrators]
        widths.clear()
        results, errors = run_in_lanes([lambda integ=integ: run(integ) for integ in integrators])
        assert errors == [None] * LANES
        assert bool(widths) is lane_calls, (renorm_every, widths)
        for (sc, sk), (lc, lk) in zip(expected, results):
            _assert_chunks_identical(sk, lk)
            assert np.array_equal(sk.twin_log, lk.twin_log)
            assert np.array_equal(sc.u, lc.u) and np.array_equal(sc.Y, lc.Y) and np.array_equal(sc.twin, lc.twin)


def test_sweeps_use_lanes_by_default_only_where_they_pay(monkeypatch):
    """Execution.lane_batch_lanes = None (the default) means LANE_BATCH_LANES on a CPU with AVX-512 and 0 (the
    scalar kernel) with AVX2 alone or less, where whole sweeps ran slower in lanes (cpu.lanes_pay_in_sweeps; the
    CPU's features faked, whatever this one has); a number set is kept; the sweep's batches follow."""
    from nldyn import execution
    from nldyn._kernels import cpu, header
    from nldyn.sweeps import runner

    for features, pays in (({"avx512f": True, "avx2": True}, True), ({"avx2": True}, False), ({}, False)):
        monkeypatch.setattr(cpu, "features", lambda f=features: f)
        assert cpu.lanes_pay_in_sweeps() is pays
        assert header.lane_count.__wrapped__() == (8 if features else 4)  # (lane_count is cached)
    default = nldyn.DEFAULT_NUMERICS
    assert default.execution.lane_batch_lanes is None
    for pays, lanes in ((True, execution.LANE_BATCH_LANES), (False, 0)):
        monkeypatch.setattr(execution, "lanes_pay_in_sweeps", lambda p=pays: p)
        assert default.execution.lanes_per_batch() == lanes
        assert runner.in_lanes(default, 1000) is pays
        assert default.replace(lane_batch_lanes=2).execution.lanes_per_batch() == 2
        assert default.replace(lane_batch_lanes=0).execution.lanes_per_batch() == 0
    with pytest.raises(nldyn.InputError, match="lane_batch_lanes"):
        default.replace(lane_batch_lanes=-1)


def test_one_integrator_serving_every_lane_keeps_each_lanes_bits():
    """Several cursors advanced by one integrator in one lane call (the starts of a basin share their map's
    integrator): each request gets a lane of its own and equals the scalar kernel to the bit. (They shared one lane
    before, and all but one lane computed another start's trajectory.)"""
    gear = curve_face_gear(preset="paper")
    p = gear.params(Omega=0.9)
    n_per = 2304
    shared = Integrator(gear, p, plan_steps(gear, p, n_per).h, n_per)
    scalar = Integrator(gear, p, plan_steps(gear, p, n_per).h, n_per)
    starts = [np.array([0.1 * k, -0.05 * k]) for k in range(LANES)]
    engine = lane_engine.LaneEngine(shared)
    assert len(set(engine.lanes_of([shared] * LANES))) == LANES
    entry = engine.entry(0, False, "specialised")
    requests = [shared.request(shared.cursor(u), 2 * n_per, sample_every=256) for u in starts]
    while live := [r for r in requests if r.remaining > 0]:
        engine.call(live, entry)
    for r, u in zip(requests, starts):
        cursor = scalar.cursor(u)
        _assert_chunks_identical(scalar.advance_steps(cursor, 2 * n_per, sample_every=256), r.finish())
        assert np.array_equal(r.cursor.u, cursor.u)
