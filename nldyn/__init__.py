"""nldyn: nonlinear dynamics of forced oscillators.

A numba RK4 core for du/dt = f(t, u, p) (:class:`ForcedSystem`, :func:`simulate`), analysers
(:func:`poincare`, :func:`event_section`, :func:`lyapunov`, :func:`lyapunov_spectrum`, :func:`zero_one_test`,
:func:`classify`), shipped models in :mod:`nldyn.models`, and every numerical setting in
:data:`DEFAULT_NUMERICS`.
"""

from importlib.metadata import PackageNotFoundError, version

from .analysis.chaos01 import zero_one_test
from .analysis.classify import Classification, classify
from .analysis.lyapunov import Exponent, Spectrum, lyapunov, lyapunov_spectrum
from .analysis.sections import Section, event_section, poincare
from .errors import InputError
from .numerics import DEFAULT_NUMERICS, Numerics
from .simulate import Trajectory, simulate
from .system import Excitation, ForcedSystem, Parameter, ParamVector, Switches

try:
    __version__ = version("nldyn")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = [
    "DEFAULT_NUMERICS", "Classification", "Excitation", "Exponent", "ForcedSystem", "InputError", "Numerics",
    "Parameter", "ParamVector", "Section", "Spectrum", "Switches", "Trajectory", "__version__", "classify",
    "event_section", "lyapunov", "lyapunov_spectrum", "poincare", "simulate", "zero_one_test",
]  # fmt: skip
