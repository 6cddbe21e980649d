"""Files written whole or not at all: a temporary file in the same folder, flushed to disk, then renamed.

A kill or a full disk during the write leaves the previous file (or none) and a ``.tmp-*`` file, never a
file cut mid-row that a reader would take for a complete one.
"""

from __future__ import annotations

import errno
import os
import tempfile
import tokenize
import zipfile
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` (same suffix) to write to; on success it is flushed to disk and
    renamed to ``path``, on any exception removed. A symbolic link at ``path`` is refused (:func:`refuse_link`):
    the rename would put nldyn's file in place of the user's link."""
    path = refuse_link(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
            os.fchmod(fh.fileno(), 0o666 & ~umask())  # mkstemp's 0600 would survive the rename
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def umask() -> int:
    """The process's umask, read without changing it where the system says it (Linux), else set and restored."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_text(path: str | os.PathLike, text: str) -> None:
    """``Path(path).write_text(text)``, atomically."""
    with atomic(path) as tmp:
        tmp.write_text(text)


_PARQUET_NOTED: list[bool] = []


def write_parquet(frame, path: Path, parquet: bool | None = None) -> bool:
    """Write ``frame`` to ``path`` as Parquet (atomically): ``parquet=None`` if pyarrow is installed (silently
    not, else: the CSV beside it holds the same table), ``True`` always (without pyarrow: one note per process,
    naming the file and how to get it), ``False`` never. Returns whether it was written."""
    import warnings

    if parquet is False:
        return False
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        if parquet and not _PARQUET_NOTED:
            _PARQUET_NOTED.append(True)
            warnings.warn(f"{Path(path).name} not written: pyarrow is not installed (pip install pyarrow, or "
                          "'nldyn[all]'); the CSV holds the same table", stacklevel=3)
        return False
    with atomic(path) as tmp:
        frame.to_parquet(tmp, index=False)
    return True


# -- nldyn's own files in a folder: never through a link, never more than a budget -----------------------------

MALFORMED = (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError, RecursionError)
"""What parsing a malformed saved file raises (each reader turns it into an InputError naming the file)."""


def reason(exc: BaseException) -> str:
    """What was wrong with a file, in a line, without numpy's advice to unpickle."""
    text = str(exc).split(". ")[0] if "allow_pickle" in str(exc) else str(exc)
    return " ".join(f"{type(exc).__name__}: {text}".split())[:200]


def refuse_link(path: str | os.PathLike, what: str = "file") -> Path:
    """``path``, unless it is a symbolic link: nldyn writes and reads its own files in its folders (checkpoints,
    journals, locks, outputs) and never follows a link there to a file elsewhere (an InputError naming it)."""
    from .errors import InputError

    path = Path(path)
    if path.is_symlink():
        raise InputError(f"{str(path)!r} is a symbolic link where nldyn keeps its own {what}; nldyn does not follow "
                         "it (it could change a file outside the folder): remove the link, or choose another folder")
    return path


def open_own(path: str | os.PathLike, mode: str = "r", what: str = "file"):
    """``open(path, mode)`` (text or binary; "r", "r+", "a", "a+", "w" and their "b" forms) that refuses a symbolic
    link (O_NOFOLLOW: even one made after a check). A new file is private to the user (mode 0600)."""
    flags = {"r": os.O_RDONLY, "r+": os.O_RDWR, "a": os.O_WRONLY | os.O_CREAT | os.O_APPEND,
             "a+": os.O_RDWR | os.O_CREAT | os.O_APPEND,
             "w": os.O_WRONLY | os.O_CREAT | os.O_TRUNC}[mode.replace("b", "")]
    refuse_link(path, what)

    def opener(name, _flags):
        return os.open(name, flags | getattr(os, "O_NOFOLLOW", 0), 0o600)

    try:
        return open(path, mode, opener=opener)  # noqa: SIM115 - the caller closes it
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            refuse_link(path, what)  # a link made since the check
        raise


def read_text_own(path: str | os.PathLike, what: str = "file") -> str:
    with open_own(path, "r", what) as fh:
        return fh.read()


def npz_sizes(zipped) -> dict[str, int]:
    """Bytes each array of an open ``np.load`` of an .npz file would take once read, from the headers of its
    members alone (nothing else is decompressed); ValueError for a member that is not a plain array (an object
    array would need unpickling)."""
    import numpy as np

    sizes = {}
    for name in zipped.files:
        with zipped.zip.open(name + ".npy") as member:
            version = np.lib.format.read_magic(member)
            read_header = {(1, 0): np.lib.format.read_array_header_1_0,
                           (2, 0): np.lib.format.read_array_header_2_0}.get(version)
            if read_header is None:
                raise ValueError(f"array {name!r} has an .npy format {version} nldyn does not write")
            shape, _, dtype = read_header(member)
        if dtype.hasobject:
            raise ValueError(f"array {name!r} holds Python objects (nldyn never writes them: it is not nldyn's file)")
        sizes[name] = int(np.prod(shape, dtype=object)) * dtype.itemsize
    return sizes


def read_arrays(path: str | os.PathLike, wanted, budget_mb: float, what: str = "file") -> dict:
    """The arrays ``wanted`` (names, or a callable name -> bool) of the .npz file at ``path``, read as data
    (``allow_pickle=False``) and only once the headers show that all of them fit in ``budget_mb`` MB; members not
    wanted are never decompressed. A file larger than that, or not an .npz of plain arrays, is a ValueError
    (OSError if it cannot be read); a symbolic link an InputError."""
    import numpy as np

    keep = wanted if callable(wanted) else set(wanted).__contains__
    with open_own(path, "rb", what) as fh:
        try:
            with np.load(fh, allow_pickle=False) as zipped:
                if not hasattr(zipped, "files"):
                    raise ValueError("it is a single array, not an .npz archive")
                sizes = {k: v for k, v in npz_sizes(zipped).items() if keep(k)}
                total = sum(sizes.values())
                if total > budget_mb * 1e6:
                    raise ValueError(f"its arrays would take {total / 1e6:.4g} MB, above "
                                     f"numerics.execution.memory_budget_mb = {budget_mb:g}")
                missing = [k for k in (() if callable(wanted) else wanted) if k not in sizes]
                if missing:
                    raise KeyError(f"it has no array {missing[0]!r}")
                return {k: zipped[k] for k in sizes}
        except (zipfile.BadZipFile, zlib.error, EOFError, NotImplementedError, tokenize.TokenError,
                SyntaxError) as exc:  # numpy parses a member's header with tokenize and ast
            raise ValueError(f"it is not a readable .npz archive ({type(exc).__name__}: {exc})") from None
