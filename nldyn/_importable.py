"""Numba functions that another process can import by name, and pickling that uses it.

numba pickles a dispatcher by value (its Python code), so that closures and interactively defined functions
travel; unpickling rebuilds a new dispatcher that has compiled nothing yet. For a function that lives in an
importable module this is wasted work: a system sent to a worker process with every sweep point cost 1 ms
to pickle (16 kB). The system types pickle such functions as (module, qualname) instead, the way pickle
treats plain functions; the receiving process imports them and gets its own, already compiled dispatcher.
"""

from __future__ import annotations

import importlib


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


def reduce_by_name(obj):
    """``__reduce__`` for a frozen dataclass: its ``__dict__`` with importable numba functions by name."""
    state = {}
    for key, value in obj.__dict__.items():
        path = import_path(value) if hasattr(value, "py_func") else None
        state[key] = _ByName(*path) if path is not None else value
    return (_rebuild, (type(obj), state))


def _rebuild(cls, state):
    obj = object.__new__(cls)
    for key, value in state.items():
        object.__setattr__(obj, key, value.resolve() if isinstance(value, _ByName) else value)
    return obj
