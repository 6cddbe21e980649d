"""Scratch arrays for the RK4 kernel: on the stack when their shape is a compile-time constant.

A heap array made by ``np.empty`` lives behind a pointer that LLVM cannot prove private, so every stage
value goes through memory: the gear step costs about 40 ns with heap scratch and 18 ns with the same
arithmetic on stack arrays, which LLVM promotes to registers once the loops over their (constant) length are
unrolled. ``stack(n0)``, ``stack2(n0, n1)`` and ``stack3(n0, n1, n2)`` return a C-contiguous float64 array
of that shape (``stack_flags(n0)`` a bool vector) in the calling function's stack frame: no allocation, no
reference count, contents undefined until written.

Rules for the caller (the kernel source in rk4.py obeys them):
- every dimension must be a compile-time integer (a literal or a module-level constant);
- the array lives as long as the *compiled* function that made it: numba inlines ``inline="always"``
  functions into their caller, so make them only in a function that is not inlined, and never return them;
- pass them only to functions that get inlined (a call to a separate function makes their address escape
  and everything they hold goes back to memory); the rare paths copy to heap arrays first;
- keep them small: :data:`MAX_STACK_BYTES` bounds one array; for systems whose scratch would exceed it the
  binding binds the heap versions below (``heap``, ``heap2``, ...) to the same names instead.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

MAX_STACK_BYTES = 16 * 1024


def _literal_dims(dims):
    if not all(isinstance(n, types.IntegerLiteral) for n in dims):
        return None
    return [max(0, n.literal_value) for n in dims]


def _make_stack(context, builder, dtype, shape, count):
    itemsize = context.get_abi_sizeof(context.get_data_type(dtype))
    arrty = types.Array(dtype, len(shape), "C")
    data = cgutils.alloca_once(builder, context.get_data_type(dtype), size=count)
    strides, stride = [], itemsize
    for n in reversed(shape):
        strides.insert(0, stride)
        stride *= max(n, 1)
    intp = lambda v: context.get_constant(types.intp, v)  # noqa: E731
    ary = context.make_array(arrty)(context, builder)
    context.populate_array(
        ary,
        data=data,
        shape=cgutils.pack_array(builder, [intp(n) for n in shape]),
        strides=cgutils.pack_array(builder, [intp(s) for s in strides]),
        itemsize=intp(itemsize),
        meminfo=None,
    )
    return ary._getvalue()


def _intrinsic_for(dtype, ndim):
    def typer(typingctx, *dims):
        if len(dims) != ndim:
            return None
        shape = _literal_dims(dims)
        if shape is None:
            return None
        # elements allocated, counting a zero dimension as one (like the strides): a zero-length alloca is
        # legal but some LLVM versions mistreat it
        count = 1
        for n in shape:
            count *= max(n, 1)
        if count * 8 > MAX_STACK_BYTES:  # a programming error in the binding, which checks the sizes first
            raise ValueError(f"stack scratch of shape {tuple(shape)} exceeds {MAX_STACK_BYTES} bytes")

        def codegen(context, builder, sig, args):
            return _make_stack(context, builder, dtype, shape, count)

        return types.Array(dtype, ndim, "C")(*dims), codegen

    return typer


@intrinsic
def stack(typingctx, n0):
    """Float64 vector of literal length n0 on the stack (uninitialised)."""
    return _intrinsic_for(types.float64, 1)(typingctx, n0)


@intrinsic
def stack2(typingctx, n0, n1):
    """Float64 (n0, n1) array on the stack (uninitialised)."""
    return _intrinsic_for(types.float64, 2)(typingctx, n0, n1)


@intrinsic
def stack3(typingctx, n0, n1, n2):
    """Float64 (n0, n1, n2) array on the stack (uninitialised)."""
    return _intrinsic_for(types.float64, 3)(typingctx, n0, n1, n2)


@intrinsic
def stack_flags(typingctx, n0):
    """Bool vector of literal length n0 on the stack (uninitialised)."""
    return _intrinsic_for(types.boolean, 1)(typingctx, n0)


@intrinsic
def stack_counts(typingctx, n0):
    """Int64 vector of literal length n0 on the stack (uninitialised)."""
    return _intrinsic_for(types.int64, 1)(typingctx, n0)


@intrinsic
def stack_counts2(typingctx, n0, n1):
    """Int64 (n0, n1) array on the stack (uninitialised)."""
    return _intrinsic_for(types.int64, 2)(typingctx, n0, n1)


@njit(inline="always")
def heap(n0):
    return np.empty(n0)


@njit(inline="always")
def heap2(n0, n1):
    return np.empty((n0, n1))


@njit(inline="always")
def heap3(n0, n1, n2):
    return np.empty((n0, n1, n2))


@njit(inline="always")
def heap_flags(n0):
    return np.empty(n0, dtype=np.bool_)


@njit(inline="always")
def heap_counts(n0):
    return np.empty(n0, dtype=np.int64)


@njit(inline="always")
def heap_counts2(n0, n1):
    return np.empty((n0, n1), dtype=np.int64)
