"""nldyn: nonlinear dynamics of forced oscillators.

A numba RK4 core for du/dt = f(t, u, p) (:class:`ForcedSystem`, :func:`simulate`), shipped models in
:mod:`nldyn.models`, and every numerical setting in :data:`DEFAULT_NUMERICS`.
"""

from importlib.metadata import PackageNotFoundError, version

from .errors import InputError
from .numerics import DEFAULT_NUMERICS, Numerics
from .simulate import Trajectory, simulate
from .system import Excitation, ForcedSystem, Parameter, ParamVector, Switches

try:
    __version__ = version("nldyn")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = [
    "DEFAULT_NUMERICS", "Excitation", "ForcedSystem", "InputError", "Numerics", "Parameter", "ParamVector",
    "Switches", "Trajectory", "simulate", "__version__",
]  # fmt: skip
