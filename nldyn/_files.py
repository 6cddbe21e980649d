"""Files written whole or not at all: a temporary file in the same folder, flushed to disk, then renamed.

A kill or a full disk during the write leaves the previous file (or none) and a ``.tmp-*`` file, never a
file cut mid-row that a reader would take for a complete one.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` (same suffix) to write to; on success it is flushed to disk and
    renamed to ``path``, on any exception removed."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    """``Path(path).write_text(text)``, atomically."""
    with atomic(path) as tmp:
        tmp.write_text(text)


def write_parquet(frame, path: Path) -> bool:
    """Write ``frame`` to ``path`` as Parquet (atomically) if pyarrow is installed; False if it is not."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    with atomic(path) as tmp:
        frame.to_parquet(tmp, index=False)
    return True


def parquet_missing(path: Path) -> str:
    """The one line that says ``path`` was not written, and how to get it."""
    return f"{Path(path).name} not written: pyarrow is not installed (pip install pyarrow, or 'nldyn[all]')"
