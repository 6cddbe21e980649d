"""``nldyn cache``: where the compiled kernels live, how much space they take, and ``--clear``."""

from __future__ import annotations

import shutil


def add_parser(sub) -> None:
    p = sub.add_parser("cache", help="show (or --clear) the folder of generated, compiled kernels")
    p.add_argument("--clear", action="store_true", help="delete every generated kernel module and its numba cache")
    p.set_defaults(func=run)


def run(args) -> int:
    from .._kernels.binding import cache_dir

    folder = cache_dir() / "kernels"
    files = [f for f in folder.rglob("*") if f.is_file()] if folder.exists() else []
    modules = sorted({f.name.split(".")[0] for f in files if f.suffix == ".py"})
    size = sum(f.stat().st_size for f in files)
    print(f"{folder}: {len(modules)} kernel modules, {len(files)} files, {size / 1e6:.1f} MB")
    if args.clear and folder.exists():
        shutil.rmtree(folder)
        print("cleared; kernels compile again on first use")
    return 0
