"""The named layout of a model's kernel vector: which entry of ``p`` holds which quantity.

A model's numba functions read the kernel vector by integer index. The indices come from one table of
names, so they cannot drift from the parameter order: ``LAYOUT = KernelLayout(parameter_names, derived)``
and ``OMEGA = LAYOUT["Omega"]`` at module level (numba compiles module-level integers as constants), and
``prepare`` builds the vector with :meth:`KernelLayout.vector`, which places every derived value by name.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np


class KernelLayout:
    """The names of a kernel vector's entries, in order: the parameters, then the derived quantities.

    ``layout["name"]`` (or ``layout.index("name")``) is the entry's position; an unknown name raises
    ``KeyError`` and a repeated name ``ValueError`` (at construction).
    """

    __slots__ = ("parameters", "derived", "names", "_index")

    def __init__(self, parameters: Iterable[str], derived: Iterable[str] = ()):
        self.parameters = tuple(parameters)
        self.derived = tuple(derived)
        self.names = self.parameters + self.derived
        index: dict[str, int] = {}
        for i, name in enumerate(self.names):
            if not isinstance(name, str) or not name:
                raise ValueError(f"kernel layout: entry {i} has no name ({name!r})")
            if name in index:
                raise ValueError(f"kernel layout: {name!r} appears twice (entries {index[name]} and {i})")
            index[name] = i
        self._index = index

    def index(self, name: str) -> int:
        """Position of ``name`` in the kernel vector (a plain int, so numba reads it as a constant)."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"kernel layout has no entry {name!r}; known: {', '.join(self.names)}") from None

    __getitem__ = index

    def offset(self, name: str) -> int:
        """Position of ``name`` counted from the end of the vector (-1 for the last entry)."""
        return self.index(name) - len(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __repr__(self) -> str:
        return f"KernelLayout({len(self.parameters)} parameters, derived {self.derived})"

    def vector(self, values: np.ndarray, derived: Mapping[str, float]) -> np.ndarray:
        """The kernel vector: ``values`` (one per parameter, in order) followed by ``derived[name]`` for every
        derived name in layout order. ``derived`` must name exactly the layout's derived entries."""
        if len(values) != len(self.parameters):
            raise ValueError(f"kernel layout: {len(values)} values for {len(self.parameters)} parameters")
        missing = [name for name in self.derived if name not in derived]
        unknown = [name for name in derived if name not in self.derived]
        if missing or unknown:
            raise ValueError(f"kernel layout: derived values missing {missing}, unknown {unknown}")
        return np.concatenate([values, np.array([derived[name] for name in self.derived], dtype=np.float64)])

    def read(self, kernel: np.ndarray, names: Iterable[str]) -> dict[str, float]:
        """The entries ``names`` of ``kernel``, by name, as floats."""
        return {name: float(kernel[self.index(name)]) for name in names}
