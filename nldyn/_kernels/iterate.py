"""The kernel of a discrete map u[n+1] = f(n, u[n], p): the call of rk4.integrate, one map step per "step".

This file is a kernel *source*, pasted after rk4.py into the generic map module (generic.py), which binds the
same names as for the RK4 kernel (rk4.py's docstring): ``_rhs(fns, t, u, p, e, out)`` is the system's map, writing
u[n+1] into ``out`` with ``t`` the step index n as a float (t0 + n h with t0 = 0, h = 1), and ``_jac`` its Jacobian
(the system's, else central differences of the map). :func:`iterate` takes the arguments of ``rk4.integrate``
(signature.py) and returns the same tuple, so the integrator, the lanes' scalar fallback and every analyser use a
map as they use a flow: tangents are advanced by Y <- J(u[n]) Y, the twin by the map itself, and the sampling,
recording, renormalisation, extent and divergence rules are rk4.integrate's (its helpers are used as they are).
A map has no excitation and no switching surfaces (``tabulated``, ``table``, ``split`` are ignored, the region
counts stay as they are). :func:`iterate` is longer than the 60 lines the project aims for for the reason rk4.py
gives for ``integrate``: it is one hot loop whose counters are scalar locals.
"""

from numba import njit


@njit(inline="always")
def tangent_map(J, Y, m, out_Y):
    """out_Y[a] = J Y[a] for the first m rows: the tangent vectors through one step of the map."""
    d = J.shape[0]
    for a in range(m):
        for r in range(d):
            acc = 0.0
            for c in range(d):
                acc += J[r, c] * Y[a, c]
            out_Y[a, r] = acc


@njit
def iterate(
    fns, u_io, Y_io, m, twin, twinned, p, t0, h, i0, n_steps, tabulated, table, steps_per_table, split,
    renorm_every, tangent_log, twin_d0, twin_log,
    sample_every, samples, record_every, record, region_counts, extent_io, bound,
):
    """Apply the map ``n_steps`` times to ``u_io`` (and its tangents ``Y_io`` and twin ``twin``) from step ``i0``.

    Arguments and returned tuple as rk4.integrate (signature.KERNEL_ARGS, KERNEL_RETURNS); arrays are updated in
    place. Step i maps the state at step i to the state at step i + 1, evaluated at n = t0 + i h.
    """
    d = dim(fns)
    u, new_u, tw, tw_new = vector(d), vector(d), vector(d), vector(d)
    Y, new_Y = matrix(m, d), matrix(m, d)
    J = matrix(d, d)
    e = vector(exc_size(fns))
    extent = matrix(2, d)
    copy_vector(u, u_io)
    copy_rows(Y, Y_io, m)
    copy_rows(extent, extent_io, 2)
    if twinned:
        for j in range(d):
            tw[j] = twin[0, j]
    status = OK
    done = n_steps
    n_s = 0
    nr = 0
    nb = 0
    to_sample = _until(i0, sample_every)
    to_record = _until(i0, record_every)
    to_renorm = _until(i0, renorm_every)
    for n in range(n_steps):
        t = t0 + (i0 + n) * h
        _rhs(fns, t, u, p, e, new_u)
        if m > 0:
            _jac(fns, t, u, p, e, J)
            tangent_map(J, Y, m, new_Y)
            copy_rows(Y, new_Y, m)
        if twinned:
            _rhs(fns, t, tw, p, e, tw_new)
            copy_vector(tw, tw_new)
        for j in range(d):
            u[j] = new_u[j]
            if u[j] < extent[0, j]:
                extent[0, j] = u[j]
            if u[j] > extent[1, j]:
                extent[1, j] = u[j]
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
    return status, done, n_s, nr, nb, 0
