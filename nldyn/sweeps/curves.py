"""Several bifurcation curves at once: one two-parameter continuation per start, on the sweep executors.

:func:`continue_curves` runs :func:`nldyn.bifurcation_curve` from each (branch, bifurcation, stop) in this process, a
local process pool or a Dask cluster, and can save every finished curve in a checkpoint folder (one file per curve,
the sweep's format), so that an interrupted run resumes with the curves already done. A curve depends only on its
inputs, so the curves are bit-identical however they ran.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence

from .._inputs import flag, shown
from ..analysis.orbits.branch import Branch
from ..analysis.orbits.curve import Curve
from ..analysis.orbits.curves import bifurcation_curve
from ..analysis.orbits.tracing import Bifurcation
from ..errors import InputError
from ..protocol import _core_digest
from ..system import ForcedSystem, check_system
from .branches import run_saved
from .checkpoint import Checkpoint, check_resume

_OPTIONS = ("bounds", "ds", "ds_min", "ds_max", "max_steps", "tol", "numerics")


def run_curve(system: ForcedSystem, branch: Branch, at: Bifurcation, param2: str, stop2: float, options: dict
              ) -> Curve:
    """One curve (a module-level function, so worker processes and Dask can import it)."""
    return bifurcation_curve(system, branch, at, param2, stop2, **options)


def _starts(starts) -> list[tuple[Branch, Bifurcation, float]]:
    ok = isinstance(starts, Sequence) and len(starts) > 0 and all(
        isinstance(s, Sequence) and len(s) == 3 and isinstance(s[0], Branch) and isinstance(s[1], Bifurcation)
        for s in starts)
    if not ok:
        raise InputError(f"starts = {shown(starts)}; allowed: a non-empty sequence of (branch, bifurcation, stop2) "
                         "triples, the bifurcation one of the branch's")
    return [(b, at, s) for b, at, s in starts]


def _identity(branch: Branch, at: Bifurcation, stop2) -> dict:
    """What a checkpoint compares of one start: the branch's system, parameters and period, the bifurcation and
    the stop (repr of every float)."""
    return {"params": {k: repr(float(v)) for k, v in branch.params.items()}, "param": branch.param,
            "period": branch.period, "steps_per_period": branch.steps_per_period, "kind": at.kind,
            "value": repr(float(at.value)), "state": [repr(float(x)) for x in at.state],
            "period_time": repr(float(at.period_time)), "stop2": repr(float(stop2))}


def continue_curves(
    system: ForcedSystem,
    starts,
    param2: str,
    *,
    workers: int | None = None,
    scheduler=None,
    scheduler_timeout: float = 10.0,
    checkpoint=None,
    resume: bool = False,
    progress: bool = True,
    **options,
) -> tuple[Curve, ...]:
    """Continue a bifurcation curve from each (branch, bifurcation, stop2) of ``starts``, in parallel.

    Each curve is :func:`nldyn.bifurcation_curve` ``(system, branch, bifurcation, param2, stop2, **options)``;
    ``workers``, ``scheduler``, ``checkpoint`` and ``resume`` are those of :func:`nldyn.sweep` (one checkpoint file
    per curve; a resumed run checks that its starts and options are those of the folder's run).

    Parameters
    ----------
    system : ForcedSystem
        The system the branches belong to.
    starts : sequence of (Branch, Bifurcation, float)
        Each curve's branch, its fold, period doubling or Neimark-Sacker point, and where the curve ends in
        ``param2``.
    param2 : str
        The second parameter of every curve.
    workers, scheduler, scheduler_timeout, checkpoint, resume, progress
        As in :func:`nldyn.sweep`.
    **options
        ``bounds``, ``ds``, ``ds_min``, ``ds_max``, ``max_steps``, ``tol``, ``numerics`` of
        :func:`nldyn.bifurcation_curve`.

    Returns
    -------
    tuple of Curve
        One curve per start, in order, bit-identical however they ran.

    Raises
    ------
    InputError
        For an input outside what is allowed (the message names it), or a checkpoint of another run.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> d = duffing()
    >>> br = nldyn.continuation(d, {"gamma": 0.25}, "gamma", 0.25, 0.28, transient=50)
    >>> pd = next(b for b in br.bifurcations if b.kind == "PD")
    >>> up, down = nldyn.continue_curves(d, [(br, pd, 1.25), (br, pd, 1.15)], "omega", workers=1, progress=False,
    ...                                  max_steps=10)
    >>> up.status, down.status
    ('reached omega = 1.25', 'reached omega = 1.15')
    """
    unknown = set(options) - set(_OPTIONS)
    if unknown:
        raise InputError(f"unknown curve option(s) {sorted(unknown)}; known: {', '.join(_OPTIONS)}")
    check_system(system)
    items = _starts(starts)
    progress = flag("progress", progress)
    for branch, at, stop2 in items:  # every start's inputs checked before anything forks
        bifurcation_curve(system, branch, at, param2, stop2, **{**options, "max_steps": 1})
    store, done = _open(system, items, param2, options, checkpoint, resume)
    calls = {i: (run_curve, system, *items[i][:2], param2, items[i][2], options)
             for i in range(len(items)) if i not in done}
    results = run_saved(system, calls, done, store, lambda i: _identity(*items[i]),
                        (workers, scheduler, scheduler_timeout), progress, "curve", f"curves {system.name}")
    return tuple(results[i] for i in range(len(items)))


def _open(system, items, param2, options, checkpoint, resume):
    check_resume(checkpoint, resume, "run")
    if checkpoint is None:
        return None, {}
    fingerprint = {
        "kind": "bifurcation curves", "system": system.name, "system_description": system.description,
        "param2": param2, "starts": [_identity(*item) for item in items],
        "options": {k: repr(v) for k, v in sorted(options.items())}, "core": _core_digest(),
    }
    digest = hashlib.sha256(json.dumps(fingerprint, sort_keys=True).encode()).hexdigest()[:20]
    store = Checkpoint(checkpoint, fingerprint, digest, resume, Curve, system)
    return store, store.load(len(items), lambda i: _identity(*items[i]))
