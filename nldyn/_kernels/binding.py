"""The specialised kernels of one system: rk4.py compiled with the system's functions inlined and its sizes constant.

numba's cache cannot key a function whose *argument* is a dispatcher (the key holds the object's address), so for
every distinct set of system functions we write a module that imports them as globals (header.py) and defines
cached entry points with plain array and float signatures. Its name carries a hash of the kernel source and of the
system's code (modules.digest), so an edit of either produces a new module rather than a stale cache hit.

Two modules per system: the scalar kernel (``nldyn_kernel_*``: rk4.py and its entries) and the lane kernel
(``nldyn_lanes_*``: rk4.py, rk4_lanes.py and theirs, importing inline copies of the functions its vectorised loop
calls). :func:`plan` names and writes them without compiling anything; compiling their entries takes 10-20 s each,
which build.py does in a separate process, off the critical path (tiers.py decides when). Functions that must be
bound in memory (resolve.py) get modules made in memory instead, compiled in this process.

The entry points of ``integrate`` and the Python dispatcher that picks one (``integrate_call``, keyword arguments
only) are generated from the description of the kernel's arguments in signature.py, and the kernel source is
refused if its ``integrate`` does not take exactly those arguments in that order.
"""

from __future__ import annotations

import ast
import itertools
import sys
import textwrap
import types
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from .header import functions_of, lane_count, render_header
from .modules import digest, load_module, memory_module, safe, variant_line, write_module
from .resolve import Resolved, resolve
from .signature import LANE_LITERALS, LANE_NAMES, LITERALS, MAX_STATIC_TANGENTS, NAMES, describe
from .user_source import UserModule, user_module

__all__ = ["Kernels", "Plan", "functions_of", "in_memory", "lane_count", "load", "plan", "render", "sizes_of"]

KERNEL_SOURCE = Path(__file__).with_name("rk4.py")
LANES_SOURCE = Path(__file__).with_name("rk4_lanes.py")

# The lane kernel's entries: one per combination of its literal arguments (tangent vectors, twin, tabulated
# excitation, splitting), as for integrate; each is compiled by build.py.
LANE_KEYS = tuple(itertools.product(range(MAX_STATIC_TANGENTS + 1), (False, True), (False, True), (False, True)))
# One entry of integrate per combination of the literal arguments (tangent count, twin, excitation mode,
# splitting) with all of them as constants, so that a call from Python takes numba's fast dispatch path; a call of
# integrate_entry with plain values re-resolves its literal arguments each time (about 6 ms per call).
STATIC_KEYS = tuple(itertools.product(*(a.values for a in LITERALS)))


def lane_entries(cache: bool) -> str:
    """Generated source of the lane kernel's entries (one per literal combination in LANE_KEYS), their table
    ``LANE_ENTRIES`` and ``integrate_lanes_call(m, twinned, tabulated, split, *rest)``, the Python dispatcher
    (the other arguments in the order of signature.LANE_NAMES)."""
    plain = [n for n in LANE_NAMES if n not in LANE_LITERALS]
    out = []
    for key in LANE_KEYS:
        values = dict(zip(LANE_LITERALS, map(repr, key)))
        out += [f"\n@njit(cache={cache})", _line(0, f"def {lane_entry_name(key)}(", plain, "):"),
                _line(4, "return integrate_lanes(", [values.get(n, n) for n in LANE_NAMES]) + "\n"]
    out += ["\nLANE_ENTRIES = {", *(f"    {key!r}: {lane_entry_name(key)}," for key in LANE_KEYS), "}\n",
            "\ndef integrate_lanes_call(m, twinned, tabulated, split, *rest):",
            "    return LANE_ENTRIES[(m, twinned, tabulated, split)](*rest)\n",
            "\nintegrate_lanes_call.entries = LANE_ENTRIES\n"]
    return "\n".join(out)


def lane_entry_name(key: tuple) -> str:
    return "integrate_lanes_" + "_".join(f"{n}{int(v)}" for n, v in zip(LANE_LITERALS, key))


def entry_name(key: tuple) -> str:
    return "integrate_" + "_".join(f"{a.name}{int(v)}" for a, v in zip(LITERALS, key))


def parameter_length(system) -> int:
    """The length of the system's kernel parameter vector (its defaults'), which the lane kernel copies per lane
    into a stack vector of constant length; a point whose vector differs runs on the scalar kernel."""
    try:
        return int(system.params().kernel.size)
    except Exception:  # noqa: BLE001 - a prepare() that fails on the defaults: no lanes (N_PARAMS 0)
        return 0


def sizes_of(system) -> tuple[int, int, int, int]:
    """(state dimension, excitation size, number of switching functions, kernel parameter length)."""
    return (system.dim, system.excitation.size if system.excitation else 0,
            system.switches.size if system.switches else 0, parameter_length(system))


def render(name: str, funcs: dict[str, object], sizes: tuple[int, int, int, int],
           imports: dict[str, tuple[str, str]] | None, cache: bool, lanes: bool = False) -> str:
    """Source of the specialised kernel module of one system: head (header.py), the kernel source, cached entries.

    ``lanes``: the lane kernel's module instead (rk4.py, whose step and split path it uses, then rk4_lanes.py and
    the lane entries), a module of its own so that the scalar kernel's module and cache stay as they are.
    ``sizes`` and ``imports`` as for header.render_header.
    """
    kernel = KERNEL_SOURCE.read_text()
    check_signature(kernel)
    title = f"Generated by nldyn._kernels.binding for system {name!r}"  # a comment: no quote ends it
    head = (render_header(title, funcs, sizes, imports) + "\n# ---- kernel source: nldyn/_kernels/rk4.py ----\n"
            + kernel)
    if lanes:
        return (head + "\n\n# ---- kernel source: nldyn/_kernels/rk4_lanes.py ----\n" + LANES_SOURCE.read_text()
                + lane_entries(cache))
    return head + integrate_entries(cache)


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


def _line(indent: int, head: str, names, tail: str = ")") -> str:
    """A line of generated code, ``head`` + comma-separated ``names`` + ``tail``, wrapped at 110 columns."""
    return textwrap.fill(head + ", ".join(names) + tail, 110, initial_indent=" " * indent,
                         subsequent_indent=" " * (indent + 8), break_long_words=False, break_on_hyphens=False)


def integrate_entries(cache: bool) -> str:
    """Generated source of integrate's entry points, all made from KERNEL_ARGS (signature.py):
    ``integrate_entry`` (every argument; ``literally`` on the literal ones), one entry per combination of
    literal values in STATIC_KEYS with those values substituted by constants, the table ``INTEGRATE_ENTRIES``
    of the latter, and ``integrate_call``, the Python dispatcher taking every argument by name."""
    literal = [a.name for a in LITERALS]
    plain = [n for n in NAMES if n not in literal]
    out = [f"\n@njit(cache={cache})", _line(0, "def integrate_entry(", NAMES, "):"),
           "    # one specialisation per value of each literal argument: code for a feature that is off costs time",
           "    # even when it is never run (rk4.py)"]
    out += [f"    literally({n})" for n in literal] + [_line(4, "return integrate(", NAMES) + "\n"]
    for key in STATIC_KEYS:
        constants = dict(zip(literal, map(repr, key)))
        out += [f"\n@njit(cache={cache})", _line(0, f"def {entry_name(key)}(", plain, "):"),
                _line(4, "return integrate_entry(", [constants.get(n, n) for n in NAMES]) + "\n"]
    out += ["\nINTEGRATE_ENTRIES = {", *(f"    {key!r}: {entry_name(key)}," for key in STATIC_KEYS), "}\n"]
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
    """The specialised entry points of one system and whether they are disk-cached.

    ``integrate``: integrate_call (keyword arguments, signature.py), whose ``entries`` are the entries by literal
    key; ``integrate_lanes``: integrate_lanes_call(m, twinned, ...) of the lane kernel (LANES points at once),
    ``entries`` likewise. The excitation table, f and df/du for Python come from the generic kernel (tiers.py).
    """

    integrate: object
    integrate_lanes: object
    cached: bool
    module_name: str
    lane_module_name: str


@dataclass(frozen=True)
class Plan:
    """The specialised modules of one system, written to the cache folder but not compiled: the scalar kernel's
    (``scalar``) and the lane kernel's (``lanes``) name and source, the generated modules they import
    (``users``: the system's functions and the inline copies of the lane kernel's), and ``resolved``."""

    system_name: str
    scalar: tuple[str, str]
    lanes: tuple[str, str]
    users: tuple[UserModule, ...]
    resolved: Resolved


_PLANS: dict[tuple, Plan] = {}
_INLINED = ("RHS", "JAC", "SWITCH")  # the roles the lane kernel calls in its vectorised loop
_INLINE: dict[int, tuple[object, UserModule | None]] = {}  # id(numba function) -> (it, its inline copy or None)


def plan(system, resolved: Resolved | None = None) -> Plan | None:
    """The specialised modules of ``system``, written to the cache folder (None: its functions are bound in memory,
    see resolve.py)."""
    resolved = resolved or resolve(system)
    if resolved.in_memory:
        return None
    sizes = sizes_of(system)
    key = (system.name, tuple(resolved.paths.values()), sizes)
    found = _PLANS.get(key)
    if found is None:
        funcs = resolved.funcs
        compiled = list(resolved.compiled.values())
        scalar = render(system.name, funcs, sizes, resolved.paths, cache=True)
        scalar = _variant(system.name, sizes, resolved.origins()) + scalar
        scalar_name = f"nldyn_kernel_{safe(system.name)}_{digest(scalar, compiled)}"
        lane_paths, inline_users = _inline_paths(funcs, resolved.paths)
        lanes = render(system.name, funcs, sizes, lane_paths, cache=True, lanes=True)
        lanes = _variant(system.name + " lanes", sizes, resolved.origins()) + lanes
        lane_name = f"nldyn_lanes_{safe(system.name)}_{digest(lanes, compiled)}"
        for name, source in ((scalar_name, scalar), (lane_name, lanes)):
            write_module(name, source)
        found = _PLANS[key] = Plan(system.name, (scalar_name, scalar), (lane_name, lanes),
                                   (*resolved.users, *inline_users), resolved)
    return found


def _variant(name: str, sizes: tuple, origins: list) -> str:
    return variant_line(repr((name, sizes, origins)))


def _inline_paths(funcs: dict, paths: dict) -> tuple[dict, list[UserModule]]:
    """The import paths of the lane module: inline copies (user_source.user_module(inline=True)) of the functions
    its vectorised loop calls; a function that cannot be copied is imported as it is (correct, but its call keeps
    LLVM from vectorising the loop)."""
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
                    load_module(made.name, made.source)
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
    return lane_paths, inline_users


def load(found: Plan) -> Kernels:
    """The specialised kernels of a plan, imported (their entries compile on first call, or load from numba's cache
    if build.py or an earlier run compiled them)."""
    return kernels(load_module(*found.scalar), load_module(*found.lanes), True)


def in_memory(system_name: str, resolved: Resolved, sizes: tuple[int, int, int, int]) -> Kernels:
    """The specialised kernels of a system whose functions are bound in memory (compiled in this process)."""
    modules = []
    for lanes in (False, True):
        source = render(system_name, resolved.funcs, sizes, None, cache=False, lanes=lanes)
        name = (f"nldyn_{'lanes' if lanes else 'kernel'}_{safe(system_name)}_memory_"
                f"{id(resolved.funcs['RHS']):x}_{sizes[0]}")
        modules.append(memory_module(name, source, resolved.funcs))
    return kernels(*modules, False)


def kernels(module: types.ModuleType, lane_module: types.ModuleType, cached: bool) -> Kernels:
    return Kernels(module.integrate_call, lane_module.integrate_lanes_call, cached, module.__name__,
                   lane_module.__name__)
