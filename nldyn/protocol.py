"""The analysis protocol: what a function must do to be swept by :func:`nldyn.sweep` (``analyse=``).

An *analysis* computes one frozen result at one parameter point. ``nldyn.classify`` is one; an exponent
alone, sections alone, a periodic-orbit refinement are others. A sweep runs it at every point, serially,
in a process pool or on a Dask cluster, seeds continuation chains from it, checkpoints it and tabulates
it, without knowing what it computes. The rules (docs/architecture.md repeats them):

1. **Signature.** ``analysis(system, params, *, settings) -> R``: a :class:`~nldyn.ForcedSystem`, its
   validated :class:`~nldyn.ParamVector` and a :class:`~nldyn.RunSettings` whose ``u0`` is the point's
   initial state. Other options are bound beforehand with ``functools.partial``.
2. **Declared result type.** The return annotation names ``R``, a frozen dataclass derived from
   :class:`~nldyn.results.PointResult`. The sweep reads it to decode checkpoints.
3. **Continuation state.** For a continued sweep (``seeding="continue"``) ``R`` has a field ``final_state``,
   shape (dim,): the state the next point of the chain starts from; ``R.restart`` (True if that state is None
   or not finite) restarts the chain from its initial condition. A sweep with ``seeding="fixed"`` needs none.
4. **Deterministic.** The result depends only on ``(system, params, settings)``: no clock, no global
   state, randomness only from ``settings.numerics.seed``. This is what makes serial, pool and Dask runs
   bit-identical and checkpoints safe to resume.
5. **No side effects.** It does not write files or print; it may run in another process or machine.
6. **Failure is a result.** A run that diverges returns a result that says so (a status field); only
   invalid *inputs* raise, as :class:`~nldyn.InputError`.
7. **Importable.** For worker processes and Dask it is a module-level function (or a partial of one)
   whose module the workers can import; its result's fields are plain values and arrays.
8. **Columns from fields.** The table a sweep gives is derived from ``R``'s fields
   (:mod:`nldyn.results`); optional hooks: a ``sections`` array (n, dim) for bifurcation
   diagrams, ``same_attractor(other, numerics)`` for coexistence and hysteresis, ``extra_columns``.
9. **Named.** Its qualified name (with the partial's arguments), the fields of its result type and a digest
   of the source of the modules defining it and its result type, and of nldyn's core (``_CORE``), enter the
   checkpoint fingerprint, so results of another analysis, or of an edited one, are never mixed in on
   resume. (An edit in a user module that the analysis calls is not seen: delete the checkpoint then.)
10. **Run options in the settings.** Options that :class:`~nldyn.RunSettings` holds (``transient``,
   ``periods``, ``u0``, ...) go to the sweep, never into the partial.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import hashlib
import inspect
import re
import sys
import typing
from collections.abc import Callable
from pathlib import Path

from .errors import InputError
from .results import PointResult, check_result_type
from .settings import RunSettings


def analysis_name(analysis: Callable) -> str:
    """A stable, readable name: ``module.qualname``, with a partial's bound arguments (callables and enums
    by name, never by address)."""
    if isinstance(analysis, functools.partial):
        parts = [_describe(a) for a in analysis.args]
        parts += [f"{k}={_describe(v)}" for k, v in sorted(analysis.keywords.items())]
        return f"{analysis_name(analysis.func)}({', '.join(parts)})"
    module = getattr(analysis, "__module__", None) or "?"
    return f"{module}.{getattr(analysis, '__qualname__', type(analysis).__qualname__)}"


def shown_name(name: str) -> str:
    """An analysis name (:func:`analysis_name`) as a user writes it: nldyn's analysers by their function's name
    (``nldyn.analysis.deciding.classify.classify`` -> ``classify``), without the option a sweep passes by default
    (``evidence=False``)."""
    name = re.sub(r"\bnldyn\.analysis\.\w+\.\w+\.(\w+)", r"\1", name)
    return name.replace("(evidence=False)", "").replace("evidence=False, ", "").replace(", evidence=False", "")


def _describe(value) -> str:
    if isinstance(value, (tuple, list)):
        inner = ", ".join(_describe(v) for v in value)
        return f"({inner},)" if isinstance(value, tuple) and len(value) == 1 else f"({inner})"
    if isinstance(value, enum.Enum):
        return f"{type(value).__qualname__}.{value.name}"
    if callable(value):
        return analysis_name(value)
    return repr(value)


def result_type(analysis: Callable) -> type[PointResult]:
    """The result type an analysis declares by its return annotation (rule 2), or InputError."""
    target = analysis
    while isinstance(target, functools.partial):
        target = target.func
    if not callable(target) or not (inspect.isfunction(target) or inspect.isbuiltin(target)):
        raise InputError(f"analyse = {analysis!r}; allowed: a function (system, params, *, settings) -> result, "
                         "or a functools.partial of one")
    return _declared(target)


@functools.cache  # run_point asks at every point; a function unpickled in a worker is the same object
def _declared(target: Callable) -> type[PointResult]:
    analysis = target
    try:
        hint = typing.get_type_hints(target).get("return")
    except Exception as exc:  # noqa: BLE001 - any failure to resolve means the rule is not met
        raise InputError(f"analysis {analysis_name(analysis)}: its return annotation cannot be resolved ({exc})"
                         ) from None
    if not (isinstance(hint, type) and issubclass(hint, PointResult)):
        raise InputError(f"analysis {analysis_name(analysis)} must declare its result type, a PointResult "
                         f"subclass, as its return annotation (found {hint!r}); see nldyn.protocol")
    check_result_type(hint)
    return hint


def check_analysis(analysis: Callable) -> None:
    """InputError unless ``analysis`` meets the rules that can be checked before it runs (2 and 10)."""
    result_type(analysis)
    bound = set()
    target = analysis
    while isinstance(target, functools.partial):
        bound |= set(target.keywords)
        target = target.func
    clash = sorted(bound & set(RunSettings.names()))
    if clash:
        raise InputError(f"analysis {analysis_name(analysis)} binds the run option(s) {clash} in its partial; give "
                         "them to the sweep (settings= or its keywords) instead")


def analysis_fingerprint(analysis: Callable) -> dict:
    """What identifies an analysis in a checkpoint: its name, its result type's fields and types, and a
    digest of the source of the modules that define the analysis and the result type, and of nldyn's core
    (every module of the analysers, the kernels, the integrator, the system and settings types): an edit
    there can change a result, so a checkpoint made before it is not resumed."""
    target = analysis
    while isinstance(target, functools.partial):
        target = target.func
    cls = result_type(analysis)
    hints = typing.get_type_hints(cls)
    fields = [f"{f.name}: {hints[f.name]!r}" for f in dataclasses.fields(cls)]
    return {"name": analysis_name(analysis), "result_type": f"{cls.__module__}.{cls.__qualname__}",
            "fields": fields, "source": _source_digest(target, cls)}


_CORE = ("analysis/**/*.py", "_kernels/*.py", "integrator.py", "trajectory.py", "system.py", "settings.py",
         "numerics.py", "maps.py", "results.py", "protocol.py")
"""The files of nldyn whose source every analysis' checkpoint digest covers (relative to the package)."""


@functools.cache  # a calibration asks once per reading; a reloaded module gives new objects, so a new key
def _source_digest(target: Callable, cls: type) -> str:
    digest = hashlib.sha256()
    for module in sorted({getattr(target, "__module__", None), cls.__module__} - {None}):
        try:
            digest.update(inspect.getsource(sys.modules[module]).encode())
        except (KeyError, OSError, TypeError):
            digest.update(f"<no source for {module}>".encode())
    digest.update(_core_digest().encode())
    return digest.hexdigest()[:20]


@functools.cache
def _core_digest() -> str:
    root = Path(__file__).resolve().parent  # the nldyn package
    digest = hashlib.sha256()
    for path in sorted({f for pattern in _CORE for f in root.glob(pattern)}):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()
