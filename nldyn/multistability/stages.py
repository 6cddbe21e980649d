"""The stages of a basin computation, each a list of independent tasks run through one executor and checkpointed.

A stage is a name and its tasks: classifying starts in full (discovery, and the starts no attractor captured) or
tracking blocks of starts (nldyn/multistability/tracking.py). Every finished task is saved at once in the stage's own
checkpoint folder (``<checkpoint>/<stage>``, the sweep's file format: nldyn/sweeps/checkpoint.py), whose manifest
holds everything that changes the stage's results, so a resumed computation reuses exactly the tasks it finished.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .._files import atomic
from .._progress import tqdm
from ..analysis.deciding.classification import Classification
from ..analysis.deciding.classify import classify
from ..errors import InputError
from ..results import PointResult
from ..sweeps.checkpoint import MANIFEST, Checkpoint
from .tracking import Tracked


def classify_start(system, params, settings, start: np.ndarray) -> Classification:
    """The full classification of the response from ``start`` (classify with its Newton refinement, no figure
    evidence): a discovery or fallback task."""
    return classify(system, params, settings=settings.replace(u0=np.asarray(start, dtype=float)), evidence=False)


def digest(fingerprint: dict) -> str:
    """A short hash of a JSON-able fingerprint."""
    return hashlib.sha256(json.dumps(fingerprint, sort_keys=True).encode()).hexdigest()[:20]


def states_fingerprint(states: np.ndarray) -> str:
    """A hash of an array of states, exact to the bit."""
    return hashlib.sha256(np.ascontiguousarray(states, dtype=np.float64).tobytes()).hexdigest()[:20]


KIND = "nldyn basins"
"""How a basin computation's top-level manifest (``<checkpoint>/manifest.json``) names it (``computation``)."""


def claim_folder(folder, fingerprint: dict, resume: bool, what: str) -> Path | None:
    """The checkpoint folder of a basin computation (``what``: "basins" or "basins along a parameter"), checked and
    marked: its top-level manifest holds the computation's fingerprint, so that a rerun without ``resume`` is
    refused, a resume checks the inputs, and ``nldyn basins --overwrite`` can clear it. A folder that holds anything
    else (a sweep's checkpoint, one's own files) is refused and left alone."""
    if folder is None:
        return None
    if not isinstance(folder, (str, os.PathLike)) or (isinstance(folder, str) and not folder.strip()):
        raise InputError(f"checkpoint = {folder!r:.60}; allowed: a folder path (str or os.PathLike), not empty")
    folder = Path(folder)
    if folder.is_symlink() or (folder.exists() and not folder.is_dir()):
        raise InputError(f"checkpoint {str(folder)!r} is not a folder; allowed: a folder (new, or of the run to "
                         "resume)")
    manifest = folder / MANIFEST
    full = {**fingerprint, "computation": f"{KIND}: {what}"}
    if manifest.exists():
        try:
            stored = json.loads(manifest.read_text())
        except (OSError, ValueError) as exc:
            raise InputError(f"checkpoint manifest {str(manifest)!r} is unreadable ({exc}); delete the folder to start "
                             "again") from None
        kind = stored.get("computation") if isinstance(stored, dict) else None
        if not isinstance(kind, str) or not kind.startswith(KIND):
            raise InputError(f"checkpoint folder {str(folder)!r} holds another run (not a basin computation's); choose "
                             "another folder (it is left as it is)")
        if not resume:
            raise InputError(f"checkpoint folder {str(folder)!r} already holds a basin computation; resume it "
                             "(resume=True, --resume), choose another folder, or start again (--overwrite)")
        old = stored.get("fingerprint", {})
        if stored.get("digest") != digest(full):
            differ = sorted(k for k in set(old) | set(full) if old.get(k) != full.get(k)) if isinstance(old, dict) \
                else []
            raise InputError(f"checkpoint in {str(folder)!r} belongs to a different basin computation (differs in: "
                             f"{', '.join(differ) or 'its inputs'}); resume with the same inputs or choose another "
                             "folder")
        return folder
    if folder.exists() and any(folder.iterdir()):
        raise InputError(f"checkpoint folder {str(folder)!r} is not empty and holds no basin computation; choose a new "
                         "or empty folder (nothing in it is touched)")
    folder.mkdir(parents=True, exist_ok=True)
    with atomic(manifest) as tmp:
        record = {"computation": full["computation"], "digest": digest(full), "fingerprint": full}
        Path(tmp).write_text(json.dumps(record, indent=1, sort_keys=True))
    return folder


class Stages:
    """Runs the stages of one basin computation through ``executor``, checkpointed in ``folder`` (or not)."""

    def __init__(self, executor, folder: Path | None, resume: bool, base_fingerprint: dict, system, progress: bool,
                 budget_mb: float, in_flight_per_worker: int):
        self.executor, self.system, self.progress = executor, system, progress
        self.folder = folder
        self.resume, self.base, self.budget_mb = resume, base_fingerprint, budget_mb
        self.limit = 1 if executor.workers == 1 else in_flight_per_worker * executor.workers
        self.computed = self.reused = 0

    def run(self, name: str, work, tasks: list[tuple], fingerprint: dict, result_type: type, weights=None,
            desc: str = "basins") -> list[PointResult]:
        """``work(*task)`` for every task, in task order; ``fingerprint`` (with the computation's own) identifies
        the stage's results in its checkpoint; ``weights`` (one per task) count starts on the progress bar."""
        weights = [1] * len(tasks) if weights is None else list(weights)
        store, done = self._open(name, fingerprint, result_type, len(tasks))
        results: dict[int, PointResult] = dict(done)
        pending = [i for i in range(len(tasks)) if i not in done]
        self.computed += len(pending)
        self.reused += len(done)
        bar = tqdm(total=sum(weights), initial=sum(weights[i] for i in done), disable=not self.progress, delay=2.0,
                   mininterval=1.0, unit="start", desc=f"{desc}: {name}")
        in_flight: dict = {}
        try:
            while pending or in_flight:
                while pending and len(in_flight) < self.limit:
                    i = pending.pop(0)
                    in_flight[self.executor.submit(work, *tasks[i])] = i
                for fut in self.executor.wait_any(list(in_flight)):
                    i = in_flight.pop(fut)
                    results[i] = fut.result()
                    if store is not None:
                        store.save(i, results[i], {"stage": name})
                    bar.update(weights[i])
        finally:
            bar.close()
            if store is not None:
                store.close()
        return [results[i] for i in range(len(tasks))]

    def _open(self, name: str, fingerprint: dict, result_type: type, n: int):
        if self.folder is None:
            return None, {}
        full = {**self.base, "stage": name, **fingerprint}
        folder = self.folder / name
        resume = self.resume and (folder / MANIFEST).exists()
        store = Checkpoint(folder, full, digest(full), resume, result_type, self.system, self.budget_mb)
        return store, store.load(n, lambda i: {"stage": name})


STAGE_TYPES = {"classify": Classification, "track": Tracked}
"""The result type each kind of stage checkpoints."""
