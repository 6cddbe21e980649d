"""What this CPU offers the kernels, asked of LLVM once per process and only when first needed (loading llvmlite
takes about 0.13 s, so nothing asks at import: the command line's help stays fast)."""

from __future__ import annotations

import functools


@functools.lru_cache(maxsize=1)
def features() -> dict:
    """LLVM's features of the host CPU (name -> bool: "avx2", "avx512f", ...)."""
    import llvmlite.binding as llvm

    return dict(llvm.get_host_cpu_features())


def lanes_pay_in_sweeps() -> bool:
    """Whether whole sweeps run faster in lanes than on the scalar kernel on this CPU: with AVX-512 (8 doubles per
    vector register), not with AVX2 alone. The default of ``Execution.lane_batch_lanes`` follows it.

    Measured (benchmarks/bench_sweep.py, bench_profile.py, bench_lanes.py, bench_map.py; docs/performance.md,
    "Lanes in a whole sweep"): on an AVX2 CPU (AMD Zen 3, 8 lanes) the 400-point gear sweep ran at 0.66-0.89x the
    scalar sweep's speed in lanes over six runs, the 100 x 100 map at 0.99x: a lane call in a sweep leaves its
    vectorised loop whenever any lane renormalises, samples, records or splits, and the classification
    renormalises every 2-256 steps. With AVX-512 lanes gave the sweep 1.8-2.2x and the map 1.8x (an earlier
    machine), measured against a scalar kernel whose split-enabled steps cost about 40 ns more than they do now
    (rk4.heap_scratch): the gain there today is smaller, and was not measured again.
    """
    return bool(features().get("avx512f"))
