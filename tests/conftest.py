"""Shared fixtures, and one generic kernel for the whole suite.

Most tests run on the generic kernel (nldyn/_kernels/generic.py), compiled once per machine: the first test to need
it compiles it (about a minute on 2 cores, in a builder process that the other pytest worker waits for) and every
later test loads it. Tests that give a cache folder of their own (NLDYN_CACHE_DIR, to check what is written there)
share it through NLDYN_GENERIC_DIR, set here for the session and inherited by the processes the tests start; a test
of a fresh machine unsets it.
"""

import os

import pytest

from nldyn._kernels.cache_folder import generic_dir

os.environ.setdefault("NLDYN_GENERIC_DIR", str(generic_dir()))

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
