"""The observed RK4 order on a system's own trajectory, and the notice for a kink the step crosses undeclared.

A dead zone (the restoring force vanishes for |x| <= b) written with ``if``: RK4's error over one forcing period
falls as h^2 across the undeclared kinks (observed order 1.97 measured), and as h^4 once the surfaces x = +-b are
declared as switches (4.02 measured). Tolerances: the order within 0.3 of 4 when split, below kink_order = 3 when not.
The smooth Duffing oscillator gives 3.85 at its period-2 point.
"""

import math

import pytest
from numba import njit

import nldyn
from nldyn.analysis.measuring import steporder
from nldyn.models import duffing


@njit
def dead_zone_edges(u, p, g):
    g[0] = u[0] - p[0]
    g[1] = u[0] + p[0]


@njit
def dead_zone(t, u, p, du):
    x, b = u[0], p[0]
    f = x - b if x > b else (x + b if x < -b else 0.0)
    du[0] = u[1]
    du[1] = -p[1] * u[1] - f + p[2] * math.cos(t)


def _system(name, switches=None):
    return nldyn.ForcedSystem(name, dead_zone, 2, {"b": 1.0, "c": 0.1, "F": 2.0}, period=lambda p: 2 * math.pi,
                              switches=switches)


def test_an_undeclared_kink_costs_the_order_and_is_said_once(capsys):
    plain = _system("step-order-dead-zone")
    c = nldyn.classify(plain, verify=True)
    assert c.verification.step_order < nldyn.DEFAULT_NUMERICS.kink_order
    assert 1.5 < c.verification.step_order < 2.5  # h^2: each crossing step loses two orders
    assert steporder.flag_undeclared_kink(plain, c.verification.step_order, 3.0)  # applies again, said no more
    err = capsys.readouterr().err
    assert err.count("'step-order-dead-zone': RK4 converges at order") == 1
    assert "switches=nldyn.Switches" in err


def test_declared_switches_keep_the_order_and_say_nothing(capsys):
    split = _system("step-order-dead-zone-split", nldyn.Switches(dead_zone_edges, 2))
    c = nldyn.classify(split, verify=True)
    assert c.verification.step_order == pytest.approx(4.0, abs=0.3)
    assert "RK4 converges at order" not in capsys.readouterr().err


def test_a_smooth_system_shows_fourth_order():
    c = nldyn.classify(duffing(), {"gamma": 0.28}, transient=50, periods=40, verify=True)
    assert c.verification.step_order == pytest.approx(4.0, abs=0.3)
    assert "RK4 order" in str(c)


def test_rounding_and_autonomous_systems_give_no_order():
    from nldyn.models import lorenz
    from nldyn.settings import RunSettings

    assert math.isnan(steporder.observed_order(lorenz(), None, RunSettings(), [1.0, 1.0, 1.0], 100))
    # at rest on the equilibrium of an unforced oscillator the three runs agree to rounding: nothing to read
    rest = duffing()
    assert math.isnan(steporder.observed_order(rest, {"gamma": 0.0}, RunSettings(), [0.0, 0.0], 256))
    assert not steporder.flag_undeclared_kink(rest, math.nan, 3.0)
