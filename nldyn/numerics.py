"""Every numerical setting, tolerance and threshold of nldyn, in one frozen object that prints.

``nldyn numerics`` (CLI) and ``print(nldyn.DEFAULT_NUMERICS)`` show them; every function that uses one
takes a ``numerics=`` argument to override, e.g. ``nldyn.DEFAULT_NUMERICS.replace(steps_per_section=512)``.
The rules that use them are explained in ``docs/numerics.md``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .errors import InputError


@dataclass(frozen=True)
class Numerics:
    """Integration and analysis settings (all times in the system's own time unit)."""

    # --- step size ---------------------------------------------------------------------------------
    steps_per_section: int = 256
    """Minimum RK4 steps per base section period (the mesh period of a gear model)."""
    min_steps_per_natural_period: int = 32
    """Minimum RK4 steps per shortest natural period: h <= T_nat / this (see docs/numerics.md)."""
    min_steps_per_period: int = 4
    """Smallest steps_per_period accepted from a user."""
    split_at_switches: bool = True
    """Split RK4 steps at switching surfaces (backlash edges) so that the step keeps 4th order."""
    tabulate_excitation: bool = True
    """Tabulate a declared time-only excitation once per parameter point."""
    # --- divergence ---------------------------------------------------------------------------------
    runaway_bound: float = 1e8
    """A state component with |u| above this (or non-finite) ends the run as 'diverged'."""
    # --- output ------------------------------------------------------------------------------------
    max_record_rows: int = 200_000
    """Default cap on recorded trajectory rows (decimation chosen to stay below it)."""

    def replace(self, **changes) -> Numerics:
        """A copy with some settings changed (validated)."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise InputError(f"unknown numerics setting(s) {sorted(unknown)}; known: {', '.join(self.names())}")
        return dataclasses.replace(self, **changes)

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    def __post_init__(self):
        _int_at_least("steps_per_section", self.steps_per_section, 4)
        _int_at_least("min_steps_per_natural_period", self.min_steps_per_natural_period, 4)
        _int_at_least("min_steps_per_period", self.min_steps_per_period, 1)
        _int_at_least("max_record_rows", self.max_record_rows, 2)
        if not (math.isfinite(self.runaway_bound) and self.runaway_bound > 0):
            raise InputError(f"numerics runaway_bound = {self.runaway_bound}; allowed: a positive finite number")

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    def __str__(self) -> str:
        docs = _field_docs()
        lines = ["nldyn numerics (override with numerics=DEFAULT_NUMERICS.replace(...))"]
        for name, value in self.as_dict().items():
            lines.append(f"  {name:<32} {value!s:<12} {docs.get(name, '')}")
        return "\n".join(lines)


def _int_at_least(name: str, value, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InputError(f"numerics {name} = {value!r}; allowed: an integer >= {low}")


def _field_docs() -> dict[str, str]:
    """The docstring that follows each field in the class body (read from the source)."""
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(Numerics))
    body = tree.body[0].body
    out = {}
    for node, nxt in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant):
            out[node.target.id] = " ".join(str(nxt.value.value).split())
    return out


DEFAULT_NUMERICS = Numerics()
