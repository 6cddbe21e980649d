"""The head of a system's generated modules: its sizes as constants and its functions under the kernel's names.

Two kinds of module start with it: the specialised kernel of one system (binding.py: the head, then rk4.py, then
its entries) and the system's C-callable wrappers that the generic kernel calls (wrappers.py). Both therefore run
the same adapters, and the same central-difference Jacobian for a system without ``jac``: the generic and the
specialised kernels compute the same bits.

The names rk4.py calls (see its docstring): ``_rhs``, ``_jac``, ``_excite``, ``_switch`` (each taking ``fns``
first, which this head ignores), the sizes ``dim(fns)``, ``n_switch(fns)``, ``exc_size(fns)``,
``switch_size(fns)`` (constants here), the constants DIM, N_SWITCH, EXC_BUF, SWITCH_BUF, N_PARAMS, LANES,
FD_STEP, HAS_EXCITATION and NO_FNS, and the scratch allocators (scratch.py: on the stack when the system is
small enough).
"""

from __future__ import annotations

import functools

import numpy as np

from . import cpu
from .scratch import MAX_STACK_BYTES

ROLES = ("RHS", "EXCITE", "JAC", "SWITCH")
_SCRATCH = {
    True: "stack as vector, stack2 as matrix, stack3 as array3, stack_flags as flags, "
          "stack_counts as counts, stack_counts2 as counts2",
    False: "heap as vector, heap2 as matrix, heap3 as array3, heap_flags as flags, "
           "heap_counts as counts, heap_counts2 as counts2",
}

# The Jacobian of a system without one: central differences of _rhs, column j with the step
# FD_STEP * max(1, |u_j|). The truncation error of a central difference is h^2 |f'''| / 6, its rounding error
# about eps |f| / h; h = eps^(1/3) balances the two, so J is accurate to about eps^(2/3) = 4e-11 relative (for
# unit-scaled f and its derivatives). The step actually taken, (u_j + h) - (u_j - h), is the divisor, so the
# rounding of u_j + h does not enter. It needs 2 dim evaluations of f per stage and only compiles into entries
# with tangent vectors: stage() calls _jac only when m is positive. Its three vectors are stack scratch; for
# systems too large for the stack (heap scratch, scratch.py) they are allocated at every call.
FD_STEP = float(np.finfo(np.float64).eps ** (1.0 / 3.0))
FD_JACOBIAN = """def _jac(fns, t, u, p, e, J):
    x, f_plus, f_minus = vector(DIM), vector(DIM), vector(DIM)
    for i in range(DIM):
        x[i] = u[i]
    for j in range(DIM):
        step = FD_STEP * max(1.0, abs(u[j]))
        x[j] = u[j] + step
        hi = x[j]
        _rhs(fns, t, x, p, e, f_plus)
        x[j] = u[j] - step
        lo = x[j]
        _rhs(fns, t, x, p, e, f_minus)
        x[j] = u[j]
        for i in range(DIM):
            J[i, j] = (f_plus[i] - f_minus[i]) / (hi - lo)"""

# Adapters binding a system's functions to the names the kernel source calls.
_ADAPTERS = {
    ("RHS", False): "def _rhs(fns, t, u, p, e, du):\n    RHS(t, u, p, du)",
    ("RHS", True): "def _rhs(fns, t, u, p, e, du):\n    RHS(t, u, p, e, du)",
    ("JAC", None): FD_JACOBIAN,
    ("JAC", False): "def _jac(fns, t, u, p, e, J):\n    JAC(t, u, p, J)",
    ("JAC", True): "def _jac(fns, t, u, p, e, J):\n    JAC(t, u, p, e, J)",
    ("EXCITE", None): "def _excite(fns, t, p, e):\n    pass",
    ("EXCITE", True): "def _excite(fns, t, p, e):\n    EXCITE(t, p, e)",
    ("SWITCH", None): "def _switch(fns, u, p, g):\n    return False",
    ("SWITCH", True): "def _switch(fns, u, p, g):\n    SWITCH(u, p, g)\n    return True",
}
_SIZES = """
@njit(inline="always")
def dim(fns):
    return DIM


@njit(inline="always")
def n_switch(fns):
    return N_SWITCH


@njit(inline="always")
def exc_size(fns):
    return EXC_BUF


@njit(inline="always")
def switch_size(fns):
    return SWITCH_BUF
"""


def on_stack(dim: int) -> bool:
    """Whether the kernel of a system of this dimension keeps its scratch on the stack (scratch.py): the
    largest array, the tangent stages (4, dim, dim), must fit in MAX_STACK_BYTES."""
    return 4 * dim * dim * 8 <= MAX_STACK_BYTES


@functools.cache
def lane_count() -> int:
    """Lanes of the lane-batched kernel (rk4_lanes.py) on this CPU: 8 with AVX2 or AVX-512, else 4. Asked of LLVM
    once per process.

    Why 8 with AVX2 (4 doubles per vector register): measured on an AVX2 CPU (AMD Zen 3,
    benchmarks/bench_lanes.py), the gear's plain steps took 50.7 ns per step and point in 4 lanes against 31.5 on
    the scalar kernel (0.62x), 22.8 in 8 lanes against 29.4 (1.29x); the measuring window's (tangent and twin)
    38.4 and 33.6 against about 100. The plain step gains little from the vector registers there; twice as many
    independent lanes hide more of its latency. With AVX-512 (8 doubles) 8 lanes were measured (1.57x and 6.1x);
    16 were not. Without AVX2 (SSE, NEON: 2 doubles per register), 4. Whether sweeps use them by default:
    nldyn._kernels.cpu.lanes_pay_in_sweeps.
    """
    vector_units = cpu.features()
    return 8 if vector_units.get("avx512f") or vector_units.get("avx2") else 4


def functions_of(system) -> dict[str, object]:
    """The system's numba functions by role (None where it has none)."""
    return {
        "RHS": system.rhs,
        "EXCITE": system.excitation.function if system.excitation else None,
        "JAC": system.jac,
        "SWITCH": system.switches.function if system.switches else None,
    }


def render_header(title: str, funcs: dict[str, object], sizes: tuple[int, int, int, int],
                  imports: dict[str, tuple[str, str]] | None) -> str:
    """The head of a system's module: a comment line ``title``, the sizes, the functions and their adapters.

    ``sizes``: (state dimension, excitation size, number of switching functions, length of the kernel parameter
    vector), 0 for absent parts. ``imports`` maps a role to the (module, name) to import it from; None means the
    functions are injected into the module namespace instead (in-memory binding).
    """
    has_exc = funcs["EXCITE"] is not None
    dim, n_exc, n_switch, n_params = sizes
    lines = [
        f"# {title}; safe to delete.",
        "from numba import literally, njit",
        f"HAS_EXCITATION = {has_exc}",
        f"DIM, N_SWITCH, EXC_BUF, SWITCH_BUF = {dim}, {n_switch}, {max(n_exc, 1)}, {max(n_switch, 1)}",
        f"FD_STEP = {FD_STEP!r}",
        "DISCRETE = False",
        f"LANES, N_PARAMS = {lane_count()}, {max(n_params, 1)}",
        "from nldyn._kernels.pointers import NO_FNS",
        "from nldyn._kernels.scratch import " + _SCRATCH[on_stack(dim)],
    ]
    for role in ROLES:
        if imports is not None and funcs[role] is not None:
            lines.append(f"from {imports[role][0]} import {imports[role][1]} as {role}")
    lines.append(_SIZES)
    for role in ROLES:
        flavour = None if funcs[role] is None else (True if role in ("EXCITE", "SWITCH") else has_exc)
        lines.append("\n@njit(inline=\"always\")\n" + _ADAPTERS[(role, flavour)])
    return "\n".join(lines) + "\n"
