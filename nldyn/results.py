"""The typed result of one analysed point, and how it becomes table columns and checkpoint records.

Every analysis a sweep can run returns a frozen dataclass derived from :class:`PointResult`. Its fields
are the single description of what it holds:

- a scalar field (number, string, bool, enum, ``int | None``) is a column of the same name;
- a nested frozen dataclass (the transient, the verification) gives its own columns, prefixed by the
  field name, or those of its ``row()`` method if it has one;
- a mapping of names to scalars gives one column per entry (``prefix`` + name);
- an array field is not a column; it is stored in checkpoints as an array, of real numbers unless the class
  names the field in ``COMPLEX_FIELDS`` (a tuple of field names: Floquet multipliers, say), so that a damaged
  file whose real array turned complex is refused rather than silently cut to its real part;
- :func:`column` metadata renames a column (``name=``), prefixes a mapping's (``prefix=``), joins a tuple
  of strings (``join=``), or keeps a field out of the table (``shown=False``) or of checkpoints
  (``stored=False``: it is restored as its default, e.g. heavy evidence kept for interactive use only).

:meth:`PointResult.row` and :meth:`PointResult.dtypes` give the columns, :func:`encode` and :func:`decode`
the exact round trip through JSON (floats by repr) and arrays.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import types
import typing
from collections.abc import Mapping

import numpy as np

from ._show import Shown, number
from .errors import InputError
from .params import ParamVector


def column(*, name: str | None = None, prefix: str | None = None, join: str | None = None, shown: bool = True,
           stored: bool = True, group: bool = False, default=dataclasses.MISSING):
    """A dataclass field with table/checkpoint metadata (see the module docstring); ``group=True``: an
    optional nested dataclass whose columns are absent, not empty, when it is None."""
    meta = {"name": name, "prefix": prefix, "join": join, "shown": shown, "stored": stored, "group": group}
    return dataclasses.field(default=default, metadata=meta, repr=shown)


class Legend(typing.NamedTuple):
    """How a sweep's figures name, order and colour one result (:meth:`nldyn.PointResult.legend`).

    ``label`` is the text of its legend entry; ``regime`` (an :class:`~nldyn.Regime`, or None: coloured from the
    palette, as a periodic label is) picks the fixed colour of a quasi-periodic, chaotic, unresolved or diverged
    response; ``period`` and ``detail`` (e.g. the maxima per period) order the labels of one regime.
    """

    label: str
    regime: enum.Enum | None = None
    period: int | None = None
    detail: int | None = None


@dataclasses.dataclass(frozen=True, repr=False)
class PointResult(Shown):
    """Base class of the typed result of one analysed point: what a sweep tabulates, checkpoints and seeds from.

    Every analysis :func:`nldyn.sweep` can run (``analyse=``; the rules are in ``nldyn.protocol``)
    returns an instance of a subclass: :class:`~nldyn.Classification` (from :func:`nldyn.classify`, the default
    analysis) and :class:`~nldyn.PeriodicOrbit` (from :func:`nldyn.periodic_orbit`) are two, and an analysis of
    one's own declares its own subclass as its return annotation. PointResult has no fields and is not
    instantiated itself. It gives the subclass its table row (``row``, ``dtypes``), the exact
    checkpoint record (``nldyn.results.encode`` and ``decode``: floats by repr, arrays as arrays),
    a one-line ``repr`` and the continuation test :attr:`restart`.

    A subclass must

    - be a frozen dataclass, ``@dataclasses.dataclass(frozen=True)``, derived from PointResult (checked before
      the first point);
    - for a sweep that continues from point to point (``seeding="continue"``, the default), have a field
      ``final_state``, an ndarray of shape (dim,): the state the next point of the chain starts from (a sweep
      with ``seeding="fixed"`` needs none; a result whose ``final_state`` is None restarts the chain);
    - have only fields a table and a checkpoint can hold: float, int, str, bool, an Enum, ndarray,
      ``X | None``, a tuple, a mapping of names to scalars, a ParamVector, or a frozen dataclass of those;
    - give no column the name of a parameter or of a sweep column (``index``, ``direction``, ``ic``,
      ``chain``, ``step``, ``seeded_from``, ``attractor``, ``coexisting``, ``hysteresis``,
      ``initial_<state>``, ``final_<state>``: refused before the first point).

    Its fields become columns: a scalar field one column of its name (None in a ``float | None`` field reads
    NaN), a nested dataclass its own columns (those of its ``row()``, or ``<field>_<name>``), a mapping one
    column per key, an array none (it is stored in checkpoints as an array). A subclass may

    - give a field ``nldyn.results.column`` metadata: ``name=`` renames its column,
      ``prefix=`` prefixes a mapping's, ``join=`` joins a tuple of strings into one, ``shown=False`` keeps it
      out of the table, ``stored=False`` out of checkpoints (it is restored as its default), ``group=True``
      makes an optional nested dataclass's columns absent, not empty, when it is None;
    - define ``extra_columns(self, coordinate=None) -> dict``, columns computed from several fields (placed
      first in the row; ``coordinate`` is the state component a sweep reports), and name them in a class
      attribute ``EXTRA_COLUMNS`` so that clashes are found before any result exists;
    - override :attr:`restart`, e.g. to restart after a failed status as well (``status != "ok" or
      super().restart``);
    - hold ``sections``, an ndarray of shape (n, dim), the section points a sweep's bifurcation diagram plots
      (``base_sections`` for ``which="base"``), and a ``label`` (str) that names them and is counted by
      ``Sweep.label_counts``, or override :meth:`legend` to say how the figures name, order and colour it;
    - define ``same_attractor(self, other, numerics) -> bool``: a sweep then groups the responses at each grid
      point into attractors and marks coexistence and hysteresis;
    - keep the one-line ``repr`` of PointResult (its first five columns) by passing ``repr=False`` to the
      dataclass decorator, and define ``__str__`` for the readable summary a notebook shows.

    Attributes
    ----------
    restart : bool
        True if a continuation chain must restart from its initial condition after this point instead of
        from ``final_state``: the subclass has no ``final_state`` or it is not finite (a diverged run). A
        property; :class:`~nldyn.Classification` and :class:`~nldyn.PeriodicOrbit` also restart after a
        run that ended early or a Newton failure.

    Examples
    --------
    An analysis of one's own, the peak-to-peak range of x, swept like ``classify``:

    >>> import dataclasses
    >>> import numpy as np
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> @dataclasses.dataclass(frozen=True, repr=False)
    ... class Range(nldyn.PointResult):
    ...     peak_to_peak: float
    ...     final_state: np.ndarray
    >>> def x_range(system, params, *, settings) -> Range:
    ...     traj = nldyn.simulate(system, params, settings=settings)
    ...     return Range(float(np.ptp(traj.u[:, 0])), traj.final_state)
    >>> r = x_range(duffing(), duffing().params(gamma=0.1), settings=nldyn.RunSettings(periods=10))
    >>> r, r.restart
    (Range(peak_to_peak=1.1...), False)
    >>> list(r.row())
    ['peak_to_peak']
    >>> sw = nldyn.sweep(duffing(), "gamma", [0.1, 0.2], analyse=x_range, periods=10, workers=1, progress=False)
    >>> sw.to_frame().columns[:8].tolist()
    ['index', 'gamma', 'direction', 'ic', 'chain', 'step', 'peak_to_peak', 'seeded_from']
    >>> type(sw.results[1]).__name__, sw.seeded_from
    ('Range', ('initial condition', 'previous point'))
    """

    @property
    def restart(self) -> bool:
        """True if a continuation chain must restart from its initial condition after this point (the
        run diverged or its final state is not finite)."""
        state = getattr(self, "final_state", None)
        return state is None or not np.all(np.isfinite(state))

    def extra_columns(self, coordinate: int | None = None) -> dict:
        """Columns computed from several fields (e.g. the display label); ``coordinate`` is the state
        component a sweep reports (its amplitude, its section points). None by default."""
        return {}

    def legend(self) -> Legend | None:
        """How a sweep's figures name, order and colour this result (the hook the plots read): by default a
        :class:`~nldyn.results.Legend` of its ``label`` if it has one (a string), else None (drawn in one colour,
        without a legend). :class:`~nldyn.Classification` gives its regime, period and maxima too."""
        label = getattr(self, "label", None)
        return Legend(label) if isinstance(label, str) else None

    def row(self, coordinate: int | None = None) -> dict:
        """The result as one table row: :meth:`extra_columns` first, then the fields' columns. ``coordinate``
        (None: the result's own choice, e.g. a classification's observable) is the state component that
        per-component columns such as an amplitude describe."""
        out = dict(self.extra_columns(coordinate))
        hints = _hints(type(self))
        for f in dataclasses.fields(self):
            if f.metadata.get("shown", True):
                value = getattr(self, f.name)
                if value is None and _optional(hints[f.name], float):
                    value = float("nan")  # a float column, NaN where there is no value
                cols = value.row(coordinate) if isinstance(value, PointResult) else _columns(f, value)
                clash = sorted(set(cols) & set(out))
                if clash:
                    raise InputError(f"{type(self).__name__}: field {f.name!r} gives the column(s) {clash}, which "
                                     "other fields already give; rename the field or the mapping's keys")
                out.update(cols)
        return out

    def _short(self) -> str:
        """The first five columns of the row (a subclass with more to say overrides it)."""
        items = list(self.row().items())
        shown = ", ".join(f"{k}={number(v)}" for k, v in items[:5])
        return f"{type(self).__name__}({shown}{', ...' if len(items) > 5 else ''})"

    @classmethod
    def dtypes(cls) -> dict[str, str]:
        """pandas dtypes of the columns that need one: ``int | None`` fields are nullable integers."""
        hints, out = _hints(cls), {}
        for f in dataclasses.fields(cls):
            if not f.metadata.get("shown", True):
                continue
            hint = hints[f.name]
            if isinstance(hint, type) and issubclass(hint, PointResult):
                out.update(hint.dtypes())
            elif _optional(hint, int):
                out[_name(f)] = "Int64"
        return out


def _name(f: dataclasses.Field) -> str:
    return f.metadata.get("name") or f.name


def _columns(f: dataclasses.Field, value) -> dict:
    meta = f.metadata
    if isinstance(value, np.ndarray) or (value is None and meta.get("group")):
        return {}
    if dataclasses.is_dataclass(value):
        if hasattr(value, "row"):
            return dict(value.row())
        return {f"{f.name}_{k.name}": _scalar(getattr(value, k.name)) for k in dataclasses.fields(value)}
    if isinstance(value, Mapping) and not isinstance(value, ParamVector):
        prefix = meta.get("prefix") or ""
        return {f"{prefix}{k.replace(' ', '_')}": _scalar(v) for k, v in value.items()}
    if isinstance(value, ParamVector):
        return {}
    if isinstance(value, tuple) and meta.get("join") is not None:
        return {_name(f): meta["join"].join(map(str, value))}
    return {_name(f): _scalar(value)}


def _scalar(value):
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, np.generic):
        return value.item()
    return value


@functools.cache
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def _optional(hint, kind: type) -> bool:
    """Whether ``hint`` is ``kind | None``."""
    union = typing.get_origin(hint) in (typing.Union, types.UnionType)
    return union and set(typing.get_args(hint)) == {kind, type(None)}


_SCALARS = (float, int, str, bool)


def check_result_type(cls) -> None:
    """InputError unless ``cls`` is a frozen dataclass derived from PointResult whose fields can be tabulated
    and stored (rule 2 of the protocol): scalars, ``X | None``, enums, arrays, tuples, mappings of
    scalars, parameter vectors and nested frozen dataclasses of those."""
    if not (isinstance(cls, type) and issubclass(cls, PointResult)):
        raise InputError(f"result type {cls!r} is not derived from nldyn.PointResult")
    if "__dataclass_fields__" not in cls.__dict__ or not cls.__dataclass_params__.frozen:
        raise InputError(f"result type {cls.__name__} must be a frozen dataclass (@dataclasses.dataclass(frozen=True))")
    hints = _hints(cls)
    for f in dataclasses.fields(cls):
        if _kept(f):
            if not _supported(hints[f.name]):
                raise InputError(f"result type {cls.__name__}: field {f.name!r} has type {hints[f.name]!r}; allowed: "
                                 "float, int, str, bool, an Enum, numpy.ndarray, X | None, tuple, a mapping of "
                                 "names to scalars, ParamVector or a frozen dataclass of those")


def _supported(hint) -> bool:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return all(a is type(None) or _supported(a) for a in args)
    if origin is tuple or origin in (Mapping, dict, typing.Mapping):
        return True
    if hint in _SCALARS or hint in (np.ndarray, ParamVector, object):
        return True
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        return True
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        sub = _hints(hint)
        return all(_supported(sub[f.name]) for f in dataclasses.fields(hint) if _kept(f))
    return False


def _kept(f: dataclasses.Field) -> bool:
    """Whether a field is tabulated or stored (a field that is neither may hold anything)."""
    return f.metadata.get("stored", True) or f.metadata.get("shown", True)


@functools.cache  # asked at every classification (the system's diagnostics may not take these names)
def column_names(cls) -> frozenset[str]:
    """The column names a result type's scalar fields give, known before any result exists (mappings and
    ``extra_columns`` add theirs at run time; ``EXTRA_COLUMNS`` on the class may declare the latter)."""
    hints, names = _hints(cls), set(getattr(cls, "EXTRA_COLUMNS", ()))
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        if not f.metadata.get("shown", True) or hint is np.ndarray:
            continue
        if isinstance(hint, type) and issubclass(hint, PointResult):
            names |= column_names(hint)
        elif not (isinstance(hint, type) and dataclasses.is_dataclass(hint)) and typing.get_origin(hint) not in (
                Mapping, dict, typing.Mapping):
            names.add(_name(f))
    return frozenset(names)


# --- checkpoint records -------------------------------------------------------------------------------
def encode(result) -> tuple[dict, dict[str, np.ndarray]]:
    """(JSON-able fields, array fields) of a frozen dataclass result; fields with ``stored=False`` are left
    out. Floats stay Python floats, so ``json.dumps`` writes them by repr and they read back to the bit."""
    fields, arrays = {}, {}
    for f in _stored(result):
        value = getattr(result, f.name)
        if isinstance(value, np.ndarray):
            arrays[f.name] = value
        else:
            fields[f.name] = _plain(value)
    return fields, arrays


def _stored(obj) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(obj) if f.metadata.get("stored", True)]


def _plain(value):
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, ParamVector):
        return {k: float(v) for k, v in value.items()}
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in _stored(value)}
    if isinstance(value, np.ndarray):  # nested in a dataclass field: inline, with its shape
        if np.iscomplexobj(value):
            return {"shape": list(value.shape), "data": value.real.ravel().tolist(),
                    "imag": value.imag.ravel().tolist()}
        return {"shape": list(value.shape), "data": value.ravel().tolist()}
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def decode(cls, fields: Mapping, arrays: Mapping[str, np.ndarray], system):
    """The result of type ``cls`` that :func:`encode` gave ``fields`` and ``arrays`` for; ``system`` (the
    ForcedSystem) rebuilds parameter vectors. Fields not stored take their defaults. KeyError, TypeError
    or ValueError if the record does not fit ``cls``, among them a complex array for a field not named in the
    class's ``COMPLEX_FIELDS`` (a damaged or crafted file: numpy would drop the imaginary part with a warning)."""
    hints = _hints(cls)
    values = {}
    for f in _stored(cls):
        if f.name in arrays:
            a = arrays[f.name]
            is_complex = np.iscomplexobj(a)
            if is_complex and f.name not in getattr(cls, "COMPLEX_FIELDS", ()):
                raise ValueError(f"{f.name} holds complex numbers; allowed: real numbers")
            values[f.name] = np.asarray(a, dtype=complex if is_complex else float)
        else:
            values[f.name] = _typed(hints[f.name], fields[f.name], system)
    return cls(**values)


def _typed(hint, value, system):
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _typed(inner[0], value, system) if len(inner) == 1 else value
    if hint is ParamVector:
        return system.coerce(dict(value))
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        return hint(value)
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return decode(hint, value, {}, system)
    if hint is np.ndarray:
        data = np.array(value["data"], dtype=float)
        if "imag" in value:
            data = data + 1j * np.array(value["imag"], dtype=float)
        return data.reshape(value["shape"])
    if origin is tuple:
        if args and isinstance(args[0], type) and dataclasses.is_dataclass(args[0]):
            return tuple(decode(args[0], v, {}, system) for v in value)
        return tuple(value)
    if hint is float:
        return float(value)
    if hint is int and not isinstance(value, bool):
        return int(value)
    if isinstance(value, dict):
        return dict(value)
    return value
