"""What the frozen settings objects share: a validated ``replace``, integer checks, the docstrings of their fields."""

from __future__ import annotations

import ast
import dataclasses
import inspect

from .errors import InputError


def checked_replace(obj, what: str, changes: dict):
    """``dataclasses.replace(obj, **changes)`` after refusing, by name, a key that is not a field of ``obj``
    (``what`` names the kind of setting in the message); the copy is validated by its ``__post_init__``."""
    names = [f.name for f in dataclasses.fields(obj)]
    unknown = set(changes) - set(names)
    if unknown:
        raise InputError(f"unknown {what} setting(s) {sorted(unknown)}; known: {', '.join(names)}")
    return dataclasses.replace(obj, **changes)


def int_at_least(what: str, name: str, value, low: int) -> None:
    """InputError unless ``value`` is an int (not a bool) of at least ``low``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InputError(f"{what} {name} = {value!r}; allowed: an integer >= {low}")


def field_docs(cls: type) -> dict[str, str]:
    """The docstring that follows each field in the body of the dataclass ``cls`` (read from its source)."""
    body = ast.parse(inspect.getsource(cls)).body[0].body
    out = {}
    for node, nxt in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant):
            out[node.target.id] = " ".join(str(nxt.value.value).split())
    return out


def field_lines(obj, docs: dict[str, str], skip: tuple[str, ...] = ()) -> list[str]:
    """One line per field of ``obj``: its name, value and docstring."""
    return [f"  {f.name:<32} {getattr(obj, f.name)!s:<12} {docs.get(f.name, '')}" for f in dataclasses.fields(obj)
            if f.name not in skip]
