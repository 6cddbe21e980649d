"""Shipped systems. Each factory returns a :class:`nldyn.ForcedSystem`; ``get(name)`` looks one up by name."""

from ..errors import InputError
from .curve_face_gear import curve_face_gear
from .discrete import henon, logistic, standard_map
from .duffing import duffing
from .linear_oscillator import linear_oscillator
from .lorenz import lorenz
from .rossler import rossler
from .spur_gear import spur_gear

REGISTRY = {
    "curve-face-gear": curve_face_gear,
    "spur-gear": spur_gear,
    "duffing": duffing,
    "lorenz": lorenz,
    "rossler": rossler,
    "linear-oscillator": linear_oscillator,
    "logistic": logistic,
    "henon": henon,
    "standard-map": standard_map,
}


def get(name: str):
    """The shipped system called ``name``, as the command line's ``--model`` names it.

    Parameters
    ----------
    name : str
        One of ``REGISTRY``'s keys ("duffing", "curve-face-gear", ...), optionally ``name:preset`` for a model
        with presets (``curve-face-gear:paper``).

    Returns
    -------
    ForcedSystem

    Raises
    ------
    InputError
        For an unknown name or preset.

    Examples
    --------
    >>> from nldyn.models import get
    >>> get("curve-face-gear:paper").name, get("duffing").dim
    ('curve-face-gear', 2)
    """
    base, _, preset = str(name).partition(":")
    if base not in REGISTRY:
        raise InputError(f"unknown model {name!r}; allowed: {', '.join(REGISTRY)} (curve-face-gear:paper for "
                         "the calibrated preset)")
    if not preset:
        return REGISTRY[base]()
    if base != "curve-face-gear":
        raise InputError(f"model {base!r} has no presets; allowed: {base}")
    return REGISTRY[base](preset=preset)


__all__ = ["curve_face_gear", "duffing", "get", "henon", "linear_oscillator", "logistic", "lorenz", "rossler",
           "spur_gear", "standard_map", "REGISTRY"]
