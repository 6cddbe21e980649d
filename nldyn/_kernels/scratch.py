"""Scratch arrays for the RK4 kernel: on the stack when their shape is a compile-time constant.

A heap array made by ``np.empty`` lives behind a pointer that LLVM cannot prove private, so every stage
value goes through memory: the gear step costs about 40 ns with heap scratch and 18 ns with the same
arithmetic on stack arrays, which LLVM promotes to registers once the loops over their (constant) length are
unrolled. ``stack(n0)``, ``stack2(n0, n1)`` and ``stack3(n0, n1, n2)`` return a C-contiguous float64 array
of that shape (``stack_flags(n0)`` a bool vector) in the calling function's stack frame: no allocation, no
reference count, contents undefined until written.

The generic kernel (generic.py) cannot know the shapes when it compiles; ``dynamic(n0)``, ``dynamic2``,
``dynamic3`` and ``dynamic_flags`` make the same arrays with run-time dimensions (a dynamically sized ``alloca``).
They have no reference count either, which is what keeps its step loop free of atomic increments: heap arrays
there cost about 3x the step. Each call grows the frame of the function that made the array until it returns, so
they are made only at the top of a function, never in a loop; the generic kernel takes systems up to
:data:`MAX_DYNAMIC_DIM` this way (a larger one uses the generic kernel built with heap scratch).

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


MAX_DYNAMIC_DIM = 64
"""Largest state dimension whose generic kernel keeps its scratch on the stack: its largest array, the tangent
stages (4, dim, dim), then takes 128 KiB, and all of them about 200 KiB of the 8 MiB a thread has."""


def _make_dynamic(context, builder, dtype, dims):
    """An array of run-time shape ``dims`` (LLVM values) in a dynamically sized alloca, without a meminfo."""
    intp_t = context.get_value_type(types.intp)
    one = intp_t(1)
    sizes = [builder.select(builder.icmp_signed(">", d, one), d, one) for d in dims]
    count = one
    for n in sizes:
        count = builder.mul(count, n)
    data = builder.alloca(context.get_data_type(dtype), size=count)
    itemsize = context.get_abi_sizeof(context.get_data_type(dtype))
    strides, stride = [], intp_t(itemsize)
    for n in reversed(sizes):
        strides.insert(0, stride)
        stride = builder.mul(stride, n)
    arrty = types.Array(dtype, len(dims), "C")
    ary = context.make_array(arrty)(context, builder)
    context.populate_array(ary, data=data, shape=cgutils.pack_array(builder, list(dims)),
                           strides=cgutils.pack_array(builder, strides), itemsize=intp_t(itemsize), meminfo=None)
    return ary._getvalue()


def _dynamic_for(dtype, ndim):
    def typer(typingctx, *dims):
        if len(dims) != ndim or not all(isinstance(n, types.Integer) for n in dims):
            return None

        def codegen(context, builder, sig, args):
            cast = [context.cast(builder, v, t, types.intp) for v, t in zip(args, sig.args)]
            return _make_dynamic(context, builder, dtype, cast)

        return types.Array(dtype, ndim, "C")(*dims), codegen

    return typer


@intrinsic
def dynamic(typingctx, n0):
    """Float64 vector of run-time length n0 on the stack (uninitialised)."""
    return _dynamic_for(types.float64, 1)(typingctx, n0)


@intrinsic
def dynamic2(typingctx, n0, n1):
    """Float64 (n0, n1) array of run-time shape on the stack (uninitialised)."""
    return _dynamic_for(types.float64, 2)(typingctx, n0, n1)


@intrinsic
def dynamic3(typingctx, n0, n1, n2):
    """Float64 (n0, n1, n2) array of run-time shape on the stack (uninitialised)."""
    return _dynamic_for(types.float64, 3)(typingctx, n0, n1, n2)


@intrinsic
def dynamic_flags(typingctx, n0):
    """Bool vector of run-time length n0 on the stack (uninitialised)."""
    return _dynamic_for(types.boolean, 1)(typingctx, n0)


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
