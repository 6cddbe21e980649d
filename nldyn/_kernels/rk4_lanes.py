"""The lane-batched RK4 kernel: up to LANES independent points advance together in one call, in SIMD lanes.

This is a kernel *source*, pasted by :mod:`nldyn._kernels.binding` after rk4.py into a system's generated module:
it uses that module's system functions (_rhs, _jac, _excite, _switch), sizes (DIM, N_SWITCH, EXC_BUF, SWITCH_BUF,
N_PARAMS: the length of the system's kernel parameter vector), scratch allocators and rk4.py's step, and the
generated constants LANES (8 with AVX2 or AVX-512, else 4: header.lane_count) and NO_FNS (the ``fns`` argument of
rk4.py's functions, which a specialised module ignores: the lane kernel exists only specialised).

Why: one trajectory's RK4 step is a chain of dependent stages, bound by the latency of its floating-point
operations; independent points have no dependence between them. The step of every lane is one loop over the lanes
whose body is the scalar kernel's own step (:func:`rk4`, inlined, on per-lane stack copies), so LLVM's loop
vectoriser runs the lanes in the vector registers, one lane per element. Two things make that possible:
- the loop runs over a *run-time* lane count (``u_io.shape[1]``): a loop of constant length 8 is fully unrolled
  before the vectoriser sees it, and numba does not run the SLP vectoriser that could rejoin the copies;
- the loop body reads the arguments and writes only stack arrays (which cannot alias the arguments), and has no
  branch that LLVM cannot turn into a select; everything rare (a step across a switching surface, a divergence,
  a renormalisation, a sample or a record) is flagged there and done afterwards, lane by lane, in plain code.

Layout (structure of arrays, lane last): state (DIM, LANES), tangents (m, DIM, LANES), twin (DIM, LANES),
parameters (N_PARAMS, LANES); the excitation tables of all lanes one after the other in ``table`` (rows, EXC_BUF),
lane l's from row ``table_start[l]``: each lane has its own steps per table, and a lane's stage rows are gathered.

Each lane has its own step index, time origin, step, table, intervals (sampling, recording, renormalisation) and
options (tangents and twin on or off), so that points in different phases of their runs share one call. A call
advances every running lane (``status_io`` OK) by ``n_steps`` steps, unless it stops early: a lane that diverges
or whose tangents overflow is frozen on that step with the scalar kernel's status.

Bit-identity with :func:`integrate`: each lane performs the scalar kernel's arithmetic in its order (the same
inlined functions, fastmath off, no FMA contraction), and its counters follow its global step index, so every
output of a lane equals the scalar kernel's to the bit (tests/test_lanes.py), however the steps are cut into
calls. A lane whose step crosses a switching surface redoes that step on the scalar split path
(:func:`split_on_heap`) while the others go on.
"""

# Rows of ``counts_io``: what each lane did in a call.
DONE, SAMPLED, RECORDED, BLOCKS, PIECES = 0, 1, 2, 3, 4
# Systems with at most FEW_SWITCHES switching functions count their REGIONS (2**N_SWITCH) in the vectorised loop,
# in stack counters (a store into region_counts, an argument, would keep LLVM from vectorising it); the others
# count in region_counts directly.
FEW_SWITCHES = 3
COUNT_IN_LOOP = N_SWITCH <= FEW_SWITCHES  # a constant bool: the branch on it is pruned at compile time
REGIONS = 2**N_SWITCH if COUNT_IN_LOOP else 1
HAS_SWITCH = N_SWITCH > 0  # a constant: the branches on it are pruned at compile time


@njit(inline="always")
def _lane_in(src, lane, dst):
    """dst[i] = src[i, lane] (a lane's column of a lane-last matrix into a vector)."""
    for i in range(dst.shape[0]):
        dst[i] = src[i, lane]


@njit(inline="always")
def _lane_out(dst, lane, src):
    """dst[i, lane] = src[i]."""
    for i in range(src.shape[0]):
        dst[i, lane] = src[i]


@njit(inline="always")
def _lane_rows_in(src, lane, dst, m):
    for a in range(m):
        for i in range(DIM):
            dst[a, i] = src[a, i, lane]


@njit(inline="always")
def _lane_rows_out(dst, lane, src, m):
    for a in range(m):
        for i in range(DIM):
            dst[a, i, lane] = src[a, i]


@njit(inline="always")
def _crossed_lane(g, side, lane):
    """Whether any switching function in ``g`` has another sign (g_k > 0 or not) than in ``side[:, lane]``, the
    switching functions at the lane's committed state (branch-free)."""
    out = False
    for k in range(N_SWITCH):
        out = out | ((g[k] > 0.0) != (side[k, lane] > 0.0))
    return out


@njit(inline="always")
def _split_inputs(heap, lane, start, trial, f_start, g_trial, sides):
    """One lane's step into the heap arrays of :func:`split_step` (heap_scratch): its start state, trial end,
    f at the start, switching functions at the trial end and sides at the start."""
    hu, _, hout, _, hg, hside, hf = heap
    for j in range(DIM):
        hu[j] = start[j, lane]
        hout[j] = trial[j, lane]
        hf[j] = f_start[j, lane]
    for k in range(N_SWITCH):
        hg[k] = g_trial[k, lane]
        hside[k] = sides[k, lane] > 0.0


@njit(inline="always")
def _keep_state(out, counts_io, which, lane, U):
    """out[k, :, lane] = U[:, lane] at the lane's next free row k (counted in counts_io[which, lane]), unless
    ``out`` is full."""
    k = counts_io[which, lane]
    if k < out.shape[0]:
        for j in range(DIM):
            out[k, j, lane] = U[j, lane]
        counts_io[which, lane] = k + 1


@njit(inline="always")
def _commit(U, NU, E, lane, bound):
    """U[:, lane] = NU[:, lane]; the running extent E (2, DIM, LANES) follows; returns whether it stays within
    +-bound (the scalar kernel's order: extent first, then the bound)."""
    finite = True
    for j in range(DIM):
        x = NU[j, lane]
        U[j, lane] = x
        if x < E[0, j, lane]:
            E[0, j, lane] = x
        if x > E[1, j, lane]:
            E[1, j, lane] = x
        finite = finite & (abs(x) <= bound)
    return finite


@njit
def integrate_lanes(u_io, Y_io, m, tw_io, twinned, P, t0, h, i_io, n_steps, tabulated, table, table_start,
                    steps_per_table, split, tangents_on, twin_on, twin_d0, renorm_every, tangent_log, twin_log,
                    sample_every, samples, record_every, record, region_counts, extent_io, bound, status_io,
                    counts_io):
    """Advance the lanes of ``u_io`` (DIM, lanes) by ``n_steps`` steps, each from its step ``i_io[l]``, in place.

    ``Y_io`` (m, DIM, lanes) tangent vectors (``m`` a literal; lanes with ``tangents_on`` False carry zeros and
    log nothing); ``tw_io`` (DIM, lanes) twin trajectories (``twinned`` a literal; used by lanes with
    ``twin_on``, put back at ``twin_d0[l]``); ``P`` (N_PARAMS, lanes) parameter vectors; ``t0``, ``h`` (lanes,)
    time origins and steps (step i of lane l at t0[l] + i h[l]); ``i_io`` (lanes,) int64 step indices;
    ``table`` (rows, EXC_BUF) the excitation tables (``tabulated`` a literal), lane l's from row
    ``table_start[l]``, of ``steps_per_table[l]`` steps; ``split`` (literal) splits steps at switching surfaces.
    Every ``renorm_every[l]``, ``sample_every[l]`` and ``record_every[l]``-th global step (int64; a huge number:
    never) lane l renormalises (``tangent_log`` (blocks, m, lanes), ``twin_log`` (blocks, lanes)), samples
    (``samples`` (n, DIM, lanes)) and records (``record`` (n, DIM, lanes)), from row 0 of each in this call.
    ``region_counts`` (2**N_SWITCH, lanes) and ``extent_io`` (2, DIM, lanes) accumulate. ``status_io`` (lanes,)
    enters OK for the lanes to advance (the others are left as they are) and leaves with each lane's status;
    ``counts_io`` (5, lanes) leaves with the steps done, samples, records, renormalisation blocks and split pieces
    of each lane in this call (rows DONE, SAMPLED, RECORDED, BLOCKS, PIECES). ``i_io`` is not advanced.
    """
    lanes = u_io.shape[1]  # run time on purpose: see the module docstring
    # lane-last working state (stack: the vector loop writes only to these)
    U, NU, K1 = matrix(DIM, LANES), matrix(DIM, LANES), matrix(DIM, LANES)
    Yl, NYl = array3(m, DIM, LANES), array3(m, DIM, LANES)
    TW, NTW, TK1 = matrix(DIM, LANES), matrix(DIM, LANES), matrix(DIM, LANES)
    G, TG = matrix(SWITCH_BUF, LANES), matrix(SWITCH_BUF, LANES)
    # the switching functions at each lane's committed state (its sides: g_k > 0), and at its twin's; floats, not
    # flags: LLVM vectorises a select of floats but not this one of flags
    SIDE, TSIDE = matrix(SWITCH_BUF, LANES), matrix(SWITCH_BUF, LANES)
    E = array3(2, DIM, LANES)
    ALIVE, CROSS, TCROSS, EVENT = flags(LANES), flags(LANES), flags(LANES), flags(LANES)
    ROW, TO_SAMPLE, TO_RECORD, TO_RENORM = counts(LANES), counts(LANES), counts(LANES), counts(LANES)
    RC = counts2(REGIONS, LANES)  # region counts of the vector loop, for systems with few regions
    # one lane's step (stack scratch of the scalar kernel's rk4)
    u, nu, k1, k2, k3, k4, us, xp = (vector(DIM), vector(DIM), vector(DIM), vector(DIM), vector(DIM), vector(DIM),
                                     vector(DIM), vector(DIM))
    Y, NY, Ys, no_Y = matrix(m, DIM), matrix(m, DIM), matrix(m, DIM), matrix(0, DIM)
    kY = array3(4, m, DIM)
    J = matrix(DIM, DIM)
    logs = matrix(1, m)
    e, g, p = vector(EXC_BUF), vector(SWITCH_BUF), vector(N_PARAMS)
    rows = matrix(3, EXC_BUF)
    no_side = flags(0)

    for lane in range(lanes):
        ALIVE[lane] = status_io[lane] == OK
        for r in range(counts_io.shape[0]):
            counts_io[r, lane] = 0
        for r in range(REGIONS):
            RC[r, lane] = 0
        for j in range(DIM):
            U[j, lane] = u_io[j, lane]
            TW[j, lane] = tw_io[j, lane] if twinned else 0.0
            E[0, j, lane] = extent_io[0, j, lane]
            E[1, j, lane] = extent_io[1, j, lane]
        for a in range(m):
            for j in range(DIM):
                Yl[a, j, lane] = Y_io[a, j, lane]
        _lane_in(P, lane, p)
        _lane_in(U, lane, u)
        _switch(NO_FNS, u, p, g)
        for k in range(N_SWITCH):
            SIDE[k, lane] = g[k]
        if twinned:
            _lane_in(TW, lane, u)
            _switch(NO_FNS, u, p, g)
            for k in range(N_SWITCH):
                TSIDE[k, lane] = g[k]
        i = i_io[lane]
        ROW[lane] = i % steps_per_table[lane] if tabulated else 0
        TO_SAMPLE[lane] = _until(i, sample_every[lane])
        TO_RECORD[lane] = _until(i, record_every[lane])
        TO_RENORM[lane] = _until(i, renorm_every[lane])

    for n in range(n_steps):
        # 1. the trial step of every lane (and of its twin), committed where it crossed no surface, and a flag for
        # what needs the lane-by-lane path: the vectorised loop. Every store is made, of the new value or of the
        # old one, and the old one is read before the choice: a conditional store or load keeps LLVM from
        # vectorising the loop (it cannot prove the address valid in every lane).
        for lane in range(lanes):
            trial_h = h[lane]
            trial_t = t0[lane] + (i_io[lane] + n) * trial_h
            r0, r1, r2 = 0, 1, 2
            if tabulated:
                trial_row = ROW[lane]
                trial_base = table_start[lane]
                trial_next = trial_row + 1
                trial_next = 0 if trial_next == steps_per_table[lane] else trial_next
                ROW[lane] = trial_next
                for j in range(EXC_BUF):
                    rows[0, j] = table[trial_base + 2 * trial_row, j]
                    rows[1, j] = table[trial_base + 2 * trial_row + 1, j]
                    rows[2, j] = table[trial_base + 2 * trial_next, j]
            _lane_in(P, lane, p)
            _lane_in(U, lane, u)
            _lane_rows_in(Yl, lane, Y, m)
            rk4(NO_FNS, trial_t, trial_h, tabulated, r0, r1, r2, rows, u, Y, m, p, nu, NY, k1, k2, k3, k4, kY, us, Ys,
                J, e, False, no_side, g, xp)
            trial_live = ALIVE[lane]
            trial_crossed = False
            if HAS_SWITCH:
                _switch(NO_FNS, nu, p, g)
                trial_crossed = _crossed_lane(g, SIDE, lane)
            CROSS[lane] = trial_crossed
            quiet = trial_live & (not trial_crossed)
            trial_finite = True
            for j in range(DIM):
                x_new = nu[j]
                NU[j, lane] = x_new
                K1[j, lane] = k1[j]
                U[j, lane] = x_new if quiet else u[j]
                low, high = E[0, j, lane], E[1, j, lane]
                E[0, j, lane] = x_new if (quiet & (x_new < low)) else low
                E[1, j, lane] = x_new if (quiet & (x_new > high)) else high
                trial_finite = trial_finite & ((abs(x_new) <= bound) | (not quiet))
            for a in range(m):
                for j in range(DIM):
                    NYl[a, j, lane] = NY[a, j]
                    Yl[a, j, lane] = NY[a, j] if quiet else Y[a, j]
            if HAS_SWITCH:
                trial_code = 0
                for k in range(N_SWITCH):
                    G[k, lane] = g[k]
                    was = SIDE[k, lane]
                    SIDE[k, lane] = g[k] if quiet else was
                    trial_code += (1 << k) if g[k] > 0.0 else 0
                if COUNT_IN_LOOP:
                    for r in range(REGIONS):
                        RC[r, lane] += 1 if (quiet & (trial_code == r)) else 0
                elif quiet:
                    region_counts[trial_code, lane] += 1
            trial_tcrossed = False
            if twinned:
                _lane_in(TW, lane, u)
                rk4(NO_FNS, trial_t, trial_h, tabulated, r0, r1, r2, rows, u, no_Y, 0, p, nu, no_Y, k1, k2, k3, k4, kY,
                    us, Ys, J, e, False, no_side, g, xp)
                if HAS_SWITCH:
                    _switch(NO_FNS, nu, p, g)
                    trial_tcrossed = _crossed_lane(g, TSIDE, lane) & twin_on[lane]
                quiet_twin = trial_live & (not trial_tcrossed)
                for j in range(DIM):
                    NTW[j, lane] = nu[j]
                    TK1[j, lane] = k1[j]
                    TW[j, lane] = nu[j] if quiet_twin else u[j]
                if HAS_SWITCH:
                    for k in range(N_SWITCH):
                        TG[k, lane] = g[k]
                        was = TSIDE[k, lane]
                        TSIDE[k, lane] = g[k] if quiet_twin else was
            TCROSS[lane] = trial_tcrossed
            TO_SAMPLE[lane] -= 1
            TO_RECORD[lane] -= 1
            TO_RENORM[lane] -= 1
            EVENT[lane] = trial_live & (trial_crossed | trial_tcrossed | (not trial_finite) | (TO_SAMPLE[lane] == 0)
                                        | (TO_RECORD[lane] == 0) | (TO_RENORM[lane] == 0))
        any_event = False
        for lane in range(lanes):
            any_event = any_event | EVENT[lane]
        if not any_event:
            continue
        # 3. lane by lane: split steps, divergence, renormalisation, samples, records (the scalar kernel's order)
        running = False
        for lane in range(lanes):
            if not EVENT[lane]:
                running = running | ALIVE[lane]
                continue
            step_h = h[lane]
            t = t0[lane] + (i_io[lane] + n) * step_h
            _lane_in(P, lane, p)
            if CROSS[lane]:
                if split:  # heap arrays made here, not held across the loop (rk4.heap_scratch)
                    heap, no_heap_Y = heap_scratch(NO_FNS, m), np.empty((1, DIM))
                    hu, hY, hout, houtY, hg, hside, hf = heap
                    _split_inputs(heap, lane, U, NU, K1, G, SIDE)
                    for a in range(m):
                        for j in range(DIM):
                            hY[a, j] = Yl[a, j, lane]
                            houtY[a, j] = NYl[a, j, lane]
                    counts_io[PIECES, lane] += split_step(NO_FNS, t, step_h, no_heap_Y, hu, hY, m, p, hout, houtY, hg,
                                                          hside, hf)
                    for j in range(DIM):
                        NU[j, lane] = hout[j]
                    for a in range(m):
                        for j in range(DIM):
                            NYl[a, j, lane] = houtY[a, j]
                    for k in range(N_SWITCH):
                        G[k, lane] = hg[k]
                for k in range(N_SWITCH):
                    SIDE[k, lane] = G[k, lane]
                code = 0
                for k in range(N_SWITCH):
                    if SIDE[k, lane] > 0.0:
                        code += 1 << k
                region_counts[code, lane] += 1
            if TCROSS[lane]:
                if split:
                    heap, no_heap_Y = heap_scratch(NO_FNS, 0), np.empty((1, DIM))
                    hu, hY, hout, houtY, hg, hside, hf = heap
                    _split_inputs(heap, lane, TW, NTW, TK1, TG, TSIDE)
                    split_step(NO_FNS, t, step_h, no_heap_Y, hu, no_heap_Y, 0, p, hout, no_heap_Y, hg, hside, hf)
                    for j in range(DIM):
                        TW[j, lane] = hout[j]
                    for k in range(N_SWITCH):
                        TSIDE[k, lane] = hg[k]
                else:
                    for j in range(DIM):
                        TW[j, lane] = NTW[j, lane]
                    for k in range(N_SWITCH):
                        TSIDE[k, lane] = TG[k, lane]
            finite = True
            if CROSS[lane]:
                finite = _commit(U, NU, E, lane, bound)
                for a in range(m):
                    for j in range(DIM):
                        Yl[a, j, lane] = NYl[a, j, lane]
            else:
                for j in range(DIM):
                    finite = finite & (abs(U[j, lane]) <= bound)
            if not finite:
                ALIVE[lane] = False
                status_io[lane] = DIVERGED
                counts_io[DONE, lane] = n + 1
                continue
            if TO_RENORM[lane] == 0:
                TO_RENORM[lane] = renorm_every[lane]
                nb = counts_io[BLOCKS, lane]
                if m > 0:
                    if tangents_on[lane]:
                        _lane_rows_in(Yl, lane, Y, m)
                        renormalise(Y, m, logs, 0)
                        for a in range(m):
                            tangent_log[nb, a, lane] = logs[0, a]
                        _lane_rows_out(Yl, lane, Y, m)
                        if not _finite_logs(logs, 0, m):  # the scalar kernel keeps the block out of its count
                            ALIVE[lane] = False
                            status_io[lane] = TANGENT_OVERFLOW
                            counts_io[DONE, lane] = n + 1
                            continue
                if twinned:
                    if twin_on[lane]:
                        _lane_in(TW, lane, nu)
                        _lane_in(U, lane, u)
                        twin_log[nb, lane] = rescale_twin(nu, u, twin_d0[lane])
                        _lane_out(TW, lane, nu)
                        if HAS_SWITCH:
                            _switch(NO_FNS, nu, p, g)
                            for k in range(N_SWITCH):
                                TSIDE[k, lane] = g[k]
                if (m > 0 and tangents_on[lane]) or (twinned and twin_on[lane]):
                    counts_io[BLOCKS, lane] = nb + 1
            if TO_SAMPLE[lane] == 0:
                TO_SAMPLE[lane] = sample_every[lane]
                _keep_state(samples, counts_io, SAMPLED, lane, U)
            if TO_RECORD[lane] == 0:
                TO_RECORD[lane] = record_every[lane]
                _keep_state(record, counts_io, RECORDED, lane, U)
            running = True
        if not running:
            break

    for lane in range(lanes):
        if COUNT_IN_LOOP:
            for r in range(REGIONS):
                region_counts[r, lane] += RC[r, lane]
        if ALIVE[lane]:
            counts_io[DONE, lane] = n_steps
        if status_io[lane] == OK or counts_io[DONE, lane] > 0:
            for j in range(DIM):
                u_io[j, lane] = U[j, lane]
                if twinned:
                    tw_io[j, lane] = TW[j, lane]
                extent_io[0, j, lane] = E[0, j, lane]
                extent_io[1, j, lane] = E[1, j, lane]
            for a in range(m):
                for j in range(DIM):
                    Y_io[a, j, lane] = Yl[a, j, lane]
