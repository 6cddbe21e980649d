"""nldyn: nonlinear dynamics of forced oscillators (and of autonomous flows, through their return maps).

A numba RK4 core for du/dt = f(t, u, p) (:class:`ForcedSystem`, :func:`simulate`) and discrete maps
u[n+1] = f(n, u[n], p) (:func:`discrete_map`), analysers
(:func:`poincare`, :func:`event_section`, :func:`lyapunov`, :func:`lyapunov_spectrum`, :func:`zero_one_test`,
:func:`classify`), periodic orbits and their bifurcations (:func:`periodic_orbit`, :func:`continuation`,
:func:`switch_branch`, :func:`continue_branches`), their fold, period-doubling and torus curves in two parameters
(:func:`bifurcation_curve`), equilibria of flows, their branches, folds and Hopf points
(:func:`equilibrium`, :func:`equilibrium_continuation`) and the limit cycles born at a Hopf point
(:func:`hopf_branch`), parameter sweeps (:func:`sweep`), calibration of unstated
parameters against a published table (:func:`calibrate`), figures (:mod:`nldyn.plot`, imported on first use),
shipped models in :mod:`nldyn.models`, and every numerical setting in :data:`DEFAULT_NUMERICS`.
"""

from ._version import __version__

_WHERE = {
    "zero_one_test": "analysis.signals.chaos01", "Classification": "analysis.deciding.classification",
    "classify": "analysis.deciding.classify", "Bifurcation": "analysis.orbits.tracing",
    "Branch": "analysis.orbits.branch", "continuation": "analysis.orbits.continuation",
    "switch_branch": "analysis.orbits.continuation", "Exponent": "analysis.measuring.exponents",
    "Spectrum": "analysis.measuring.exponents", "lyapunov": "analysis.measuring.lyapunov",
    "lyapunov_spectrum": "analysis.measuring.lyapunov", "Regime": "analysis.deciding.regimes",
    "PointResult": "results", "Section": "analysis.measuring.sections",
    "event_section": "analysis.measuring.sections", "poincare": "analysis.measuring.sections",
    "PeriodicOrbit": "analysis.orbits.orbit", "periodic_orbit": "analysis.orbits.shooting",
    "Calibration": "calibration", "Range": "calibration", "calibrate": "calibration", "InputError": "errors",
    "DEFAULT_NUMERICS": "numerics", "Numerics": "numerics", "Execution": "execution", "Hyperplane": "settings",
    "RunSettings": "settings", "Trajectory": "trajectory", "simulate": "trajectory", "Sweep": "sweeps",
    "sweep": "sweeps", "basins": "multistability.api", "basin_fractions": "multistability.api",
    "Basins": "multistability.result", "Fractions": "multistability.result",
    "basins_continuation": "multistability.along", "AttractorsAlong": "multistability.along",
    "continue_branches": "sweeps.branches", "Excitation": "system", "ForcedSystem": "system",
    "Parameter": "system", "ParamVector": "params", "Switches": "system", "discrete_map": "maps", "plot": None,
    "models": None, "equilibrium": "analysis.equilibria.equilibrium",
    "Equilibrium": "analysis.equilibria.equilibrium",
    "equilibrium_continuation": "analysis.equilibria.continuation",
    "EquilibriumBranch": "analysis.equilibria.branch", "EquilibriumBifurcation": "analysis.equilibria.branch",
    "hopf_branch": "analysis.equilibria.cycles", "bifurcation_curve": "analysis.orbits.curves",
    "Curve": "analysis.orbits.curve", "Codim2Point": "analysis.orbits.curve", "continue_curves": "sweeps.curves",
}
"""Where each public name lives: nldyn imports it when it is first used (PEP 562), so that ``import nldyn`` and
``nldyn --help`` take a fraction of a second, and matplotlib, scipy and numba load only for what needs them."""

__all__ = ["__version__", *(name for name in _WHERE if name != "models")]  # nldyn.models: its own page


def __getattr__(name):
    import importlib

    if name not in _WHERE:
        raise AttributeError(f"module 'nldyn' has no attribute {name!r}")
    module = importlib.import_module(f".{_WHERE[name] or name}", __name__)
    value = module if _WHERE[name] is None else getattr(module, name)
    globals()[name] = value  # found directly from now on
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
