"""The checks a ForcedSystem's fields pass when it is made: each refusal is an InputError naming the field."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

import numpy as np

from ._inputs import shown
from .errors import InputError
from .system_parts import Parameter

_NAME = re.compile(r"[A-Za-z0-9_.:+-]{1,120}")
"""What a system's name may hold: it is part of cache file names and of the generated kernel module's source."""


def check_identity(name, rhs, jac, dim) -> None:
    """The name (letters, digits and _ . : + -), the dimension (a positive integer) and the numba functions."""
    if isinstance(dim, (bool, np.bool_)):
        raise InputError(f"ForcedSystem dim = {dim!r}; allowed: a positive integer")
    if rhs is None:
        raise InputError("ForcedSystem rhs = None; allowed: a numba @njit function rhs(t, u, p, du)")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise InputError(f"ForcedSystem name = {name!r:.60}; allowed: letters, digits and _ . : + - (the "
                         "name enters file names and generated code)")
    if not isinstance(dim, (int, np.integer)) or dim < 1:
        raise InputError(f"ForcedSystem {name!r}: dim must be a positive integer, got {dim!r}")
    for role, fn in (("rhs", rhs), ("jac", jac)):
        if fn is not None and not hasattr(fn, "py_func"):
            raise InputError(f"ForcedSystem {name!r}: {role} must be a numba @njit function, got {type(fn).__name__}")


def parameter_specs(name: str, defaults, bounds) -> tuple[Parameter, ...]:
    """The Parameters of ``defaults`` (values or Parameters), plain values bounded by ``bounds``."""
    for what, given in (("defaults", defaults), ("bounds", bounds)):
        if not isinstance(given, Mapping) and not (what == "bounds" and given is None):
            raise InputError(f"ForcedSystem {name!r}: {what} = {shown(given)}; allowed: a mapping of parameter names "
                             "to " + ("default values or Parameters" if what == "defaults" else "(lower, upper) pairs"))
    bounds = dict(bounds or {})
    for what, mapping in (("defaults", defaults), ("bounds", bounds)):
        odd = [k for k in mapping if not isinstance(k, str)]
        if odd:
            raise InputError(f"ForcedSystem {name!r}: {what} has the key {shown(odd[0])}; allowed: parameter names "
                             "(strings)")
    specs = []
    for pname, spec in defaults.items():
        if isinstance(spec, Parameter):
            if spec.name != pname:
                raise InputError(f"ForcedSystem {name!r}: key {pname!r} names Parameter {spec.name!r}")
            specs.append(spec)
            continue
        pair = bounds.pop(pname, (-math.inf, math.inf))
        if not (isinstance(pair, (tuple, list)) and len(pair) == 2):
            raise InputError(f"ForcedSystem {name!r}: bounds[{shown(pname)}] = {shown(pair)}; allowed: a "
                             "(lower, upper) pair")
        try:
            specs.append(Parameter(pname, spec, *pair))
        except InputError as exc:
            raise InputError(f"ForcedSystem {name!r}: defaults / bounds of {shown(pname)}: {exc}") from None
    if bounds:
        raise InputError(f"ForcedSystem {name!r}: bounds given for unknown parameters {sorted(bounds)}")
    return tuple(specs)


def state_labels(name: str, dim: int, state_names, state_units, time_unit) -> tuple[tuple[str, ...],
                                                                                  tuple[str, ...] | None]:
    """The state names (default u0, u1, ...) and units, and the time unit checked."""
    names_ok = state_names is None or (
        isinstance(state_names, (tuple, list)) and len(state_names) == dim
        and all(isinstance(n, str) and n for n in state_names) and len(set(state_names)) == dim)
    if not names_ok:
        raise InputError(f"ForcedSystem {name!r}: state_names = {shown(state_names)}; allowed: None or {dim} "
                         "different non-empty strings (each names columns such as final_<state>)")
    if not (state_units is None or (isinstance(state_units, (tuple, list)) and len(state_units) == dim
                                    and all(isinstance(u, str) and len(u) <= 40 for u in state_units))):
        raise InputError(f"ForcedSystem {name!r}: state_units = {shown(state_units)}; allowed: None or {dim} "
                         "strings of at most 40 characters (\"\" for a component without a unit)")
    if not (time_unit is None or (isinstance(time_unit, str) and len(time_unit) <= 40)):
        raise InputError(f"ForcedSystem {name!r}: time_unit = {shown(time_unit)}; allowed: None or a "
                         "string of at most 40 characters")
    names = tuple(state_names or (f"u{i}" for i in range(dim)))
    return names, None if state_units is None else tuple(state_units)


FLOW_ONLY = ("period", "excitation", "switches", "sections_per_period", "natural_period", "decay_time")
"""The fields of a flow that a discrete map cannot have."""


def checked_discrete(system) -> bool:
    """``system.discrete`` as a bool, refused for a map that declares a flow's field (FLOW_ONLY)."""
    if not isinstance(system.discrete, (bool, np.bool_)):
        raise InputError(f"ForcedSystem {system.name!r}: discrete = {shown(system.discrete)}; allowed: True (a map "
                         "u[n+1] = f(n, u, p)) or False (an ODE du/dt = f(t, u, p))")
    given = [name for name in FLOW_ONLY if system.discrete and getattr(system, name) is not None]
    if given:
        raise InputError(f"ForcedSystem {system.name!r}: a discrete map has no {', '.join(given)} (it steps once per "
                         "iteration, with no excitation or switching surfaces to resolve); allowed: None")
    return bool(system.discrete)
