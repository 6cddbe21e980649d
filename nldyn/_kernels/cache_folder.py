"""The folder of generated kernel modules: where it is, who may write it, its size cap and pruning.

Every generated module (KINDS: the generic kernel, a system's wrappers, its specialised and lane kernels, a user's
numba function) is one ``.py`` file plus the files numba caches for it in ``__pycache__/`` and, for those a builder
compiles, its ``.ready`` and ``.lock`` files (build.py), all named after the module. Loading a module sets the
access time of its ``.py`` file (not its modification time: numba checks that against its cache index), so pruning
removes the modules used longest ago first.

A process holds a shared ``flock`` on the ``.py`` file of every module it loaded, for as long as it runs; pruning
deletes a module only while it holds the exclusive lock on it, so it never deletes one that a live process (a
long sweep, another checkout sharing the cache) still uses. Two kinds of pruning:

- :func:`prune_versions`, when a new module is written: the other versions of the same system (same variant
  line: the same system name, sizes and function origins, an older source) go, but the KEEP_VERSIONS used last;
- :func:`prune`: beyond the size cap, whole modules, those used longest ago first.
"""

from __future__ import annotations

import fcntl
import math
import os
import sys
import time
from pathlib import Path

from ..errors import InputError

CACHE_CAP_MB = 500.0
"""Default size cap of the kernels folder (MB); ``$NLDYN_CACHE_MAX_MB`` sets another. A system's kernel module
with every specialisation it compiled takes 0.5 to 1 MB."""

KINDS = {"nldyn_generic_": "generic kernel", "nldyn_wrap_": "wrappers", "nldyn_kernel_": "kernel",
         "nldyn_lanes_": "lane kernel", "nldyn_user_": "script function", "nldyn_inline_": "inline copy"}
"""The generated modules by name prefix: the generic kernel (generic.py), a system's wrappers for it (wrappers.py),
its specialised kernels and lane kernels (binding.py), user functions and their inline copies (the lane kernel's,
user_source.user_module(inline=True))."""
KEEP_VERSIONS = 3
"""Older versions of one system's module kept besides the newest (an edit reverted finds its kernels again); the
size cap prunes the rest, those used longest ago first."""
PREFIXES = tuple(KINDS)
VARIANT = "# nldyn variant "
"""First line of every generated module: the prefix, then a hash of what makes it a version of one system."""

_HELD: dict[str, int] = {}  # module name -> descriptor of its .py file, shared-locked while this process runs


def cache_dir() -> Path:
    """Folder of the generated kernel modules: $NLDYN_CACHE_DIR, else $XDG_CACHE_HOME/nldyn, else ~/.cache/nldyn."""
    root = os.environ.get("NLDYN_CACHE_DIR")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "nldyn"


def kernels_dir() -> Path:
    return cache_dir() / "kernels"


def generic_dir() -> Path:
    """Folder of the generic kernel (generic.py), which is the same for every system and user: $NLDYN_GENERIC_DIR,
    else :func:`kernels_dir`. Several cache folders (a test suite's, a cluster's) can share one generic kernel by
    pointing it at one folder."""
    root = os.environ.get("NLDYN_GENERIC_DIR")
    return Path(root) if root else kernels_dir()


def trusted_kernels_dir() -> Path:
    """:func:`kernels_dir`, made private and checked (:func:`trusted`)."""
    return trusted(kernels_dir())


def trusted(folder: Path) -> Path:
    """``folder`` (and its parent), created private (mode 0700) if new, and checked: the files there are code
    that nldyn imports (and numba's index files there are unpickled), so a folder that another user owns or
    that group or others may write is refused (an InputError naming it and the fix)."""
    from ..errors import InputError

    for path in (folder.parent, folder):
        if not path.exists():
            path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = path.stat()
        mine = not hasattr(os, "getuid") or st.st_uid == os.getuid()
        if not mine or st.st_mode & 0o022:
            why = "is owned by another user" if not mine else "can be written by group or others"
            raise InputError(f"the kernel cache folder {str(path)!r} {why}: its files are code nldyn imports, so "
                             f"it must be yours alone (chmod go-w {str(path)!r}, or set NLDYN_CACHE_DIR to a "
                             "private folder)")
    return folder


def cap_bytes() -> float:
    """The size cap in bytes: ``$NLDYN_CACHE_MAX_MB`` if set, else CACHE_CAP_MB."""
    text = os.environ.get("NLDYN_CACHE_MAX_MB")
    if text is None or not text.strip():
        return CACHE_CAP_MB * 1e6
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0):
        raise InputError(f"NLDYN_CACHE_MAX_MB = {text!r}; allowed: a size in MB >= 0 (unset: {CACHE_CAP_MB:g})")
    return value * 1e6


def modules(folder: Path) -> dict[str, list[Path]]:
    """The generated modules in ``folder``: module name -> its files (source and caches)."""
    out: dict[str, list[Path]] = {}
    if folder.exists():
        for f in folder.rglob("*"):
            name = f.name.split(".")[0]
            if f.is_file() and name.startswith(PREFIXES):
                out.setdefault(name, []).append(f)
    return out


def touch(path: Path) -> None:
    """Mark the module ``path`` as used now (its access time; the modification time is kept)."""
    try:
        st = path.stat()
        os.utime(path, ns=(time.time_ns(), st.st_mtime_ns))
    except OSError:
        pass  # a read-only or vanished file is not worth failing a computation for


def hold(path: Path) -> bool:
    """Take a shared lock on the module file ``path`` for the rest of this process (pruning by any process
    then spares it). False if the file is gone (pruned between writing and loading it: write it again)."""
    name = path.name.split(".")[0]
    if name in _HELD:
        return True
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return False
    fcntl.flock(fd, fcntl.LOCK_SH)
    try:
        same = os.fstat(fd).st_ino == os.stat(path).st_ino
    except FileNotFoundError:
        same = False
    if not same:
        os.close(fd)
        return False
    _HELD[name] = fd
    return True


def prune_versions(folder: Path, module_name: str, variant: str, keep: int = KEEP_VERSIONS) -> list[str]:
    """Delete the other versions of ``module_name`` in ``folder`` but the ``keep`` used last: the modules of the
    same kind whose first line is the same ``variant`` line, unless a process holds them. Returns the deleted
    module names."""
    prefix = next((p for p in PREFIXES if module_name.startswith(p)), None)
    if prefix is None:
        return []
    found = modules(folder)
    others = [name for name in found
              if name != module_name and name.startswith(prefix) and _variant(folder / f"{name}.py") == variant]
    others.sort(key=lambda n: (_used(folder / f"{n}.py"), n), reverse=True)
    return [name for name in sorted(others[keep:]) if _delete(folder, name, found[name])]


def prune(folder: Path, cap: float, keep=()) -> list[str]:
    """Delete whole modules, those used longest ago first, until the generated files in ``folder`` take at
    most ``cap`` bytes; never a module named in ``keep``, loaded in this process or held by another. Returns
    the deleted module names."""
    found = modules(folder)
    sizes = {name: sum(_size(f) for f in files) for name, files in found.items()}
    total = sum(sizes.values())
    spared = set(keep) | {name for name in sys.modules if name.startswith(PREFIXES)}
    deleted = []
    for name in sorted(found, key=lambda n: (_used(folder / f"{n}.py"), n)):
        if total <= cap:
            break
        if name in spared or not _delete(folder, name, found[name]):
            continue
        total -= sizes[name]
        deleted.append(name)
    return deleted


def _variant(source: Path) -> str | None:
    try:
        with open(source) as fh:
            line = fh.readline().rstrip("\n")
    except (OSError, UnicodeDecodeError):
        return None
    return line if line.startswith(VARIANT) else None


def _delete(folder: Path, name: str, files: list[Path]) -> bool:
    """Delete ``files``, those of module ``name``, while holding the exclusive lock on its source; False
    (nothing deleted) if a process holds it, this one included."""
    if name in _HELD:
        return False
    source = folder / f"{name}.py"
    try:
        fd = os.open(source, os.O_RDONLY)
    except FileNotFoundError:
        fd = None  # only cache files left
    try:
        if fd is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return False
        for f in files:
            try:
                f.unlink()
            except OSError:
                pass
        return True
    finally:
        if fd is not None:
            os.close(fd)


def _size(f: Path) -> int:
    try:
        return f.stat().st_size
    except OSError:
        return 0


def _used(source: Path) -> float:
    try:
        return source.stat().st_atime
    except OSError:
        return 0.0  # only cache files left: oldest
