"""The lane-batched RK4 kernel: LANES independent points advance together in one call.

This is a kernel *source*, pasted by :mod:`nldyn._kernels.binding` after rk4.py into a system's generated module:
it uses that module's system functions (_rhs, _excite, _switch), sizes (DIM, N_SWITCH, EXC_BUF, SWITCH_BUF),
scratch allocators and rk4.py's helpers, and the generated constant LANES (the lane count, a compile-time
constant chosen for the CPU).

Why: one trajectory's RK4 step is a chain of dependent stages, bound by the latency of its floating-point
operations. Independent points have no dependence between them, so stage s of every lane is computed before stage
s + 1 of any: the processor overlaps the lanes' chains, and the lane loops that combine stages (u + h/2 k1, the
final weighted sum) run over contiguous lane-last arrays.

Layout (structure of arrays, lane last): state (DIM, LANES); excitation table (rows, EXC_BUF, LANES); samples
(n_samples, DIM, LANES); extent (2, DIM, LANES); region counts (regions, LANES). Parameters are (LANES, n_p): the
system's functions take one point's 1-D parameter vector.

Every lane shares the step index i, so lane l's time is t0[l] + i * h[l] with its own step h[l], and with a
tabulated excitation the table rows of all lanes line up (they share the steps per table).

Bit-identity with :func:`integrate`: each lane performs the scalar kernel's arithmetic in the scalar kernel's
order (the same expressions, fastmath off), so its state after n steps equals the scalar kernel's to the bit.
A lane whose step crosses a switching surface takes the scalar split path (:func:`split_on_heap`) for that
step, while the others go on. A lane that diverges is frozen (its state is the first one outside the bound, as
the scalar kernel leaves it) and reported in ``status``; when every lane is frozen the call returns.
"""


@njit(inline="always")
def _lane_excitation(tabulated, table, row, t, p, e, lane):
    """e = the excitation of one lane at time t: its column of table row ``row`` if ``tabulated`` (a literal),
    else evaluated directly."""
    if tabulated:
        for j in range(e.shape[0]):
            e[j] = table[row, j, lane]
    else:
        _excite(t, p, e)


@njit(inline="always")
def _lane_stage(t, h, factor, tabulated, table, row, P, base, k_in, k_out, x, dx, e, alive):
    """k_out[:, l] = f(t_l + factor h_l, base[:, l] + factor h_l k_in[:, l]) for every live lane, with the
    scalar kernel's expressions: the stage state is u + (factor * h) * k (factor 0: u itself)."""
    for lane in range(LANES):
        if not alive[lane]:
            continue
        step = factor * h[lane]
        for i in range(DIM):
            x[i] = base[i, lane] + step * k_in[i, lane] if factor != 0.0 else base[i, lane]
        p = P[lane]
        _lane_excitation(tabulated, table, row, t[lane] + step, p, e, lane)
        _rhs(t[lane] + step, x, p, e, dx)
        for i in range(DIM):
            k_out[i, lane] = dx[i]


@njit
def integrate_lanes(u_io, P, t0, h, i0, n_steps, tabulated, table, steps_per_table, split, sample_every,
                    samples, region_counts, extent_io, bound, status_io, done_io, extra_io, sampled_io):
    """Advance the LANES points in ``u_io`` (DIM, LANES) by ``n_steps`` steps from step ``i0``, in place.

    ``P`` (LANES, n_p) parameter vectors; ``t0``, ``h`` (LANES,) start times and steps; ``table`` (rows, EXC_BUF,
    LANES) the tabulated excitation (when ``tabulated``, a literal) at the stage times of ``steps_per_table``
    steps; ``split`` (literal) splits steps at switching surfaces; every ``sample_every``-th global step the
    states go to ``samples`` (n, DIM, LANES); ``region_counts`` (regions, LANES) and ``extent_io`` (2, DIM, LANES)
    accumulate as in :func:`integrate`. ``status_io`` (LANES,) enters with OK for the lanes to advance (a lane
    already DIVERGED stays frozen) and leaves with each lane's status; ``done_io`` (LANES,) the steps each lane
    did in this call; ``extra_io`` (LANES,) the split pieces each lane added; ``sampled_io`` (LANES,) the samples
    of each lane (rows 0 .. sampled_io[l] - 1 of ``samples``; a lane frozen earlier has fewer: as the scalar
    kernel, none of the step on which it diverged). Returns the number of sample rows written.
    """
    u, new_u = matrix(DIM, LANES), matrix(DIM, LANES)
    k1, k2, k3, k4 = matrix(DIM, LANES), matrix(DIM, LANES), matrix(DIM, LANES), matrix(DIM, LANES)
    x, dx, e = vector(DIM), vector(DIM), vector(EXC_BUF)
    g = vector(SWITCH_BUF)
    side = np.empty((SWITCH_BUF, LANES), dtype=np.bool_)
    side_l = flags(SWITCH_BUF)
    alive = np.empty(LANES, dtype=np.bool_)
    t = np.empty(LANES)
    no_table = np.empty((1, EXC_BUF))  # the split path evaluates the excitation directly
    heap = heap_scratch(0)
    no_Y = np.empty((1, DIM))
    for lane in range(LANES):
        alive[lane] = status_io[lane] == OK
        done_io[lane] = 0
        extra_io[lane] = 0
        sampled_io[lane] = 0
        for i in range(DIM):
            u[i, lane] = u_io[i, lane]
    has_switch = False
    for lane in range(LANES):
        for i in range(DIM):
            x[i] = u[i, lane]
        has_switch = _switch(x, P[lane], g)
        for k in range(N_SWITCH):
            side[k, lane] = g[k] > 0.0
    row = i0 % steps_per_table if tabulated else 0
    to_sample = _until(i0, sample_every)
    ns = 0
    r0, r1, r2 = -1, -1, -1
    for n in range(n_steps):
        i = i0 + n
        for lane in range(LANES):
            t[lane] = t0[lane] + i * h[lane]
        if tabulated:
            r0, r1, r2, row = table_rows(row, steps_per_table)
        _lane_stage(t, h, 0.0, tabulated, table, r0, P, u, k1, k1, x, dx, e, alive)
        _lane_stage(t, h, 0.5, tabulated, table, r1, P, u, k1, k2, x, dx, e, alive)
        _lane_stage(t, h, 0.5, tabulated, table, r1, P, u, k2, k3, x, dx, e, alive)
        _lane_stage(t, h, 1.0, tabulated, table, r2, P, u, k3, k4, x, dx, e, alive)
        for lane in range(LANES):
            sixth = h[lane] / 6.0
            for j in range(DIM):
                new_u[j, lane] = u[j, lane] + sixth * (k1[j, lane] + 2.0 * k2[j, lane] + 2.0 * k3[j, lane]
                                                       + k4[j, lane])
        if has_switch:
            for lane in range(LANES):
                if not alive[lane]:
                    continue
                for j in range(DIM):
                    x[j] = new_u[j, lane]
                _switch(x, P[lane], g)
                for k in range(N_SWITCH):
                    side_l[k] = side[k, lane]
                if split:
                    if crossed(g, side_l):
                        hu, _, hout, _, hg, hside, hf = heap
                        for j in range(DIM):
                            hu[j] = u[j, lane]
                            hout[j] = new_u[j, lane]
                            hf[j] = k1[j, lane]
                        for k in range(SWITCH_BUF):
                            hg[k] = g[k]
                            hside[k] = side_l[k]
                        extra_io[lane] += split_step(t[lane], h[lane], no_table, hu, no_Y, 0, P[lane], hout, no_Y,
                                                     hg, hside, hf)
                        for j in range(DIM):
                            new_u[j, lane] = hout[j]
                        for k in range(SWITCH_BUF):
                            g[k] = hg[k]
                code = 0
                for k in range(N_SWITCH):
                    side[k, lane] = g[k] > 0.0
                    if side[k, lane]:
                        code += 1 << k
                region_counts[code, lane] += 1
        running = False
        for lane in range(LANES):
            if not alive[lane]:
                continue
            finite = True
            for j in range(DIM):
                u[j, lane] = new_u[j, lane]
                if u[j, lane] < extent_io[0, j, lane]:
                    extent_io[0, j, lane] = u[j, lane]
                if u[j, lane] > extent_io[1, j, lane]:
                    extent_io[1, j, lane] = u[j, lane]
                if not (abs(u[j, lane]) <= bound):
                    finite = False
            done_io[lane] = n + 1
            if not finite:
                alive[lane] = False
                status_io[lane] = DIVERGED
            else:
                running = True
        to_sample -= 1
        if to_sample == 0 and ns < samples.shape[0]:
            to_sample = sample_every
            for j in range(DIM):
                for lane in range(LANES):
                    samples[ns, j, lane] = u[j, lane]
            for lane in range(LANES):
                if alive[lane]:
                    sampled_io[lane] += 1
            ns += 1
        if not running:
            break
    for lane in range(LANES):
        for i in range(DIM):
            u_io[i, lane] = u[i, lane]
    return ns
