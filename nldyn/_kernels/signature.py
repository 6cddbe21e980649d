"""The one description of the RK4 kernel's call: the arguments of :func:`nldyn._kernels.rk4.integrate`, in order.

Everything that spells out the call is made from :data:`KERNEL_ARGS`: the entry points and the Python
dispatcher that :mod:`nldyn._kernels.binding` generates for each system, and through the dispatcher's
keyword-only parameters the call in :meth:`nldyn.integrator.Integrator.advance`. ``rk4.integrate`` keeps
its explicit parameter list (it is the numba source); the binding refuses to render a kernel module whose
``integrate`` parameters differ from these names, in order.

Adding an argument: one line here, the parameter in ``rk4.integrate`` (same place), and its value in the
caller (``Integrator._integrate`` or its ``advance``).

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


@dataclass(frozen=True)
class KernelArg:
    """One argument of the kernel: its name, what it holds (shape, units), and ``values``: for a
    compile-time literal, the values that get a specialised entry each (empty for a run-time argument)."""

    name: str
    doc: str
    values: tuple = ()

    @property
    def literal(self) -> bool:
        """Whether the kernel is compiled separately for each value (code for a feature that is off costs
        time even when it never runs, see rk4.py)."""
        return bool(self.values)


KERNEL_ARGS = (
    KernelArg("u_io", "(DIM,) float64: state at step i0; on return the state after the last step taken"),
    KernelArg("Y_io", "(m, DIM) float64: tangent vectors, advanced with the Jacobian in place"),
    KernelArg("m", "int, literal: number of tangent vectors (rows of Y_io), may be 0",
              tuple(range(MAX_STATIC_TANGENTS + 1))),
    KernelArg("twin", "(k, DIM) float64, k = 1 if twinned else 0: twin trajectory, advanced in place"),
    KernelArg("twinned", "bool, literal: whether twin holds a trajectory", _BOOLS),
    KernelArg("p", "(n_kernel,) float64: the system's kernel parameter vector (ParamVector.kernel)"),
    KernelArg("t0", "float: time of step 0 (time unit of the system)"),
    KernelArg("h", "float: step size (time unit of the system)"),
    KernelArg("i0", "int: global index of the first step taken"),
    KernelArg("n_steps", "int: number of steps to take"),
    KernelArg("tabulated", "bool, literal: take the excitation from table instead of evaluating it", _BOOLS),
    KernelArg("table", "(2N, n_exc) float64, N = steps_per_table: excitation at t0 + j*h/2 (the RK4 stage "
                       "times of one table period); step i reads rows 2*(i mod N), +1, +2"),
    KernelArg("steps_per_table", "int: steps per table period N (0 when not tabulated)"),
    KernelArg("split", "bool, literal: split steps at the switching surfaces", _BOOLS),
    KernelArg("renorm_every", "int: every renorm_every steps the tangents are orthonormalised and the twin "
                              "put back at distance twin_d0, their log growth stored"),
    KernelArg("tangent_log", "(blocks, m) float64: log of each tangent's growth per renormalisation block"),
    KernelArg("twin_d0", "float: distance of the twin from u after each rescale (state units)"),
    KernelArg("twin_log", "(blocks,) float64: log(distance / twin_d0) of the twin per block"),
    KernelArg("sample_every", "int: every sample_every steps the state goes to samples"),
    KernelArg("samples", "(n_samples, DIM) float64: sampled states; writing stops when it is full"),
    KernelArg("record_every", "int: every record_every steps the state goes to record"),
    KernelArg("record", "(n_records, DIM) float64: recorded states; writing stops when it is full"),
    KernelArg("region_counts", "(2**N_SWITCH,) int64: steps ending in each sign pattern of the switching "
                               "functions (bit k set if g_k > 0), incremented"),
    KernelArg("extent_io", "(2, DIM) float64: running minimum (row 0) and maximum (row 1) of each coordinate"),
    KernelArg("bound", "float: a step ending with a coordinate beyond +-bound (or not finite) stops the run "
                       "with DIVERGED"),
)
KERNEL_RETURNS = "(status, steps done, samples written, records written, blocks written, extra pieces)"

NAMES = tuple(a.name for a in KERNEL_ARGS)
LITERALS = tuple(a for a in KERNEL_ARGS if a.literal)


def describe() -> str:
    """The arguments as text, one per line (the docstring of the generated dispatcher)."""
    width = max(len(n) for n in NAMES) + 2
    lines = [textwrap.fill(f"{a.name:<{width}}{a.doc}", 106, subsequent_indent=" " * width) for a in KERNEL_ARGS]
    returns = f"Returns {KERNEL_RETURNS}; status OK, DIVERGED or TANGENT_OVERFLOW (rk4.py)."
    return "\n".join(lines + [textwrap.fill(returns, 106)])
