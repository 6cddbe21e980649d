"""Every numerical setting, tolerance and threshold of nldyn, in one frozen object that prints.

``nldyn numerics`` (CLI) and ``print(nldyn.DEFAULT_NUMERICS)`` show them; every function that uses one
takes a ``numerics=`` argument to override, e.g. ``nldyn.DEFAULT_NUMERICS.replace(steps_per_section=512)``.
The rules that use them are explained in ``docs/numerics.md``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from ._fields import checked_replace, field_docs, field_lines, int_at_least
from .errors import InputError
from .execution import EXECUTION_FIELDS, KERNEL_TIERS, Execution

__all__ = ["DEFAULT_NUMERICS", "KERNEL_TIERS", "Execution", "Numerics", "checked_replace"]


@dataclass(frozen=True)
class Numerics:
    """Every numerical setting, tolerance and threshold of nldyn, in one frozen, validated object.

    Integration and analysis settings, all times in the system's own time unit: the RK4 step rules, the
    divergence bound, transients, the measuring window, periodicity and quasi-periodicity tests, Lyapunov
    exponents, the 0-1 test, attractor matching in sweeps, Newton and continuation, and resource limits.
    Each field is documented by the docstring that follows it in the source; ``print(DEFAULT_NUMERICS)`` and
    ``nldyn numerics`` list every field with its value and that text (and the compile-time constants of
    the RK4 kernel, which cannot be overridden per call), and docs/numerics.md explains the rules that use
    them.

    :data:`nldyn.DEFAULT_NUMERICS` holds the defaults. Every function that uses a setting takes a
    ``numerics=`` argument (or reads ``RunSettings.numerics``), and ``nldyn sweep`` and ``nldyn continue``
    take ``--numerics NAME=VALUE``. Override with ``DEFAULT_NUMERICS.replace(name=value, ...)``, or make one
    with ``Numerics(name=value, ...)``, keywords named as the fields (the others keep their defaults);
    both validate every value, and an unknown name or a value out of range is an :class:`InputError`.
    How the work is carried out (kernel tiers, chunking, memory, record caps, sweep scheduling) is its
    ``execution`` (:class:`~nldyn.execution.Execution`): never a result, so checkpoint digests leave it out
    (:meth:`fingerprint`).

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> fast = nldyn.DEFAULT_NUMERICS.replace(measure_periods=40, twin_exponent=False)
    >>> fast.measure_periods, nldyn.DEFAULT_NUMERICS.measure_periods
    (40, 200)
    >>> c = nldyn.classify(duffing(), {"gamma": 0.1}, transient=20, numerics=fast)
    >>> c.label, c.lle_method, c.evidence.tangent.method
    ('period-1 (1 maximum)', 'floquet', 'tangent')
    >>> nldyn.DEFAULT_NUMERICS.replace(measure_period=40)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: unknown numerics setting(s) ['measure_period']; known: steps_per_section, ...
    >>> nldyn.Numerics(period_tol=-1)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: numerics period_tol = -1; allowed: a finite number >= 0
    >>> print(nldyn.DEFAULT_NUMERICS)
    nldyn numerics: what can change a result (override with numerics=DEFAULT_NUMERICS.replace(...))
      steps_per_section                256          Minimum RK4 steps per base section period (the mesh period ...
    ...
    """

    # --- step size ---------------------------------------------------------------------------------
    steps_per_section: int = 256
    """Minimum RK4 steps per base section period (the mesh period of a gear model)."""
    min_steps_per_natural_period: int = 32
    """Minimum RK4 steps per shortest natural period: h <= T_nat / this (see docs/numerics.md)."""
    min_steps_per_period: int = 4
    """Smallest steps_per_period accepted from a user."""
    split_at_switches: bool = True
    """Split RK4 steps at switching surfaces (backlash edges) so that the step keeps 4th order."""
    tabulate_excitation: bool = True
    """Tabulate a declared time-only excitation once per parameter point."""
    # --- divergence ---------------------------------------------------------------------------------
    runaway_bound: float = 1e8
    """A state component with |u| above this (or non-finite) ends the run as 'diverged'."""
    # --- output ------------------------------------------------------------------------------------
    simulate_periods: int = 300
    """Full excitation periods ``simulate`` integrates when not told."""
    # --- transients ---------------------------------------------------------------------------------
    transient_min_periods: int = 20
    """Transient: at least this many full excitation periods are discarded."""
    transient_decay_multiples: float = 5.0
    """Transient: at least this many slowest decay times (1/zeta for the gear models) are discarded."""
    transient_max_periods: int = 3000
    """Automatic transient: give up (and say so) after this many full periods."""
    transient_check_periods: int = 40
    """Automatic transient: the section is tested for convergence every this many full periods."""
    autonomous_transient_fraction: float = 0.1
    """Autonomous systems, transient "auto": this fraction of the measured duration is discarded first."""
    # --- autonomous systems: step and event section (docs/numerics.md, "Autonomous systems") ------------
    autonomous_steps_per_natural_period: int = field(default=256, metadata={"scope": "autonomous"})
    """Autonomous systems without dt: h = natural period / this (InputError if none is declared)."""
    section_chunk_steps: int = field(default=4096, metadata={"scope": "autonomous"})
    """Autonomous systems: the trajectory streams through the section in chunks of this many steps; only
    crossings are kept, so memory is O(chunk + returns)."""
    section_idle_chunks: int = field(default=64, metadata={"scope": "autonomous"})
    """Autonomous systems: this many chunks in a row without a return end a phase ('no returns': the flow
    settled on an equilibrium or no longer reaches the section)."""
    section_tie: float = field(default=0.9, metadata={"scope": "autonomous"})
    """Default section: coordinates whose mean is crossed at least this fraction as often as the most
    crossed one tie, and the one of largest standard deviation among them is the normal."""
    # --- measurement --------------------------------------------------------------------------------
    measure_periods: int = 200
    """Full periods in the measuring window (sections, exponents, 0-1 test) after the transient."""
    extend_max_periods: int = 1600
    """classify, with the default window: while the evidence is undecided
    (``nldyn.analysis.deciding.regimes.undecided``:
    the exponent and the 0-1 test disagree, or the exponent sits in its zero band with neither a torus nor chaos
    shown, or a period repeats too few times) the measuring window doubles, up to this many periods (returns to
    the section, for a flow) in all. An explicit ``periods=`` is the caller's window and is never extended."""
    measure_min_periods: int = 40
    """Adaptive window (classify with the default window): after this many periods, and every
    transient_check_periods after that, the window ends early once the full-period section repeats and the
    largest exponent is negative beyond its zero band (a settled periodic response); at most
    measure_periods. Set it equal to measure_periods for a fixed window."""
    # --- periodicity --------------------------------------------------------------------------------
    period_tol: float = 1e-6
    """Section points repeat if they agree within this fraction of the attractor's size."""
    size_resolution: float = field(default=1e-9, metadata={"scope": "when changed"})
    """The attractor's size is at least this times max(1, max |u|): the section points of a stable fixed point of
    a map can cycle between neighbouring floating-point numbers, and repeat only to that resolution."""
    max_period: int = 64
    """Longest section period looked for (in full excitation periods)."""
    period_repeats: int = 4
    """A period counts once it fits this many times in the measuring window (the window is extended, or the
    adaptive one runs on, until it does)."""
    prominence: float = 0.02
    """A maximum of u counts as a cycle's peak if its prominence exceeds this fraction of u's range."""
    kink_order: float = field(default=3.0, metadata={"changes_results": False})
    """A convergence check (``verify=True``) says once that the right-hand side seems to have an undeclared kink when
    RK4's observed order over one forcing period (N, 2N, 4N steps) is below this (4 where smooth; a kink crossed
    without a switching surface gives about 2 or less). Only a notice: results do not depend on it."""
    loop_separation: float = 0.01
    """Two loops of a periodic response's phase portrait (x, dx/dt), each axis scaled to its range as a figure
    scales it, are visibly different if corresponding points lie farther apart than this fraction somewhere: 1 %
    is about two line widths (1 pt) on a 3.5-inch panel, so two such loops are drawn as two lines."""
    # --- Lyapunov exponents -------------------------------------------------------------------------
    renorm_time: float = 2.0
    """Tangent vectors and the twin are renormalised at most this many time units apart."""
    twin_separation: float = 1e-8
    """Initial and renormalised twin distance, as a fraction of max(1, |u|) at the start."""
    twin_exponent: bool = True
    """classify also estimates the exponent from a twin trajectory (a cross-check of the tangent method);
    off, the measuring window costs about half (lle_twin is then NaN)."""
    lyapunov_batches: int = 8
    """Exponent errors: the variance of the log growth summed over n/b, n/2b, n/4b, n/8b and n/16b consecutive
    renormalisation blocks (n in the window, b this number) is fitted as a + s L; error sqrt(a + s n) / time."""
    lyapunov_max_windows: int = 400
    """lyapunov(rtol=...): the window (periods, or duration for autonomous systems) doubles until the error
    is below rtol |lambda|, up to this many windows."""
    lle_zero_sigmas: float = 4.0
    """An exponent is 'zero' if |lambda| is within this many standard errors ..."""
    lle_zero_floor: float = 2e-4
    """... or within this absolute band (per unit time)."""
    lle_undecided_sigmas: float = 1.0
    """classify: an exponent above this many standard errors but inside its zero band is undecided (more window
    may show it positive, as weak chaos needs), and the default window is extended (``extend_max_periods``)."""
    # --- 0-1 test ----------------------------------------------------------------------------------
    k01_threshold: float = 0.5
    """0-1 test: K above this counts as evidence of chaos, below as regular."""
    k01_frequencies: int = 64
    """Number of random c values in (pi/5, 4 pi/5); K is their median."""
    k01_max_samples: int = 2000
    """At most this many (latest) section samples enter the 0-1 test (its cost grows as their square: 2000 take
    about 25 ms; an extended window of one section per period reaches it at 2000 periods)."""
    seed: int = 20141227
    """Seed of every random choice (0-1 test c values); recorded in outputs."""
    # --- quasi-periodicity ---------------------------------------------------------------------------
    closed_curve_ratio: float = 1.6
    """Section points form a closed curve if their angle-ordered path is at most this times the
    perimeter of their convex hull."""
    converging_spread_ratio: float = 0.5
    """A section is still converging if, for some period q <= max_period (a proper divisor of its period if
    it repeats; at most a quarter of the window), its mismatch over the second half of the measuring window
    is below this fraction of that over the first half; an automatic transient is then continued (up to
    transient_max_periods in total) and the response measured again. 0 switches this off."""
    forcing_period_tol: float = 1e-9
    """Area argument: f(t + T, u) counts as f(t, u) (T the declared period) if they differ by at most this
    fraction of the largest |f| at the sampled states."""
    divergence_floor: float = 2e-4
    """Area argument: the divergence (trace of df/du, per unit time) counts as negative below minus this, the
    resolution of the exponents (lle_zero_floor), whose sum it is."""
    divergence_step: float = 1e-6
    """Area argument: central-difference step of the divergence, as a fraction of max(|u_j|, attractor size)."""
    contraction_samples: int = 32
    """Area argument: base-section points of the window sampled, each also halfway to their centroid, and
    the centroid (the disc a closed curve through them would bound)."""
    # --- coexisting attractors (sweeps) ---------------------------------------------------------------
    attractor_match_tol: float = 1e-3
    """Two periodic responses are the same attractor if they have the same period and every section point
    of one lies within this fraction of the attractor size of a section point of the other."""
    attractor_extent_tol: float = 0.05
    """Two non-periodic responses with the same label are the same attractor if the minima and maxima of
    every state component agree within this fraction of the attractor size."""

    # --- basins of attraction (nldyn.basins; docs/basins.md) -------------------------------------------
    basin_discovery_per_axis: int = field(default=5, metadata={"scope": "when changed"})
    """Basins: starts per grid axis classified in full before any start is tracked (5 x 5 in a 2-D grid), at the
    centres of equal blocks of the grid; their attractors are the first catalogue."""
    basin_capture_tol: float = field(default=0.05, metadata={"scope": "when changed"})
    """Basins: a start is captured by a periodic attractor once its section points lie within this fraction of
    the attractor's size (max norm) of the attractor's points for ``basin_confirm_cycles`` whole cycles in a row
    (the radius is also at most a third of the distance to the nearest other attractor)."""
    basin_confirm_cycles: int = field(default=3, metadata={"scope": "when changed"})
    """Basins: whole cycles of a periodic attractor (its period times this, in map steps) a start's section
    points must stay within the capture radius to be labelled with it."""
    basin_cloud_tol: float = field(default=0.05, metadata={"scope": "when changed"})
    """Basins: a section point is inside a quasi-periodic or chaotic attractor when it lies within this fraction
    of the attractor's size of one of the attractor's measured section points."""
    basin_cloud_hits: int = field(default=30, metadata={"scope": "when changed"})
    """Basins: consecutive map steps inside a quasi-periodic or chaotic attractor that label a start with it."""
    basin_max_periods: int = field(default=400, metadata={"scope": "when changed"})
    """Basins: map steps a start is tracked before it is classified in full (a catalogue attractor not reached:
    a long transient, or an attractor not yet found)."""
    basin_rounds: int = field(default=3, metadata={"scope": "when changed"})
    """Basins: discovery rounds at most: after a tracking pass, up to ``basin_discovery_per_axis`` ** dim of the
    starts left undecided are classified, their new attractors join the catalogue and the undecided starts
    are tracked again; after the last round the starts still undecided are each classified in full."""

    # --- periodic orbits and continuation (docs/numerics.md, "Periodic orbits") --------------------------
    newton_tol: float = 1e-10
    """Periodic orbits (and classify's check of a periodic reading): Newton on P^p(u) - u = 0 has converged
    when |P^p(u) - u| (max norm) is at most this times max(1, |u|)."""
    newton_max_iter: int = 30
    """Periodic orbits: most Newton iterations (each one integrates p periods with dim tangent vectors)."""
    newton_backtracks: int = 10
    """Periodic orbits: a Newton step that does not lower the residual is halved up to this many times."""
    param_fd_step: float = field(default=6.0555e-6, metadata={"scope": "orbits"})
    """Continuation: central-difference step of dF/d(parameter), this times max(1, |parameter|) (eps^(1/3))."""
    continuation_ds: float = field(default=0.02, metadata={"scope": "orbits"})
    """Continuation: first pseudo-arclength step, in the Euclidean norm of (state, parameter)."""
    continuation_ds_min: float = field(default=1e-7, metadata={"scope": "orbits"})
    """Continuation: the step is halved after a failed corrector down to this; below it the branch ends."""
    continuation_ds_max: float = field(default=0.2, metadata={"scope": "orbits"})
    """Continuation: the step grows by 1.5 after an easy corrector (at most 2 iterations) up to this."""
    corrector_max_iter: int = field(default=8, metadata={"scope": "orbits"})
    """Continuation: Newton iterations of one corrector before the step is halved."""
    bifurcation_tol: float = field(default=1e-8, metadata={"scope": "orbits"})
    """Continuation: a bifurcation is located when its bracket along the branch is at most this times
    max(1, |(state, parameter)|) long (secant / regula falsi on the test function)."""
    jump_multiplier_distance: float = field(default=0.05, metadata={"scope": "orbits"})
    """Continuation: a test function that changes sign while the critical multiplier at the located point is
    farther than this from +1 or -1 is a jump of the multipliers, as where a piecewise-smooth orbit grazes a
    switching surface, not a fold or a period doubling: not reported (a smooth one is found within ~1e-6)."""
    multiplier_real_tol: float = 1e-8
    """Floquet multipliers with |Im mu| at most this times max(1, |mu|) count as real."""
    switch_amplitude: float = field(default=1e-3, metadata={"scope": "orbits"})
    """Branch switching at a period doubling: the period-2p orbit is sought this times max(1, |u|) away from
    the period-p orbit, along the eigenvector of the multiplier -1."""
    # --- equilibria of flows and their Hopf points (docs/numerics.md, "Equilibria and Hopf points") -------
    eigenvalue_zero_tol: float = field(default=1e-8, metadata={"scope": "when changed"})
    """Equilibria: an eigenvalue's imaginary part at most this times max(1, |lambda|) in magnitude counts as zero
    (a real eigenvalue: node or saddle, not focus; a real pair +-a zeroing the Hopf test is a neutral saddle,
    dropped), and so does its real part (on the imaginary axis: a non-hyperbolic equilibrium)."""
    hopf_fd_step: float = field(default=1.2e-4, metadata={"scope": "when changed"})
    """Hopf points, systems with ``jac``: the second and third derivatives B and C of f are central differences
    of the Jacobian displaced by this times max(1, |u|) along each (max-norm unit) direction; eps^(1/4), which
    balances the rounding eps/h^2 of the nested difference against its truncation h^2: l1 to about 1e-8 of its
    scale."""
    hopf_fd_step_no_jac: float = field(default=2.5e-3, metadata={"scope": "when changed"})
    """Hopf points, systems without ``jac`` (whose Jacobian is itself a central difference, to about eps^(2/3) =
    4e-11): the step of B and C, (eps^(2/3))^(1/4) = eps^(1/6), for l1 to about 1e-5 of its scale."""
    hopf_degenerate_tol: float = field(default=1e-4, metadata={"scope": "when changed"})
    """Hopf points: the first Lyapunov coefficient is 'degenerate' (neither sub- nor supercritical) when |l1| is
    at most this times its scale, ``(|<p, C(q, q, conj q)>| + 2 |<p, B(q, A^-1 B(q, conj q))>| + |<p, B(conj q,
    (2 i omega - A)^-1 B(q, q))>|) / (2 omega)``: above the finite differences' error without ``jac``."""
    hopf_switch_amplitude: float = field(default=1e-2, metadata={"scope": "when changed"})
    """Hopf branch switch: the first limit cycle is sought with this radius times max(1, max |u|) of the Hopf point's
    state, at the parameter offset the normal form gives for it (r^2 = -beta / (l1 omega))."""
    cusp_tangent_ratio: float = field(default=1e-3, metadata={"scope": "when changed"})
    """Bifurcation curves: a cusp is located where the parameter part of the curve's unit tangent falls to at most
    this times its size at the ends of the bracket it was found in (1e-11 at hardening Duffing's cusp); above, it is
    only detected (the projection reversed in a sharp turn or at a corner)."""


    # --- how the work is carried out (never a result) -------------------------------------------------
    execution: Execution = field(default_factory=Execution, metadata={"changes_results": False})
    """Kernel tiers, chunking, memory, record caps and sweep scheduling (:class:`~nldyn.execution.Execution`): they
    decide how the work runs, never what it computes, so no fingerprint holds them. ``replace`` takes their names
    too (``replace(kernels="generic")`` changes ``execution.kernels``)."""

    def replace(self, **changes) -> Numerics:
        """A copy with some settings changed (validated); the names of :class:`~nldyn.execution.Execution`'s fields
        change ``execution``."""
        moved = {name: changes.pop(name) for name in EXECUTION_FIELDS if name in changes}
        if moved:
            changes["execution"] = changes.get("execution", self.execution).replace(**moved)
        return checked_replace(self, "numerics", changes)

    @classmethod
    def from_dict(cls, values: Mapping) -> Numerics:
        """The Numerics of ``as_dict()`` (execution's fields flat beside the others, as sweeps store them)."""
        return DEFAULT_NUMERICS.replace(**dict(values))

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    def __post_init__(self):
        int_at_least("numerics", "steps_per_section", self.steps_per_section, 4)
        int_at_least("numerics", "min_steps_per_natural_period", self.min_steps_per_natural_period, 4)
        int_at_least("numerics", "min_steps_per_period", self.min_steps_per_period, 1)
        int_at_least("numerics", "autonomous_steps_per_natural_period", self.autonomous_steps_per_natural_period, 4)
        int_at_least("numerics", "section_chunk_steps", self.section_chunk_steps, 16)
        for name in ("transient_min_periods", "transient_max_periods", "transient_check_periods",
                     "measure_periods", "measure_min_periods", "max_period", "lyapunov_batches", "lyapunov_max_windows",
                     "k01_frequencies", "k01_max_samples", "simulate_periods",
                     "section_idle_chunks", "contraction_samples", "newton_max_iter", "corrector_max_iter",
                     "period_repeats", "extend_max_periods", "basin_discovery_per_axis", "basin_confirm_cycles",
                     "basin_cloud_hits", "basin_max_periods", "basin_rounds"):
            int_at_least("numerics", name, getattr(self, name), 1)
        int_at_least("numerics", "seed", self.seed, 0)
        int_at_least("numerics", "newton_backtracks", self.newton_backtracks, 0)
        if not isinstance(self.execution, Execution):
            raise InputError(f"numerics execution = {self.execution!r:.60}; allowed: an nldyn.Execution")
        for name in ("split_at_switches", "tabulate_excitation", "twin_exponent"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"numerics {name} = {getattr(self, name)!r}; allowed: True or False")
        for name in ("transient_decay_multiples", "period_tol", "prominence", "loop_separation", "kink_order",
                     "renorm_time", "twin_separation", "size_resolution",
                     "lle_zero_sigmas", "lle_zero_floor", "lle_undecided_sigmas", "k01_threshold", "closed_curve_ratio",
                     "attractor_match_tol", "attractor_extent_tol", "basin_capture_tol", "basin_cloud_tol",
                     "runaway_bound", "autonomous_transient_fraction",
                     "converging_spread_ratio", "forcing_period_tol", "divergence_floor", "divergence_step",
                     "newton_tol", "param_fd_step", "continuation_ds", "continuation_ds_min", "continuation_ds_max",
                     "bifurcation_tol", "jump_multiplier_distance", "multiplier_real_tol", "switch_amplitude",
                     "eigenvalue_zero_tol", "hopf_fd_step", "hopf_fd_step_no_jac", "hopf_degenerate_tol",
                     "hopf_switch_amplitude", "cusp_tangent_ratio"):
            value = getattr(self, name)
            finite = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            if not (finite and value >= 0):
                raise InputError(f"numerics {name} = {value!r}; allowed: a finite number >= 0")
        if not (isinstance(self.section_tie, (int, float)) and not isinstance(self.section_tie, bool)
                and 0 < self.section_tie <= 1):
            raise InputError(f"numerics section_tie = {self.section_tie!r}; allowed: a number in (0, 1]")
        if self.divergence_step == 0:
            raise InputError("numerics divergence_step = 0; allowed: a positive finite number")
        if self.converging_spread_ratio > 1:
            raise InputError(f"numerics converging_spread_ratio = {self.converging_spread_ratio!r}; allowed: a number "
                             "in [0, 1]")
        for name in ("param_fd_step", "continuation_ds", "continuation_ds_min", "switch_amplitude", "hopf_fd_step",
                     "hopf_fd_step_no_jac", "hopf_switch_amplitude"):
            if getattr(self, name) == 0:
                raise InputError(f"numerics {name} = 0; allowed: a positive finite number")
        if not 0 < self.newton_tol < 1:
            raise InputError(f"numerics newton_tol = {self.newton_tol!r}; allowed: a number in (0, 1) (a relative "
                             "residual)")
        if not self.continuation_ds_min <= self.continuation_ds <= self.continuation_ds_max:
            raise InputError(f"numerics continuation_ds = {self.continuation_ds!r}; allowed: between "
                             f"continuation_ds_min = {self.continuation_ds_min!r} and continuation_ds_max = "
                             f"{self.continuation_ds_max!r}")
        if not self.continuation_ds_min <= self.continuation_ds_max:
            raise InputError(f"numerics continuation_ds_min = {self.continuation_ds_min!r} is above "
                             f"continuation_ds_max = {self.continuation_ds_max!r}; allowed: min <= max")
        if self.runaway_bound == 0:
            raise InputError(f"numerics runaway_bound = {self.runaway_bound}; allowed: a positive finite number")
        for name, most in (("basin_max_periods", 100_000), ("basin_discovery_per_axis", 100), ("basin_rounds", 100),
                           ("basin_confirm_cycles", 10_000), ("basin_cloud_hits", 100_000)):
            if getattr(self, name) > most:  # a start on an unstable orbit is tracked this long: a hang, not a bound
                raise InputError(f"numerics {name} = {getattr(self, name)}; allowed: an integer from 1 to {most}")
        if self.transient_max_periods < self.transient_min_periods:
            raise InputError(f"numerics transient_max_periods = {self.transient_max_periods} is below "
                             f"transient_min_periods = {self.transient_min_periods}; allowed: >= it")

    def as_dict(self) -> dict:
        """Every setting by name, execution's flat beside the others (``from_dict`` reads it back)."""
        flat = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "execution"}
        return flat | dataclasses.asdict(self.execution)

    def fingerprint(self, autonomous: bool = False, orbits: bool = False) -> dict:
        """The settings that can change a result, as exact strings (repr), for checkpoint digests: all but
        ``execution`` (how the work runs) and ``kink_order`` (a warning's threshold), unless ``autonomous``
        those only autonomous systems read (the ``section_*`` settings), and unless ``orbits`` or changed from
        their defaults those only Newton and continuation read, so that the digests of runs that do not read
        them, such as the stored calibration's, do not depend on them."""
        def kept(f: dataclasses.Field) -> bool:
            scope = f.metadata.get("scope")
            if scope == "autonomous":
                return autonomous
            if scope == "orbits":
                return orbits or getattr(self, f.name) != f.default
            if scope == "when changed":  # added after stored digests were written: they stay valid
                return getattr(self, f.name) != f.default
            return f.metadata.get("changes_results", True)

        return {f.name: repr(getattr(self, f.name)) for f in dataclasses.fields(self) if kept(f)}

    def __str__(self) -> str:
        lines = ["nldyn numerics: what can change a result (override with numerics=DEFAULT_NUMERICS.replace(...))",
                 *field_lines(self, field_docs(Numerics), skip=("execution",)), str(self.execution)]
        from ._kernels import header, rk4  # compiled into the kernels, so not overridable per call

        lines.append("compile-time constants of the RK4 kernel (nldyn/_kernels/rk4.py, header.py)")
        for name, doc in _KERNEL_CONSTANTS.items():
            value = getattr(rk4, name) if hasattr(rk4, name) else getattr(header, name)
            lines.append(f"  {name:<32} {value!s:<12} {doc}")
        return "\n".join(lines)


_KERNEL_CONSTANTS = {
    "MAX_PIECES": "Most pieces one RK4 step is split into at switching surfaces.",
    "ROOT_ITERATIONS": "Most regula-falsi iterations to locate one crossing.",
    "ROOT_TOL": "Crossing located to this fraction of the step (or where the switching function is 0).",
    "SIDE_ITERATIONS": "Tangents in a split piece: most projections of a stage state that lies across a surface back "
                       "onto the piece's side before its Jacobian is taken.",
    "SIDE_OFFSET": "... to this times max(1, |u|) past the surface.",
    "FD_STEP": "Systems without jac: central-difference step of the Jacobian, this times max(1, |u_j|) "
               "(eps^(1/3); J to about 4e-11 relative).",
}


DEFAULT_NUMERICS = Numerics()
