"""The shipped per-point analysers swept as they are (``nldyn.sweep(..., analyse=...)``), results without a
final state in fixed-seeding sweeps, and the figures reading the results' legend hook.

Values checked: the Duffing oscillator's spectrum sums to -delta (the divergence of its flow, to 1e-9); the logistic
map's exponent at r = 4 is ln 2 within 3 standard errors; a Poincare section's points are those ``poincare`` gives
at the same point, to the bit.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest

import nldyn
import nldyn.plot
from nldyn.models import duffing, logistic, lorenz
from nldyn.results import Legend, PointResult


def test_lyapunov_is_swept_as_it_is_with_the_classifiers_column_names():
    sw = nldyn.sweep(logistic(), "r", [3.2, 4.0], analyse=nldyn.lyapunov, periods=20000)
    df = sw.to_frame()
    assert {"lle", "lle_error", "lle_method", "final_x"} <= set(df.columns)
    assert abs(df["lle"].iloc[1] - math.log(2)) < 3 * df["lle_error"].iloc[1]
    assert df["lle"].iloc[0] < 0 and list(sw.seeded_from) == ["initial condition", "previous point"]


def test_a_flows_exponent_is_swept_with_its_duration_bound():
    analyse = functools.partial(nldyn.lyapunov, duration=40.0)
    sw = nldyn.sweep(lorenz(), "rho", [28.0], analyse=analyse, dt=0.01)
    assert sw.to_frame()["lle"].iloc[0] > 0.5


def test_the_spectrum_is_swept_with_one_column_per_exponent():
    sw = nldyn.sweep(duffing(), "gamma", [0.1, 0.2], analyse=nldyn.lyapunov_spectrum, periods=60, transient=20)
    df = sw.to_frame()
    np.testing.assert_allclose(df["lambda_1"] + df["lambda_2"], -0.3, atol=1e-9)  # -delta
    assert (df["lambda_1"] >= df["lambda_2"]).all() and "lyapunov_sum" in df


def test_poincare_is_swept_and_its_diagram_draws_its_points_unlabelled():
    sw = nldyn.sweep(duffing(), "gamma", [0.1, 0.3], analyse=nldyn.poincare, transient=50)
    alone = nldyn.poincare(duffing(), {"gamma": 0.1}, transient=50)
    assert np.array_equal(sw.results[0].points, alone.points)
    x, y, labels = sw.section_points(0, "up")
    assert x.size == 2 * alone.points.shape[0] and set(labels) == {""}
    fig = nldyn.plot.bifurcation(sw)
    assert fig.legends == [] and sum(len(line.get_xdata()) for line in fig.axes[0].lines) == x.size
    with pytest.raises(nldyn.InputError, match="carry no label"):
        nldyn.plot.regime_strip(sw)


def test_periodic_orbit_is_swept_as_it_is():
    sw = nldyn.sweep(duffing(), "gamma", [0.1, 0.15], analyse=nldyn.periodic_orbit, transient=50)
    assert list(sw.to_frame()["status"]) == ["converged", "converged"]


@dataclasses.dataclass(frozen=True, repr=False)
class Peak(PointResult):
    peak: float


def peak_only(system, params, *, settings) -> Peak:
    traj = nldyn.simulate(system, params, settings=settings.replace(transient="auto"))
    return Peak(float(np.max(traj.u[:, 0])))


def test_a_result_without_final_state_needs_fixed_seeding_and_says_so():
    with pytest.raises(nldyn.InputError, match="no final_state"):
        nldyn.sweep(duffing(), "gamma", [0.1, 0.2], analyse=peak_only)
    sw = nldyn.sweep(duffing(), "gamma", [0.1, 0.2], analyse=peak_only, seeding="fixed", periods=20)
    df = sw.to_frame()
    assert "peak" in df and not any(c.startswith("final_") for c in df.columns)


@dataclasses.dataclass(frozen=True, repr=False)
class Banded(PointResult):
    band: int
    final_state: np.ndarray

    def legend(self) -> Legend:
        return Legend(f"band {self.band}", None, self.band)


def banded(system, params, *, settings) -> Banded:
    traj = nldyn.simulate(system, params, settings=settings.replace(transient="auto", periods=5))
    return Banded(int(np.max(traj.u[:, 0]) > 1.0), traj.final_state)


def test_the_figures_colour_a_result_by_its_legend_hook_alone():
    sw = nldyn.sweep(duffing(), "gamma", [0.1, 0.5], analyse=banded)
    colors = nldyn.plot.label_colors(sw.results)
    assert set(colors) == {r.legend().label for r in sw.results}
    assert sw.label_counts() == {label: sum(r.legend().label == label for r in sw.results) for label in colors}


def test_a_sweep_of_exponents_is_saved_and_loaded_to_the_bit(tmp_path):
    sw = nldyn.sweep(logistic(), "r", [3.5, 3.9], analyse=nldyn.lyapunov, periods=2000)
    sw.save(tmp_path / "exp")
    back = nldyn.Sweep.load(tmp_path / "exp", system=logistic())
    assert type(back.results[0]).__name__ == "Exponent"
    np.testing.assert_array_equal(back.to_frame()["lle"], sw.to_frame()["lle"])


def test_sweeps_saved_before_the_analysers_moved_name_their_types_as_they_were():
    from nldyn.sweeps.stored import _result_type

    assert _result_type("nldyn.analysis.classify:Classification") is nldyn.Classification
    assert _result_type("nldyn.analysis.shooting:PeriodicOrbit") is nldyn.PeriodicOrbit
