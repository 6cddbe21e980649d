"""The declared pieces a :class:`~nldyn.ForcedSystem` is built from: its parameters (:class:`Parameter`, each with
its range, unit and provenance), the time-only part of its right-hand side (:class:`Excitation`) and its
switching surfaces (:class:`Switches`). None of them depends on the system type; ``nldyn.system`` re-exports them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ._importable import reduce_by_name
from ._inputs import flag, is_integer, is_number, is_real, shown
from .errors import InputError


@dataclass(frozen=True)
class Parameter:
    """A named scalar parameter of a system: its default, allowed values, unit and where its value comes from.

    Every parameter of a :class:`ForcedSystem` is one: a plain default in ``ForcedSystem(defaults=...)``
    becomes ``Parameter(name, default, *bounds[name])``. :meth:`ForcedSystem.parameter` returns one by name and
    :attr:`ForcedSystem.parameters` lists them in kernel-vector order; :meth:`ForcedSystem.params` checks every
    value through ``check``, and ``allowed`` says what is allowed in every error message (and in the
    parameter tables of :meth:`ForcedSystem.describe` and ``nldyn params``). A frozen dataclass, validated when
    made, the default included: a bad field is an :class:`InputError`.

    Parameters
    ----------
    name : str
        A Python identifier: the key in ``ForcedSystem.defaults``, the keyword of
        :meth:`ForcedSystem.params` and the name of sweep columns.
    default : float
        The value :meth:`ForcedSystem.params` uses when none is given, in ``unit``; it must itself be allowed.
    lower : float, default -inf
        The smallest allowed value (inclusive); stored as a float.
    upper : float, default inf
        The largest allowed value (inclusive), at least ``lower``; stored as a float.
    unit : str, default ""
        The unit of the value (e.g. ``"1/time"``; ``"-"`` or ``""`` for none), for tables and axis labels.
    description : str, default ""
        What the parameter is, one line, for the parameter tables.
    provenance : str, default ""
        Where the default comes from: the shipped models say ``"paper"``, ``"derived"``, ``"assumed"``,
        ``"swept"`` or which preset set it; free text for user systems.
    choices : tuple of float or None, default None
        A finite set of allowed values (a *reading switch*, e.g. a sign convention ``(1, -1, 0)``), checked
        instead of [lower, upper]; stored as a tuple of floats. Such a parameter cannot be swept, and a
        calibration searches it as a sequence of choices, not a :class:`Range`. None: any value in the range.
    integer : bool, default False
        Only whole numbers are allowed (on top of the range or the choices); a calibration rounds its
        readings of it to whole numbers.

    Examples
    --------
    >>> import nldyn
    >>> c = nldyn.Parameter("c", 0.1, 0.0, 10.0, "1/s", "damping", "assumed")
    >>> c.allowed(), c.check(2)
    ('[0, 10]', 2.0)
    >>> c.check(-1)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: parameter 'c' = -1 is out of range; allowed: [0, 10]
    >>> nldyn.Parameter("sign", 1.0, choices=(1, -1, 0)).allowed()
    'one of 1, -1, 0'
    >>> nldyn.Parameter("teeth", 18, 4, 400, integer=True).allowed()
    'whole numbers in [4, 400]'
    >>> from nldyn.models import spur_gear
    >>> phase = spur_gear().parameter("phi_e")
    >>> phase.default, phase.unit, phase.allowed()
    (0.0, 'rad', '[-6.28319, 6.28319]')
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
    """The time-only part of a system's right-hand side, declared so that the core can tabulate it.

    ``function(t, p, e)`` fills ``e``, shape ``(size,)``, with the quantities of f(t, u, p) that depend on
    the time and the parameters only (the gear models: the mesh stiffness and the force, ``e = [kappa, F]``).
    Give it as ``ForcedSystem(excitation=...)``; the system's ``rhs`` and ``jac`` then take ``e`` as an extra
    argument, ``rhs(t, u, p, e, du)`` and ``jac(t, u, p, e, J)``. Declaring it lets the core tabulate it once
    per parameter point, at the RK4 stage times of one full excitation period (they repeat every period),
    instead of evaluating it at every RK4 stage (``numerics.tabulate_excitation``; the pieces of a step split
    at a switching surface, and autonomous runs, evaluate it directly). It must therefore repeat with the
    system's ``period``. A frozen dataclass; nothing is checked when it is made: the functions of a user
    system are run once as Python, to catch indexing outside their arrays, before its kernels are first bound.

    Parameters
    ----------
    function : numba dispatcher
        An ``@njit`` function ``excite(t, p, e)``: ``t`` a float (time unit of the system), ``p`` the kernel
        vector (``ParamVector.kernel``), ``e`` the array of shape ``(size,)`` it fills in place.
    size : int
        The number of entries of ``e`` (at least 1).
    names : tuple of str, default ()
        Names of the entries of ``e``, for the reader (the gear models: ``("kappa", "force")``); nldyn does not
        use them.

    Examples
    --------
    >>> import math
    >>> import numpy as np
    >>> import nldyn
    >>> from numba import njit
    >>> @njit
    ... def excite(t, p, e):  # the force F cos(w t) of x'' + c x' + x = F cos(w t)
    ...     e[0] = p[1] * math.cos(p[2] * t)
    >>> @njit
    ... def rhs(t, u, p, e, du):
    ...     du[0] = u[1]
    ...     du[1] = -p[0] * u[1] - u[0] + e[0]
    >>> forcing = nldyn.Excitation(excite, 1, ("force",))
    >>> system = nldyn.ForcedSystem("doc-excited", rhs, 2, {"c": 0.1, "F": 0.5, "w": 1.4},
    ...                             period=lambda p: 2 * math.pi / p["w"], excitation=forcing)
    >>> system
    ForcedSystem('doc-excited': dim 2 (u0, u1), 3 parameters, forced, excitation)
    >>> e = np.empty(forcing.size)
    >>> excite(0.0, system.params(F=0.2).kernel, e)
    >>> e.tolist()
    [0.2]

    The gear models declare theirs:

    >>> from nldyn.models import curve_face_gear
    >>> gear = curve_face_gear().excitation
    >>> gear.size, gear.names
    (2, ('kappa', 'force'))
    """

    function: Callable
    size: int
    names: tuple[str, ...] = ()

    __reduce__ = reduce_by_name

    def __post_init__(self):
        _check_part(self, "Excitation", "function(t, p, e)")
        if not (isinstance(self.names, (tuple, list)) and len(self.names) in (0, self.size)
                and all(isinstance(n, str) for n in self.names)):
            raise InputError(f"Excitation names = {shown(self.names)}; allowed: () or {self.size} strings")
        object.__setattr__(self, "names", tuple(self.names))


@dataclass(frozen=True)
class Switches:
    """Switching surfaces g_k(u, p) = 0 where a piecewise-smooth right-hand side has a kink (e.g. u = ±b).

    Give them as ``ForcedSystem(switches=...)``. ``function(u, p, g)`` fills ``g`` of length ``size``. The
    integrator splits an RK4 step at a sign change of any g_k, so that the step keeps 4th order
    (``numerics.split_at_switches``; ``Trajectory.extra_pieces`` counts the pieces added), and it counts the
    steps that end in each sign pattern: the pattern's code is ``sum_k [g_k > 0] 2**k``, and ``region_names`` names
    the codes. The named fractions of the steps are ``region_fractions`` of a :class:`Trajectory` or a
    :class:`~nldyn.Classification`; ``describe``, optional, turns them into the system's own diagnostics, which
    classifications carry as ``diagnostics`` and sweep tables as columns of those names. A frozen dataclass;
    nothing is checked when it is made (the function is run once as Python, to catch indexing outside its
    arrays, before the kernels of a user system are first bound; ``describe``'s answer is checked when a
    classification reads it).

    Parameters
    ----------
    function : numba dispatcher
        An ``@njit`` function ``switch(u, p, g)``: ``u`` the state, shape ``(dim,)``, ``p`` the kernel vector
        (``ParamVector.kernel``), ``g`` the array of shape ``(size,)`` it fills with g_k(u, p) in place.
    size : int
        The number of switching functions (at least 1).
    region_names : mapping of int to str, default {}
        The name of each sign pattern, by its code ``sum_k [g_k > 0] 2**k``, 0 to ``2**size - 1`` (the gear
        models: ``{0: "back contact", 1: "back contact", 2: "separated", 3: "contact"}``). Codes that share a
        name add their fractions; a code without a name is reported as ``"region <code>"``.
    describe : callable or None, default None
        ``describe(fractions) -> mapping``: from the named region fractions (a mapping name -> fraction of the
        steps), the system's diagnostics, a mapping of names to numbers or strings that are not names of
        classification columns (the gear models: ``{"contact": "no impact"}``, ``"single-sided impact"`` or
        ``"double-sided impact"``). None: no diagnostics.

    Examples
    --------
    A dead zone, where the restoring force vanishes for -b <= x <= b, has two surfaces, x = b and x = -b:

    >>> import math
    >>> import numpy as np
    >>> import nldyn
    >>> from numba import njit
    >>> @njit
    ... def edges(u, p, g):  # b = p[0]
    ...     g[0] = u[0] - p[0]
    ...     g[1] = u[0] + p[0]
    >>> @njit
    ... def rhs(t, u, p, du):  # x'' + c x' + f(x) = F cos t, f(x) = 0 in the dead zone
    ...     x, b = u[0], p[0]
    ...     f = x - b if x > b else (x + b if x < -b else 0.0)
    ...     du[0] = u[1]
    ...     du[1] = -p[1] * u[1] - f + p[2] * math.cos(t)
    >>> gap = nldyn.Switches(edges, 2, {0: "left", 2: "gap", 3: "right"})
    >>> system = nldyn.ForcedSystem("doc-dead-zone", rhs, 2, {"b": 1.0, "c": 0.1, "F": 2.0},
    ...                             period=lambda p: 2 * math.pi, switches=gap)
    >>> system
    ForcedSystem('doc-dead-zone': dim 2 (u0, u1), 3 parameters, forced, switching surfaces)
    >>> g = np.empty(gap.size)
    >>> edges(np.array([0.5, 0.0]), system.params().kernel, g)
    >>> g.tolist()  # g0 < 0 < g1: code 2, "gap"
    [-0.5, 1.5]

    The gear models' surfaces in use:

    >>> from nldyn.models import curve_face_gear
    >>> gear = curve_face_gear()
    >>> traj = nldyn.simulate(gear, periods=1)
    >>> sorted(traj.region_fractions), round(float(sum(traj.region_fractions.values())), 9)
    (['back contact', 'contact', 'separated'], 1.0)
    >>> gear.switches.describe({"separated": 0.1})
    {'contact': 'single-sided impact'}
    """

    function: Callable
    size: int
    region_names: Mapping[int, str] = field(default_factory=dict)
    describe: Callable[[Mapping[str, float]], Mapping[str, object]] | None = None

    __reduce__ = reduce_by_name

    def __post_init__(self):
        _check_part(self, "Switches", "function(u, p, g)")
        names = self.region_names
        if not (isinstance(names, Mapping) and all(is_integer(k) and isinstance(v, str) for k, v in names.items())):
            raise InputError(f"Switches region_names = {shown(names)}; allowed: a mapping sign-pattern code (int) -> "
                             "name")
        if self.describe is not None and not callable(self.describe):
            raise InputError(f"Switches describe = {shown(self.describe)}; allowed: None or a function of the region "
                             "fractions")


def _check_part(part, kind: str, signature: str) -> None:
    """An Excitation's or a Switches' ``function`` is a numba function and its ``size`` a positive integer (checked
    when it is made: a plain Python function used to fail only when the kernels were first bound)."""
    if not hasattr(part.function, "py_func"):
        raise InputError(f"{kind} function = {shown(part.function)}; allowed: a numba @njit function {signature}")
    if not (is_integer(part.size) and 1 <= part.size <= 10_000):
        raise InputError(f"{kind} size = {shown(part.size)}; allowed: a whole number 1 .. 10000 (the length of the "
                         "array the function fills)")
