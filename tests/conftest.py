"""Shared fixtures, and one generic kernel for the whole suite.

Most tests run on the generic kernel (nldyn/_kernels/generic.py), compiled once per machine: the first test to need
it compiles it (about a minute on 2 cores, in a builder process that the other pytest worker waits for) and every
later test loads it. The suite runs with NLDYN_KERNELS=cached: a specialised kernel is used where the cache has one,
but no background compile starts (each would cost 15-45 s of a core in a run that ends before it pays); the tests
that compare the kernels ask for "specialised" and compile what they need. Tests that give a cache folder of their
own (NLDYN_CACHE_DIR, to check what is written there) share the generic kernel through NLDYN_GENERIC_DIR, set here
for the session and inherited by the processes the tests start; a test of a fresh machine unsets it.

Every test runs in a temporary folder of its own (``_own_folder``): a command that writes ``nldyn-out/`` by
default, or a file named without a folder, writes there, never into the folder pytest was started in, so that the
suite runs twice in the same clone, after ``nldyn reproduce`` or a sweep of one's own there, with the same result.
"""

import os

os.environ.setdefault("NLDYN_KERNELS", "cached")  # before nldyn is imported: the default of numerics.execution.kernels

import pytest  # noqa: E402

from nldyn._kernels.cache_folder import generic_dir  # noqa: E402

os.environ.setdefault("NLDYN_GENERIC_DIR", str(generic_dir()))

from nldyn.models import curve_face_gear, duffing, linear_oscillator, lorenz, spur_gear


@pytest.fixture(autouse=True)
def _own_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)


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
