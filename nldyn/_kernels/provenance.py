"""What a system's compiled kernels depend on: the source files of its functions and the values they freeze.

numba compiles a function together with every numba function it calls, and freezes the global and closure
values it reads (numbers, tuples, arrays) into the machine code. A cached kernel is stale when one of those
changes, and only then. :func:`provenance` walks from a system's functions through what they read:

- a numba function: the file of its module (none for ``__main__`` or a notebook: a generated module whose text
  carries the function's source stands for it, see user_source.py), then what it reads in turn;
- a module it reads an attribute of (``eq.mesh_force``): the module's file and every numba function in it,
  if it is the user's code or nldyn's (an installed library is covered by its version);
- any other value: its exact text (numbers, strings, tuples), its bytes (arrays), else its type and name.

An edit of one model's file therefore recompiles the systems whose functions come from that file or call into
it, and no other; an edit of the CLI, the analysers or a sibling model recompiles nothing.
"""

from __future__ import annotations

import hashlib
import sys
import types
from pathlib import Path

import numpy as np

from .._importable import MAIN_MODULES, function_key
from .user_source import global_names, literal, user_code

__all__ = ["Provenance", "provenance"]


class Provenance(tuple):
    """(files, values): module name -> source file of each module the functions come from, and the sorted
    ``"<function>:<name>=<text>"`` lines of the values they freeze."""

    __slots__ = ()

    def __new__(cls, files: dict[str, Path], values: list[str]):
        return super().__new__(cls, (dict(sorted(files.items())), sorted(set(values))))

    @property
    def files(self) -> dict[str, Path]:
        return self[0]

    @property
    def values(self) -> list[str]:
        return self[1]

    def update(self, h) -> None:
        """Feed the module names, the bytes of their files (not their install path) and the values to the hash
        ``h``."""
        for name, path in self.files.items():
            h.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
        for line in self.values:
            h.update(line.encode() + b"\0")


def provenance(functions) -> Provenance:
    """The files and frozen values the numba functions ``functions`` (None entries are skipped) depend on."""
    files: dict[str, Path] = {}
    values: list[str] = []
    seen: set[int] = set()
    pending = [f for f in functions if f is not None]
    while pending:
        obj = pending.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        if isinstance(obj, types.ModuleType):
            path = _own_file(obj)
            if path is not None:
                files[obj.__name__] = path
                pending += [v for v in vars(obj).values() if hasattr(v, "py_func")]
            continue
        py = obj.py_func
        module = sys.modules.get(py.__module__)
        if module is not None and (path := _own_file(module)) is not None:
            files[module.__name__] = path
        where = function_key(py)
        for name, value in _reads(py):
            if hasattr(value, "py_func") or isinstance(value, types.ModuleType):
                pending.append(value)
            else:
                values.append(f"{where}:{name}={_text(value)}")
    return Provenance(files, values)


def _reads(py) -> list[tuple[str, object]]:
    """(name, value) of each closure cell and global (builtins not) the Python function ``py`` reads."""
    out = []
    for var, cell in zip(py.__code__.co_freevars, py.__closure__ or ()):
        try:
            out.append((var, cell.cell_contents))
        except ValueError:  # an empty cell: numba refuses it when it compiles
            out.append((var, "<empty cell>"))
    out += [(g, py.__globals__[g]) for g in sorted(global_names(py.__code__)) if g in py.__globals__]
    return out


def _own_file(module: types.ModuleType) -> Path | None:
    """The ``.py`` file of ``module`` if it is nldyn's or the user's own code, else None (installed libraries,
    ``__main__``, modules without a file)."""
    name = module.__name__
    file = getattr(module, "__file__", None)
    if name in MAIN_MODULES or not file or not file.endswith(".py"):
        return None
    if name.partition(".")[0] != "nldyn" and not user_code(name):
        return None
    path = Path(file)
    return path if path.is_file() else None


def _text(value) -> str:
    """A text that changes exactly when numba would freeze a different value (never an address)."""
    text = literal(value)
    if text is not None:
        return text
    if isinstance(value, np.ndarray):
        data = np.ascontiguousarray(value)
        return f"array({data.dtype.str}, {data.shape}, {hashlib.sha256(data.tobytes()).hexdigest()})"
    kind = type(value)
    name = getattr(value, "__qualname__", None) or getattr(value, "__name__", None)
    owner = getattr(value, "__module__", None)
    return f"{kind.__module__}.{kind.__qualname__}" + (f"({owner}.{name})" if name else "")
