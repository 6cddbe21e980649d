"""The ForcedSystem type: validation and user-defined systems."""

import math

import numpy as np
import pytest
from numba import njit

import nldyn


@njit(cache=True)
def user_duffing_rhs(t, u, p, du):
    # Same right-hand side as nldyn.models.duffing.rhs, written by a "user".
    x = u[0]
    du[0] = u[1]
    du[1] = -p[0] * u[1] - p[1] * x - p[2] * x * x * x + p[3] * math.cos(p[4] * t)


def user_period(p):
    return 2 * math.pi / p["omega"]


def test_user_system_matches_shipped(duff):
    mine = nldyn.ForcedSystem(
        name="my-duffing",
        rhs=user_duffing_rhs,
        dim=2,
        defaults={"delta": 0.3, "alpha": -1.0, "beta": 1.0, "gamma": 0.5, "omega": 1.2},
        bounds={"delta": (0.0, 100.0)},
        period=user_period,
        initial_state=(0.1, 0.0),
    )
    a = nldyn.simulate(mine, mine.params(gamma=0.37), periods=30, steps_per_period=128)
    b = nldyn.simulate(duff, duff.params(gamma=0.37), periods=30, steps_per_period=128)
    assert np.array_equal(a.u, b.u) and np.array_equal(a.section, b.section)
    with pytest.raises(nldyn.InputError, match=r"'delta'.*\[0, 100\]"):
        mine.params(delta=-1.0)


def test_unknown_parameter_named_with_suggestion(gear):
    with pytest.raises(ValueError, match=r"unknown parameter 'Omegaa'.*did you mean 'Omega'"):
        gear.params(Omegaa=1)


@pytest.mark.parametrize(
    "name, value, pattern",
    [
        ("Omega", 1e9, r"'Omega' = 1e\+09 is out of range; allowed: \[0.001, 20\]"),
        ("Omega", float("nan"), r"'Omega' = nan is not finite"),
        ("zeta", -0.1, r"'zeta' = -0.1 is out of range"),
        ("mu_formula", 0.5, r"'mu_formula' = 0.5 is not one of its choices; allowed: one of 0, 1"),
        ("z1", 18.5, r"'z1' = 18.5 must be a whole number"),
        ("k", "0.1", r"'k' must be a real number"),
    ],
)
def test_bad_values_named_with_range(gear, name, value, pattern):
    with pytest.raises(nldyn.InputError, match=pattern):
        gear.params(**{name: value})


def test_params_are_immutable_mappings(gear):
    p = gear.params(Omega=0.5)
    assert p["Omega"] == 0.5 and len(p) == len(gear.parameter_names)
    with pytest.raises(AttributeError):
        p.values = None
    with pytest.raises(ValueError):
        p.values[0] = 3.0
    assert gear.params(p, k=0.05)["k"] == 0.05 and gear.params(p, k=0.05)["Omega"] == 0.5


def test_params_of_another_system_rejected(gear, duff):
    with pytest.raises(nldyn.InputError, match="belong to system 'duffing'"):
        nldyn.simulate(gear, duff.params(), periods=1)


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        (dict(periods=0), r"periods = 0; allowed: None or an integer >= 1"),
        (dict(periods=2.5), r"periods = 2.5"),
        (dict(steps_per_period=2), r"steps_per_period = 2; allowed: an integer >= 4"),
        (dict(steps_per_period=100), r"multiple of the 9 sections"),
        (dict(u0=[1.0]), r"initial state"),
        (dict(record_every=0), r"record_every = 0"),
    ],
)
def test_bad_numerics_named(gear, kwargs, pattern):
    with pytest.raises(nldyn.InputError, match=pattern):
        nldyn.simulate(gear, **kwargs)


def test_rhs_must_be_numba():
    with pytest.raises(nldyn.InputError, match="rhs must be a numba"):
        nldyn.ForcedSystem(name="x", rhs=lambda t, u, p, du: None, dim=1, defaults={}, period=None)


def test_numerics_prints_every_setting():
    text = str(nldyn.DEFAULT_NUMERICS)
    for name in [n for n in nldyn.Numerics.names() if n != "execution"] + list(nldyn.Execution.__dataclass_fields__):
        assert f"  {name} " in text
    assert "how the work is carried out" in text
    with pytest.raises(nldyn.InputError, match="unknown numerics"):
        nldyn.DEFAULT_NUMERICS.replace(step=3)


def test_pickling_sends_importable_numba_functions_by_name(gear):
    # A system goes to a worker process with every sweep point: importable numba functions travel as
    # (module, name) and come back as the very dispatchers of this process; others travel by value.
    import pickle

    blob = pickle.dumps(gear)
    back = pickle.loads(blob)
    assert len(blob) < 8000  # was 16 kB with numba's by-value pickling
    assert back.rhs is gear.rhs and back.excitation.function is gear.excitation.function
    assert back.switches.function is gear.switches.function and back.params(Omega=0.5) == gear.params(Omega=0.5)

    @njit
    def local_rhs(t, u, p, du):  # a closure-like local function: not importable, so by value
        du[0] = -p[0] * u[0]

    copy = pickle.loads(pickle.dumps(nldyn.ForcedSystem(name="decay", rhs=local_rhs, dim=1, defaults={"k": 1.0})))
    assert copy.rhs.py_func.__code__ == local_rhs.py_func.__code__  # (numba returns its own copy in-process)


def test_an_excitation_or_switches_that_cannot_work_is_refused_when_made():
    """A plain Python function as an Excitation's or a Switches' function failed only when the kernels were bound,
    as an AttributeError on py_func; a size of 0 or True went through. Now each is an InputError naming it."""
    import pytest

    import nldyn
    from nldyn.models import curve_face_gear

    gear = curve_face_gear()
    bad = [
        (lambda: nldyn.Excitation(function=lambda t, p, e: None, size=2), "Excitation function"),
        (lambda: nldyn.Excitation(function=gear.excitation.function, size=0), "Excitation size"),
        (lambda: nldyn.Excitation(function=gear.excitation.function, size=True), "Excitation size"),
        (lambda: nldyn.Excitation(function=gear.excitation.function, size=2, names=("one",)), "Excitation names"),
        (lambda: nldyn.Switches(function=lambda u, p, g: None, size=1), "Switches function"),
        (lambda: nldyn.Switches(function=gear.switches.function, size=2, region_names={"a": 1}),
         "Switches region_names"),
        (lambda: nldyn.Switches(function=gear.switches.function, size=2, describe="contact"), "Switches describe"),
    ]
    for make, named in bad:
        with pytest.raises(nldyn.InputError, match=named):
            make()
