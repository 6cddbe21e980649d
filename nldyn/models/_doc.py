"""The docstring of a shipped model's factory, written from its parameter table, so that the documented
defaults, units and meanings are the ones the model uses."""

from __future__ import annotations


def factory_doc(summary: str, parameters, states: str, example: str, notes: str = "") -> str:
    """A numpydoc docstring: ``summary``, ``notes``, Returns (the system, its states and every parameter of
    ``parameters`` with default, unit and meaning), Examples (``example``, doctest text)."""
    rows = "\n".join(f"    - ``{p.name}`` = {p.default:g}" + (f" [{p.unit}]" if p.unit else "") + f": {p.description}"
                     for p in parameters)
    return f"""{summary}
{chr(10) + notes + chr(10) if notes else ""}
Returns
-------
ForcedSystem
    States {states}; parameters (default, unit, meaning), each overridable through ``params``:

{rows}

Examples
--------
{example.strip()}
"""
