"""``nldyn cache``: where the compiled kernels live, how much space they take, the size cap, ``--clear``."""

from __future__ import annotations

import shutil

from .common import examples


def add_parser(sub) -> None:
    p = sub.add_parser("cache", help="show (or --clear) the folder of generated, compiled kernels",
                       description="Show the folder of nldyn's generated and compiled kernels ($NLDYN_CACHE_DIR, "
                       "default ~/.cache/nldyn): each system with its kept versions, their size and last use, and "
                       "the size cap; --clear deletes it (everything compiles again on first use).",
                       epilog=examples("nldyn cache", "nldyn cache --clear"))
    p.add_argument("--clear", action="store_true", help="delete every generated kernel module and its numba cache")
    p.set_defaults(func=run)


def per_system(found: dict) -> list[dict]:
    """One row per system (or script function) in the cache and kind of module: how many versions (one per
    source version of its functions) are kept, their size and when one was last used. Module names are
    ``<prefix><system>_<digest>`` (the system name with every character that is not a letter or digit
    written as ``_``; the generic kernel's is ``nldyn_generic_<scratch>_<digest>``)."""
    import time

    from .._kernels.cache_folder import KINDS

    rows: dict[tuple, dict] = {}
    for name, files in found.items():
        prefix = next(p for p in KINDS if name.startswith(p))
        system = name[len(prefix):].rsplit("_", 1)[0]
        kind = KINDS[prefix]
        row = rows.setdefault((system, kind), {"system": system, "kind": kind, "versions": 0, "size": 0, "used": 0.0})
        row["versions"] += 1
        row["size"] += sum(f.stat().st_size for f in files)
        row["used"] = max(row["used"], max(max(f.stat().st_atime, f.stat().st_mtime) for f in files))
    out = sorted(rows.values(), key=lambda r: (r["system"], r["kind"]))
    for r in out:
        r["last used"] = time.strftime("%Y-%m-%d %H:%M", time.localtime(r.pop("used")))
    return out


def run(args) -> int:
    from .._kernels.cache_folder import KINDS, cap_bytes, kernels_dir, modules

    folder = kernels_dir()
    files = [f for f in folder.rglob("*") if f.is_file()] if folder.exists() else []
    found = modules(folder)
    kind = {name: next(k for p, k in KINDS.items() if name.startswith(p)) for name in found}
    counts = {k: sum(v == k for v in kind.values()) for k in KINDS.values()}
    size = sum(f.stat().st_size for f in files)
    held = ", ".join(f"{n} {k}" for k, n in counts.items() if n) or "no modules"
    print(f"{folder}: {held}; {len(files)} files, {size / 1e6:.1f} MB (cap {cap_bytes() / 1e6:g} MB, "
          "$NLDYN_CACHE_MAX_MB; the modules used longest ago are deleted beyond it)")
    for row in per_system(found):
        print(f"  {row['system']:<32} {row['kind']:<16} {row['versions']:>3} version(s) {row['size'] / 1e6:8.2f} MB  "
              f"last used {row['last used']}")
    if args.clear and folder.exists():
        shutil.rmtree(folder)
        print("cleared; kernels compile again on first use")
    return 0
