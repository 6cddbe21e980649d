"""The one description of the RK4 kernel's call: the arguments of :func:`nldyn._kernels.rk4.integrate`, in order.

Everything that spells out the call is made from :data:`KERNEL_ARGS`: the entry points and the Python
dispatcher that :mod:`nldyn._kernels.binding` generates for each system, the typed entry of the generic kernel
(:mod:`nldyn._kernels.generic`), and through the dispatchers' keyword-only parameters the call in
:mod:`nldyn._kernels.steppers`. ``rk4.integrate`` keeps
its explicit parameter list (it is the numba source); the binding refuses to render a kernel module whose
``integrate`` parameters differ from these names, in order.

Adding an argument: one line here (with its numba type for the generic entry), the parameter in
``rk4.integrate`` (same place), and its value in the caller (``steppers.ScalarStepper.advance``).

Shapes use DIM (state dimension), m (tangent vectors), N_SWITCH (switching functions) and the excitation
size n_exc of the bound system. Step indices are global: step i is at time t0 + i*h, and "every k steps"
means at the steps whose global index is a multiple of k.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass

# Most tangent vectors with a specialised entry (binding.py): more compile on first use and re-resolve
# their literal arguments at every call (about 6 ms).
MAX_STATIC_TANGENTS = 6
_BOOLS = (False, True)


# What an argument is, as the numba type its entries are compiled for: C-contiguous arrays (float64 unless named;
# "in": only read, so a read-only array such as ParamVector.kernel is taken as it is), scalars, and ``fns``
# (pointers.FNS_TYPE). The generic kernel's entry is typed with them (generic.py); the specialised entries are
# compiled for them by build.py and then take nothing else (tiers.py), so no call ever compiles by surprise.
TYPES = {
    "fns": "types.UniTuple(types.int64, 7)",
    "int": "types.int64",
    "float": "types.float64",
    "bool": "types.boolean",
    "vector": "types.float64[::1]",
    "matrix": "types.float64[:, ::1]",
    "array3": "types.float64[:, :, ::1]",
    "int vector": "types.int64[::1]",
    "int matrix": "types.int64[:, ::1]",
    "bool vector": "types.boolean[::1]",
    "in vector": "types.Array(types.float64, 1, 'C', readonly=True)",
    "in matrix": "types.Array(types.float64, 2, 'C', readonly=True)",
}
KINDS = tuple(TYPES)


@dataclass(frozen=True)
class KernelArg:
    """One argument of the kernel: its name, its kind (one of KINDS), what it holds (shape, units), and
    ``values``: for a compile-time literal of the specialised kernel, the values that get an entry each (empty for
    a run-time argument). The generic kernel takes every argument at run time."""

    name: str
    kind: str
    doc: str
    values: tuple = ()

    @property
    def literal(self) -> bool:
        """Whether the kernel is compiled separately for each value (code for a feature that is off costs
        time even when it never runs, see rk4.py)."""
        return bool(self.values)


KERNEL_ARGS = (
    KernelArg("fns", "fns", "tuple of 7 int64: the system's function addresses and sizes (pointers.py) for the generic "
                     "kernel; the specialised kernel of a system ignores it (NO_FNS)"),
    KernelArg("u_io", "vector", "(DIM,) float64: state at step i0; on return the state after the last step taken"),
    KernelArg("Y_io", "matrix", "(m, DIM) float64: tangent vectors, advanced with the Jacobian in place"),
    KernelArg("m", "int", "int, literal: number of tangent vectors (rows of Y_io), may be 0",
              tuple(range(MAX_STATIC_TANGENTS + 1))),
    KernelArg("twin", "matrix", "(k, DIM) float64, k = 1 if twinned else 0: twin trajectory, advanced in place"),
    KernelArg("twinned", "bool", "bool, literal: whether twin holds a trajectory", _BOOLS),
    KernelArg("p", "in vector", "(n_kernel,) float64: the system's kernel parameter vector (ParamVector.kernel)"),
    KernelArg("t0", "float", "float: time of step 0 (time unit of the system)"),
    KernelArg("h", "float", "float: step size (time unit of the system)"),
    KernelArg("i0", "int", "int: global index of the first step taken"),
    KernelArg("n_steps", "int", "int: number of steps to take"),
    KernelArg("tabulated", "bool", "bool, literal: take the excitation from table instead of evaluating it", _BOOLS),
    KernelArg("table", "in matrix", "(2N, n_exc) float64, N = steps_per_table: excitation at t0 + j*h/2 (the RK4 stage "
                       "times of one table period); step i reads rows 2*(i mod N), +1, +2"),
    KernelArg("steps_per_table", "int", "int: steps per table period N (0 when not tabulated)"),
    KernelArg("split", "bool", "bool, literal: split steps at the switching surfaces", _BOOLS),
    KernelArg("renorm_every", "int", "int: every renorm_every steps the tangents are orthonormalised and the twin "
                              "put back at distance twin_d0, their log growth stored"),
    KernelArg("tangent_log", "matrix", "(blocks, m) float64: log of each tangent's growth per renormalisation block"),
    KernelArg("twin_d0", "float", "float: distance of the twin from u after each rescale (state units)"),
    KernelArg("twin_log", "vector", "(blocks,) float64: log(distance / twin_d0) of the twin per block"),
    KernelArg("sample_every", "int", "int: every sample_every steps the state goes to samples"),
    KernelArg("samples", "matrix", "(n_samples, DIM) float64: sampled states; writing stops when it is full"),
    KernelArg("record_every", "int", "int: every record_every steps the state goes to record"),
    KernelArg("record", "matrix", "(n_records, DIM) float64: recorded states; writing stops when it is full"),
    KernelArg("region_counts", "int vector", "(2**N_SWITCH,) int64: steps ending in each sign pattern of the switching "
                               "functions (bit k set if g_k > 0), incremented"),
    KernelArg("extent_io", "matrix", "(2, DIM) float64: running minimum (row 0) and maximum (row 1) of each "
                                     "coordinate"),
    KernelArg("bound", "float", "float: a step ending with a coordinate beyond +-bound (or not finite) stops the run "
                       "with DIVERGED"),
)
KERNEL_RETURNS = "(status, steps done, samples written, records written, blocks written, extra pieces)"
RETURN_TYPE = "types.UniTuple(types.int64, 6)"

NAMES = tuple(a.name for a in KERNEL_ARGS)
LITERALS = tuple(a for a in KERNEL_ARGS if a.literal)

# The lane kernel's arguments (rk4_lanes.integrate_lanes, which documents them), in order, with their kinds; the
# literal ones (m, twinned, tabulated, split) get one entry per combination, as for integrate.
LANE_ARGS = (
    ("u_io", "matrix"), ("Y_io", "array3"), ("m", "int"), ("tw_io", "matrix"), ("twinned", "bool"),
    ("P", "in matrix"), ("t0", "in vector"), ("h", "in vector"), ("i_io", "int vector"), ("n_steps", "int"),
    ("tabulated", "bool"), ("table", "in matrix"), ("table_start", "int vector"), ("steps_per_table", "int vector"),
    ("split", "bool"), ("tangents_on", "bool vector"), ("twin_on", "bool vector"), ("twin_d0", "in vector"),
    ("renorm_every", "int vector"), ("tangent_log", "array3"), ("twin_log", "matrix"), ("sample_every", "int vector"),
    ("samples", "array3"), ("record_every", "int vector"), ("record", "array3"), ("region_counts", "int matrix"),
    ("extent_io", "array3"), ("bound", "float"), ("status_io", "int vector"), ("counts_io", "int matrix"),
)
LANE_NAMES = tuple(name for name, _ in LANE_ARGS)
LANE_LITERALS = ("m", "twinned", "tabulated", "split")


def signature_text(names, kinds: dict[str, str], returns: str) -> str:
    """The numba signature of an entry taking the arguments ``names`` (their kinds in ``kinds``), as source text
    (``types`` is numba.types)."""
    return f"{returns}(" + ", ".join(TYPES[kinds[n]] for n in names) + ")"


def kernel_signature(names=NAMES) -> str:
    """signature_text of an integrate entry taking ``names`` (default: every argument, the generic entry)."""
    return signature_text(names, {a.name: a.kind for a in KERNEL_ARGS}, RETURN_TYPE)


def lane_signature() -> str:
    """signature_text of a lane entry (every argument but the literal ones)."""
    return signature_text([n for n in LANE_NAMES if n not in LANE_LITERALS], dict(LANE_ARGS), "types.void")


def describe() -> str:
    """The arguments as text, one per line (the docstring of the generated dispatcher)."""
    width = max(len(n) for n in NAMES) + 2
    lines = [textwrap.fill(f"{a.name:<{width}}{a.doc}", 106, subsequent_indent=" " * width) for a in KERNEL_ARGS]
    returns = f"Returns {KERNEL_RETURNS}; status OK, DIVERGED or TANGENT_OVERFLOW (rk4.py)."
    return "\n".join(lines + [textwrap.fill(returns, 106)])
