"""The calibration checkpoint: an append-only journal of finished sweep points, one JSON line each.

Layout of a checkpoint folder::

    manifest.json    what wrote it (the calibration's fingerprint, for the reader) and the format version
    points.jsonl     one line per finished point: the digest of its sweep, its index and its result's
                     fields and arrays (nldyn.results.encode; floats written by repr, so they read
                     back to the bit)
    .lock            locked (fcntl.lockf, a POSIX record lock: released when the writing process dies,
                     and not inherited by the worker processes it forks) by the one process writing here

Points are keyed by the digest of their sweep (:meth:`SweepSpec.digest`), which covers every input that
changes a result, so a point is only ever reused for exactly the sweep that computed it; a resumed or
enlarged calibration (a larger budget, another held-out grid) recomputes nothing it has. Each line carries
the digest of its content, so a line damaged or edited by hand is found and refused. The digest is a checksum,
not a signature: whoever can write the folder can also write a line with a matching digest, so the journal is
only as trustworthy as the folder's permissions. Any malformed content is an InputError naming the file and the
line, never a traceback; nldyn's files there are never reached through a symbolic link (a link is refused,
naming it), so nothing outside the folder is read, truncated or appended to. Each line is written and flushed
at once, so a SIGKILL loses no finished point; a line cut short by a kill is the
last one and is dropped on resume. The file is synced to disk every :data:`SYNC_SECONDS`.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np

from .._files import MALFORMED, open_own, read_text_own, reason, refuse_link, write_text
from .._inputs import flag
from ..errors import InputError
from ..results import encode

MANIFEST, POINTS, LOCK = "manifest.json", "points.jsonl", ".lock"
FORMAT = "nldyn calibration journal 3"
SYNC_SECONDS = 2.0
_HELD: set[str] = set()  # folders this process holds (POSIX record locks do not exclude their own process)


class Journal:
    """An open checkpoint folder (see the module docstring); ``close()`` releases it."""

    def __init__(self, folder, fingerprint: dict, resume: bool):
        if not isinstance(folder, (str, os.PathLike)):
            raise InputError(f"checkpoint = {folder!r}; allowed: a folder path")
        self.folder = Path(folder)
        resume = flag("resume", resume)
        if self.folder.is_symlink() or (self.folder.exists() and not self.folder.is_dir()):
            raise InputError(f"checkpoint = {str(self.folder)!r} is not a folder (or is a link to one)")
        manifest = self.folder / MANIFEST
        if manifest.exists() and not resume:
            raise InputError(f"checkpoint folder {str(self.folder)!r} already holds a calibration; resume it "
                             "(resume=True, --resume) or choose another folder")
        if not manifest.exists() and self.folder.exists() and any(p.name != LOCK for p in self.folder.iterdir()):
            raise InputError(f"checkpoint folder {str(self.folder)!r} is not empty and holds no calibration; "
                             "choose another folder")
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            self._lock = open_own(self.folder / LOCK, "a", "lock file")  # held until close()
        except OSError as exc:
            raise InputError(f"checkpoint folder {str(self.folder)!r} cannot be written ({exc.strerror})") from None
        self._key = str(self.folder.resolve())
        try:
            if self._key in _HELD:
                raise OSError
            fcntl.lockf(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock.close()
            raise InputError(f"checkpoint folder {str(self.folder)!r} is in use by another running "
                             "calibration") from None
        _HELD.add(self._key)
        try:
            if manifest.exists():
                self._check(manifest)
            else:
                text = json.dumps({"format": FORMAT, "fingerprint": fingerprint}, indent=1, sort_keys=True)
                write_text(manifest, text)
            self.lines: dict[tuple[str, int], int] = {}  # (digest, index) -> its line in POINTS
            self.done = self._read()
            self._file = open_own(self.folder / POINTS, "a", "journal")  # appended to until close()
        except InputError:
            self.close()
            raise
        except OSError as exc:
            self.close()
            raise InputError(f"checkpoint folder {str(self.folder)!r} cannot be used ({exc.strerror}: "
                             f"{exc.filename})") from None
        self._synced = time.monotonic()

    def _check(self, manifest: Path) -> None:
        try:
            stored = json.loads(read_text_own(manifest, "checkpoint manifest"))
            found = stored.get("format") if isinstance(stored, dict) else None
        except InputError:
            self.close()
            raise
        except (OSError, *MALFORMED):
            found = None
        if found != FORMAT:
            self.close()
            what = (f"was written in another journal format ({found!r}, this version reads {FORMAT!r})"
                    if isinstance(found, str) and found.startswith("nldyn calibration journal") else
                    "is not an nldyn calibration journal")
            raise InputError(f"checkpoint manifest {str(manifest)!r} {what}; choose another folder")

    def _read(self) -> dict[str, dict[int, tuple[dict, dict]]]:
        """Every finished point by sweep digest and index, as (fields, arrays) for
        :func:`nldyn.results.decode`. A damaged last line (a kill during its write) is
        cut off; damage anywhere else is an error."""
        path = refuse_link(self.folder / POINTS, "journal")
        if not path.exists():
            return {}
        with open_own(path, "rb", "journal") as fh:
            data = fh.read()
        done: dict[str, dict[int, tuple[dict, dict]]] = {}
        lines = data.split(b"\n")
        good = 0
        for n, line in enumerate(lines):
            if not line:
                if n < len(lines) - 1:
                    raise InputError(f"checkpoint file {str(path)!r} has an empty line {n + 1}; it is damaged")
                continue
            try:
                digest, index, record = _parse(line)
                done.setdefault(digest, {})[index] = record
                self.lines[digest, index] = n + 1
            except MALFORMED as exc:
                if n == len(lines) - 1:  # cut short by a kill: drop it
                    break
                raise InputError(f"checkpoint file {str(path)!r} is damaged at line {n + 1} ({reason(exc)}); "
                                 "delete the folder to start again") from None
            good += len(line) + 1
        if good < len(data):
            with open_own(path, "r+b", "journal") as fh:
                fh.truncate(good)
        return done

    def where(self, digest: str, index: int) -> str:
        """The file and line of a stored point, for a message."""
        return f"{str(self.folder / POINTS)!r} line {self.lines.get((digest, index), '?')}"

    def append(self, digest: str, index: int, result) -> None:
        fields, arrays = encode(result)
        shaped = {k: {"shape": list(v.shape), "data": v.ravel().tolist()} for k, v in arrays.items()}
        body = json.dumps({"d": digest, "i": int(index), "fields": fields, "arrays": shaped})
        self._file.write(f'{{"h": "{_hash(body)}", "p": {body}}}\n')
        self.done.setdefault(digest, {})[int(index)] = (fields, arrays)
        self._file.flush()  # in the OS from here on: a SIGKILL of this process cannot lose it
        if time.monotonic() - self._synced > SYNC_SECONDS:
            os.fsync(self._file.fileno())
            self._synced = time.monotonic()

    def close(self) -> None:
        f = getattr(self, "_file", None)
        if f is not None and not f.closed:
            f.flush()
            os.fsync(f.fileno())
            f.close()
        lock = getattr(self, "_lock", None)
        if lock is not None and not lock.closed:
            fcntl.lockf(lock, fcntl.LOCK_UN)
            lock.close()
            _HELD.discard(self._key)


def _hash(body: str) -> str:
    return hashlib.sha256(body.encode()).hexdigest()[:16]


def _parse(line: bytes) -> tuple[str, int, tuple[dict, dict]]:
    """(sweep digest, point index, (fields, arrays)) of one journal line; ValueError if it is damaged or
    was edited."""
    outer = json.loads(line)
    body = json.dumps(outer["p"])
    if not isinstance(outer["h"], str) or outer["h"] != _hash(body):
        raise ValueError("content digest does not match")
    rec = outer["p"]
    if (not isinstance(rec["fields"], dict) or not isinstance(rec["d"], str) or not isinstance(rec["i"], int)
            or isinstance(rec["i"], bool) or rec["i"] < 0 or not isinstance(rec["arrays"], dict)):
        raise ValueError("malformed record")
    arrays = {}
    for k, v in rec["arrays"].items():
        if not isinstance(v["shape"], list) or not all(isinstance(n, int) and n >= 0 for n in v["shape"]):
            raise ValueError(f"array {k!r} has no valid shape")
        arrays[k] = np.array(v["data"], dtype=float).reshape(v["shape"])
    return rec["d"], rec["i"], (rec["fields"], arrays)
