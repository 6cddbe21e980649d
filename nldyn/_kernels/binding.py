"""Bind a system's numba functions to the generic RK4 kernels, with an on-disk cache that survives processes.

numba's cache cannot key a function whose *argument* is a dispatcher (the key holds the object's address),
so for every distinct set of system functions we write a tiny module that imports them as globals and
defines cached entry points with plain array/float signatures. Its file name carries a hash of the kernel
and model sources, so editing either produces a new module rather than a stale cache hit.

Functions that cannot be imported by name (defined in ``__main__``, a notebook or a closure) are written into
a generated module of their own (user_source.py), which the kernel module imports by name like a shipped
model: cached on disk the same way. Those that cannot be written (their source is missing, or they read a
value that is not a constant) are bound in memory, without the on-disk cache: they compile once per process.
The first compilation of a system's kernels prints one line (notice.py); the folder is pruned beyond a size
cap (cache_folder.py).

The entry points of ``integrate`` and the Python dispatcher that picks one (``integrate_call``, keyword
arguments only) are generated from the description of the kernel's arguments in signature.py, and the
kernel source is refused if its ``integrate`` does not take exactly those arguments in that order.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib
import importlib.util
import itertools
import sys
import textwrap
import threading
import types
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from .._files import write_text
from .._importable import import_path
from ..errors import InputError
from ..system import ForcedSystem
from . import notice
from .cache_folder import (
    VARIANT,
    cache_dir,
    cap_bytes,
    hold,
    kernels_dir,
    prune,
    prune_versions,
    touch,
    trusted_kernels_dir,
)
from .probe import check_bounds
from .provenance import provenance
from .scratch import MAX_STACK_BYTES
from .signature import LITERALS, MAX_STATIC_TANGENTS, NAMES, describe
from .user_source import Unsupported, UserModule, user_module

__all__ = ["Kernels", "cache_dir", "kernels_for", "render"]

_ROLES = ("RHS", "EXCITE", "JAC", "SWITCH")
_SCRATCH = {
    True: "stack as vector, stack2 as matrix, stack3 as array3, stack_flags as flags, "
          "stack_counts as counts, stack_counts2 as counts2",
    False: "heap as vector, heap2 as matrix, heap3 as array3, heap_flags as flags, "
           "heap_counts as counts, heap_counts2 as counts2",
}
_KERNEL_SOURCE = Path(__file__).with_name("rk4.py")
_LANES_SOURCE = Path(__file__).with_name("rk4_lanes.py")
_SCRATCH_SOURCE = Path(__file__).with_name("scratch.py")

# The Jacobian of a system without one: central differences of _rhs, column j with the step
# FD_STEP * max(1, |u_j|). The truncation error of a central difference is h^2 |f'''| / 6, its rounding error
# about eps |f| / h; h = eps^(1/3) balances the two, so J is accurate to about eps^(2/3) = 4e-11 relative (for
# unit-scaled f and its derivatives). The step actually taken, (u_j + h) - (u_j - h), is the divisor, so the
# rounding of u_j + h does not enter. It needs 2 dim evaluations of f per stage and only compiles into entries
# with tangent vectors: stage() calls _jac only when the literal m is positive. Its three vectors are stack
# scratch; for systems too large for the stack (heap scratch, scratch.py) they are allocated at every call.
FD_STEP = float(np.finfo(np.float64).eps ** (1.0 / 3.0))
FD_JACOBIAN = """def _jac(t, u, p, e, J):
    x, f_plus, f_minus = vector(DIM), vector(DIM), vector(DIM)
    for i in range(DIM):
        x[i] = u[i]
    for j in range(DIM):
        step = FD_STEP * max(1.0, abs(u[j]))
        x[j] = u[j] + step
        hi = x[j]
        _rhs(t, x, p, e, f_plus)
        x[j] = u[j] - step
        lo = x[j]
        _rhs(t, x, p, e, f_minus)
        x[j] = u[j]
        for i in range(DIM):
            J[i, j] = (f_plus[i] - f_minus[i]) / (hi - lo)"""

# Adapters binding a system's functions to the names the kernel source calls (see rk4.py's docstring).
_ADAPTERS = {
    ("RHS", False): "def _rhs(t, u, p, e, du):\n    RHS(t, u, p, du)",
    ("RHS", True): "def _rhs(t, u, p, e, du):\n    RHS(t, u, p, e, du)",
    ("JAC", None): FD_JACOBIAN,
    ("JAC", False): "def _jac(t, u, p, e, J):\n    JAC(t, u, p, J)",
    ("JAC", True): "def _jac(t, u, p, e, J):\n    JAC(t, u, p, e, J)",
    ("EXCITE", None): "def _excite(t, p, e):\n    pass",
    ("EXCITE", True): "def _excite(t, p, e):\n    EXCITE(t, p, e)",
    ("SWITCH", None): "def _switch(u, p, g):\n    return False",
    ("SWITCH", True): "def _switch(u, p, g):\n    SWITCH(u, p, g)\n    return True",
}

_ENTRIES = """
@njit(cache={cache})
def tabulate_entry(p, t0, h, table):
    tabulate(p, t0, h, table)


@njit(cache={cache})
def evaluate_entry(t, u, p, ebuf, du):
    evaluate(t, u, p, ebuf, du)


@njit(cache={cache})
def jacobian_entry(t, u, p, ebuf, J):
    _excite(t, p, ebuf)
    _jac(t, u, p, ebuf, J)
"""


# The lane kernel's entries: one per combination of its literal arguments (tangent vectors, twin, tabulated
# excitation, splitting), as for integrate; each compiles on its first call only.
LANE_ARGS = ("u_io", "Y_io", "m", "tw_io", "twinned", "P", "t0", "h", "i_io", "n_steps", "tabulated", "table",
             "table_start", "steps_per_table", "split", "tangents_on", "twin_on", "twin_d0", "renorm_every",
             "tangent_log", "twin_log", "sample_every", "samples", "record_every", "record", "region_counts",
             "extent_io", "bound", "status_io", "counts_io")
LANE_LITERALS = ("m", "twinned", "tabulated", "split")
_LANE_KEYS = tuple(itertools.product(range(MAX_STATIC_TANGENTS + 1), (False, True), (False, True), (False, True)))


def lane_entries(cache: bool) -> str:
    """Generated source of the lane kernel's entries (one per literal combination in _LANE_KEYS), their table
    ``LANE_ENTRIES`` and ``integrate_lanes_call(m, twinned, tabulated, split, *rest)``, the Python dispatcher
    (the other arguments in the order of LANE_ARGS)."""
    plain = [n for n in LANE_ARGS if n not in LANE_LITERALS]
    out = []
    for key in _LANE_KEYS:
        values = dict(zip(LANE_LITERALS, map(repr, key)))
        out += [f"\n@njit(cache={cache})", _line(0, f"def {_lane_entry_name(key)}(", plain, "):"),
                _line(4, "return integrate_lanes(", [values.get(n, n) for n in LANE_ARGS]) + "\n"]
    out += ["\nLANE_ENTRIES = {", *(f"    {key!r}: {_lane_entry_name(key)}," for key in _LANE_KEYS), "}\n",
            "\ndef integrate_lanes_call(m, twinned, tabulated, split, *rest):",
            "    return LANE_ENTRIES[(m, twinned, tabulated, split)](*rest)\n",
            "\nintegrate_lanes_call.entries = LANE_ENTRIES\n"]
    return "\n".join(out)


def _lane_entry_name(key: tuple) -> str:
    return "integrate_lanes_" + "_".join(f"{n}{int(v)}" for n, v in zip(LANE_LITERALS, key))


def parameter_length(system: ForcedSystem) -> int:
    """The length of the system's kernel parameter vector (its defaults'), which the lane kernel copies per lane
    into a stack vector of constant length; a point whose vector differs runs on the scalar kernel."""
    try:
        return int(system.params().kernel.size)
    except Exception:  # noqa: BLE001 - a prepare() that fails on the defaults: no lanes (N_PARAMS 0)
        return 0


def on_stack(dim: int) -> bool:
    """Whether the kernel of a system of this dimension keeps its scratch on the stack (scratch.py): the
    largest array, the tangent stages (4, dim, dim), must fit in MAX_STACK_BYTES."""
    return 4 * dim * dim * 8 <= MAX_STACK_BYTES


@functools.cache
def lane_count() -> int:
    """Lanes of the lane-batched kernel (rk4_lanes.py) on this CPU: 8 with AVX-512 (8 doubles per vector
    register), else 4 (AVX2: 4 doubles). Asked of LLVM once per process."""
    import llvmlite.binding as llvm

    return 8 if llvm.get_host_cpu_features().get("avx512f") else 4


def render(name: str, funcs: dict[str, object], sizes: tuple[int, int, int, int],
           imports: dict[str, tuple[str, str]] | None, cache: bool, lanes: bool = False) -> str:
    """Source of the kernel module of one system: header, adapters, the kernel source, cached entries.

    ``lanes``: the lane kernel's module instead (rk4.py, whose step and split path it uses, then rk4_lanes.py and
    the lane entries), a module of its own so that the scalar kernel's module and cache stay as they are.

    ``sizes``: (state dimension, excitation size, number of switching functions, length of the kernel parameter
    vector), 0 for absent parts.
    ``imports`` maps a role to (module, name) to import it from; None means the functions are injected
    into the module namespace instead (in-memory binding).
    """
    has_exc = funcs["EXCITE"] is not None
    dim, n_exc, n_switch, n_params = sizes
    lines = [
        f"# Generated by nldyn._kernels.binding for system {name!r}; safe to delete.",  # a comment: no quote ends it
        "from numba import literally, njit",
        f"HAS_EXCITATION = {has_exc}",
        f"DIM, N_SWITCH, EXC_BUF, SWITCH_BUF = {dim}, {n_switch}, {max(n_exc, 1)}, {max(n_switch, 1)}",
        f"FD_STEP = {FD_STEP!r}",
        f"LANES, N_PARAMS = {lane_count()}, {max(n_params, 1)}",
        "from nldyn._kernels.scratch import " + _SCRATCH[on_stack(dim)],
    ]
    for role in _ROLES:
        if imports is not None and funcs[role] is not None:
            lines.append(f"from {imports[role][0]} import {imports[role][1]} as {role}")
    for role in _ROLES:
        flavour = None if funcs[role] is None else (True if role in ("EXCITE", "SWITCH") else has_exc)
        lines.append("\n@njit(inline=\"always\")\n" + _ADAPTERS[(role, flavour)])
    kernel = _KERNEL_SOURCE.read_text()
    check_signature(kernel)
    head = "\n".join(lines) + "\n\n# ---- kernel source: nldyn/_kernels/rk4.py ----\n" + kernel
    if lanes:
        return (head + "\n\n# ---- kernel source: nldyn/_kernels/rk4_lanes.py ----\n" + _LANES_SOURCE.read_text()
                + lane_entries(cache))
    return head + integrate_entries(cache) + _ENTRIES.format(cache=cache)


def kernel_parameters(source: str) -> tuple[str, ...]:
    """The parameter names of ``integrate`` in a kernel source, in order (() if it defines none)."""
    for node in ast.parse(source).body:
        if isinstance(node, ast.FunctionDef) and node.name == "integrate":
            a = node.args
            rest = [v.arg for v in (a.vararg, a.kwarg) if v is not None]
            return tuple(v.arg for v in a.posonlyargs + a.args + a.kwonlyargs) + tuple(rest)
    return ()


def check_signature(source: str) -> None:
    """Refuse a kernel source whose ``integrate`` parameters are not KERNEL_ARGS (signature.py), in order."""
    found = kernel_parameters(source)
    if found != NAMES:
        raise RuntimeError(f"rk4.integrate has parameters {found}; nldyn/_kernels/signature.py describes {NAMES}: "
                           "the two must list the same names in the same order")


# One entry per combination of the literal arguments (tangent count, twin, excitation mode, splitting) with
# all of them as constants, so that a call from Python takes numba's fast dispatch path; a call of
# integrate_entry with plain values re-resolves its literal arguments each time (about 6 ms per call). Each
# entry compiles on its first call only.
_STATIC_KEYS = tuple(itertools.product(*(a.values for a in LITERALS)))


def _entry_name(key: tuple) -> str:
    return "integrate_" + "_".join(f"{a.name}{int(v)}" for a, v in zip(LITERALS, key))


def _line(indent: int, head: str, names, tail: str = ")") -> str:
    """A line of generated code, ``head`` + comma-separated ``names`` + ``tail``, wrapped at 110 columns."""
    return textwrap.fill(head + ", ".join(names) + tail, 110, initial_indent=" " * indent,
                         subsequent_indent=" " * (indent + 8), break_long_words=False, break_on_hyphens=False)


def integrate_entries(cache: bool) -> str:
    """Generated source of integrate's entry points, all made from KERNEL_ARGS (signature.py):
    ``integrate_entry`` (every argument; ``literally`` on the literal ones), one entry per combination of
    literal values in _STATIC_KEYS with those values substituted by constants, the table ``INTEGRATE_ENTRIES``
    of the latter, and ``integrate_call``, the Python dispatcher taking every argument by name."""
    literal = [a.name for a in LITERALS]
    plain = [n for n in NAMES if n not in literal]
    out = [f"\n@njit(cache={cache})", _line(0, "def integrate_entry(", NAMES, "):"),
           "    # one specialisation per value of each literal argument: code for a feature that is off costs time",
           "    # even when it is never run (rk4.py)"]
    out += [f"    literally({n})" for n in literal] + [_line(4, "return integrate(", NAMES) + "\n"]
    for key in _STATIC_KEYS:
        constants = dict(zip(literal, map(repr, key)))
        out += [f"\n@njit(cache={cache})", _line(0, f"def {_entry_name(key)}(", plain, "):"),
                _line(4, "return integrate_entry(", [constants.get(n, n) for n in NAMES]) + "\n"]
    out += ["\nINTEGRATE_ENTRIES = {", *(f"    {key!r}: {_entry_name(key)}," for key in _STATIC_KEYS), "}\n"]
    doc = textwrap.indent(describe(), "    ")
    key = ", ".join(f"{type(a.values[0]).__name__}({a.name})" for a in LITERALS) + ("," if len(LITERALS) == 1 else "")
    out += ["", _line(0, "def integrate_call(*, ", NAMES, "):"),
            '    """integrate on the entry specialised for its literal arguments, every argument by name:\n',
            f'{doc}\n    """',
            f"    key = ({key})",
            "    entry = INTEGRATE_ENTRIES.get(key)",
            "    if entry is None:  # no specialised entry (many tangent vectors): literal dispatch at every call",
            f"        {', '.join(literal)}{',' if len(literal) == 1 else ''} = key",
            _line(8, "return integrate_entry(", NAMES),
            _line(4, "return entry(", plain) + "\n",
            "\nintegrate_call.entries = INTEGRATE_ENTRIES  # the numba dispatchers, for cache statistics\n\n"]
    return "\n".join(out)


@dataclass(frozen=True)
class Kernels:
    """The compiled entry points of one system (see the template above) and whether they are disk-cached."""

    integrate: object
    tabulate: object
    evaluate: object
    cached: bool
    module_name: str
    jacobian: object = None  # J = df/du as the kernel computes it (the system's jac or central differences)
    integrate_lanes: object = None  # LANES points at once (rk4_lanes.py): integrate_lanes_call(m, twinned, ...)
    lanes: int = 1
    n_params: int = 0  # length of the kernel parameter vector the lane kernel copies per lane
    lane_module_name: str = ""


_BOUND: dict[tuple, Kernels] = {}
_LOCK = threading.Lock()


_USER: dict[int, tuple[object, UserModule | str]] = {}  # id(numba function) -> (it, its module or why not)


def kernels_for(system: ForcedSystem) -> Kernels:
    """The kernels of ``system``, generated and loaded at most once per process per set of functions."""
    funcs = _functions(system)
    with _LOCK:
        paths, users, reason = _import_paths(funcs)
        importable = not reason
        # functions are keyed by import path: a system unpickled in a worker process finds the kernels of the
        # original instead of compiling a copy of its own
        sizes = (system.dim, system.excitation.size if system.excitation else 0,
                 system.switches.size if system.switches else 0, parameter_length(system))
        key = ("import", system.name, tuple(paths.values())) if importable else ("memory", tuple(funcs.values()))
        key += sizes
        found = _BOUND.get(key)
        if found is None:
            check_bounds(system)
            found = _bind(system.name, funcs, sizes, paths if importable else None, users, reason)
            _BOUND[key] = found
        return found


def _import_paths(funcs: dict[str, object]) -> tuple[dict, list[UserModule], str]:
    """(module, name) to import each role's function from, the generated modules of the user's functions
    among them, and "" or why some function can be imported neither by name nor from a generated module."""
    paths, users = {}, []
    for role, fn in funcs.items():
        paths[role] = import_path(fn) if fn is not None else None
        if fn is None or paths[role] is not None:
            continue
        if id(fn) not in _USER:
            try:
                _USER[id(fn)] = (fn, user_module(fn))
            except Unsupported as exc:
                _USER[id(fn)] = (fn, str(exc))
            except Exception as exc:  # noqa: BLE001 - an object user_source does not know: compile in memory
                _USER[id(fn)] = (fn, f"{role.lower()} could not be written out ({type(exc).__name__}: {exc})")
        made = _USER[id(fn)][1]
        if isinstance(made, str):
            return paths, [], made
        users.append(made)
        paths[role] = (made.name, made.function)
    return paths, users, ""


def _functions(system: ForcedSystem) -> dict[str, object]:
    return {
        "RHS": system.rhs,
        "EXCITE": system.excitation.function if system.excitation else None,
        "JAC": system.jac,
        "SWITCH": system.switches.function if system.switches else None,
    }


def _bind(name: str, funcs: dict[str, object], sizes: tuple[int, int, int, int], paths: dict | None,
          users: list[UserModule] = (), reason: str = "") -> Kernels:
    """The kernels of one set of functions: a cached module importing them by ``paths`` (generated modules
    ``users`` among them), else (``paths`` None, or an unwritable cache folder) bound in memory."""
    if paths is not None:
        source = _variant_line(name, sizes, paths, users) + render(name, funcs, sizes, paths, cache=True)
        module_name = f"nldyn_kernel_{_safe(name)}_{_digest(source, funcs)}"
        try:
            _load_users(users)  # the kernel module imports them by name
            notice.watch(module_name, name)
            scalar = _load_module(module_name, source)
            return _kernels(scalar, _lane_module(name, funcs, sizes, paths, users), True)
        except OSError as exc:
            reason = f"the cache folder {str(kernels_dir())!r} is not writable ({exc.strerror or exc})"
        except Unsupported as exc:
            reason = str(exc)
    modules = []
    for lanes in (False, True):
        source = render(name, funcs, sizes, None, cache=False, lanes=lanes)
        module_name = f"nldyn_{'lanes' if lanes else 'kernel'}_{_safe(name)}_memory_{id(funcs['RHS']):x}_{sizes[0]}"
        module = types.ModuleType(module_name)
        module.__dict__.update(funcs)
        notice.watch(module_name, name, reason)
        exec(compile(source, f"<{module_name}>", "exec"), module.__dict__)
        modules.append(module)
    return _kernels(*modules, False)


_INLINED = ("RHS", "JAC", "SWITCH")  # the roles the lane kernel calls in its vectorised loop
_INLINE: dict[int, tuple[object, UserModule | None]] = {}  # id(numba function) -> (it, its inline copy or None)


def _lane_module(name: str, funcs: dict[str, object], sizes: tuple[int, int, int, int], paths: dict,
                 users: list[UserModule]) -> types.ModuleType:
    """The cached module of the lane kernel: like the scalar one, but importing inline copies of the functions
    its vectorised loop calls (user_source.user_module(inline=True)); a function that cannot be copied is imported
    as it is (correct, but its call keeps LLVM from vectorising the loop)."""
    lane_paths, inline_users = dict(paths), []
    for role in _INLINED:
        fn = funcs[role]
        if fn is None:
            continue
        if id(fn) not in _INLINE:
            try:
                made = user_module(fn, inline=True)
            except Exception:  # noqa: BLE001 - Unsupported, or an object user_source does not know: not inlined
                made = None
            if made is not None:
                try:
                    _load_module(made.name, made.source)
                except (OSError, InputError):
                    raise
                except Exception:  # noqa: BLE001 - generated code that does not import: not inlined
                    sys.modules.pop(made.name, None)
                    made = None
            _INLINE[id(fn)] = (fn, made)
        made = _INLINE[id(fn)][1]
        if made is not None:
            lane_paths[role] = (made.name, made.function)
            inline_users.append(made)
    source = (_variant_line(name + " lanes", sizes, lane_paths, [*users, *inline_users])
              + render(name, funcs, sizes, lane_paths, cache=True, lanes=True))
    module_name = f"nldyn_lanes_{_safe(name)}_{_digest(source, funcs)}"
    notice.watch(module_name, name)
    return _load_module(module_name, source)


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name)


def _variant_line(name: str, sizes: tuple[int, int, int, int], paths: dict, users: list[UserModule]) -> str:
    """First line of a kernel module: a hash of what stays the same across versions of one system's kernels
    (its name, sizes and the functions' import paths, a generated module's by its origin), so that writing a
    new version prunes the old ones (cache_folder.prune_versions)."""
    origin = {u.name: u.origin for u in users}
    roles = [None if paths[r] is None else origin.get(paths[r][0]) or ":".join(paths[r]) for r in _ROLES]
    key = repr((name, sizes, roles)).encode()
    return f"{VARIANT}{hashlib.sha256(key).hexdigest()[:16]}\n"


def _digest(source: str, funcs: dict[str, object]) -> str:
    """Hash of the generated source (which holds the kernel source), the numba, numpy and Python versions, the
    scratch module the source imports, and the provenance of the system's functions: the files they and the
    numba functions they call come from, and the values they freeze (provenance.py). An edit of one model
    file gives new kernel modules to the systems that use it, and only to those."""
    h = hashlib.sha256(source.encode())
    for version in (numba.__version__, np.__version__, sys.version):
        h.update(version.encode() + b"\0")
    h.update(_SCRATCH_SOURCE.read_bytes())
    provenance(funcs.values()).update(h)
    return h.hexdigest()[:16]


def _load_users(users: list[UserModule]) -> None:
    """Load the generated modules of the user's functions; one that does not import is Unsupported."""
    for user in users:
        try:
            _load_module(user.name, user.source)
        except (OSError, InputError):  # an unwritable or untrusted cache folder is not the function's fault
            raise
        except Exception as exc:  # noqa: BLE001 - whatever the generated code raised: compile in memory instead
            sys.modules.pop(user.name, None)
            raise Unsupported(f"its generated module {user.name} does not import ({type(exc).__name__}: {exc})"
                              ) from None


def _load_module(module_name: str, source: str) -> types.ModuleType:
    """The generated module ``module_name``: written to the cache folder unless it is there already (the other
    versions of it, and then the folder beyond its size cap, are pruned), held for this process, imported unless
    it is already, and marked as used now."""
    folder = trusted_kernels_dir()
    path = folder / f"{module_name}.py"
    new = False
    for _ in range(3):  # another process may prune it between the write and the lock
        if not path.exists() or path.read_text() != source:
            write_text(path, source)
            new = True
        if hold(path):
            break
    module = sys.modules.get(module_name)
    if module is None:
        spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module  # numba's cache rebuilds the environment by module name
        spec.loader.exec_module(module)
    touch(path)
    if new:
        variant = source.partition("\n")[0]
        if variant.startswith(VARIANT):
            prune_versions(folder, module_name, variant)
        prune(folder, cap_bytes())
    return module


def _kernels(module, lane_module, cached: bool) -> Kernels:
    return Kernels(module.integrate_call, module.tabulate_entry, module.evaluate_entry, cached, module.__name__,
                   module.jacobian_entry, lane_module.integrate_lanes_call, module.LANES, module.N_PARAMS,
                   lane_module.__name__)
