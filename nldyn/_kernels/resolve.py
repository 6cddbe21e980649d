"""How a system's generated modules reach its numba functions: by their code, by their name, or in memory.

- A user's function (a script's, a notebook's, a module's of one's own) is written into a generated module of its
  own (user_source.py) and imported from there: the modules that use it are then keyed on its code, however it
  was reached (run as a script, imported from a module, a renamed copy).
- nldyn's own functions, and a user's function that cannot be written out but can be imported, are imported by
  their module and name; the files they come from are in the digest (provenance.py).
- A function that is neither (its source is missing, it reads an array from its globals) is injected into a
  module made in memory: its kernels compile once per process and are not cached on disk. ``reason`` says why.
"""

from __future__ import annotations

import sys
import threading
from dataclasses import dataclass, field

from .._importable import import_path
from ..errors import InputError
from .header import ROLES, functions_of
from .modules import load_module
from .user_source import Unsupported, UserModule, user_module


@dataclass(frozen=True)
class Resolved:
    """A system's functions and how generated modules import them.

    ``funcs``: role -> numba function or None (header.ROLES); ``paths``: role -> (module, name) to import it from,
    or None for an absent role; ``users``: the generated modules among them; ``compiled``: the functions as the
    generated code will import them (a user's from its generated module: their provenance is that of the code);
    ``reason``: "" or why some function must be bound in memory (``paths`` is then unusable).
    """

    funcs: dict
    paths: dict = field(default_factory=dict)
    users: tuple[UserModule, ...] = ()
    compiled: dict = field(default_factory=dict)
    reason: str = ""

    @property
    def in_memory(self) -> bool:
        return bool(self.reason)

    def origins(self) -> list:
        """Per role what stays the same across versions of the function (the origin of a generated module, else
        its import path): the key of a module's variant line."""
        origin = {u.name: u.origin for u in self.users}
        return [None if self.paths.get(r) is None else origin.get(self.paths[r][0]) or ":".join(self.paths[r])
                for r in ROLES]


_MADE: dict[int, tuple[object, UserModule | str]] = {}  # id(numba function) -> (it, its module or why not)
_LOCK = threading.RLock()


def resolve(system) -> Resolved:
    """How the generated modules of ``system`` import its functions (see the module docstring)."""
    funcs = functions_of(system)
    with _LOCK:
        paths, users, compiled = {}, [], {}
        for role, fn in funcs.items():
            if fn is None:
                paths[role] = None
                continue
            by_name = import_path(fn)
            if by_name is not None and by_name[0].partition(".")[0] == "nldyn":
                paths[role], compiled[role] = by_name, fn
                continue
            made = _written(role, fn)
            if isinstance(made, UserModule):
                module = sys.modules[made.name]
                paths[role], compiled[role] = (made.name, made.function), getattr(module, made.function)
                users.append(made)
            elif by_name is not None:
                paths[role], compiled[role] = by_name, fn
            else:
                return Resolved(funcs, reason=made)
        return Resolved(funcs, paths, tuple(users), compiled)


def _written(role: str, fn) -> UserModule | str:
    """The generated module of ``fn``, loaded (its code compiles only when a kernel calls it), or why there is
    none."""
    if id(fn) in _MADE:
        return _MADE[id(fn)][1]
    try:
        made = user_module(fn)
        try:
            load_module(made.name, made.source)
        except (OSError, InputError):  # an unwritable or untrusted cache folder is not the function's fault
            raise
        except Exception as exc:  # noqa: BLE001 - whatever the generated code raised: import by name or in memory
            raise Unsupported(f"its generated module {made.name} does not import ({type(exc).__name__}: {exc})"
                              ) from None
    except Unsupported as exc:
        made = str(exc)
    except OSError as exc:
        made = f"the cache folder is not writable ({exc.strerror or exc})"
    except InputError:  # an untrusted cache folder: refused, naming it (cache_folder.trusted, numba_cache)
        raise
    except Exception as exc:  # noqa: BLE001 - an object user_source does not know: compile in memory
        made = f"{role.lower()} could not be written out ({type(exc).__name__}: {exc})"
    _MADE[id(fn)] = (fn, made)
    return made
