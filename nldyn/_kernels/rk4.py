"""Fixed-step classical RK4 kernels, generic over a system's numba functions.

This file is a kernel *source*: :mod:`nldyn._kernels.binding` and :mod:`nldyn._kernels.generic` compile it in a
generated module that first binds the names used here. Every function that calls a system function or needs a
size takes ``fns`` first: the *generic* module (compiled once per machine, for every system) reads the system's
function addresses and sizes from it at run time, the *specialised* module of one system (its functions
inlined, its sizes compile-time constants) ignores it. The names each module binds:

    _rhs(fns, t, u, p, e, du)      du = f(t, u)        (e: excitation vector, ignored by systems without one)
    _jac(fns, t, u, p, e, J)       J = df/du           (the system's jac, else central differences of _rhs)
    _excite(fns, t, p, e)          e = time-only part  (no-op for systems without one)
    _switch(fns, u, p, g) -> bool  g = switching functions; False for systems without switches
    DISCRETE                       True in the module of discrete maps (generic.py): a step applies the map
                                   u[n+1] = _rhs(t = n, u) and its Jacobian instead of an RK4 step
    dim(fns), n_switch(fns)        state dimension and number of switching functions
    exc_size(fns), switch_size(fns)
                                   lengths of the excitation and switch buffers (at least 1)
    vector, matrix, array3, flags  scratch arrays: on the stack with constant shapes in a specialised module
                                   (scratch.py), on the heap in the generic one and for systems too large
                                   for the stack
    FD_STEP                        the central-difference step (header.py), also used for switch gradients

Performance rules learned the hard way (see docs/performance.md):
- no function is passed as an argument: numba turns a function-valued argument into a run-time address
  unless LLVM happens to inline the callee, and such code cannot be cached on disk;
- no array view (``a[i]``) is made in the step: each view is a reference-counted struct, which cost
  more than the arithmetic of a step. Stages have their own arrays; table rows are copied;
- scratch arrays of the step live on the stack with constant shapes, so LLVM keeps the stage values in
  registers (45 -> 20 ns per gear step); they are never handed to a function that is not inlined;
- code for a feature that is off must not be compiled at all (LLVM optimises the whole loop worse
  around it): the number of tangent vectors ``m``, the excitation mode, the twin trajectory and step
  splitting are compile-time literals (one entry per combination, see binding.py) and HAS_EXCITATION a
  constant, so a plain run carries no tangent, twin, split or table code.

Conventions: time of step ``i`` is ``t0 + i*h`` (never accumulated); no array is allocated inside the
step loop; fastmath is off. Status codes of :func:`integrate`: OK, DIVERGED, TANGENT_OVERFLOW. Both modules
perform the same operations in the same order, so the generic and the specialised kernel give the same bits
(tests/test_tiers.py).

Sizes: this file is longer than the 400 lines the project aims for because it is one kernel source,
pasted whole into every generated module; splitting it would make the binding assemble the kernel from
several files that share its generated globals. :func:`integrate` is longer than 60 lines because it is
the one hot loop: its counters and running state are scalar locals, which helpers (inlined, since no stack
array may be passed to a call) could only update by returning tuples of them; the loop reads better whole.
"""

import math

import numpy as np
from numba import njit

OK, DIVERGED, TANGENT_OVERFLOW = 0, 1, 2
# Step splitting at switching surfaces (docs/numerics.md): pieces per step at most, regula-falsi
# iterations at most, and the tolerance on the crossing fraction of the step.
MAX_PIECES = 4
ROOT_ITERATIONS = 60
ROOT_TOL = 1e-14
# A stage state of a split piece that lies across a surface (by the RK4 error of the piece) is moved onto the
# piece's side before its Jacobian is taken: at most SIDE_ITERATIONS projections along the gradient of the
# switching function, to SIDE_OFFSET times max(1, |u|) past the surface.
SIDE_ITERATIONS = 4
SIDE_OFFSET = 1e-12


@njit(inline="always")
def excitation_at(fns, tabulated, table, row, t, p, ebuf):
    """Fill ``ebuf`` with the excitation at time t: a copy of ``table[row]`` if ``tabulated`` (a
    compile-time literal), else evaluated directly."""
    if tabulated:
        for j in range(ebuf.shape[0]):
            ebuf[j] = table[row, j]
    else:
        _excite(fns, t, p, ebuf)


@njit
def jacobian_on_side(fns, t, x, p, e, J, side, g, xp):
    """J = df/du at x as seen from the side of every surface recorded in ``side`` (g_k > 0 or not): at x itself
    if x is on those sides, else at x moved just onto them (along the central-difference gradient of each
    violated g_k). A piece of a split step ends on a surface only to within the RK4 error, so a stage state
    there may lie on either side; a Jacobian that jumps across the surface (a dead zone's f' in {0, 1}) must be
    the one of the piece's region. ``g``, ``xp``: scratch (switch buffer, dim)."""
    d = dim(fns)
    for i in range(d):
        xp[i] = x[i]
    scale = 1.0
    for i in range(d):
        scale = max(scale, abs(x[i]))
    for _ in range(SIDE_ITERATIONS):
        _switch(fns, xp, p, g)
        worst = -1
        for k in range(n_switch(fns)):
            if (g[k] > 0.0) != side[k]:
                worst = k
        if worst < 0:
            break
        gk = g[worst]
        norm2 = 0.0
        grad = vector(dim(fns))
        for j in range(d):
            step = FD_STEP * max(1.0, abs(xp[j]))
            keep = xp[j]
            xp[j] = keep + step
            hi = xp[j]
            _switch(fns, xp, p, g)
            up = g[worst]
            xp[j] = keep - step
            lo = xp[j]
            _switch(fns, xp, p, g)
            grad[j] = (up - g[worst]) / (hi - lo)
            xp[j] = keep
            norm2 += grad[j] * grad[j]
        if norm2 == 0.0:
            break
        target = SIDE_OFFSET * scale * math.sqrt(norm2)
        if not side[worst]:
            target = -target
        alpha = (target - gk) / norm2
        for j in range(d):
            xp[j] += alpha * grad[j]
    _jac(fns, t, xp, p, e, J)


@njit(inline="always")
def stage(fns, t, x, X, m, p, e, dx, dX, s, J, sided, side, gs, xp):
    """Stage s of RK4: dx = f(t, x); dX[s, a] = J(t, x) @ X[a] for the m tangent vectors. Inside a split
    piece (``sided``, a constant: True only there) J is taken on the piece's side of every surface, ``side``
    (:func:`jacobian_on_side`); elsewhere the call is not compiled in."""
    _rhs(fns, t, x, p, e, dx)
    if m > 0:
        if sided:
            jacobian_on_side(fns, t, x, p, e, J, side, gs, xp)
        else:
            _jac(fns, t, x, p, e, J)
        d = x.shape[0]
        for a in range(m):
            for i in range(d):
                acc = 0.0
                for j in range(d):
                    acc += J[i, j] * X[a, j]
                dX[s, a, i] = acc


@njit(inline="always")
def rk4(fns, t, h, tabulated, r0, r1, r2, table, u, Y, m, p, out_u, out_Y, k1, k2, k3, k4, kY, us, Ys, J, e,
        sided, side, gs, xp):
    """One classical RK4 step of length h from (t, u, Y) into (out_u, out_Y).

    ``tabulated`` (literal): take the excitation from table rows r0, r1, r2 (at t, t + h/2, t + h).
    ``sided`` (constant), ``side``: inside a split piece, the piece's side of every surface (:func:`stage`).
    Scratch: k1..k4, us and xp (d,), kY (4, m, d), Ys (m, d), J (d, d), e (n_exc,), gs (switch buffer).
    k1 holds f(t, u) after.
    """
    d = u.shape[0]
    half = 0.5 * h
    excitation_at(fns, tabulated, table, r0, t, p, e)
    stage(fns, t, u, Y, m, p, e, k1, kY, 0, J, sided, side, gs, xp)
    for i in range(d):
        us[i] = u[i] + half * k1[i]
    for a in range(m):
        for i in range(d):
            Ys[a, i] = Y[a, i] + half * kY[0, a, i]
    excitation_at(fns, tabulated, table, r1, t + half, p, e)
    stage(fns, t + half, us, Ys, m, p, e, k2, kY, 1, J, sided, side, gs, xp)
    for i in range(d):
        us[i] = u[i] + half * k2[i]
    for a in range(m):
        for i in range(d):
            Ys[a, i] = Y[a, i] + half * kY[1, a, i]
    stage(fns, t + half, us, Ys, m, p, e, k3, kY, 2, J, sided, side, gs, xp)
    for i in range(d):
        us[i] = u[i] + h * k3[i]
    for a in range(m):
        for i in range(d):
            Ys[a, i] = Y[a, i] + h * kY[2, a, i]
    excitation_at(fns, tabulated, table, r2, t + h, p, e)
    stage(fns, t + h, us, Ys, m, p, e, k4, kY, 3, J, sided, side, gs, xp)
    sixth = h / 6.0
    for i in range(d):
        out_u[i] = u[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    for a in range(m):
        for i in range(d):
            out_Y[a, i] = Y[a, i] + sixth * (kY[0, a, i] + 2.0 * kY[1, a, i] + 2.0 * kY[2, a, i] + kY[3, a, i])


@njit(inline="always")
def hermite(theta, length, ua, fa, ub, fb, out):
    """Cubic Hermite interpolant at fraction theta of a piece of the given length, into ``out``.

    Has no system dependency, so it is also used from Python (event sections)."""
    t2 = theta * theta
    t3 = t2 * theta
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = t3 - 2.0 * t2 + theta
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = t3 - t2
    for i in range(ua.shape[0]):
        out[i] = h00 * ua[i] + h10 * length * fa[i] + h01 * ub[i] + h11 * length * fb[i]


@njit(inline="always")
def _crossing(fns, k, p, length, ua, fa, ub, fb, uh, g):
    """Fraction in (0, 1] where g_k of the Hermite interpolant changes sign (Illinois regula falsi);
    0 if g_k does not change sign between the ends."""
    lo, hi = 0.0, 1.0
    _switch(fns, ua, p, g)
    glo = g[k]
    _switch(fns, ub, p, g)
    ghi = g[k]
    if glo == 0.0 or (glo > 0.0) == (ghi > 0.0):
        return 0.0
    side = 0
    for _ in range(ROOT_ITERATIONS):
        theta = (lo * ghi - hi * glo) / (ghi - glo)
        if not (lo < theta < hi):
            theta = 0.5 * (lo + hi)
        hermite(theta, length, ua, fa, ub, fb, uh)
        _switch(fns, uh, p, g)
        gm = g[k]
        if gm == 0.0:  # on the surface to the last bit; regula falsi would stall and bisect from here
            return theta
        if (gm > 0.0) == (ghi > 0.0):
            hi, ghi = theta, gm
            if side == 1:
                glo *= 0.5
            side = 1
        else:
            lo, glo = theta, gm
            if side == -1:
                ghi *= 0.5
            side = -1
        if hi - lo < ROOT_TOL:
            break
    return hi


@njit(inline="always")
def crossed(g, side):
    """True if any switching function g_k has left the side recorded in ``side[k]`` (g_k > 0)."""
    for k in range(side.shape[0]):
        if (g[k] > 0.0) != side[k]:
            return True
    return False


@njit
def split_step(fns, t, h, table, u, Y, m, p, out_u, out_Y, g, side, f_u):
    """Redo the step t -> t + h from (u, Y) in pieces that end on the switching surfaces.

    Called when the full trial step already in (out_u, out_Y), with f_u = f(t, u), crossed a surface;
    ``side`` holds the side of each surface at u and is updated; ``g`` holds the switching functions at
    out_u on return. The crossing is located on the cubic Hermite interpolant of the trial, a piece is
    integrated up to it, and the rest of the step is tried again from there (at most MAX_PIECES pieces).
    The pieces evaluate the excitation directly (their stage times are not on the table's grid), and the
    tangent vectors' Jacobian on the piece's side of each surface (:func:`jacobian_on_side`). Its arguments
    are heap arrays (see :func:`split_on_heap`); its own scratch is on its stack. Returns the number of
    pieces added.
    """
    d, ns = dim(fns), switch_size(fns)
    cu, fa, fb, uh = vector(d), vector(d), vector(d), vector(d)  # piece start, f there, f at end
    k1, k2, k3, k4, us, xp = vector(d), vector(d), vector(d), vector(d), vector(d), vector(d)
    kY, Ys, sY = array3(4, m, d), matrix(m, d), matrix(m, d)
    J, e, gs, gj = matrix(d, d), vector(exc_size(fns)), vector(ns), vector(ns)
    piece_side = flags(ns)
    copy_vector(cu, u)
    copy_vector(k1, f_u)
    copy_rows(sY, Y, m)
    done = 0.0  # fraction of h already integrated
    pieces = 0
    while pieces < MAX_PIECES and crossed(g, side):
        length = (1.0 - done) * h
        copy_vector(fa, k1)
        _excite(fns, t + h, p, e)
        _rhs(fns, t + h, out_u, p, e, fb)
        theta = 1.0
        first = -1
        for k in range(n_switch(fns)):
            if (g[k] > 0.0) != side[k]:
                th = _crossing(fns, k, p, length, cu, fa, out_u, fb, uh, gs)
                if th < theta:
                    theta, first = th, k
        if first < 0 or theta * length <= ROOT_TOL * h or theta >= 1.0:
            break
        copy_vector(piece_side, side)
        rk4(fns, t + done * h, theta * length, False, -1, -1, -1, table, cu, sY, m, p, out_u, out_Y,
            k1, k2, k3, k4, kY, us, Ys, J, e, True, piece_side, gj, xp)
        copy_vector(cu, out_u)
        copy_rows(sY, out_Y, m)
        side[first] = not side[first]
        done = done + theta * (1.0 - done)
        pieces += 1
        copy_vector(piece_side, side)
        rk4(fns, t + done * h, (1.0 - done) * h, False, -1, -1, -1, table, cu, sY, m, p, out_u, out_Y,
            k1, k2, k3, k4, kY, us, Ys, J, e, True, piece_side, gj, xp)
        _switch(fns, out_u, p, g)
    return pieces


@njit(inline="always")
def copy_vector(dst, src):
    """dst[:] = src (1-D, same length), without views."""
    for j in range(src.shape[0]):
        dst[j] = src[j]


@njit(inline="always")
def copy_rows(dst, src, m):
    """dst[:m] = src[:m] (2-D, rows of the same length), without views."""
    for a in range(m):
        for j in range(src.shape[1]):
            dst[a, j] = src[a, j]


@njit
def heap_scratch(fns, m):
    """The heap arrays of :func:`split_on_heap`: u, Y, out_u, out_Y, g, side, f_u. Made on the split path
    itself, at each split (seven small allocations against a split's 3 us): made once before the step loop
    and held across it, these reference-counted arrays made every step of the split-enabled loop cost about
    40 ns more on the gear, whether or not it split (benchmarks/bench_split.py, docs/performance.md)."""
    d, ns = dim(fns), switch_size(fns)
    return (np.empty(d), np.empty((max(m, 1), d)), np.empty(d), np.empty((max(m, 1), d)),
            np.empty(ns), np.empty(ns, dtype=np.bool_), np.empty(d))


@njit(inline="always")
def split_on_heap(fns, t, h, table, u, Y, m, p, out_u, out_Y, g, side, f_u):
    """:func:`split_step` on heap copies of the (stack) arrays it reads and writes: a stack array passed to a
    function that is not inlined would escape, and LLVM would keep all of it in memory (see scratch.py)."""
    hu, hY, hout, houtY, hg, hside, hf = heap_scratch(fns, m)
    copy_vector(hu, u)
    copy_rows(hY, Y, m)
    copy_vector(hout, out_u)
    copy_rows(houtY, out_Y, m)
    copy_vector(hg, g)
    copy_vector(hside, side)
    copy_vector(hf, f_u)
    pieces = split_step(fns, t, h, table, hu, hY, m, p, hout, houtY, hg, hside, hf)
    copy_vector(out_u, hout)
    copy_rows(out_Y, houtY, m)
    copy_vector(g, hg)
    copy_vector(side, hside)
    return pieces


@njit(inline="always")
def twin_step(fns, t, h, tabulated, r0, r1, r2, table, tw, p, split, has_switch, out, g, side,
              k1, k2, k3, k4, kY, us, Ys, J, e, no_Y, no_side, xp):
    """One (split) step of the twin trajectory ``tw``, in place, for the two-trajectory exponent."""
    rk4(fns, t, h, tabulated, r0, r1, r2, table, tw, no_Y, 0, p, out, no_Y, k1, k2, k3, k4, kY, us, Ys, J, e,
        False, no_side, g, xp)
    if has_switch:
        _switch(fns, out, p, g)
        if split:
            if crossed(g, side):
                split_on_heap(fns, t, h, table, tw, no_Y, 0, p, out, no_Y, g, side, k1)
        for k in range(side.shape[0]):
            side[k] = g[k] > 0.0
    copy_vector(tw, out)


@njit(inline="always")
def twin_sides(fns, tw, p, g, side):
    """side[k] = g_k(tw) > 0 for the twin trajectory at ``tw`` (nothing for a system without switches)."""
    if _switch(fns, tw, p, g):
        for k in range(n_switch(fns)):
            side[k] = g[k] > 0.0


@njit(inline="always")
def renormalise(Y, m, logs, row):
    """Modified Gram-Schmidt on the first m rows of Y; logs[row, a] = log of the a-th R diagonal."""
    d = Y.shape[1]
    for a in range(m):
        for b in range(a):
            dot = 0.0
            for i in range(d):
                dot += Y[a, i] * Y[b, i]
            for i in range(d):
                Y[a, i] -= dot * Y[b, i]
        norm = 0.0
        for i in range(d):
            norm += Y[a, i] * Y[a, i]
        norm = math.sqrt(norm)
        if norm > 0.0:
            logs[row, a] = math.log(norm)
            for i in range(d):
                Y[a, i] /= norm
        else:  # underflow to 0 over one block: not finite growth, reported as a tangent overflow (no 1/0 raised)
            logs[row, a] = -np.inf


@njit(inline="always")
def rescale_twin(tw, u, d0):
    """Put the twin back at distance d0 from u along the current separation; return log(dist / d0).

    If the separation has vanished to the last bit, the twin restarts along the first axis and -inf is
    returned (the exponent estimate then reports the floor)."""
    dist = 0.0
    for j in range(u.shape[0]):
        dist += (tw[j] - u[j]) ** 2
    dist = math.sqrt(dist)
    if dist > 0.0:
        for j in range(u.shape[0]):
            tw[j] = u[j] + (d0 / dist) * (tw[j] - u[j])
        return math.log(dist / d0)
    tw[0] = u[0] + d0
    for j in range(1, u.shape[0]):
        tw[j] = u[j]
    return -np.inf


@njit(inline="always")
def tangent_map(J, Y, m, out_Y):
    """out_Y[a] = J Y[a] for the first m rows: the tangent vectors through one step of a discrete map."""
    d = J.shape[0]
    for a in range(m):
        for r in range(d):
            acc = 0.0
            for c in range(d):
                acc += J[r, c] * Y[a, c]
            out_Y[a, r] = acc


@njit(inline="always")
def _finite_within(u, bound):
    for i in range(u.shape[0]):
        if not (abs(u[i]) <= bound):
            return False
    return True


@njit(inline="always")
def _finite_logs(logs, row, m):
    for a in range(m):
        if not math.isfinite(logs[row, a]):
            return False
    return True


@njit(inline="always")
def table_rows(row, steps_per_table):
    """The excitation table rows of a step that starts ``row`` steps into the table (at t, t + h/2, t + h) and
    the row of the next step (a counter instead of a modulo: a 64-bit division costs more than a stage)."""
    r0 = 2 * row
    row += 1
    if row == steps_per_table:
        row = 0
    return r0, r0 + 1, 2 * row, row


@njit(inline="always")
def _until(i, every):
    """Steps from global step i to the next multiple of ``every`` (1 .. every)."""
    return every - i % every


@njit
def integrate(
    fns, u_io, Y_io, m, twin, twinned, p, t0, h, i0, n_steps, tabulated, table, steps_per_table, split,
    renorm_every, tangent_log, twin_d0, twin_log,
    sample_every, samples, record_every, record, region_counts, extent_io, bound,
):
    """Advance ``u_io`` (and tangents ``Y_io``, twin trajectory ``twin``) by ``n_steps`` steps from step ``i0``.

    The arguments (shapes, units, which are compile-time literals) and the returned tuple are described
    once, by KERNEL_ARGS (in this order) and KERNEL_RETURNS in nldyn/_kernels/signature.py; the binding
    refuses a source whose parameters differ. Arrays are updated in place.
    """
    # Working copies and scratch on the stack (scratch.py): the step then runs in registers.
    d, ns = dim(fns), switch_size(fns)
    u, new_u, tw, tw_new = vector(d), vector(d), vector(d), vector(d)
    k1, k2, k3, k4, us = vector(d), vector(d), vector(d), vector(d), vector(d)
    Y, new_Y, Ys, no_Y = matrix(m, d), matrix(m, d), matrix(m, d), matrix(0, d)
    kY = array3(4, m, d)
    J = matrix(d, d)
    e = vector(exc_size(fns))
    g, g_tw = vector(ns), vector(ns)
    side, side_tw, no_side = flags(ns), flags(ns), flags(0)
    xp = vector(d)
    extent = matrix(2, d)
    copy_vector(u, u_io)
    copy_rows(Y, Y_io, m)
    copy_rows(extent, extent_io, 2)
    has_switch = _switch(fns, u, p, g)
    for k in range(n_switch(fns)):
        side[k] = g[k] > 0.0
    if twinned:
        for j in range(d):
            tw[j] = twin[0, j]
        twin_sides(fns, tw, p, g_tw, side_tw)
    status = OK
    done = n_steps
    n_s = 0
    nr = 0
    nb = 0
    extra = 0
    # Counters instead of integer modulo in the loop (a 64-bit division costs more than a stage).
    row = i0 % steps_per_table if tabulated else 0
    to_sample = _until(i0, sample_every)
    to_record = _until(i0, record_every)
    to_renorm = _until(i0, renorm_every)
    r0, r1, r2 = -1, -1, -1
    for n in range(n_steps):
        i = i0 + n
        t = t0 + i * h
        if DISCRETE:  # a map: the step is the map itself (no excitation, no switching surfaces)
            _rhs(fns, t, u, p, e, new_u)
            if m > 0:
                _jac(fns, t, u, p, e, J)
                tangent_map(J, Y, m, new_Y)
            if twinned:
                _rhs(fns, t, tw, p, e, tw_new)
                copy_vector(tw, tw_new)
        else:
            if tabulated:
                r0, r1, r2, row = table_rows(row, steps_per_table)
            rk4(fns, t, h, tabulated, r0, r1, r2, table, u, Y, m, p, new_u, new_Y, k1, k2, k3, k4, kY, us, Ys, J,
                e, False, no_side, g, xp)
            if has_switch:
                _switch(fns, new_u, p, g)
                if split:  # not "split and ...": numba prunes a branch on a literal only when it stands alone
                    if crossed(g, side):
                        extra += split_on_heap(fns, t, h, table, u, Y, m, p, new_u, new_Y, g, side, k1)
                code = 0
                for k in range(n_switch(fns)):
                    side[k] = g[k] > 0.0
                    if side[k]:
                        code += 1 << k
                region_counts[code] += 1
            if twinned:
                twin_step(fns, t, h, tabulated, r0, r1, r2, table, tw, p, split, has_switch, tw_new, g_tw, side_tw,
                          k1, k2, k3, k4, kY, us, Ys, J, e, no_Y, no_side, xp)
        for j in range(d):
            u[j] = new_u[j]
            if u[j] < extent[0, j]:
                extent[0, j] = u[j]
            if u[j] > extent[1, j]:
                extent[1, j] = u[j]
        copy_rows(Y, new_Y, m)
        if not _finite_within(u, bound):
            status, done = DIVERGED, n + 1
            break
        to_renorm -= 1
        if to_renorm == 0 and (m > 0 or twinned):
            to_renorm = renorm_every
            if m > 0:
                renormalise(Y, m, tangent_log, nb)
                if not _finite_logs(tangent_log, nb, m):
                    status, done = TANGENT_OVERFLOW, n + 1
                    break
            if twinned:
                twin_log[nb] = rescale_twin(tw, u, twin_d0)
                if has_switch:  # the twin moved: its sides are those of its new place, whatever the call boundaries
                    twin_sides(fns, tw, p, g_tw, side_tw)
            nb += 1
        to_sample -= 1
        if to_sample == 0 and n_s < samples.shape[0]:
            to_sample = sample_every
            for j in range(d):
                samples[n_s, j] = u[j]
            n_s += 1
        to_record -= 1
        if to_record == 0 and nr < record.shape[0]:
            to_record = record_every
            for j in range(d):
                record[nr, j] = u[j]
            nr += 1
    copy_vector(u_io, u)
    copy_rows(Y_io, Y, m)
    copy_rows(extent_io, extent, 2)
    if twinned:
        for j in range(d):
            twin[0, j] = tw[j]
    return status, done, n_s, nr, nb, extra


@njit
def tabulate(fns, p, t0, h, table):
    """Fill table[j] with the excitation at t0 + j*h/2, j = 0 .. rows-1 (the RK4 stage times)."""
    half = 0.5 * h
    for j in range(table.shape[0]):
        _excite(fns, t0 + j * half, p, table[j])


@njit
def evaluate(fns, t, u, p, ebuf, du):
    """du = f(t, u) with the excitation evaluated directly into ebuf, for use from Python."""
    _excite(fns, t, p, ebuf)
    _rhs(fns, t, u, p, ebuf, du)


@njit
def jacobian(fns, t, u, p, ebuf, J):
    """J = df/du at (t, u) as the tangent vectors see it, with the excitation evaluated directly into ebuf."""
    _excite(fns, t, p, ebuf)
    _jac(fns, t, u, p, ebuf, J)
