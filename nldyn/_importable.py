"""Numba functions that another process can import by name, and pickling that uses it.

numba pickles a dispatcher by value (its Python code), so that closures and interactively defined functions
travel; unpickling rebuilds a new dispatcher that has compiled nothing yet. For a function that lives in an
importable module this is wasted work: a system sent to a worker process with every sweep point cost 1 ms
to pickle (16 kB). The system types pickle such functions as (module, qualname) instead, the way pickle
treats plain functions; the receiving process imports them and gets its own, already compiled dispatcher.

Every other callable of a system (``period``, ``prepare``, ``Switches.describe``, ...) that pickle cannot store
by name (a lambda, a closure, a function of a script's ``__main__`` or a notebook, a partial of one) travels by
value with cloudpickle, so that a system written in a script runs on worker processes and Dask workers too.
Numba functions of ``__main__`` travel by value through numba's own pickling.
"""

from __future__ import annotations

import importlib
import pickle
import types

MAIN_MODULES = ("__main__", "__mp_main__")
"""The names a script's module has: in its own process, and re-imported in a spawned worker process."""


def function_key(py) -> str:
    """The name of the Python function ``py`` the same in a script and in its spawned workers: the qualified
    name, after the module name unless that is the script's."""
    return py.__qualname__ if py.__module__ in MAIN_MODULES else f"{py.__module__}.{py.__qualname__}"


def import_path(fn) -> tuple[str, str] | None:
    """(module, qualname) if the numba function ``fn`` can be re-imported by name in another process, else
    None (functions of ``__main__``, closures, nested functions, or a name that is bound to other code)."""
    py = getattr(fn, "py_func", None)
    if py is None:
        return None
    mod, qual = py.__module__, py.__qualname__
    if mod in (None, "__main__") or "<" in qual or "." in qual:
        return None
    try:
        named = getattr(importlib.import_module(mod), qual)
    except Exception:  # noqa: BLE001 - any import failure means "not importable"
        return None
    # a copy made by pickling (numba pickles the Python function by value) counts if its code is the same
    same = named is fn or getattr(getattr(named, "py_func", None), "__code__", None) == py.__code__
    return (mod, qual) if same else None


class _ByName:
    """Stands for an importable numba function inside a pickled state."""

    __slots__ = ("module", "qualname")

    def __init__(self, module: str, qualname: str):
        self.module, self.qualname = module, qualname

    def __reduce__(self):
        return (_ByName, (self.module, self.qualname))

    def resolve(self):
        return getattr(importlib.import_module(self.module), self.qualname)


class _ByValue:
    """Stands for a callable that pickle cannot store by name; it pickles as its cloudpickle bytes, and
    unpickles (with plain ``pickle.loads``) as the callable itself."""

    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value

    def __reduce__(self):
        import cloudpickle

        return (pickle.loads, (cloudpickle.dumps(self.value),))


def by_name(obj) -> bool:
    """Whether pickle stores the function ``obj`` by reference: a module-level function (or builtin) of an
    importable module other than ``__main__`` that its (module, qualname) finds again."""
    if not isinstance(obj, (types.FunctionType, types.BuiltinFunctionType)):
        return False
    mod, qual = getattr(obj, "__module__", None), getattr(obj, "__qualname__", "")
    if mod in (None, "__main__") or "<" in qual:
        return False
    return resolve(mod, qual) is obj


_MISSING = object()


def resolve(module: str, qualname: str):
    """The object ``module.qualname`` names after importing ``module`` (a private sentinel if that fails:
    any import failure means "not importable by name")."""
    try:
        found = importlib.import_module(module)
        for part in qualname.split("."):
            found = getattr(found, part)
    except Exception:  # noqa: BLE001 - user modules may raise anything on import
        return _MISSING
    return found


def _travelling(value):
    """``value`` as it goes into a pickled state (see the module docstring)."""
    if hasattr(value, "py_func"):
        path = import_path(value)
        return value if path is None else _ByName(*path)
    if callable(value) and not isinstance(value, type) and not by_name(value):
        return _ByValue(value)
    return value


def reduce_by_name(obj):
    """``__reduce__`` for a frozen dataclass: its ``__dict__`` with importable numba functions by name and
    callables that pickle cannot store by name by value (cloudpickle)."""
    return (_rebuild, (type(obj), {key: _travelling(value) for key, value in obj.__dict__.items()}))


def _rebuild(cls, state):
    obj = object.__new__(cls)
    for key, value in state.items():
        object.__setattr__(obj, key, value.resolve() if isinstance(value, _ByName) else value)
    return obj
