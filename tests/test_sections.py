"""Poincare sections: stroboscopic samples exactly on RK4 steps (base and full periods), the return map of a flow,
and the crossings of a given hyperplane located on the step's Hermite interpolant."""

import math

import numpy as np

import nldyn


def test_poincare_sections_land_on_mesh_and_full_periods(gear):
    p = gear.params(Omega=0.8, I2=0.083)
    mesh = nldyn.poincare(gear, p, every=1, points=18, transient=40)
    full = nldyn.poincare(gear, p, every="period", points=4, transient=40)
    T = 2 * math.pi / 0.8
    assert np.allclose(np.diff(mesh.times), T) and np.allclose(np.diff(full.times), 9 * T)
    assert np.allclose(mesh.points[8::9], full.points[:2], rtol=1e-9, atol=1e-9)
    assert full.transient.outcome == "fixed"


def test_event_section_of_lorenz_lies_on_the_plane(lor):
    sec = nldyn.event_section(lor, normal=[0, 0, 1], offset=27.0, direction=-1, dt=0.01, duration=100.0,
                              transient=10.0)
    assert sec.points.shape[0] > 50
    assert np.allclose(sec.points[:, 2], 27.0, atol=1e-9)
