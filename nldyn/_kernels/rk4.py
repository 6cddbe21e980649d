"""Fixed-step classical RK4 kernels, generic over a system's numba functions.

This file is a kernel *source*: :mod:`nldyn._kernels.binding` compiles it once per system, in a generated
module that first binds the system's functions to the four adapter globals used here:

    _rhs(t, u, p, e, du)      du = f(t, u)        (e: excitation vector, ignored by systems without one)
    _jac(t, u, p, e, J)       J = df/du           (no-op for systems without a Jacobian)
    _excite(t, p, e)          e = time-only part  (no-op for systems without one)
    _switch(u, p, g) -> bool  g = switching functions; False for systems without switches

No function is ever passed as an argument: numba turns a function-valued argument into a run-time
address unless LLVM happens to inline the callee, and such code cannot be cached on disk.

Conventions: time of step ``i`` is ``t0 + i*h`` (never accumulated); no array is allocated inside the
step loop; fastmath is off.
Status codes returned by :func:`integrate`: 0 finished, 1 the state left the bound or became non-finite,
2 a tangent vector became non-finite.
"""

import math

import numpy as np
from numba import njit

OK, DIVERGED, TANGENT_OVERFLOW = 0, 1, 2
# Limits of the step-splitting search (see docs/numerics.md): pieces per step, regula-falsi iterations and
# the relative tolerance on the crossing fraction.
MAX_PIECES = 4
ROOT_ITERATIONS = 60
ROOT_TOL = 1e-14


@njit
def excitation_at(table, row, t, p, ebuf):
    """The excitation vector at time t: ``table[row]`` if ``row >= 0``, else evaluated into ``ebuf``."""
    if row >= 0:
        return table[row]
    _excite(t, p, ebuf)
    return ebuf


@njit
def derivatives(t, u, p, e, du, Y, m, J, dY):
    """du = f(t, u); for the first m rows of Y, dY = J(t, u) @ Y[a]."""
    _rhs(t, u, p, e, du)
    if m > 0:
        _jac(t, u, p, e, J)
        d = u.shape[0]
        for a in range(m):
            for i in range(d):
                s = 0.0
                for j in range(d):
                    s += J[i, j] * Y[a, j]
                dY[a, i] = s


@njit
def rk4(t, h, r0, r1, r2, table, u, Y, m, p, ws, out_u, out_Y):
    """One classical RK4 step of length h from (t, u, Y) into (out_u, out_Y).

    ``r0, r1, r2`` are the table rows for t, t + h/2, t + h (-1: evaluate the excitation directly).
    ``ws`` is the workspace tuple from :func:`workspace`; ``ws[0][0]`` holds f(t, u) afterwards.
    """
    k, kY, us, Ys, J, ebuf = ws[0], ws[1], ws[2], ws[3], ws[4], ws[5]
    d = u.shape[0]
    half = 0.5 * h
    for s in range(4):
        c = 0.0 if s == 0 else (half if s < 3 else h)
        row = r0 if s == 0 else (r1 if s < 3 else r2)
        for i in range(d):
            us[i] = u[i] if s == 0 else u[i] + c * k[s - 1, i]
        for a in range(m):
            for i in range(d):
                Ys[a, i] = Y[a, i] if s == 0 else Y[a, i] + c * kY[s - 1, a, i]
        if s != 2:  # stages 2 and 3 share the time t + h/2
            e = excitation_at(table, row, t + c, p, ebuf)
        derivatives(t + c, us, p, e, k[s], Ys, m, J, kY[s])
    sixth = h / 6.0
    for i in range(d):
        out_u[i] = u[i] + sixth * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
    for a in range(m):
        for i in range(d):
            out_Y[a, i] = Y[a, i] + sixth * (kY[0, a, i] + 2.0 * kY[1, a, i] + 2.0 * kY[2, a, i] + kY[3, a, i])


@njit
def workspace(d, m, n_exc, n_switch):
    """Scratch arrays for :func:`rk4` and :func:`step` (allocated once per kernel call)."""
    rk = (
        np.empty((4, d)),
        np.empty((4, max(m, 1), d)),
        np.empty(d),
        np.empty((max(m, 1), d)),
        np.empty((d, d)),
        np.empty(max(n_exc, 1)),
    )
    split = (
        np.empty(d),  # piece start state
        np.empty((max(m, 1), d)),  # piece start tangents
        np.empty(d),  # f at the piece start
        np.empty(d),  # f at the trial end
        np.empty(d),  # interpolated state
        np.empty(max(n_switch, 1)),  # g at a probe point
        np.zeros(max(n_switch, 1), dtype=np.bool_),  # side of each surface: g > 0
    )
    return rk, split


@njit
def _hermite(theta, length, ua, fa, ub, fb, out):
    """Cubic Hermite interpolant at fraction theta of a piece of the given length."""
    t2 = theta * theta
    t3 = t2 * theta
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = t3 - 2.0 * t2 + theta
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = t3 - t2
    for i in range(ua.shape[0]):
        out[i] = h00 * ua[i] + h10 * length * fa[i] + h01 * ub[i] + h11 * length * fb[i]


@njit
def _crossing(k, p, length, ua, fa, ub, fb, uh, g):
    """Fraction in (0, 1) where g_k of the Hermite interpolant changes sign (Illinois regula falsi)."""
    lo, hi = 0.0, 1.0
    _switch(ua, p, g)
    glo = g[k]
    _switch(ub, p, g)
    ghi = g[k]
    if glo == 0.0 or (glo > 0.0) == (ghi > 0.0):
        return 0.0
    side = 0
    for _ in range(ROOT_ITERATIONS):
        theta = (lo * ghi - hi * glo) / (ghi - glo)
        if not (lo < theta < hi):
            theta = 0.5 * (lo + hi)
        _hermite(theta, length, ua, fa, ub, fb, uh)
        _switch(uh, p, g)
        gm = g[k]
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


@njit
def step(t, h, r0, r1, r2, table, u, Y, m, p, split, ws, sws, out_u, out_Y):
    """One RK4 step from t to t + h; with ``split``, pieces end at the switching surfaces.

    A full step is tried first. If a switching function changes sign over it, the crossing is located on
    the cubic Hermite interpolant of the trial, a piece is integrated up to it, and the rest of the step is
    tried again from there (at most MAX_PIECES pieces). Returns the number of extra pieces taken.
    """
    rk4(t, h, r0, r1, r2, table, u, Y, m, p, ws, out_u, out_Y)
    if not split:
        return 0
    cu, cY, fa, fb, uh, g, side = sws[0], sws[1], sws[2], sws[3], sws[4], sws[5], sws[6]
    ns = side.shape[0]
    d = u.shape[0]
    if not _switch(u, p, g):
        return 0
    for k in range(ns):
        side[k] = g[k] > 0.0
    for i in range(d):
        cu[i] = u[i]
    for a in range(m):
        for i in range(d):
            cY[a, i] = Y[a, i]
    done = 0.0  # fraction of h already integrated
    pieces = 0
    while pieces < MAX_PIECES:
        _switch(out_u, p, g)
        crossed = False
        for k in range(ns):
            if (g[k] > 0.0) != side[k]:
                crossed = True
        if not crossed:
            break
        length = (1.0 - done) * h
        ts = t + done * h
        for i in range(d):
            fa[i] = ws[0][0, i]
        e = excitation_at(table, -1, t + h, p, ws[5])
        derivatives(t + h, out_u, p, e, fb, Y, 0, ws[4], ws[1][0])
        theta = 1.0
        first = -1
        for k in range(ns):
            _switch(out_u, p, g)
            if (g[k] > 0.0) != side[k]:
                th = _crossing(k, p, length, cu, fa, out_u, fb, uh, g)
                if th < theta:
                    theta, first = th, k
        if first < 0 or theta * length <= ROOT_TOL * h or theta >= 1.0:
            break
        rk4(ts, theta * length, -1, -1, -1, table, cu, cY, m, p, ws, out_u, out_Y)
        for i in range(d):
            cu[i] = out_u[i]
        for a in range(m):
            for i in range(d):
                cY[a, i] = out_Y[a, i]
        side[first] = not side[first]
        done = done + theta * (1.0 - done)
        pieces += 1
        rk4(t + done * h, (1.0 - done) * h, -1, -1, -1, table, cu, cY, m, p, ws, out_u, out_Y)
    return pieces


@njit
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
        logs[row, a] = math.log(norm)
        for i in range(d):
            Y[a, i] /= norm


@njit
def _finite_within(u, bound):
    for i in range(u.shape[0]):
        if not (abs(u[i]) <= bound):
            return False
    return True


@njit
def integrate(
    u, Y, twin, p, t0, h, i0, n_steps, table, steps_per_table, split,
    renorm_every, tangent_log, twin_d0, twin_log,
    sample_every, samples, record_every, record, region_counts, bound,
):  # fmt: skip
    """Advance ``u`` (and tangents ``Y``, twin trajectory ``twin``) by ``n_steps`` steps from step ``i0``.

    Shapes: u (d,), Y (m, d) with m = 0 for none, twin (k, d) with k in {0, 1}, table (2N, n_exc) or
    (0, n_exc) for direct evaluation, where N = steps_per_table; tangent_log (blocks, m), twin_log
    (blocks,), samples (n_samples, d), record (n_records, d), region_counts (2**n_switch,).

    Every ``sample_every`` steps (global index) the state goes to ``samples``, every ``record_every`` to
    ``record``; every ``renorm_every`` steps the tangents are orthonormalised and the twin rescaled to
    distance ``twin_d0``, their log growth stored. Arrays are updated in place.

    Returns (status, steps done, samples written, records written, blocks written, extra pieces).
    """
    d = u.shape[0]
    m = Y.shape[0]
    n_switch = int(round(math.log2(region_counts.shape[0])))
    n_exc = table.shape[1]
    ws, sws = workspace(d, m, n_exc, n_switch)
    new_u = np.empty(d)
    new_Y = np.empty((max(m, 1), d))
    twin_new = np.empty(d)
    no_Y = np.empty((0, d))
    g = np.empty(max(n_switch, 1))
    use_table = table.shape[0] == 2 * steps_per_table and steps_per_table > 0
    n_rows = 2 * steps_per_table
    ns = 0
    nr = 0
    nb = 0
    extra = 0
    for n in range(n_steps):
        i = i0 + n
        t = t0 + i * h
        if use_table:
            r0 = 2 * (i % steps_per_table)
            r1 = r0 + 1
            r2 = (r0 + 2) % n_rows
        else:
            r0 = -1
            r1 = -1
            r2 = -1
        extra += step(t, h, r0, r1, r2, table, u, Y, m, p, split, ws, sws, new_u, new_Y)
        for j in range(d):
            u[j] = new_u[j]
        for a in range(m):
            for j in range(d):
                Y[a, j] = new_Y[a, j]
        if twin.shape[0] > 0:
            tw = twin[0]
            step(t, h, r0, r1, r2, table, tw, no_Y, 0, p, split, ws, sws, twin_new, no_Y)
            for j in range(d):
                tw[j] = twin_new[j]
        if not _finite_within(u, bound):
            return DIVERGED, n + 1, ns, nr, nb, extra
        if _switch(u, p, g):
            code = 0
            for k in range(n_switch):
                if g[k] > 0.0:
                    code += 1 << k
            region_counts[code] += 1
        done = i + 1
        if (m > 0 or twin.shape[0] > 0) and done % renorm_every == 0:
            if m > 0:
                renormalise(Y, m, tangent_log, nb)
                for a in range(m):
                    if not math.isfinite(tangent_log[nb, a]):
                        return TANGENT_OVERFLOW, n + 1, ns, nr, nb, extra
            if twin.shape[0] > 0:
                tw = twin[0]
                dist = 0.0
                for j in range(d):
                    dist += (tw[j] - u[j]) ** 2
                dist = math.sqrt(dist)
                if dist > 0.0:
                    twin_log[nb] = math.log(dist / twin_d0)
                    for j in range(d):
                        tw[j] = u[j] + (twin_d0 / dist) * (tw[j] - u[j])
                else:  # the twin merged to the last bit: record the floor, restart along u0
                    twin_log[nb] = -np.inf
                    tw[0] = u[0] + twin_d0
                    for j in range(1, d):
                        tw[j] = u[j]
            nb += 1
        if done % sample_every == 0 and ns < samples.shape[0]:
            for j in range(d):
                samples[ns, j] = u[j]
            ns += 1
        if done % record_every == 0 and nr < record.shape[0]:
            for j in range(d):
                record[nr, j] = u[j]
            nr += 1
    return OK, n_steps, ns, nr, nb, extra


@njit
def tabulate(p, t0, h, table):
    """Fill table[j] with the excitation at t0 + j*h/2, j = 0 .. rows-1 (the RK4 stage times)."""
    half = 0.5 * h
    for j in range(table.shape[0]):
        _excite(t0 + j * half, p, table[j])


@njit
def evaluate(t, u, p, ebuf, du):
    """du = f(t, u) with the excitation evaluated directly into ebuf, for use from Python."""
    _excite(t, p, ebuf)
    _rhs(t, u, p, ebuf, du)
