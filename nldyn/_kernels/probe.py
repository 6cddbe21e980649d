"""One call of a user system's functions as plain Python, to catch indexing outside their arrays.

numba does not check bounds: an ``rhs`` that writes ``du[dim]`` or reads a parameter past the end of ``p``
corrupts memory or reads garbage, silently. Run as Python, the same code raises IndexError. Before a user
system's kernels are bound, :func:`check_bounds` runs each of its functions once, through their Python source
(``py_func``, with every numba function they call replaced by its own Python source too, so nothing
compiles), on arrays of exactly the sizes the kernel passes: the state and its derivative (dim,), the
parameter vector (the parameters and derived values ``prepare`` appends), the excitation buffer, the Jacobian
(dim, dim) and the switch buffer. An IndexError is an InputError naming the function and the sizes; any other
failure of the Python run proves nothing (numba's typing differs from Python's in places) and is ignored.
Shipped models are tested and not probed.
"""

from __future__ import annotations

import types

import numpy as np

from ..errors import InputError
from .user_source import global_names


def check_bounds(system) -> None:
    """InputError if a function of ``system`` (not a shipped model) indexes outside the arrays it is given."""
    roles = {"rhs": system.rhs, "jac": system.jac,
             "excitation": system.excitation.function if system.excitation else None,
             "switches": system.switches.function if system.switches else None}
    if all(fn is None or (fn.py_func.__module__ or "").partition(".")[0] == "nldyn" for fn in roles.values()):
        return
    try:
        p = system.params().kernel
    except Exception:  # noqa: BLE001 - invalid defaults are reported where they are used
        return
    dim = system.dim
    u = np.array(system.initial_state, dtype=np.float64)
    n_exc = system.excitation.size if system.excitation else 0
    e = np.zeros(n_exc)
    calls = {"excitation": lambda f: f(0.0, p, e),
             "rhs": lambda f: f(0.0, u, p, e, np.zeros(dim)) if n_exc else f(0.0, u, p, np.zeros(dim)),
             "jac": lambda f: f(0.0, u, p, e, np.zeros((dim, dim))) if n_exc else f(0.0, u, p, np.zeros((dim, dim))),
             "switches": lambda f: f(u, p, np.zeros(system.switches.size if system.switches else 0))}
    sizes = (f"u and du have dim = {dim} entries, p has {p.size} (the parameters in the order of the system's "
             f"defaults, then any prepare() appends), e has {n_exc}, J is ({dim}, {dim})")
    for role in ("excitation", "rhs", "jac", "switches"):  # the excitation first: it fills e for the others
        fn = roles[role]
        if fn is None:
            continue
        try:
            with np.errstate(all="ignore"):
                calls[role](_plain(fn, {}))
        except IndexError as exc:
            raise InputError(f"system {system.name!r}: {role} indexes outside its arrays ({exc}); {sizes}. Compiled, "
                             "such an access reads or writes memory that is not the array's") from None
        except Exception:  # noqa: BLE001, S112 - Python and numba semantics differ: inconclusive, not an error
            continue


def _plain(fn, memo: dict):
    """The Python function of the numba function ``fn``, calling the Python functions of the numba functions it
    reads from its globals and closure (recursively), so that running it compiles nothing. A function met again
    while it is being built (recursion) is called as the numba function itself."""
    if id(fn) in memo:
        return memo[id(fn)] or fn
    memo[id(fn)] = None
    py = fn.py_func
    namespace = dict(py.__globals__)
    for name in global_names(py.__code__):
        value = namespace.get(name)
        if hasattr(value, "py_func"):
            namespace[name] = _plain(value, memo)
    cells = None
    if py.__closure__:
        cells = []
        for cell in py.__closure__:
            try:
                value = cell.cell_contents
            except ValueError:
                cells.append(cell)
                continue
            cells.append(types.CellType(_plain(value, memo) if hasattr(value, "py_func") else value))
        cells = tuple(cells)
    memo[id(fn)] = types.FunctionType(py.__code__, namespace, py.__name__, py.__defaults__, cells)
    return memo[id(fn)]
