"""The one system type of nldyn: a forced ODE du/dt = f(t, u, p) with named, validated parameters.

Every model, shipped or user-defined, is a :class:`ForcedSystem`. The integrators and analysers only ever
see this type; they never import a model.

Numba functions a system provides (all write their result in place, none allocates):

=================  ==========================================  ===========================================
role               signature without excitation                 signature when ``excitation`` is declared
=================  ==========================================  ===========================================
``rhs``            ``rhs(t, u, p, du)``                         ``rhs(t, u, p, e, du)``
``jac`` (opt.)     ``jac(t, u, p, J)``                          ``jac(t, u, p, e, J)``
``excitation``     --                                           ``excite(t, p, e)``: the time-only part
``switches`` (opt) ``switch(u, p, g)``: g_k = 0 on the k-th switching surface (kinks of a piecewise RHS)
=================  ==========================================  ===========================================

``t`` is a float, ``u``/``du`` have shape ``(dim,)``, ``J`` shape ``(dim, dim)``, ``p`` is the *kernel
vector* (see :meth:`ForcedSystem.params`), ``e`` has shape ``(excitation.size,)``, ``g`` shape
``(switches.size,)``.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._importable import reduce_by_name
from ._inputs import component, flag, is_integer, is_number, is_real, shown, state
from ._show import Shown
from .errors import InputError


@dataclass(frozen=True)
class Parameter:
    """A named scalar parameter with its allowed range and where its value comes from.

    ``lower``/``upper`` are inclusive. ``choices`` restricts the value to a finite set (reading switches).
    ``provenance`` is one of ``"paper"``, ``"derived"``, ``"assumed"`` or free text for user systems.
    """

    name: str
    default: float
    lower: float = -math.inf
    upper: float = math.inf
    unit: str = ""
    description: str = ""
    provenance: str = ""
    choices: tuple[float, ...] | None = None
    integer: bool = False

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise InputError(f"Parameter name = {shown(self.name)}; allowed: a Python identifier")
        for what in ("lower", "upper"):
            bound = getattr(self, what)
            if not (is_real(bound) or (is_number(bound) and math.isinf(bound))):
                raise InputError(f"Parameter {self.name!r}: {what} = {shown(bound)}; allowed: a number or +-inf")
            object.__setattr__(self, what, float(bound))
        if not self.lower <= self.upper:
            raise InputError(f"Parameter {self.name!r}: lower bound {self.lower} exceeds upper bound {self.upper}")
        for what in ("unit", "description", "provenance"):
            if not isinstance(getattr(self, what), str):
                raise InputError(f"Parameter {self.name!r}: {what} = {shown(getattr(self, what))}; allowed: a string")
        object.__setattr__(self, "integer", flag(f"Parameter {self.name!r}: integer", self.integer))
        if self.choices is not None:
            values = self.choices
            if not (isinstance(values, (tuple, list)) and values and all(is_real(v) for v in values)):
                raise InputError(f"Parameter {self.name!r}: choices = {shown(values)}; allowed: None or a non-empty "
                                 "tuple of finite numbers")
            object.__setattr__(self, "choices", tuple(float(v) for v in values))
        try:
            self.check(self.default)
        except InputError as exc:
            raise InputError(f"Parameter {self.name!r}: default = {shown(self.default)}: {exc}") from None

    def allowed(self) -> str:
        """Human-readable allowed values, used in every error message."""
        if self.choices is not None:
            return "one of " + ", ".join(_fmt(c) for c in self.choices)
        kind = "whole numbers in " if self.integer else ""
        return f"{kind}[{_fmt(self.lower)}, {_fmt(self.upper)}]"

    def check(self, value: Any) -> float:
        """Return ``value`` as a float or raise :class:`InputError` naming this parameter."""
        if not is_number(value):
            raise InputError(
                f"parameter {self.name!r} must be a real number, got {shown(value)}; allowed: {self.allowed()}"
            )
        try:
            x = float(value)
        except OverflowError:
            raise InputError(f"parameter {self.name!r} = {shown(value)} is too large for a float; "
                             f"allowed: {self.allowed()}") from None
        if not math.isfinite(x):
            raise InputError(f"parameter {self.name!r} = {x} is not finite; allowed: {self.allowed()}")
        if self.choices is not None:
            if x not in self.choices:
                raise InputError(f"parameter {self.name!r} = {_fmt(x)} is not one of its choices; allowed: "
                                 f"{self.allowed()}")
        elif not self.lower <= x <= self.upper:
            raise InputError(f"parameter {self.name!r} = {_fmt(x)} is out of range; allowed: {self.allowed()}")
        if self.integer and x != int(x):
            raise InputError(f"parameter {self.name!r} = {_fmt(x)} must be a whole number; allowed: {self.allowed()}")
        return x


def _fmt(x: float) -> str:
    return f"{x:g}" if math.isfinite(x) else ("-inf" if x < 0 else "inf")


@dataclass(frozen=True)
class Excitation:
    """The time-only part of a system: ``function(t, p, e)`` fills ``e`` of length ``size``.

    Declaring it lets the core tabulate it once per parameter point (the stage times repeat every
    excitation period) instead of evaluating it at every RK4 stage.
    """

    function: Callable
    size: int
    names: tuple[str, ...] = ()

    __reduce__ = reduce_by_name


@dataclass(frozen=True)
class Switches:
    """Switching surfaces g_k(u, p) = 0 where a piecewise-smooth RHS has a kink (e.g. u = ±b).

    ``function(u, p, g)`` fills ``g`` of length ``size``. The integrator can split an RK4 step at a sign
    change of any g_k so that the step keeps 4th order, and it counts the time spent in each sign pattern
    (``region_names`` maps a pattern code sum_k [g_k > 0] * 2**k to a name). ``describe``, optional,
    turns the named fractions into the system's own diagnostics, a mapping of names to numbers or strings
    (the gear models: ``{"contact": "no impact"}``, ...), which classifications carry as ``diagnostics``
    and sweep tables as columns of those names.
    """

    function: Callable
    size: int
    region_names: Mapping[int, str] = field(default_factory=dict)
    describe: Callable[[Mapping[str, float]], Mapping[str, object]] | None = None

    __reduce__ = reduce_by_name


class ParamVector(Mapping):
    """Validated parameter values of one system (a read-only mapping name -> float).

    ``values`` has shape ``(n_params,)`` in the system's parameter order; ``kernel`` is the vector the numba
    functions receive: ``values`` followed by any derived quantities the system's ``prepare`` appends.
    """

    __slots__ = ("system_name", "names", "values", "kernel")

    def __init__(self, system_name: str, names: tuple[str, ...], values: np.ndarray, kernel: np.ndarray):
        values = np.array(values, dtype=np.float64)
        kernel = np.ascontiguousarray(kernel, dtype=np.float64)
        values.flags.writeable = False
        kernel.flags.writeable = False
        object.__setattr__(self, "system_name", system_name)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "kernel", kernel)

    def __setattr__(self, name, value):
        raise AttributeError("ParamVector is immutable; use system.params(**overrides) or .replace()")

    def __getitem__(self, name: str) -> float:
        try:
            return float(self.values[self.names.index(name)])
        except ValueError:
            raise KeyError(name) from None

    def __iter__(self):
        return iter(self.names)

    def __len__(self):
        return len(self.names)

    def __eq__(self, other):
        if not isinstance(other, ParamVector):
            return NotImplemented
        return (self.system_name, self.names) == (other.system_name, other.names) and np.array_equal(
            self.values, other.values
        )

    def __hash__(self):
        return hash((self.system_name, self.names, self.values.tobytes()))

    def __repr__(self):
        body = ", ".join(f"{n}={v:g}" for n, v in zip(self.names, self.values))
        return f"ParamVector({self.system_name}: {body})"

    def __reduce__(self):
        return (ParamVector, (self.system_name, self.names, np.array(self.values), np.array(self.kernel)))


_NAME = re.compile(r"[A-Za-z0-9_.:+-]{1,120}")
"""What a system's name may hold: it is part of cache file names and of the generated kernel module's source."""


@dataclass(frozen=True, eq=False, repr=False)
class ForcedSystem(Shown):
    """A forced (or autonomous) ODE du/dt = f(t, u, p) with named parameters.

    Parameters
    ----------
    name : str
        Identifier used in outputs, cache file names and the generated kernel module: letters, digits and
        ``_ . : + -``, at most 120 characters.
    rhs : numba dispatcher
        ``rhs(t, u, p, du)`` (or ``rhs(t, u, p, e, du)`` with ``excitation``), writing du/dt in place.
    dim : int
        State dimension.
    defaults : mapping
        Parameter name -> default value or :class:`Parameter` (order is the order in ``p``).
    period : callable or None
        ``period(params) -> float``: the full excitation period (the time after which f(t, ., p)
        repeats), in the system's time unit. ``None`` for an autonomous system.
    bounds : mapping, optional
        Parameter name -> (lower, upper) for parameters given as plain defaults.
    jac : numba dispatcher, optional
        ``jac(t, u, p, J)``: the Jacobian df/du, needed for tangent-space Lyapunov exponents.
    excitation : Excitation, optional
        Time-only part of f, evaluated separately (see :class:`Excitation`).
    switches : Switches, optional
        Switching surfaces of a piecewise RHS (see :class:`Switches`).
    prepare : callable, optional
        ``prepare(values: ndarray) -> ndarray``: the kernel vector, ``values`` followed by derived
        quantities (computed once per parameter point, in Python).
    sections_per_period : callable, optional
        ``(params) -> int``: number of equally spaced base sections in one full period (the curve-face gear
        drive: 9 mesh periods per excitation period). Default 1.
    natural_period : callable, optional
        ``(params) -> float``: the shortest natural period of the system (time unit), used to size h.
    decay_time : callable, optional
        ``(params) -> float``: the slowest free-decay time constant (time unit), used to size transients.
    state_names : tuple of str, optional
        Names of the state components (default ``u0, u1, ...``).
    initial_state : sequence of float, optional
        Default initial condition (default zeros).
    time_scale : callable, optional
        ``(params) -> float``: seconds per unit of the system's time (nondimensional models).
    state_units : tuple of str, optional
        Unit of each state component (e.g. "um"; "" for none), for axis labels and outputs.
    time_unit : str, optional
        Unit of the time variable t (e.g. "s", or "tau" for a nondimensional time), for axis labels.
    angles : tuple of int or str, optional
        State components that live on a circle (an angle in radians, unwrapped by the integrator, e.g. a
        pendulum's or a rotor's angle): sections compare them modulo 2 pi, responses count their net
        rotations, and they are never the default observable. Indices or state names.
    """

    name: str
    rhs: Callable
    dim: int
    defaults: Mapping[str, float | Parameter]
    period: Callable[[ParamVector], float] | None = None
    bounds: Mapping[str, tuple[float, float]] | None = None
    jac: Callable | None = None
    excitation: Excitation | None = None
    switches: Switches | None = None
    prepare: Callable[[np.ndarray], np.ndarray] | None = None
    sections_per_period: Callable[[ParamVector], int] | None = None
    natural_period: Callable[[ParamVector], float] | None = None
    decay_time: Callable[[ParamVector], float] | None = None
    state_names: tuple[str, ...] | None = None
    initial_state: tuple[float, ...] | None = None
    description: str = ""
    time_scale: Callable[[ParamVector], float] | None = None
    state_units: tuple[str, ...] | None = None
    angles: tuple[int | str, ...] = ()
    time_unit: str | None = None

    __reduce__ = reduce_by_name  # numba functions of importable modules travel by name (_importable.py)

    def __post_init__(self):
        if isinstance(self.dim, (bool, np.bool_)):
            raise InputError(f"ForcedSystem dim = {self.dim!r}; allowed: a positive integer")
        if self.rhs is None:
            raise InputError("ForcedSystem rhs = None; allowed: a numba @njit function rhs(t, u, p, du)")
        if not isinstance(self.name, str) or not _NAME.fullmatch(self.name):
            raise InputError(f"ForcedSystem name = {self.name!r:.60}; allowed: letters, digits and _ . : + - (the "
                             "name enters file names and generated code)")
        if not isinstance(self.dim, (int, np.integer)) or self.dim < 1:
            raise InputError(f"ForcedSystem {self.name!r}: dim must be a positive integer, got {self.dim!r}")
        for role in ("rhs", "jac"):
            fn = getattr(self, role)
            if fn is not None and not hasattr(fn, "py_func"):
                raise InputError(
                    f"ForcedSystem {self.name!r}: {role} must be a numba @njit function, got {type(fn).__name__}"
                )
        specs = []
        for what in ("defaults", "bounds"):
            if not isinstance(getattr(self, what), Mapping) and not (what == "bounds" and self.bounds is None):
                raise InputError(f"ForcedSystem {self.name!r}: {what} = {shown(getattr(self, what))}; allowed: a "
                                 "mapping of parameter names to " + ("default values or Parameters" if what ==
                                                                      "defaults" else "(lower, upper) pairs"))
        bounds = dict(self.bounds or {})
        for what, mapping in (("defaults", self.defaults), ("bounds", bounds)):
            odd = [k for k in mapping if not isinstance(k, str)]
            if odd:
                raise InputError(f"ForcedSystem {self.name!r}: {what} has the key {shown(odd[0])}; allowed: parameter "
                                 "names (strings)")
        for pname, spec in self.defaults.items():
            if isinstance(spec, Parameter):
                if spec.name != pname:
                    raise InputError(f"ForcedSystem {self.name!r}: key {pname!r} names Parameter {spec.name!r}")
                specs.append(spec)
                continue
            pair = bounds.pop(pname, (-math.inf, math.inf))
            if not (isinstance(pair, (tuple, list)) and len(pair) == 2):
                raise InputError(f"ForcedSystem {self.name!r}: bounds[{shown(pname)}] = {shown(pair)}; allowed: a "
                                 "(lower, upper) pair")
            try:
                specs.append(Parameter(pname, spec, *pair))
            except InputError as exc:
                raise InputError(f"ForcedSystem {self.name!r}: defaults / bounds of {shown(pname)}: {exc}") from None
        if bounds:
            raise InputError(f"ForcedSystem {self.name!r}: bounds given for unknown parameters {sorted(bounds)}")
        object.__setattr__(self, "defaults", dict(self.defaults))
        object.__setattr__(self, "_specs", tuple(specs))
        names = tuple(s.name for s in specs)
        given = self.state_names
        names_ok = given is None or (isinstance(given, (tuple, list)) and len(given) == self.dim
                                     and all(isinstance(n, str) and n for n in given) and len(set(given)) == self.dim)
        if not names_ok:
            raise InputError(f"ForcedSystem {self.name!r}: state_names = {shown(given)}; allowed: None or {self.dim} "
                             "different non-empty strings (each names columns such as final_<state>)")
        object.__setattr__(self, "state_names", tuple(given or (f"u{i}" for i in range(self.dim))))
        units = self.state_units
        if not (units is None or (isinstance(units, (tuple, list)) and len(units) == self.dim
                                  and all(isinstance(u, str) and len(u) <= 40 for u in units))):
            raise InputError(f"ForcedSystem {self.name!r}: state_units = {shown(units)}; allowed: None or {self.dim} "
                             "strings of at most 40 characters (\"\" for a component without a unit)")
        object.__setattr__(self, "state_units", None if units is None else tuple(units))
        if not (self.time_unit is None or (isinstance(self.time_unit, str) and len(self.time_unit) <= 40)):
            raise InputError(f"ForcedSystem {self.name!r}: time_unit = {shown(self.time_unit)}; allowed: None or a "
                             "string of at most 40 characters")
        u0 = (0.0,) * self.dim if self.initial_state is None else state(
            f"ForcedSystem {self.name!r}: initial_state", self.initial_state, self.dim)
        object.__setattr__(self, "initial_state", u0)
        object.__setattr__(self, "_names", names)
        object.__setattr__(self, "angles", self._angle_indices(self.angles))

    def _angle_indices(self, angles) -> tuple[int, ...]:
        if isinstance(angles, (str, int, np.integer)) or not isinstance(angles, (tuple, list)):
            raise InputError(f"ForcedSystem {self.name!r}: angles = {angles!r}; allowed: a tuple of state indices "
                             f"or names, e.g. (0,) or ({self.state_names[0]!r},)")
        out = tuple(sorted({self.state_index(a, "angles") for a in angles}))
        if len(out) != len(angles):
            raise InputError(f"ForcedSystem {self.name!r}: angles = {angles!r} names a component twice")
        return out

    def state_index(self, which, role: str = "observable") -> int:
        """The index of a state component given by index (0 .. dim - 1) or by name (``state_names``)."""
        return component(role, which, self.state_names, f"for system {self.name!r}")

    def observable_index(self, which=None) -> int:
        """The state component read for cycles, the 0-1 test and amplitudes: ``which`` (an index or a state
        name), or by default the first component that is not an angle. An angle cannot be the observable: its
        unwrapped value drifts by a turn per rotation, so neither its maxima nor the 0-1 test mean anything."""
        k = self.state_index(which) if which is not None else next(
            (j for j in range(self.dim) if j not in self.angles), None)
        if k is None or k in self.angles:
            free = [self.state_names[j] for j in range(self.dim) if j not in self.angles]
            what = f"observable = {which!r} is" if which is not None else "every component is"
            raise InputError(f"system {self.name!r}: {what} an angle (angles = {self.angles}); the observable must "
                             "be a component that is not, " + (f"one of {', '.join(free)}" if free else
                                                                 "and this system has none"))
        return k

    # -- parameters ---------------------------------------------------------------------------------
    @property
    def parameters(self) -> tuple[Parameter, ...]:
        """The parameter specifications, in kernel-vector order."""
        return self._specs

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return self._names

    @property
    def autonomous(self) -> bool:
        return self.period is None

    def parameter(self, name: str) -> Parameter:
        """The :class:`Parameter` called ``name`` (an error naming close matches otherwise)."""
        if not isinstance(name, str):
            raise InputError(f"parameter name {shown(name)} for system {self.name!r}: allowed: a string, one of "
                             f"{', '.join(self._names)}")
        try:
            return self._specs[self._names.index(name)]
        except ValueError:
            close = difflib.get_close_matches(name, self._names, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise InputError(
                f"unknown parameter {name!r} for system {self.name!r}{hint}; known: {', '.join(self._names)}"
            ) from None

    def params(self, base: Mapping[str, float] | None = None, /, **overrides: float) -> ParamVector:
        """Validated parameters: the defaults, updated by ``base`` then by ``overrides``.

        Raises :class:`nldyn.InputError` (a ``ValueError``) naming the parameter and its allowed range for
        an unknown name or a value out of range.
        """
        if base is not None and not isinstance(base, Mapping):
            raise InputError(f"params({base!r:.40}): the first argument is a mapping of parameter values (or a "
                             f"ParamVector), got {type(base).__name__}; e.g. {self.name}.params({{'name': value}}) or "
                             "params(name=value)")
        values = np.array([s.default for s in self._specs], dtype=np.float64)
        for source in (base or {}), overrides:
            for key, value in source.items():
                spec = self.parameter(key)
                values[self._names.index(key)] = spec.check(value)
        return self._vector(values)

    def _vector(self, values: np.ndarray) -> ParamVector:
        kernel = values if self.prepare is None else np.asarray(self.prepare(values.copy()), dtype=np.float64)
        if kernel.ndim != 1 or kernel.size < values.size or not np.array_equal(kernel[: values.size], values):
            raise InputError(f"system {self.name!r}: prepare() must return the values followed by derived ones")
        return ParamVector(self.name, self._names, values, kernel)

    def coerce(self, params: ParamVector | Mapping[str, float] | None) -> ParamVector:
        """Accept a ParamVector of this system, a mapping of overrides, or None (the defaults)."""
        if params is None:
            return self.params()
        if isinstance(params, ParamVector):
            if params.system_name != self.name or params.names != self._names:
                raise InputError(
                    f"parameters belong to system {params.system_name!r}, not to {self.name!r}"
                )
            return params
        if isinstance(params, Mapping):
            return self.params(params)
        raise InputError(f"params must be a ParamVector, a mapping or None, got {type(params).__name__}")

    # -- time scales ----------------------------------------------------------------------------------
    def full_period(self, params: ParamVector) -> float | None:
        """Full excitation period for ``params`` (None if autonomous), validated to be positive and finite."""
        if self.period is None:
            return None
        return self.checked_time("period", self.period(params))

    def hinted_time(self, what: str, value) -> float | None:
        """A hint such as ``natural_period()`` or ``decay_time()``: its value as a float, None if it is not
        positive and finite (the hint is then not used); InputError if it is not a real number at all."""
        try:
            return self.checked_time(what, value)
        except InputError:
            if not is_number(value):
                raise
            return None

    def checked_time(self, what: str, value) -> float:
        """A time scale returned by one of the system's functions: a positive finite real number, else an
        InputError naming the function (a string, None, a bool or an overflow is refused, not converted)."""
        if not is_number(value):
            raise InputError(f"system {self.name!r}: {what}() returned {value!r:.40} ({type(value).__name__}); "
                             "allowed: a positive finite number")
        try:
            T = float(value)
        except OverflowError:
            T = math.inf
        if not (math.isfinite(T) and T > 0):
            raise InputError(f"system {self.name!r}: {what}() returned {value!r:.40}; allowed: a positive finite "
                             "number")
        return T

    def sections(self, params: ParamVector) -> int:
        """Number of base sections per full period (>= 1)."""
        if self.sections_per_period is None:
            return 1
        n = self.sections_per_period(params)
        whole = is_integer(n) or (is_real(n) and float(n).is_integer())
        if not whole or n < 1:
            raise InputError(f"system {self.name!r}: sections_per_period() returned {shown(n)}; allowed: a whole "
                             "number >= 1")
        return int(n)

    def _short(self) -> str:
        kind = "autonomous" if self.autonomous else "forced"
        extra = (", excitation" if self.excitation else "") + (", switching surfaces" if self.switches else "")
        return (f"ForcedSystem({self.name!r}: dim {self.dim} ({', '.join(self.state_names)}), "
                f"{len(self._specs)} parameters, {kind}{extra})")

    def __str__(self) -> str:
        return self.describe()

    def _repr_html_(self) -> str:
        """The parameter table as HTML (a notebook cell's display)."""
        import html

        head = "".join(f"<th>{h}</th>" for h in ("name", "default", "allowed", "unit", "provenance", "description"))
        rows = "".join("<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in (
            s.name, f"{s.default:g}", s.allowed(), s.unit, s.provenance, s.description)) + "</tr>"
            for s in self._specs)
        return (f"<p><b>{html.escape(self.name)}</b>: {html.escape(self.description)} (dim {self.dim}, "
                f"{'autonomous' if self.autonomous else 'forced'})</p><table><tr>{head}</tr>{rows}</table>")

    def describe(self) -> str:
        """A table of the parameters: name, default, allowed, unit, provenance, description."""
        rows = [f"{self.name}: {self.description}".rstrip(": ")]
        for s in self._specs:
            rows.append(
                f"  {s.name:<22} {s.default:<12g} {s.allowed():<24} {s.unit:<10} {s.provenance:<9} {s.description}"
            )
        return "\n".join(rows)


def check_system(system, *numerics) -> None:
    """InputError unless ``system`` is a ForcedSystem (forced or autonomous) and ``numerics``, if given (None
    included), a Numerics."""
    from .numerics import Numerics

    if not isinstance(system, ForcedSystem):
        raise InputError(f"system must be a ForcedSystem, got {type(system).__name__} ({shown(system)})")
    if numerics and not isinstance(numerics[0], Numerics):
        raise InputError(f"numerics must be a Numerics, got {type(numerics[0]).__name__}")
