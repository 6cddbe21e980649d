"""Basins of attraction, basin fractions, boundary measures and attractors across a parameter (nldyn.basins,
nldyn.basin_fractions, nldyn.basins_continuation; docs/basins.md).

References and tolerances are stated at each test. Every grid here is small: a start is tracked for a few map
steps, and the classification of the discovery starts dominates (the suite runs the generic kernel).
"""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from numba import njit

import nldyn
from nldyn.errors import InputError
from nldyn.models import curve_face_gear, duffing, linear_oscillator, rossler
from nldyn.models.linear_oscillator import steady_state
from nldyn.multistability import DIVERGED, basin_entropy, uncertainty_exponent
from nldyn.multistability.measures import uncertain_fraction

DOUBLE_WELL = {"delta": 0.3, "alpha": -1.0, "beta": 1.0, "gamma": 0.0}
"""x'' + 0.3 x' - x + x^3 = 0: stable equilibria x = -1 and x = 1, a saddle at 0; the vector field is odd, so the
basin of -1 is the mirror image (x, v) -> (-x, -v) of the basin of +1."""
QUIET = dict(workers=1, progress=False)


def test_one_attractor_fills_the_box_and_is_the_closed_form_steady_state():
    """The linear oscillator has one attractor, the forced steady state (Rao, Mechanical Vibrations, 6th ed.,
    eq. 3.29): fraction 1 everywhere, and the attractor's point at t = 0 is the closed form, to the RK4 error of
    the default step (1e-7 relative)."""
    system = linear_oscillator()
    params = system.params()
    axis = np.linspace(-3.0, 3.0, 7)
    b = nldyn.basins(system, params, {"x": axis, "v": axis}, **QUIET)
    assert len(b.attractors) == 1 and np.all(b.labels == 0)
    assert b.fractions == {"0: period-1 (1 maximum)": 1.0}
    exact = np.array(steady_state(params, np.array([0.0]))).reshape(-1)
    np.testing.assert_allclose(b.attractors[0].points[0], exact, rtol=1e-7, atol=1e-7 * np.abs(exact).max())
    assert b.attractors[0].orbit.status == "converged" and b.attractors[0].orbit.stable


def test_symmetric_double_well_has_mirror_basins_and_equal_fractions():
    """Mirror symmetry: on a grid symmetric about 0 the basin of +1 is the mirror image of the basin of -1 start
    for start (RK4 commutes with negation exactly), so the grid fractions are equal; from random starts they are
    equal within the sampling error: |f0 - f1| <= 3 sqrt((f0 + f1) / n) (the standard error of the difference of two
    multinomial fractions, at most sqrt((f0 + f1) / n))."""
    axis = np.linspace(-2.0, 2.0, 14)
    b = nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, **QUIET)
    assert len(b.attractors) == 2
    centres = sorted(float(a.points[0, 0]) for a in b.attractors)
    np.testing.assert_allclose(centres, [-1.0, 1.0], atol=1e-9)  # the equilibria, to Newton's tolerance
    assert np.array_equal(b.labels == 0, (b.labels == 1)[::-1, ::-1])
    table = b.fractions_frame()
    assert table["fraction"].tolist() == [0.5, 0.5] and table["count"].sum() == axis.size**2
    f = nldyn.basin_fractions(duffing(), DOUBLE_WELL, {"x": (-2, 2), "v": (-2, 2)}, n=200, **QUIET)
    frame = f.to_frame()
    f0, f1 = frame["fraction"]
    assert frame["count"].sum() == 200 and math.isclose(f0 + f1, 1.0)
    assert abs(f0 - f1) <= 3 * math.sqrt((f0 + f1) / 200)
    assert (frame["low"] <= frame["fraction"]).all() and (frame["fraction"] <= frame["high"]).all()


def test_escaping_starts_are_labelled_diverged_and_counted():
    """Softening Duffing x'' + 0.3 x' + x - x^3 = 0: starts far outside the saddles at x = +-1 escape (labelled -1,
    never dropped); starts near the origin end on it. The fractions of attractor and escape sum to 1. (The grid
    leaves out the saddles themselves: a start on one stays there, and its classification is "unresolved".)"""
    system = duffing()
    axis = np.linspace(-2.0, 2.0, 10)
    b = nldyn.basins(system, {"delta": 0.3, "alpha": 1.0, "beta": -1.0, "gamma": 0.0}, {"x": axis, "v": axis},
                     **QUIET)
    assert len(b.attractors) == 1
    centre, corner = b.labels[5, 5], b.labels[-1, -1]
    assert centre == 0 and corner == DIVERGED
    table = b.fractions_frame()
    assert set(table["label"]) == {"period-1 (1 maximum)", "diverged"}
    assert table["count"].sum() == axis.size**2 and math.isclose(table["fraction"].sum(), 1.0)
    assert "diverged" in b.to_frame()["outcome"].tolist()


@njit
def grebogi_step(n, u, p, out):
    theta, x = u[0], u[1]
    t = theta + p[0] * math.sin(2 * theta) - p[1] * math.sin(4 * theta) - x * math.sin(theta)
    out[0] = t - 2 * math.pi * math.floor(t / (2 * math.pi))
    out[1] = -p[2] * math.cos(theta)


@njit
def grebogi_jac(n, u, p, J):
    theta, x = u[0], u[1]
    J[0, 0] = 1 + 2 * p[0] * math.cos(2 * theta) - 4 * p[1] * math.cos(4 * theta) - x * math.cos(theta)
    J[0, 1] = -math.sin(theta)
    J[1, 0] = p[2] * math.sin(theta)
    J[1, 1] = 0.0


def test_basin_entropy_and_uncertainty_exponent_of_the_grebogi_map():
    """The map of Grebogi, McDonald, Ott & Yorke (Phys. Lett. A 99, 415, 1983): theta -> theta + a sin 2 theta -
    b sin 4 theta - x sin theta, x -> -J0 cos theta with a = 1.32, b = 0.9, J0 = 0.3 has two attractors with a
    fractal boundary. On a 300 x 300 grid of [0, 2 pi] x [-0.5, 0.5] with boxes of 6 cells the anchor
    (Attractors.jl, test/basins/uncertainty_tests.jl) finds S_b in [0.40, 0.42] and S_bb in [0.60, 0.61]; the
    uncertainty exponent over displacements 3-15 cells is in [0.2, 0.3] (GMOY 1983 report about 0.2)."""
    grebogi = nldyn.discrete_map("grebogi", grebogi_step, 2, {"a": 1.32, "b": 0.9, "J0": 0.3}, jac=grebogi_jac,
                                 state_names=("theta", "x"), initial_state=(0.5, 0.0), angles=(0,))
    grid = {"theta": np.linspace(0, 2 * math.pi, 300), "x": np.linspace(-0.5, 0.5, 300)}
    b = nldyn.basins(grebogi, None, grid, workers=2, progress=False)
    assert len(b.attractors) == 2 and b.attractors[0].period == 1
    entropy = b.entropy(6)
    assert 0.40 <= entropy.basin_entropy <= 0.42 and 0.60 <= entropy.boundary_entropy <= 0.61
    alpha = b.uncertainty_exponent(list(range(3, 16))).alpha
    assert 0.2 <= alpha <= 0.3


def test_measures_of_a_straight_boundary_and_of_an_intermingled_grid():
    """Closed forms (Daza et al. 2016, eqs. 1-4; McDonald et al. 1985): a straight boundary through column 52 of a
    100 x 100 grid puts 2 : 3 cells of each 5 x 5 box on its two sides in one column of 20 boxes, so
    S_bb = -(0.4 ln 0.4 + 0.6 ln 0.6) and S_b = S_bb / 20; a start k cells away from it is uncertain in 2k of the
    100 - 2k interior columns, so the exponent is that of 2k / (100 - 2k). A checkerboard has S_bb = ln 2 in every
    box of 2 x 2: the log 2 criterion is met only above ln 2, so it is not called fractal, a 3-label one is."""
    labels = np.zeros((100, 100), dtype=np.int64)
    labels[:, 52:] = 1
    e = basin_entropy(labels, 5)
    s = -(0.4 * math.log(0.4) + 0.6 * math.log(0.6))
    assert e.boundary_boxes == 20 and math.isclose(e.boundary_entropy, s, rel_tol=1e-12)
    assert math.isclose(e.basin_entropy, s / 20, rel_tol=1e-12) and not e.fractal
    for k in (1, 2, 4, 8):
        assert math.isclose(uncertain_fraction(labels, k), 2 * k / (100 - 2 * k), rel_tol=1e-12)
    ks = np.array([1, 2, 4, 8])
    expected = np.polyfit(np.log(ks), np.log(2 * ks / (100 - 2 * ks)), 1)[0]
    assert math.isclose(uncertainty_exponent(labels, ks).alpha, expected, rel_tol=1e-12)
    board = np.indices((40, 40)).sum(axis=0) % 2
    assert math.isclose(basin_entropy(board, 2).boundary_entropy, math.log(2)) and not basin_entropy(board, 2).fractal
    three = np.indices((42, 42)).sum(axis=0) % 3
    assert basin_entropy(three, 3).fractal


def test_a_flow_is_read_on_its_return_map():
    """Rössler (a = b = 0.2, c = 2.5) has one attracting limit cycle: every start of a box near it ends there, read
    on the plane x = 0."""
    b = nldyn.basins(rossler(), {"a": 0.2, "b": 0.2, "c": 2.5}, {"x": [-2.0, 2.0], "y": [-2.0, 2.0]},
                     base_state=[0, 0, 0.5], section=((1, 0, 0), 0.0), **QUIET)
    assert np.all(b.labels == 0) and b.attractors[0].label == "period-1 (1 maximum)"
    assert b.period_unit == "returns to the section"


DUFFING_FOLDS = {"delta": 0.1, "alpha": 1.0, "beta": 0.05, "gamma": 0.5}
"""The hardening Duffing oscillator of tests/test_orbits.py: two folds of its period-1 branch near omega = 1.171
and 1.265 (Nayfeh & Mook eq. 4.1.17 by harmonic balance: 1.170773 and 1.262828); two stable orbits between."""


def test_attractors_appear_and_disappear_at_the_folds_the_continuation_locates():
    """Along omega, the small-amplitude orbit appears between the two values that bracket the lower fold and the
    resonant one disappears between the two that bracket the upper fold, both as located by nldyn.continuation
    on the same system."""
    system = duffing()
    branch = nldyn.continuation(system, DUFFING_FOLDS, "omega", 1.10, 1.34, max_steps=400)
    folds = sorted(b.value for b in branch.bifurcations if b.kind == "SN")
    assert len(folds) == 2
    values = np.linspace(1.10, 1.34, 7)
    along = nldyn.basins_continuation(system, "omega", values, params=DUFFING_FOLDS, box={"x": (-8, 8), "v": (-8, 8)},
                                      n=120, workers=2, progress=False)
    events = along.events()
    assert events["event"].tolist().count("appears") == 1 and events["event"].tolist().count("disappears") == 1
    appear = events[events["event"] == "appears"].iloc[0]
    vanish = events[events["event"] == "disappears"].iloc[0]
    assert appear["after"] < folds[0] < appear["before"] and vanish["after"] < folds[1] < vanish["before"]
    frame = along.to_frame()
    assert np.allclose(frame.groupby("omega")["fraction"].sum(), 1.0)


def test_serial_and_two_workers_give_the_same_labels():
    axis = np.linspace(-2.0, 2.0, 16)
    one = nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, **QUIET)
    two = nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, workers=2, progress=False)
    assert np.array_equal(one.labels, two.labels) and np.array_equal(one.steps, two.steps)
    for a, b in zip(one.attractors, two.attractors):
        assert np.array_equal(a.points, b.points) and a.radius == b.radius


KILLED = """
import sys
import numpy as np
import nldyn
from nldyn.models import duffing
axis = np.linspace(-2.0, 2.0, {n})
nldyn.basins(duffing(), {params!r}, {{"x": axis, "v": axis}}, workers=1, progress=False, checkpoint=sys.argv[1])
"""


def test_resumed_after_sigkill_gives_the_same_labels(tmp_path):
    n = 40
    axis = np.linspace(-2.0, 2.0, n)
    whole = nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, **QUIET)
    folder = tmp_path / "ck"
    script = tmp_path / "run.py"
    script.write_text(KILLED.format(n=n, params=DOUBLE_WELL))
    proc = subprocess.Popen([sys.executable, str(script), str(folder)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    tracked = folder / "round-0-track"
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and len(list(tracked.glob("point-*.npz"))) < 20:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = len(list(tracked.glob("point-*.npz")))
    assert 20 <= before < 200, "the computation finished before it could be killed"
    resumed = nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, checkpoint=folder, resume=True, **QUIET)
    assert np.array_equal(resumed.labels, whole.labels) and np.array_equal(resumed.steps, whole.steps)
    assert resumed.meta["tasks_from_checkpoint"] >= before + 25  # the 25 discovery starts and the blocks saved
    with pytest.raises(InputError, match="already holds"):
        nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, checkpoint=folder, **QUIET)


@pytest.mark.parametrize(("grid", "message"), [
    (None, "grid = None"),
    ({}, "grid = {}"),
    ({"q": [0, 1]}, "grid component = 'q'"),
    ({"x": [0.0]}, "at least 2 strictly increasing"),
    ({"x": [1.0, 0.0]}, "at least 2 strictly increasing"),
    ({"x": [0.0, float("nan")]}, "at least 2 strictly increasing"),
    ({"x": [[0, 1], [2, 3]]}, "at least 2 strictly increasing"),
    ({"x": "ab"}, "grid\\['x'\\]"),
    ([("x", [0, 1]), (0, [0, 1])], "names component 'x' twice"),
    ({"x": [0, 1j]}, "grid\\['x'\\]"),
])
def test_refused_grids_name_the_input(grid, message):
    with pytest.raises(InputError, match=message):
        nldyn.basins(duffing(), DOUBLE_WELL, grid, **QUIET)


def test_refused_inputs_name_the_input():
    grid = {"x": [0.0, 1.0]}
    with pytest.raises(InputError, match="base_state"):
        nldyn.basins(duffing(), DOUBLE_WELL, grid, base_state=[0.0], **QUIET)
    with pytest.raises(InputError, match="settings.u0"):
        nldyn.basins(duffing(), DOUBLE_WELL, grid, settings=nldyn.RunSettings(u0=(0.0, 0.0)), **QUIET)
    with pytest.raises(InputError, match="give section="):
        nldyn.basins(rossler(), None, grid, **QUIET)
    with pytest.raises(InputError, match="resume=True needs"):
        nldyn.basins(duffing(), DOUBLE_WELL, grid, resume=True, **QUIET)
    with pytest.raises(InputError, match="allowed: at most"):
        nldyn.basins(duffing(), DOUBLE_WELL, {"x": np.arange(3000.0), "v": np.arange(3000.0)}, **QUIET)
    for box in (None, {}, {"x": (1, 0)}, {"x": (0, float("inf"))}, {"x": 3}, {"q": (0, 1)}):
        with pytest.raises(InputError):
            nldyn.basin_fractions(duffing(), DOUBLE_WELL, box, n=10, **QUIET)
    for n in (1, 0, 2.5, True, "10"):
        with pytest.raises(InputError, match="n = "):
            nldyn.basin_fractions(duffing(), DOUBLE_WELL, {"x": (0, 1)}, n=n, **QUIET)
    with pytest.raises(InputError, match="box= .* or grid="):
        nldyn.basins_continuation(duffing(), "gamma", [0.0, 0.1], **QUIET)
    with pytest.raises(InputError, match="at least 2 values"):
        nldyn.basins_continuation(duffing(), "gamma", [0.0], box={"x": (0, 1)}, **QUIET)
    for labels, box in ((np.zeros((4, 4)), 2), (np.zeros((4, 4), dtype=int), 5), (np.zeros((4, 4), dtype=int), 1)):
        with pytest.raises(InputError):
            basin_entropy(labels, box)
    with pytest.raises(InputError, match="no boundary"):
        uncertainty_exponent(np.zeros((20, 20), dtype=int))
    with pytest.raises(InputError, match="distinct"):
        uncertainty_exponent(np.indices((20, 20)).sum(axis=0) % 2, [1, 1])
    with pytest.raises(InputError, match="too small for the default"):
        uncertainty_exponent(np.indices((6, 6)).sum(axis=0) % 2)
    with pytest.raises(InputError, match="ragged"):
        basin_entropy([[0, 1], [1]], 2)
    for values in ([False, True], ["0", "1"], [2.0, 1.0], [0.0, float("inf")], [-1e308, 1e308]):
        with pytest.raises(InputError, match="grid\\['x'\\]"):
            nldyn.basins(duffing(), DOUBLE_WELL, {"x": values}, **QUIET)
    with pytest.raises(InputError, match="box\\['x'\\]"):
        nldyn.basin_fractions(duffing(), DOUBLE_WELL, {"x": (-1e308, 1e308)}, n=10, **QUIET)
    with pytest.raises(InputError, match="basin_max_periods"):
        nldyn.DEFAULT_NUMERICS.replace(basin_max_periods=10**9)
    with pytest.raises(InputError, match="resume=True needs"):
        nldyn.basins_continuation(duffing(), "gamma", [0.0, 0.1], box={"x": (0, 1)}, resume=True, **QUIET)


def test_checkpoint_folders_are_claimed_and_foreign_ones_refused(tmp_path):
    """A basin computation marks its folder (a top-level manifest): a second run without resume is refused, a resume
    with other inputs names what differs, and a file, a non-empty folder of one's own, a sweep's checkpoint or a path
    that is not one are refused and left alone."""
    grid = {"x": np.linspace(-2.0, 2.0, 4)}
    folder = tmp_path / "ck"
    nldyn.basins(duffing(), DOUBLE_WELL, grid, checkpoint=folder, **QUIET)
    with pytest.raises(InputError, match="already holds a basin computation"):
        nldyn.basins(duffing(), DOUBLE_WELL, grid, checkpoint=folder, **QUIET)
    with pytest.raises(InputError, match="differs in: params"):
        nldyn.basins(duffing(), {**DOUBLE_WELL, "delta": 0.31}, grid, checkpoint=folder, resume=True, **QUIET)
    (tmp_path / "file").write_text("x")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("x")
    nldyn.sweep(duffing(), "gamma", [0.0], params=DOUBLE_WELL, seeding="fixed", periods=5, transient=2,
                checkpoint=tmp_path / "sweep", **QUIET)
    for where, message in ((tmp_path / "file", "not a folder"), (tmp_path / "mine", "not empty"),
                           (tmp_path / "sweep", "holds another run"), (5, "checkpoint = 5"), ("", "checkpoint = ''")):
        with pytest.raises(InputError, match=message):
            nldyn.basins(duffing(), DOUBLE_WELL, grid, checkpoint=where, resume=where == tmp_path / "sweep", **QUIET)
    assert (tmp_path / "mine" / "notes.txt").read_text() == "x"


def test_the_same_labels_on_a_dask_cluster():
    distributed = pytest.importorskip("distributed")
    axis = np.linspace(-2.0, 2.0, 12)
    serial = nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, **QUIET)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        on_dask = nldyn.basins(duffing(), DOUBLE_WELL, {"x": axis, "v": axis}, scheduler=cluster.scheduler_address,
                               progress=False)
    assert "dask" in on_dask.meta["where"]
    assert np.array_equal(serial.labels, on_dask.labels) and np.array_equal(serial.steps, on_dask.steps)


def test_gear_attractors_are_stable_orbits_that_newton_confirms():
    """The curve-face gear at 2b = 100 um, Omega = 2.2 (several coexisting period-1 orbits, docs/reproduction.md):
    every attractor basins finds is a stable period-1 orbit, the fixed point periodic_orbit converges to from its
    point to Newton's tolerance (numerics.newton_tol = 1e-10 relative), and every start is accounted for."""
    gear_paper = curve_face_gear(preset="paper")
    axis = np.linspace(-1500.0, 1500.0, 8)
    num = nldyn.DEFAULT_NUMERICS.replace(basin_discovery_per_axis=3)
    b = nldyn.basins(gear_paper, {"backlash": 100.0, "Omega": 2.2}, {"u": axis, "v": axis}, numerics=num,
                     workers=2, progress=False)
    assert len(b.attractors) >= 2 and b.fractions_frame()["count"].sum() == axis.size**2
    assert set(np.unique(b.labels)) <= {a.id for a in b.attractors}
    for a in b.attractors:
        assert a.period == 1 and a.orbit.stable
        orbit = nldyn.periodic_orbit(gear_paper, {"backlash": 100.0, "Omega": 2.2}, u0=a.points[0])
        assert orbit.status == "converged"
        assert np.abs(orbit.state - a.points[0]).max() <= 1e-10 * max(1.0, np.abs(orbit.state).max())


def test_the_basins_command_writes_its_files_and_refuses_bad_input(tmp_path):
    from nldyn.cli.main import main

    out = tmp_path / "b"
    assert main(["basins", "--model", "duffing", "--set", "gamma=0", "--grid", "x=-2:2:8", "--grid", "v=-2:2:8",
                 "--workers", "1", "--out", str(out), "--quiet"]) == 0
    for name in ("basins.csv", "attractors.csv", "fractions.csv", "basins.json", "basins.png"):
        assert (out / name).stat().st_size > 0, name
    assert main(["basins", "--model", "duffing", "--set", "gamma=0", "--grid", "x=-2:2:8", "--grid", "v=-2:2:8",
                 "--workers", "1", "--out", str(out), "--quiet"]) == 2  # the folder holds a run: --resume
    assert main(["basins", "--model", "duffing", "--set", "gamma=0", "--grid", "x=-2:2:8", "--grid", "v=-2:2:8",
                 "--workers", "1", "--out", str(out), "--quiet", "--resume"]) == 0
    assert main(["basins", "--model", "duffing", "--set", "gamma=0", "--grid", "x=-2:2:8", "--grid", "v=-2:2:8",
                 "--workers", "1", "--out", str(out), "--quiet", "--overwrite"]) == 0
    for bad in (["--grid", "x=-2:2"], ["--box", "x=0:1"], ["--grid", "x=0:1:5", "--box", "x=0:1", "--samples", "5"],
                ["--grid", "x=0:1:1.5"], ["--grid", "x=0:1:5", "--range", "0:1:3"], ["--grid", "x=2:-2:5"],
                ["--grid", "x=0:1:5", "--box-cells", "0"]):
        assert main(["basins", "--model", "duffing", "--out", str(tmp_path / "bad"), "--quiet", *bad]) == 2
