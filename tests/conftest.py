"""Shared fixtures. Kernels compile once per system per machine (numba's on-disk cache), so the suite
reuses a few parameter points rather than many systems."""

import pytest

from nldyn.models import curve_face_gear, duffing, linear_oscillator, lorenz, spur_gear


@pytest.fixture(scope="session")
def gear():
    return curve_face_gear()


@pytest.fixture(scope="session")
def spur():
    return spur_gear()


@pytest.fixture(scope="session")
def linear():
    return linear_oscillator()


@pytest.fixture(scope="session")
def duff():
    return duffing()


@pytest.fixture(scope="session")
def lor():
    return lorenz()
