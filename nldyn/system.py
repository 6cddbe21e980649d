"""The one system type of nldyn: an ODE du/dt = f(t, u, p), forced or autonomous, or a discrete map, with named,
validated parameters. Every model, shipped or user-defined, is a :class:`ForcedSystem`; the analysers see only it.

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
import html
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ._importable import reduce_by_name
from ._inputs import component, is_integer, is_number, is_real, shown, state
from ._show import Shown
from ._system_checks import check_identity, checked_discrete, parameter_specs, state_labels
from .errors import InputError
from .numerics import Numerics
from .params import ParamVector
from .system_parts import Excitation, Parameter, Switches

__all__ = ["Excitation", "ForcedSystem", "ParamVector", "Parameter", "Switches", "check_system"]


@dataclass(frozen=True, eq=False, repr=False)
class ForcedSystem(Shown):
    """A forced (or autonomous) ODE du/dt = f(t, u, p) with named, validated parameters.

    Every model, shipped (:mod:`nldyn.models`) or user-defined, is one: :func:`simulate`, :func:`classify`,
    :func:`poincare`, :func:`lyapunov`, :func:`sweep`, :func:`periodic_orbit`, :func:`continuation`,
    :func:`calibrate` and the other analysers take it as their first argument, and never import a model. Its
    numba functions write their result in place and allocate nothing (their signatures are in the table of
    ``nldyn.system``); they compile into kernels on first use, cached on disk, also for functions of a
    script or a notebook (docs/numerics.md, "Compilation and caching"). A frozen dataclass, validated when
    made (an :class:`InputError` names the field); ``print`` it (:meth:`describe`) for the parameter table,
    and :meth:`params` gives validated parameter values.

    Parameters
    ----------
    name : str
        Identifier used in outputs, cache file names and the generated kernel module: 1 to 120 letters,
        digits and ``_ . : + -``.
    rhs : numba dispatcher
        An ``@njit`` function ``rhs(t, u, p, du)`` (``rhs(t, u, p, e, du)`` with ``excitation``) writing
        du/dt, shape ``(dim,)``, in place: ``t`` a float, ``u`` the state ``(dim,)``, ``p`` the kernel vector
        (``ParamVector.kernel``: the parameters in the order of ``defaults``, then what ``prepare``
        appends), ``e`` the excitation ``(excitation.size,)``.
    dim : int
        State dimension, at least 1.
    defaults : mapping of str to float or Parameter
        Parameter name -> default value or :class:`Parameter` (whose name must be the key); the order is
        the order in ``p``. A plain value becomes a Parameter bounded by ``bounds``.
    period : callable or None, default None
        ``period(params) -> float``, ``params`` a :class:`ParamVector`: the full excitation period (the time
        after which f(t, ., p) repeats), in the system's time unit, positive and finite. None for an
        autonomous system, which is analysed through the return map of a section (:class:`Hyperplane`).
    bounds : mapping of str to (float, float), optional
        Parameter name -> (lower, upper), inclusive, for parameters given as plain defaults (default: no
        bound); a name that is not a plain default is an error.
    jac : numba dispatcher, optional
        ``jac(t, u, p, J)`` (``jac(t, u, p, e, J)`` with ``excitation``): the Jacobian df/du, shape
        ``(dim, dim)``, in place. Without it :func:`lyapunov`, :func:`lyapunov_spectrum` and the periodic
        orbits use a central-difference Jacobian of ``rhs``, and :func:`classify` estimates the exponent from
        the twin trajectory only.
    excitation : Excitation, optional
        The time-only part of f, tabulated once per parameter point (see :class:`Excitation`).
    switches : Switches, optional
        Switching surfaces of a piecewise-smooth f, where steps are split and the time in each region is
        counted (see :class:`Switches`).
    prepare : callable, optional
        ``prepare(values) -> ndarray``: the kernel vector, ``values`` (a copy, shape ``(n_params,)``)
        followed by derived quantities, computed once per parameter point in Python. Default: the values.
    sections_per_period : callable, optional
        ``sections_per_period(params) -> int``: the number of equally spaced base sections in one full
        period, a whole number >= 1 (the curve-face gear drive: 9 mesh periods per excitation period). The
        steps per period are a multiple of it, and stroboscopic samples can be taken at every base section.
        Default 1.
    natural_period : callable, optional
        ``natural_period(params) -> float``: the shortest natural period of the system (time unit). It sizes
        the RK4 step (at least ``numerics.min_steps_per_natural_period`` steps in it) and, for an autonomous
        system, the default ``dt`` (it over ``numerics.autonomous_steps_per_natural_period``); a value that is
        not positive and finite is ignored. Without it a forced system's step is sized from the fastest
        linearised time scale over a probe period (``nldyn.integrator.plan_steps``).
    decay_time : callable, optional
        ``decay_time(params) -> float``: the slowest free-decay time constant (time unit). An automatic
        transient then lasts at least ``numerics.transient_decay_multiples`` of it; a value that is not
        positive and finite is ignored.
    state_names : tuple of str, optional
        Names of the state components, ``dim`` different non-empty strings (they name table columns such as
        ``final_<name>``). Default ``("u0", "u1", ...)``.
    initial_state : sequence of float, optional
        The default initial condition, shape ``(dim,)``, finite; stored as a tuple of floats. Default zeros.
    description : str, default ""
        What the system is, one line, shown by :meth:`describe`, ``nldyn params`` and a notebook cell.
    time_scale : callable, optional
        ``time_scale(params) -> float``: seconds per unit of the system's time (nondimensional models);
        trajectories then carry it (``Trajectory.time_scale``) and their tables a ``t_s`` column.
    state_units : tuple of str, optional
        The unit of each state component, ``dim`` strings of at most 40 characters (e.g. ``"um"``; ``""`` for
        none), for axis labels and outputs. Default: none declared.
    angles : tuple of int or str, default ()
        State components that live on a circle (an angle in radians, unwrapped by the integrator, e.g. a
        pendulum's or a rotor's angle): sections compare them modulo 2 pi, responses count their net
        rotations, and none can be the observable. Indices or state names; stored as sorted indices.
    time_unit : str, optional
        Unit of the time variable t (e.g. ``"s"``, or ``"tau"`` for a nondimensional time), at most 40
        characters, for axis labels and results (``Trajectory.time_unit``, ``Sweep.time_unit``). Default:
        none declared.
    discrete : bool, default False
        A discrete map u[n+1] = f(n, u[n], p) instead of an ODE: ``rhs(n, u, p, out)`` writes u[n+1] into
        ``out`` (``n`` the step index, a float) and ``jac(n, u, p, J)`` its Jacobian df/du (central differences
        of the map without one). Every analyser takes it: one step of the map is one "period" (its
        classification counts periods in iterations), its exponents are per iteration. A map has no
        ``period``, ``excitation``, ``switches``, ``sections_per_period``, ``natural_period`` or
        ``decay_time``. :func:`nldyn.discrete_map` makes one.

    Attributes
    ----------
    parameters : tuple of Parameter
        The parameter specifications, in kernel-vector order.
    parameter_names : tuple of str
        Their names, in the same order.
    autonomous : bool
        True for a flow without ``period`` (a discrete map is not autonomous: it is sampled at every step).

    Examples
    --------
    A linear oscillator x'' + c x' + x = F cos(w t):

    >>> import math
    >>> import nldyn
    >>> from numba import njit
    >>> @njit
    ... def rhs(t, u, p, du):  # p: c, F, w, in the order of defaults
    ...     du[0] = u[1]
    ...     du[1] = -p[0] * u[1] - u[0] + p[1] * math.cos(p[2] * t)
    >>> oscillator = nldyn.ForcedSystem(
    ...     name="doc-oscillator", rhs=rhs, dim=2, period=lambda p: 2 * math.pi / p["w"],
    ...     defaults={"c": 0.1, "F": 0.5, "w": 1.4}, bounds={"c": (0, 10)}, state_names=("x", "v"))
    >>> oscillator
    ForcedSystem('doc-oscillator': dim 2 (x, v), 3 parameters, forced)
    >>> oscillator.parameter_names, oscillator.parameter("c").allowed()
    (('c', 'F', 'w'), '[0, 10]')
    >>> p = oscillator.params(F=0.2)
    >>> round(oscillator.full_period(p), 4)
    4.488
    >>> traj = nldyn.simulate(oscillator, p, periods=5, steps_per_period=64)
    >>> traj.u.shape, traj.status
    ((321, 2), 'ok')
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
    discrete: bool = False

    __reduce__ = reduce_by_name  # numba functions of importable modules travel by name (_importable.py)

    def __post_init__(self):
        check_identity(self.name, self.rhs, self.jac, self.dim)
        specs = parameter_specs(self.name, self.defaults, self.bounds)
        object.__setattr__(self, "defaults", dict(self.defaults))
        object.__setattr__(self, "_specs", specs)
        object.__setattr__(self, "_names", tuple(spec.name for spec in specs))
        names, units = state_labels(self.name, self.dim, self.state_names, self.state_units, self.time_unit)
        object.__setattr__(self, "state_names", names)
        object.__setattr__(self, "state_units", units)
        u0 = (0.0,) * self.dim if self.initial_state is None else state(
            f"ForcedSystem {self.name!r}: initial_state", self.initial_state, self.dim)
        object.__setattr__(self, "initial_state", u0)
        object.__setattr__(self, "angles", self._angle_indices(self.angles))
        object.__setattr__(self, "discrete", checked_discrete(self))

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
        return self.period is None and not self.discrete

    def index(self, name: str) -> int:
        """The position of parameter ``name`` in the kernel vector ``p`` that ``rhs`` and the other numba functions
        read (the order of ``defaults``), as a plain int: ``W = system.index("w")`` at module level, then
        ``p[W]`` in ``rhs`` (numba reads a module-level int as a constant when it compiles, at the first call).
        An unknown name is an InputError naming close matches.

        Examples
        --------
        >>> from nldyn.models import duffing
        >>> duffing().index("omega"), duffing().parameter_names[duffing().index("omega")]
        (4, 'omega')
        """
        self.parameter(name)  # the error for an unknown name
        return self._names.index(name)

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
        """Full excitation period for ``params`` (None if autonomous, one step for a discrete map), validated to be
        positive and finite."""
        if self.discrete:
            return 1.0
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

    @property
    def kind(self) -> str:
        """"discrete map", "autonomous" or "forced"."""
        return "discrete map" if self.discrete else "autonomous" if self.autonomous else "forced"

    def _short(self) -> str:
        extra = (", excitation" if self.excitation else "") + (", switching surfaces" if self.switches else "")
        return (f"ForcedSystem({self.name!r}: dim {self.dim} ({', '.join(self.state_names)}), "
                f"{len(self._specs)} parameters, {self.kind}{extra})")

    def __str__(self) -> str:
        return self.describe()

    def _repr_html_(self) -> str:
        """The parameter table as HTML (a notebook cell's display)."""
        head = "".join(f"<th>{h}</th>" for h in ("name", "default", "allowed", "unit", "provenance", "description"))
        rows = "".join("<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in (
            s.name, f"{s.default:g}", s.allowed(), s.unit, s.provenance, s.description)) + "</tr>"
            for s in self._specs)
        return (f"<p><b>{html.escape(self.name)}</b>: {html.escape(self.description)} (dim {self.dim}, "
                f"{self.kind})</p><table><tr>{head}</tr>{rows}</table>")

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
    if not isinstance(system, ForcedSystem):
        raise InputError(f"system must be a ForcedSystem, got {type(system).__name__} ({shown(system)})")
    if numerics and not isinstance(numerics[0], Numerics):
        raise InputError(f"numerics must be a Numerics, got {type(numerics[0]).__name__}")
