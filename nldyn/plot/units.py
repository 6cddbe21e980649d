"""Axis labels with units: a quantity's name followed by its unit in brackets, as the system declares it
(``Parameter.unit``, ``ForcedSystem.state_units``), written for print ("um" as "µm", "tau" as "τ", "-" as "–"
for a dimensionless quantity). A quantity whose unit is not declared is labelled by its name alone."""

from __future__ import annotations

import re

_WORDS = {"um": "µm", "tau": "τ", "omega": "ω", "Omega": "Ω", "mu": "µ"}


def display_unit(unit: str | None) -> str:
    """``unit`` as printed: "" if not declared, "–" if dimensionless, symbols for um, tau, ..."""
    if not unit:
        return ""
    if unit.strip() in ("-", "1", "dimensionless"):
        return "–"
    return re.sub(r"[A-Za-z]+", lambda m: _WORDS.get(m.group(0), m.group(0)), unit)


def axis_label(name: str, unit: str | None, what: str = "") -> str:
    """"<name> [<unit>]<what>", e.g. "u [µm] at full-period section"; no brackets without a declared unit."""
    shown = display_unit(unit)
    return f"{name} [{shown}]{what}" if shown else f"{name}{what}"
