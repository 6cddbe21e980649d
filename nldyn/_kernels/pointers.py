"""Calls through function addresses: how the generic kernel reaches a system's functions at run time.

The generic kernel (generic.py) is compiled once per machine and nldyn version, for every system. It cannot
inline a system's functions; it calls them through the addresses of small C-callable wrappers (``numba.cfunc``,
wrappers.py) that each system compiles in about a second. ``fns``, the first argument of every kernel function
(rk4.py), carries those addresses and the system's sizes, in the order of :data:`FNS_FIELDS`:

    rhs      address of  void(double t, double *u, double *p, int64 n_p, double *e, double *du)
    jac      address of  void(double t, double *u, double *p, int64 n_p, double *e, double *J)
             (the system's jac, or central differences of its rhs: never 0)
    excite   address of  void(double t, double *p, int64 n_p, double *e)         (0: no excitation)
    switch   address of  void(double *u, double *p, int64 n_p, double *g)        (0: no switching functions)
    dim, n_switch, n_exc the state dimension, the number of switching functions, the excitation size

``u``, ``du``, ``e``, ``g`` point at C-contiguous vectors, ``J`` at a C-contiguous (dim, dim) matrix, ``p`` at the
``n_p`` parameters. A specialised module ignores ``fns`` (NO_FNS there): its functions are inlined.

The intrinsics below pass the data pointers of numba arrays to such an address. They hold no object and no
address at compile time, so the generic kernel caches on disk like any numba function.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

FNS_FIELDS = ("rhs", "jac", "excite", "switch", "dim", "n_switch", "n_exc")
FNS_TYPE = types.UniTuple(types.int64, len(FNS_FIELDS))
"""The numba type of ``fns``: one int64 per field of FNS_FIELDS."""
NO_FNS = (0,) * len(FNS_FIELDS)
"""``fns`` of a specialised kernel, which reads nothing from it."""

_F64P = types.CPointer(types.float64)
RHS_SIGNATURE = types.void(types.float64, _F64P, _F64P, types.int64, _F64P, _F64P)
JAC_SIGNATURE = RHS_SIGNATURE
EXCITE_SIGNATURE = types.void(types.float64, _F64P, types.int64, _F64P)
SWITCH_SIGNATURE = types.void(_F64P, _F64P, types.int64, _F64P)


def _data(context, builder, aryty, value):
    return context.make_array(aryty)(context, builder, value).data


def _length(context, builder, aryty, value):
    return builder.extract_value(context.make_array(aryty)(context, builder, value).shape, 0)


def _call(builder, address, arguments):
    """Call the function at ``address`` (an int64) with LLVM values ``arguments``; it returns nothing."""
    fnty = ir.FunctionType(ir.VoidType(), [a.type for a in arguments])
    builder.call(builder.inttoptr(address, fnty.as_pointer()), arguments)


@intrinsic
def call_rhs(typingctx, address, t, u, p, e, du):
    """rhs at ``address``: du = f(t, u) with parameters p and excitation e (arrays, C-contiguous)."""
    sig = types.void(address, t, u, p, e, du)

    def codegen(context, builder, sig, args):
        a, tt, uu, pp, ee, dd = args
        aty = sig.args
        _call(builder, a, [tt, _data(context, builder, aty[2], uu), _data(context, builder, aty[3], pp),
                           _length(context, builder, aty[3], pp), _data(context, builder, aty[4], ee),
                           _data(context, builder, aty[5], dd)])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_jac(typingctx, address, t, u, p, e, J):
    """jac at ``address``: J = df/du at (t, u)."""
    sig = types.void(address, t, u, p, e, J)

    def codegen(context, builder, sig, args):
        a, tt, uu, pp, ee, jj = args
        aty = sig.args
        _call(builder, a, [tt, _data(context, builder, aty[2], uu), _data(context, builder, aty[3], pp),
                           _length(context, builder, aty[3], pp), _data(context, builder, aty[4], ee),
                           _data(context, builder, aty[5], jj)])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_excite(typingctx, address, t, p, e):
    """excitation at ``address``: e = the time-only part at t."""
    sig = types.void(address, t, p, e)

    def codegen(context, builder, sig, args):
        a, tt, pp, ee = args
        aty = sig.args
        _call(builder, a, [tt, _data(context, builder, aty[2], pp), _length(context, builder, aty[2], pp),
                           _data(context, builder, aty[3], ee)])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_switch(typingctx, address, u, p, g):
    """switching functions at ``address``: g = g(u)."""
    sig = types.void(address, u, p, g)

    def codegen(context, builder, sig, args):
        a, uu, pp, gg = args
        aty = sig.args
        _call(builder, a, [_data(context, builder, aty[1], uu), _data(context, builder, aty[2], pp),
                           _length(context, builder, aty[2], pp), _data(context, builder, aty[3], gg)])
        return context.get_dummy_value()

    return sig, codegen
