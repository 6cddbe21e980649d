"""The search strategy: space-filling screening, then a pattern search around the best candidates.

1. **Screening by successive halving over the choices.** A scrambled Sobol sequence of the continuous
   dimensions (scipy.stats.qmc, seeded). The first rung crosses its first ``first_rung`` points with every
   combination of the choices. Each further rung keeps the better half of the combinations (ranked by the
   best score each has reached) and doubles their points (the next points of the same sequence), while the
   screen stays within ``screen_fraction`` x budget; a single remaining combination keeps doubling. A
   combination that reads the paper badly thus costs ``first_rung`` readings, not a share of the budget.
   With ``halving=False`` the whole screen is one cross of 2^m points with every combination. A larger
   budget keeps the smaller budget's readings (a Sobol sequence's first points do not depend on its length).
2. **Refinement.** The ``candidates`` best screened readings that differ (in their choices, or by more
   than ``initial_step`` in a continuous coordinate) each start a compass search in the unit cube: poll
   +- step along every continuous dimension and every other value of every choice; move to the best poll
   if it scores strictly higher (ties go to the first poll); otherwise halve the step, and stop below
   ``min_step``. Strict improvement is what makes the search work on a piecewise-constant score (a fraction of
   grid points): a plateau shrinks the step instead of wandering. No gradient is used. When every
   candidate has converged and budget remains, the next best screened readings that differ from every
   earlier start and end point start a new round of candidates (a multi-start search).

Every evaluated reading is kept, in evaluation order. Readings are evaluated in batches (the whole
screen, then one poll round of every active candidate), so a batch runs in parallel. The search is a
pure function of the space, the budget, the seed and the scores: the same inputs give the same readings.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from .._inputs import is_integer, is_number
from ..errors import InputError
from .space import Space

SEARCH_VERSION = 2
"""Changes whenever the search would choose other readings from the same inputs (part of a calibration's
fingerprint, so that a stored calibration made by another version is reported stale)."""


@dataclass(frozen=True)
class Strategy:
    """Settings of the search (see the module docstring)."""

    screen_fraction: float = 0.5
    """Share of the budget spent on screening (at least one Sobol point per choice combination)."""
    candidates: int = 4
    """Screened readings refined by pattern search."""
    initial_step: float = 0.25
    """First poll step, as a fraction of each continuous range (of its log for log ranges)."""
    min_step: float = 1.0 / 64.0
    """A candidate stops when its step falls below this."""
    halving: bool = True
    """Screen by successive halving over the choice combinations (module docstring); False: one full cross."""
    first_rung: int = 4
    """Sobol points per combination in the first rung of the halving (a power of 2)."""

    def __post_init__(self):
        checks = {"screen_fraction": (0.0, 1.0), "initial_step": (0.0, 1.0), "min_step": (0.0, 1.0)}
        for name, (lo, hi) in checks.items():
            v = getattr(self, name)
            if not is_number(v) or not lo < v <= hi:
                raise InputError(f"Strategy {name} = {v!r}; allowed: a number in ({lo:g}, {hi:g}]")
        if not is_integer(self.candidates) or self.candidates < 0:
            raise InputError(f"Strategy candidates = {self.candidates!r}; allowed: an integer >= 0")
        rung = self.first_rung
        if not is_integer(rung) or rung < 1 or (int(rung) & (int(rung) - 1)):
            raise InputError(f"Strategy first_rung = {self.first_rung!r}; allowed: a power of 2 (1, 2, 4, ...)")
        if not isinstance(self.halving, bool):
            raise InputError(f"Strategy halving = {self.halving!r}; allowed: True or False")
        if self.min_step > self.initial_step:
            raise InputError(f"Strategy min_step = {self.min_step} exceeds initial_step = {self.initial_step}")


@dataclass(frozen=True)
class Step:
    """One evaluated reading: its values, the stage ("screen" or "refine"), the candidate it belongs to
    (None while screening), the refinement round, and what the evaluator returned (``score`` first)."""

    reading: dict
    stage: str
    candidate: int | None
    round: int
    result: dict

    @property
    def score(self) -> float:
        return self.result["score"]


def _key(reading: dict) -> tuple:
    return tuple(sorted(reading.items()))


def _sobol(space: Space, n: int, seed: int) -> np.ndarray:
    if space.dim == 0:
        return np.zeros((1, 0))
    return qmc.Sobol(d=space.dim, scramble=True, seed=seed).random_base2(int(math.ceil(math.log2(max(n, 1)))))


def screen(space: Space, run, budget: int, seed: int, strategy: Strategy) -> list[tuple[np.ndarray, dict, dict]]:
    """Run the screening rungs (see the module docstring) through ``run(readings, owners, round)``, which
    returns each reading's result (None where the budget ran out). Returns every screened (coordinates,
    choices, reading)."""
    combos = space.combinations()
    limit = max(len(combos), int(strategy.screen_fraction * budget))
    full = 1 if space.dim == 0 else 2 ** int(math.floor(math.log2(max(1, limit // len(combos)))))
    halving = strategy.halving and space.dim > 0
    points = _sobol(space, limit, seed)
    done: list[tuple[np.ndarray, dict, dict]] = []
    best = [-math.inf] * len(combos)
    alive, lo, hi, spent, rung = list(range(len(combos))), 0, min(strategy.first_rung, full) if halving else full, 0, 0
    while True:
        design = [(points[i], c) for i in range(lo, hi) for c in alive]
        readings = [space.decode(x, combos[c]) for x, c in design]
        results = run(readings, [None] * len(readings), rung)
        for (x, c), reading, res in zip(design, readings, results):
            if res is not None:
                done.append((x, combos[c], reading))
                best[c] = max(best[c], _score(res))
        spent += len(design)
        if not halving or any(r is None for r in results):
            return done
        if len(alive) > 1:  # the better half by the best score reached, and every combination tied with it
            cut = sorted((best[c] for c in alive), reverse=True)[-(-len(alive) // 2) - 1]
            alive = [c for c in alive if best[c] >= cut]
        lo, hi, rung = hi, 2 * hi, rung + 1
        if hi > len(points) or spent + (hi - lo) * len(alive) > limit:
            return done


@dataclass
class _Candidate:
    number: int
    x: np.ndarray
    combo: dict
    reading: dict
    score: float
    step: float


def search(space: Space, evaluate: Callable[[list[dict], str], list[dict]], budget: int, seed: int,
           strategy: Strategy = Strategy()) -> list[Step]:
    """Run the search. ``evaluate(readings, stage)`` returns one dict per reading with a ``score``
    (higher is better, NaN for a reading that cannot be evaluated). Returns every evaluated reading."""
    steps: list[Step] = []
    cache: dict[tuple, dict] = {}

    def run(batch: list[dict], stage: str, owners: list[int | None], round_: int) -> None:
        fresh, seen = [], set()
        for reading, owner in zip(batch, owners):
            k = _key(reading)
            if k in cache or k in seen or len(steps) + len(fresh) >= budget:
                continue
            seen.add(k)
            fresh.append((reading, owner))
        if fresh:
            results = evaluate([r for r, _ in fresh], stage)
            for (reading, owner), result in zip(fresh, results):
                cache[_key(reading)] = result
                steps.append(Step(reading, stage, owner, round_, result))
        return [cache.get(_key(r)) for r in batch]

    screened = screen(space, lambda readings, owners, r: run(readings, "screen", owners, r), budget, seed, strategy)
    used: list[_Candidate] = []  # the start and the end point of every candidate so far
    round_ = 0
    while len(steps) < budget:
        active = _start(screened, cache, strategy, used)  # a restart once every candidate has converged
        if not active:
            break
        used += [dataclasses.replace(c, x=c.x.copy()) for c in active] + active
        while active and len(steps) < budget:
            round_ += 1
            polls = [(c, *p) for c in active for p in _polls(space, c)]
            run([r for _, _, _, r in polls], "refine", [c.number for c, _, _, _ in polls], round_)
            if any(_key(r) not in cache for _, _, _, r in polls):
                return steps  # the budget ran out inside this round
            active = _advance(active, polls, cache, strategy)
    return steps


def _score(result: dict) -> float:
    s = result["score"]
    return s if math.isfinite(s) else -math.inf


def _start(screened, cache, strategy: Strategy, used: list[_Candidate]) -> list[_Candidate]:
    """The next ``strategy.candidates`` best screened readings that differ from each other and from every
    earlier start and end point in ``used`` (in their choices, or by more than the first step)."""
    order = sorted(range(len(screened)), key=lambda i: -_score(cache[_key(screened[i][2])]))
    chosen: list[_Candidate] = []
    for i in order:
        if len(chosen) >= strategy.candidates:
            break
        x, combo, reading = screened[i]
        score = _score(cache[_key(reading)])
        if score == -math.inf:
            break
        distinct = all(combo != c.combo or np.max(np.abs(x - c.x), initial=0.0) > strategy.initial_step
                       for c in chosen + used)
        if distinct:
            number = len(used) + len(chosen)
            chosen.append(_Candidate(number, x.copy(), dict(combo), reading, score, strategy.initial_step))
    return chosen


def _polls(space: Space, c: _Candidate) -> list[tuple[np.ndarray, dict, dict]]:
    """The candidate's polls as (unit coordinates, choices, reading), in a fixed order."""
    out = []
    for i in range(space.dim):
        for sign in (1.0, -1.0):
            x = c.x.copy()
            x[i] = min(1.0, max(0.0, x[i] + sign * c.step))
            reading = space.decode(x, c.combo)
            if reading != c.reading:
                out.append((x, c.combo, reading))
    for name, values in space.choices:
        for v in values:
            if v != c.combo[name]:
                combo = {**c.combo, name: v}
                out.append((c.x.copy(), combo, space.decode(c.x, combo)))
    return out


def _advance(active: list[_Candidate], polls, cache, strategy: Strategy) -> list[_Candidate]:
    kept: list[_Candidate] = []
    for c in active:
        best = None
        for owner, x, combo, reading in polls:
            if owner is c:
                s = _score(cache[_key(reading)])
                if s > (c.score if best is None else best[0]):
                    best = (s, x, combo, reading)
        if best is not None:
            c.score, c.x, c.combo, c.reading = best
        else:
            c.step /= 2.0
        if c.step >= strategy.min_step and all(_key(c.reading) != _key(k.reading) for k in kept):
            kept.append(c)  # a candidate that lands on another's reading merges into it
    return kept
