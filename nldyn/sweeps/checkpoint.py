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

from .._files import atomic
from .._inputs import flag
from ..analysis.results import decode, encode
from ..errors import InputError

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
    with open(folder / LOCK, "a") as fh:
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
    fh = open(folder / LOCK, "a+")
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
                 system):
        if not isinstance(folder, (str, os.PathLike)):
            raise InputError(f"checkpoint = {folder!r:.40}; allowed: a folder path (str or os.PathLike)")
        self.folder = Path(folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise InputError(f"checkpoint {str(self.folder)!r} is not a folder; allowed: a folder (new or of the "
                             "run to resume)")
        self.digest = digest
        self.result_type, self.system = result_type, system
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
        for tmp in self.folder.glob(".tmp-*"):  # left by a kill during a write (the lock says no writer is live)
            tmp.unlink(missing_ok=True)

    def close(self) -> None:
        """Release the folder's lock (another run may then open it)."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def _check_manifest(self, manifest: Path, fingerprint: dict) -> None:
        try:
            stored = json.loads(manifest.read_text())
            old_digest, old = stored["digest"], stored["fingerprint"]
            if not isinstance(old, dict) or not isinstance(old_digest, str):
                raise TypeError("its digest is not a string or its fingerprint not a mapping")
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise InputError(f"checkpoint manifest {str(manifest)!r} is unreadable ({exc}); delete the folder "
                             "to start again") from None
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
                with np.load(p, allow_pickle=False) as z:
                    if str(z["digest"]) != self.digest:
                        raise ValueError("written by a different sweep")
                    own = json.loads(str(z["inputs"]))
                    arrays = {k[len("array_"):]: z[k] for k in z.files if k.startswith("array_")}
                    done[index] = decode(self.result_type, json.loads(str(z["fields"])), arrays, self.system)
            except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
                raise InputError(f"checkpoint file {str(p)!r} is damaged or not a point file of this run "
                                 f"({_reason(exc)}); delete it to recompute that point") from None
            expected = json.loads(json.dumps({"index": index, **(inputs(index) if inputs else {})}, sort_keys=True))
            if own != expected:
                raise InputError(f"checkpoint file {str(p)!r} holds point {own.get('index')} ({own}), not point "
                                 f"{index} ({expected}): it was copied or renamed; delete it to recompute that point")
        return done


def _reason(exc: Exception) -> str:
    """The reason of a failed read in a line, without numpy's advice to load pickled data."""
    text = str(exc).split(". ")[0] if "allow_pickle" in str(exc) else str(exc)
    return " ".join(f"{type(exc).__name__}: {text}".split())[:200]
