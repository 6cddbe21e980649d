"""How results and systems show themselves: a short ``repr`` (one line, under 300 characters: name, size, key
numbers) for a shell or a list, and the readable summary (``str``) as the rich display of a notebook cell and
of IPython's pretty printer, instead of a dump of every field."""

from __future__ import annotations

import html

import numpy as np

REPR_WIDTH = 300
"""The longest ``repr`` of a result or system (longer ones end in "...")."""


class Shown:
    """Mixin: ``repr`` is :meth:`_short` (cut to REPR_WIDTH), ``_repr_html_`` and ``_repr_pretty_`` show ``str``."""

    def _short(self) -> str:  # pragma: no cover - every user defines it
        raise NotImplementedError

    def __repr__(self) -> str:
        text = self._short()
        return text if len(text) <= REPR_WIDTH else text[: REPR_WIDTH - 4] + "...)"

    def _repr_html_(self) -> str:
        return f"<pre>{html.escape(str(self))}</pre>"

    def _repr_pretty_(self, printer, cycle: bool) -> None:
        printer.text(repr(self) if cycle else str(self))


def number(x) -> str:
    """A number for a one-line summary: 4 significant digits, None as "-"."""
    if x is None:
        return "-"
    if isinstance(x, (float, np.floating)):
        return f"{float(x):.4g}"
    return str(x)
