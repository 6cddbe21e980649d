"""Generated modules in the kernel cache: their names, their text, how they are written and loaded.

Every generated module is one ``.py`` file in the kernels folder (cache_folder.py), numba's cache files beside it
in ``__pycache__/``. Its first line is a *variant* line (``# nldyn variant <hash>``): what makes it a version of one
thing (a system's kernels, a script function), used to prune stale versions; the rest is its *body*. The module's
name carries a hash of the body and of everything the compiled code depends on (:func:`digest`), never of the
variant line: the same code reached another way (a script and the module it was copied from, a renamed copy)
gets the same module, and its numba cache.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
import types
from pathlib import Path

import numba
import numpy as np

from .._files import write_text
from . import numba_cache
from .cache_folder import VARIANT, cap_bytes, hold, kernels_dir, prune, prune_versions, touch, trusted
from .provenance import provenance

_SCRATCH_SOURCE = Path(__file__).with_name("scratch.py")
_POINTERS_SOURCE = Path(__file__).with_name("pointers.py")


def safe(name: str) -> str:
    """``name`` with every character that is not a letter or a digit written as ``_`` (a module name part)."""
    return "".join(c if c.isalnum() else "_" for c in name)


def variant_line(key: str) -> str:
    """The first line of a generated module: VARIANT and a hash of ``key``."""
    return f"{VARIANT}{hashlib.sha256(key.encode()).hexdigest()[:16]}\n"


def body(source: str) -> str:
    """A module's text without its variant line."""
    return source.partition("\n")[2] if source.startswith(VARIANT) else source


def digest(source: str, funcs=()) -> str:
    """Hash of a module's body, the numba, numpy and Python versions, the scratch and pointer modules the
    generated code imports, and the provenance of the numba functions ``funcs`` (provenance.py: the files they and
    the functions they call come from, and the values they freeze). An edit of one model file gives new modules
    to the systems that use it, and only to those."""
    h = hashlib.sha256(body(source).encode())
    for version in (numba.__version__, np.__version__, sys.version):
        h.update(version.encode() + b"\0")
    h.update(_SCRATCH_SOURCE.read_bytes())
    h.update(_POINTERS_SOURCE.read_bytes())
    provenance([f for f in funcs if f is not None]).update(h)
    return h.hexdigest()[:16]


def module_path(module_name: str, folder: Path | None = None) -> Path:
    """The file of a generated module (in the kernels folder unless ``folder`` is given)."""
    return (folder or kernels_dir()) / f"{module_name}.py"


def write_module(module_name: str, source: str, folder: Path | None = None) -> tuple[Path, bool]:
    """Write the module's file (in the kernels folder unless ``folder`` is given) unless it holds the same body
    already (a file rewritten with the same text would still lose numba's cache, which checks its modification
    time), and hold it for this process so that no pruning deletes it. Returns its path and whether it was
    written."""
    folder = trusted(folder or kernels_dir())
    path = folder / f"{module_name}.py"
    new = False
    for _ in range(3):  # another process may prune it between the write and the lock
        if not path.exists() or body(_read(path)) != body(source):
            write_text(path, source)
            new = True
        if hold(path):
            break
    if new:
        variant = source.partition("\n")[0]
        if variant.startswith(VARIANT):
            prune_versions(folder, module_name, variant)
        prune(folder, cap_bytes())
    return path, new


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError):
        return ""


def load_module(module_name: str, source: str, folder: Path | None = None) -> types.ModuleType:
    """The generated module ``module_name``: written to the cache folder (or ``folder``) unless it is there
    already (:func:`write_module`), imported unless it is already, and marked as used now. An import that fails
    or is interrupted (Ctrl-C) leaves nothing in ``sys.modules``: the next call imports it again."""
    path, _ = write_module(module_name, source, folder)
    module = sys.modules.get(module_name)
    if module is None:
        numba_cache.install()
        numba_cache.check_files(path)
        spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module  # numba's cache rebuilds the environment by module name
        try:
            spec.loader.exec_module(module)
        except BaseException:
            sys.modules.pop(module_name, None)
            raise
    touch(path)
    return module


def memory_module(module_name: str, source: str, namespace: dict) -> types.ModuleType:
    """A module made from ``source`` in memory, with ``namespace`` (the system's functions) injected first;
    compiled once per process, never cached on disk."""
    module = types.ModuleType(module_name)
    module.__dict__.update(namespace)
    exec(compile(source, f"<{module_name}>", "exec"), module.__dict__)
    return module
