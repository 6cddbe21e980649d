"""How the work is carried out, never what it computes: kernel tiers, chunking, memory, record caps, sweep scheduling.

:class:`~nldyn.numerics.Numerics` holds every setting that can change a result (step rules, tolerances, thresholds):
those enter the fingerprints of checkpoints and calibrations. :class:`Execution` holds the others; a result is the
same to the bit whatever they are (the tests check it for the kernel tiers, the chunking and the lanes), so no
fingerprint holds them. A Numerics carries one as ``numerics.execution``, and ``numerics.replace`` takes its names.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from ._fields import checked_replace, field_docs, field_lines, int_at_least
from ._kernels.cpu import lanes_pay_in_sweeps
from .errors import InputError

KERNEL_TIERS = ("auto", "cached", "generic", "specialised")
"""The values of Execution.kernels (nldyn/_kernels/tiers.py carries them out)."""
LANE_BATCH_LANES = 4
"""Execution.lane_batch_lanes with lanes on: batches of 4 x the lane count points per worker."""


@dataclass(frozen=True)
class Execution:
    """How the work is carried out (see the module docstring): frozen and validated; ``print`` it for every field
    with its value and meaning, ``replace(name=value)`` for a changed copy.

    Examples
    --------
    >>> import nldyn
    >>> nldyn.DEFAULT_NUMERICS.replace(lane_batch_lanes=0).execution.lane_batch_lanes
    0
    """

    kernels: str = field(default_factory=lambda: os.environ.get("NLDYN_KERNELS", "auto"))
    """Which compiled RK4 kernel runs: "auto" (the system's fast specialised kernel where the cache has it, else
    the generic kernel, compiled once per machine, while a background process compiles the specialised one once
    the work pays for it), "cached" (the same, but nothing compiles: what the cache has is used), "generic", or
    "specialised" (compiled first if need be, in a separate process). The results are the same to the bit
    (docs/numerics.md, "Compilation and caching"). The default is $NLDYN_KERNELS if set, else "auto"."""
    kernel_chunk_steps: int = 2**21
    """The RK4 kernel runs in calls of at most this many steps (about 0.05-0.5 s), so that Ctrl-C is heard
    between them; the results are the same to the bit whatever it is."""
    memory_budget_mb: int = 4096
    """One integration may keep at most this many MB of samples, records and exponent logs; a larger request
    is an InputError naming it (raise this to allow it)."""
    max_record_rows: int = 200_000
    """Default cap on recorded trajectory rows (decimation chosen to stay below it)."""
    points_in_flight_per_worker: int = 2
    """Sweeps keep this many points (or batches of points, with lanes) per worker submitted, so a worker never
    waits for the next one."""
    lane_batch_lanes: int | None = None
    """Sweeps hand each worker its independent points (fixed seeding, the heads of several continuation chains)
    in batches of up to this many times the lane count (8 with AVX2 or AVX-512, else 4), which it runs side by side in
    the lanes of the SIMD kernel (nldyn/lanes.py) once the system's lane kernel is compiled, on the scalar kernel
    until then; 0 runs every point alone on the scalar kernel. The results are the same to the bit either way.
    None (the default): 4 (LANE_BATCH_LANES) on a CPU with AVX-512, 0 elsewhere, where whole sweeps ran slower in
    lanes (nldyn._kernels.cpu.lanes_pay_in_sweeps); ``lanes_per_batch()`` says which. Set 4 to use them anyway."""

    def __post_init__(self):
        for name, low in (("kernel_chunk_steps", 1), ("memory_budget_mb", 1), ("max_record_rows", 2),
                          ("points_in_flight_per_worker", 1)):
            int_at_least("execution", name, getattr(self, name), low)
        if self.lane_batch_lanes is not None:  # None: this CPU's default (lanes_per_batch)
            int_at_least("execution", "lane_batch_lanes", self.lane_batch_lanes, 0)
        if not isinstance(self.kernels, str) or self.kernels not in KERNEL_TIERS:
            from_env = isinstance(self.kernels, str) and self.kernels == os.environ.get("NLDYN_KERNELS")
            where = " (from $NLDYN_KERNELS)" if from_env else ""
            raise InputError(f"execution kernels = {self.kernels!r}{where}; allowed: "
                             + ", ".join(map(repr, KERNEL_TIERS)))

    def lanes_per_batch(self) -> int:
        """``lane_batch_lanes``, or where it is None, this CPU's default (LANE_BATCH_LANES if lanes pay in whole
        sweeps here, else 0)."""
        if self.lane_batch_lanes is not None:
            return self.lane_batch_lanes
        return LANE_BATCH_LANES if lanes_pay_in_sweeps() else 0

    def replace(self, **changes) -> Execution:
        """A copy with some settings changed (validated)."""
        return checked_replace(self, "execution", changes)

    def __str__(self) -> str:
        return "\n".join(["how the work is carried out (Execution: never changes a result, in no fingerprint)",
                          *field_lines(self, field_docs(Execution))])


EXECUTION_FIELDS = ("kernels", "kernel_chunk_steps", "memory_budget_mb", "max_record_rows",
                    "points_in_flight_per_worker", "lane_batch_lanes")
DEFAULT_EXECUTION = Execution()
