"""Checkpoints: one file per finished point, written atomically, so an interrupted sweep loses nothing.

Layout of a checkpoint folder::

    manifest.json         the sweep's fingerprint (every input that changes a result) and its digest
    point-000123.npz      the result of point 123: its fields (JSON, floats by repr) and array fields

A point file is written to a temporary name in the same folder, flushed to disk and renamed; a kill at
any moment leaves either the complete file or a temporary one, which is ignored (and removed) on resume.
A checkpoint written by a different sweep, or a damaged point file, is an error, never mixed in silently.
"""

from __future__ import annotations

import json
import os
import re
import zipfile
from pathlib import Path

import numpy as np

from .._files import MALFORMED, atomic, open_own, read_arrays, read_text_own, reason
from .._inputs import flag
from ..errors import InputError
from ..results import decode, encode

MANIFEST = "manifest.json"
_POINT = re.compile(r"^point-(\d{6,})\.npz$")


def check_resume(checkpoint, resume, what: str) -> None:
    """InputError unless ``resume`` is a bool and, if True, ``checkpoint`` names the folder of the interrupted
    ``what`` ("sweep", "run")."""
    if flag("resume", resume) and checkpoint is None:
        raise InputError(f"resume=True needs the checkpoint folder of the interrupted {what} (checkpoint=...)")


LOCK = ".lock"


def clear(folder: Path) -> None:
    """Delete the checkpoint folder ``folder`` (a sweep's, a calibration's or a continuation's) to start again,
    unless another run holds its lock (then an InputError). Only a folder with nldyn's own manifest or lock is
    deleted."""
    import shutil

    folder = Path(folder)
    if not folder.exists():
        return
    if not folder.is_dir() or not ((folder / MANIFEST).exists() or (folder / LOCK).exists()):
        raise InputError(f"{str(folder)!r} is not an nldyn checkpoint folder (no {MANIFEST}); it is left alone")
    held = _lock(folder)
    try:
        _not_locked_by_a_calibration(folder)
        shutil.rmtree(folder)
    finally:
        if held is not None:
            held.close()


def _not_locked_by_a_calibration(folder: Path) -> None:
    """A calibration's journal locks its folder with fcntl.lockf (a record lock, which its forked workers do
    not inherit), which flock does not see: test that lock too, releasing it at once."""
    try:
        import fcntl
    except ImportError:
        return
    with open_own(folder / LOCK, "a", "lock file") as fh:
        try:
            fcntl.lockf(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError(f"checkpoint folder {str(folder)!r} is in use by a running calibration (it holds its "
                             "lock); wait for it to finish, or choose another folder") from None
        fcntl.lockf(fh, fcntl.LOCK_UN)


def _lock(folder: Path):
    """An exclusive lock on ``folder`` (fcntl.flock on its .lock file, released when the file is closed or the
    process ends); a second run on the same folder gets an InputError. No lock where fcntl is missing."""
    try:
        import fcntl
    except ImportError:  # not POSIX
        return None
    fh = open_own(folder / LOCK, "a+", "lock file")
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise InputError(f"checkpoint folder {str(folder)!r} is in use by another run (it holds its lock); wait "
                         "for it to finish, or choose another folder") from None
    return fh


def _atomic_write(path: Path, write) -> None:
    with atomic(path) as tmp, open(tmp, "wb") as fh:
        write(fh)


class Checkpoint:
    """A checkpoint folder for one sweep (see the module docstring)."""

    def __init__(self, folder: str | os.PathLike, fingerprint: dict, digest: str, resume: bool, result_type: type,
                 system, budget_mb: float = 4096.0):
        if not isinstance(folder, (str, os.PathLike)):
            raise InputError(f"checkpoint = {folder!r:.40}; allowed: a folder path (str or os.PathLike)")
        self.folder = Path(folder)
        if self.folder.is_symlink() or (self.folder.exists() and not self.folder.is_dir()):
            raise InputError(f"checkpoint {str(self.folder)!r} is not a folder; allowed: a folder (new or of the "
                             "run to resume)")
        self.digest = digest
        self.result_type, self.system = result_type, system
        self.budget_mb = budget_mb
        self.made_folder, self.made_manifest = not self.folder.exists(), False
        self.folder.mkdir(parents=True, exist_ok=True)
        self._lock = _lock(self.folder)  # held until close() or the process ends
        try:
            self._open(fingerprint, resume)
        except BaseException:
            self.close()
            raise

    def _open(self, fingerprint: dict, resume: bool) -> None:
        """Check or write the manifest (under the lock), and remove the temporary files of a killed writer."""
        digest = self.digest
        manifest = self.folder / MANIFEST
        if manifest.exists():
            if not resume:
                raise InputError(f"checkpoint folder {str(self.folder)!r} already holds a sweep; resume it "
                                 "(resume=True, --resume) or choose another folder")
            self._check_manifest(manifest, fingerprint)
        else:
            if self.folder.exists() and any(_POINT.match(p.name) for p in self.folder.iterdir()):
                raise InputError(f"checkpoint folder {str(self.folder)!r} has point files but no {MANIFEST}; "
                                 "it is not a usable checkpoint: delete it or choose another folder")
            text = json.dumps({"digest": digest, "fingerprint": fingerprint}, indent=1, sort_keys=True)
            _atomic_write(manifest, lambda fh: fh.write(text.encode()))
            self.made_manifest = True
        for tmp in self.folder.glob(".tmp-*"):  # left by a kill during a write (the lock says no writer is live)
            tmp.unlink(missing_ok=True)

    def close(self, unused: bool = False) -> None:
        """Release the folder's lock (another run may then open it). ``unused``: the run stopped before computing
        anything (no scheduler, say): what this call created (the manifest, the lock file, the folder) is removed,
        so that the same command can run again without --resume or --overwrite."""
        if unused and self.made_manifest and self._lock is not None and not any(
                _POINT.match(p.name) for p in self.folder.iterdir()):
            (self.folder / MANIFEST).unlink(missing_ok=True)
            (self.folder / LOCK).unlink(missing_ok=True)
            if self.made_folder and not any(self.folder.iterdir()):
                self.folder.rmdir()
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def _check_manifest(self, manifest: Path, fingerprint: dict) -> None:
        def unreadable(exc):
            return InputError(f"checkpoint manifest {str(manifest)!r} is unreadable ({reason(exc)}); delete the "
                              "folder to start again")
        try:
            stored = json.loads(read_text_own(manifest, "checkpoint manifest"))
        except InputError:
            raise
        except (OSError, *MALFORMED) as exc:
            raise unreadable(exc) from None
        if _other_kind(stored):
            raise InputError(f"{str(self.folder)!r} holds {_other_kind(stored)}, not the checkpoint of a sweep; "
                             "choose another folder (it is left as it is)")
        try:
            old_digest, old = stored["digest"], stored["fingerprint"]
            if not isinstance(old, dict) or not isinstance(old_digest, str):
                raise TypeError("its digest is not a string or its fingerprint not a mapping")
        except MALFORMED as exc:
            raise unreadable(exc) from None
        if old_digest != self.digest:
            differ = sorted(k for k in set(old) | set(fingerprint) if old.get(k) != fingerprint.get(k))
            raise InputError(f"checkpoint in {str(self.folder)!r} belongs to a different sweep (differs in: "
                             f"{', '.join(differ) or 'version'}); resume with the same inputs or choose another "
                             "folder")

    def path(self, index: int) -> Path:
        return self.folder / f"point-{index:06d}.npz"

    def save(self, index: int, result, inputs: dict | None = None) -> None:
        """Write the point file of point ``index``: the result, the sweep's digest, the index and ``inputs``
        (JSON-able: what identifies the point, e.g. its parameter values and chain), checked on resume."""
        fields, arrays = encode(result)
        text = json.dumps(fields)  # floats round-trip exactly (repr); NaN allowed
        own = json.dumps({"index": int(index), **(inputs or {})}, sort_keys=True)

        def write(fh):
            np.savez(fh, fields=np.array(text), digest=np.array(self.digest), inputs=np.array(own),
                     **{f"array_{k}": v for k, v in arrays.items()})

        _atomic_write(self.path(index), write)

    def load(self, n_points: int, inputs=None) -> dict:
        """Every finished point: index -> result (of the sweep's result type). ``inputs(index)``, if given, is
        what :meth:`save` recorded for that point; a file holding another point (copied or renamed) is an
        InputError (the lock is then released)."""
        try:
            return self._load(n_points, inputs)
        except BaseException:
            self.close()
            raise

    def _load(self, n_points: int, inputs) -> dict:
        done: dict = {}
        for p in sorted(self.folder.iterdir()):
            m = _POINT.match(p.name)
            if not m:
                continue
            index = int(m.group(1))
            if index >= n_points:
                raise InputError(f"checkpoint file {str(p)!r} names point {index}, but the sweep has {n_points}")
            try:
                z = read_arrays(p, lambda k: k in ("fields", "digest", "inputs") or k.startswith("array_"),
                                self.budget_mb, "checkpoint file")
                if str(z["digest"]) != self.digest:
                    raise ValueError("written by a different sweep")
                own = json.loads(str(z["inputs"]))
                if not isinstance(own, dict):
                    raise TypeError("its inputs are not a mapping")
                arrays = {k[len("array_"):]: v for k, v in z.items() if k.startswith("array_")}
                done[index] = decode(self.result_type, json.loads(str(z["fields"])), arrays, self.system)
            except InputError as exc:
                if str(p) in str(exc):
                    raise
                raise InputError(f"checkpoint file {str(p)!r} holds a value nldyn refuses ({exc}); delete it to "
                                 "recompute that point") from None
            except (OSError, EOFError, zipfile.BadZipFile, *MALFORMED) as exc:
                raise InputError(f"checkpoint file {str(p)!r} is damaged or not a point file of this run "
                                 f"({reason(exc)}); delete it to recompute that point") from None
            expected = json.loads(json.dumps({"index": index, **(inputs(index) if inputs else {})}, sort_keys=True))
            if own != expected:
                raise InputError(f"checkpoint file {str(p)!r} holds point {own.get('index')} ({own}), not point "
                                 f"{index} ({expected}): it was copied or renamed; delete it to recompute that point")
        return done


def _other_kind(stored) -> str:
    """What else an nldyn folder with this manifest holds ("a calibration's journal"), or ""."""
    if isinstance(stored, dict) and str(stored.get("format", "")).startswith("nldyn calibration journal"):
        return "a calibration's journal"
    return ""
