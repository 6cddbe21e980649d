"""Checks of the scalar options every entry point takes: each returns the value in its canonical type or raises
an InputError that names the option, shows the value (shortened: a user may pass a 10**5000 or a huge array)
and says what is allowed. numpy scalars count as their Python kind; a bool is not a number here."""

from __future__ import annotations

import math
import reprlib
import warnings

import numpy as np

from .errors import InputError

_REPR = reprlib.Repr()
_REPR.maxstring = 40
_REPR.maxother = 40
_REPR.maxlong = 40


def shown(value) -> str:
    """A short repr of ``value`` for a message (never fails, never thousands of digits)."""
    try:
        return _REPR.repr(value)
    except Exception:  # noqa: BLE001 - a repr that raises must not hide the real error
        return f"<{type(value).__name__}>"


def flag(name: str, value) -> bool:
    """``value`` as a bool: True, False or a numpy bool."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} = {shown(value)}; allowed: True or False")
    return bool(value)


def choice(name: str, value, allowed: tuple[str, ...]) -> str:
    """``value`` if it is one of the strings ``allowed``."""
    if not (isinstance(value, str) and value in allowed):
        raise InputError(f"{name} = {shown(value)}; allowed: {', '.join(map(repr, allowed))}")
    return value


def is_auto(value) -> bool:
    """Whether ``value`` is the string "auto" (an array or a number is not, and comparing it raises nothing)."""
    return isinstance(value, str) and value == "auto"


def is_integer(value) -> bool:
    """Whether ``value`` is an int or a numpy integer (not a bool)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def is_number(value) -> bool:
    """Whether ``value`` is a real number of a plain type: int, float, numpy integer or float (not a bool, a
    complex, a string or an array), finite or not."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def is_real(value) -> bool:
    """Whether ``value`` is a real number of a plain type (:func:`is_number`) and finite as a float (an integer
    beyond the float range is not)."""
    if not is_number(value):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def positive_int(name: str, value, low: int = 1) -> int:
    """``value`` as an int >= ``low`` (an integer type, not a bool), or an InputError naming it."""
    if not is_integer(value) or int(value) < low:
        raise InputError(f"{name} = {shown(value)}; allowed: an integer >= {low}")
    return int(value)


def real_array(name: str, value, allowed: str, ndmin: int = 0) -> np.ndarray:
    """``value`` as a float array (any shape, at least ``ndmin`` dimensions), or an InputError naming it and
    saying what is ``allowed``: for anything that is not numbers, and for complex numbers (numpy would drop
    their imaginary part with only a warning)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", np.exceptions.ComplexWarning)
            return np.array(value, dtype=float, ndmin=ndmin)
    except (TypeError, ValueError, OverflowError, np.exceptions.ComplexWarning):
        raise InputError(f"{name} = {shown(value)}; allowed: {allowed}") from None


def state(name: str, value, dim: int | None = None) -> tuple[float, ...]:
    """``value`` as one state: a non-empty 1-D sequence of finite numbers (``dim`` of them if given)."""
    arr = real_array(name, value, "a sequence of finite real numbers")
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        shape = f" (shape {arr.shape})" if arr.ndim != 1 else ""
        raise InputError(f"{name} = {shown(value)}{shape}; allowed: one state, a non-empty 1-D sequence of finite "
                         "numbers")
    if dim is not None and arr.size != dim:
        raise InputError(f"{name} has {arr.size} entries; allowed: {dim} (the state dimension)")
    return tuple(float(x) for x in arr)


def component(role: str, which, names: tuple[str, ...], owner: str = "") -> int:
    """The index of the state component ``which`` (an index 0 .. len(names) - 1 or one of ``names``), or an
    InputError naming ``role`` (and ``owner``, e.g. "for system 'duffing'")."""
    if isinstance(which, str):
        if which in names:
            return names.index(which)
    elif is_integer(which) and 0 <= which < len(names):
        return int(which)
    where = f" {owner}" if owner else ""
    raise InputError(f"{role} = {shown(which)}{where}; allowed: an index in [0, {len(names) - 1}] or one of "
                     f"{', '.join(names)}")
