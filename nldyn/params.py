"""The validated parameter values of one system: ParamVector, a read-only mapping name -> float that also holds the
kernel vector the numba functions receive."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


class ParamVector(Mapping):
    """Validated parameter values of one system: a read-only mapping name -> float.

    Made by :meth:`ForcedSystem.params` (the defaults, updated by a mapping and then by keywords, each value
    checked by its :class:`Parameter`) and ``ForcedSystem.coerce``, not by hand. Every analyser takes one
    as ``params`` (or a mapping of overrides, or None for the defaults), and results carry the one they ran
    with (``Trajectory.params``, ``Sweep.params``, ...); the system's ``period``, ``natural_period`` and its
    other functions of ``params`` receive one. ``vector[name]`` is a float, iteration gives the names in the
    system's order. Two vectors are equal (and hash alike) when their system name, names and values are.
    Immutable: a changed copy is ``system.params(vector, name=value)``.

    Attributes
    ----------
    system_name : str
        The name of the system the values belong to (``ForcedSystem.coerce`` refuses the vector of
        another system).
    names : tuple of str
        The parameter names, in the system's order (the order of its ``defaults``).
    values : ndarray, shape (n_params,)
        The values, float64 and read-only, in the order of ``names``. This attribute hides the mapping's
        ``values()`` method: for the pairs use ``vector.items()`` or ``dict(vector)``.
    kernel : ndarray, shape (n_kernel,)
        The vector the numba functions receive as ``p`` (float64, contiguous, read-only): ``values``
        followed by the derived quantities the system's ``prepare`` appends (n_kernel = n_params without
        ``prepare``).

    Examples
    --------
    >>> from nldyn.models import curve_face_gear, duffing
    >>> p = duffing().params({"gamma": 0.2}, omega=1.0)
    >>> p
    ParamVector(duffing: delta=0.3, alpha=-1, beta=1, gamma=0.2, omega=1)
    >>> p["gamma"], p.names[:2], p.values.shape
    (0.2, ('delta', 'alpha'), (5,))
    >>> duffing().params(p, gamma=0.3)["gamma"], p == duffing().params(gamma=0.2, omega=1)
    (0.3, True)
    >>> p.values[0] = 1.0
    Traceback (most recent call last):
        ...
    ValueError: assignment destination is read-only
    >>> gear = curve_face_gear().params()
    >>> gear.kernel.size > gear.values.size, bool((gear.kernel[:gear.values.size] == gear.values).all())
    (True, True)
    """

    __slots__ = ("system_name", "names", "values", "kernel")

    def __init__(self, system_name: str, names: tuple[str, ...], values: np.ndarray, kernel: np.ndarray):
        values = np.array(values, dtype=np.float64)
        kernel = np.ascontiguousarray(kernel, dtype=np.float64)
        values.flags.writeable = False
        kernel.flags.writeable = False
        object.__setattr__(self, "system_name", system_name)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "kernel", kernel)

    def __setattr__(self, name, value):
        raise AttributeError("ParamVector is immutable; use system.params(**overrides) for another point")

    def __getitem__(self, name: str) -> float:
        try:
            return float(self.values[self.names.index(name)])
        except ValueError:
            raise KeyError(name) from None

    def __iter__(self):
        return iter(self.names)

    def __len__(self):
        return len(self.names)

    def __eq__(self, other):
        if not isinstance(other, ParamVector):
            return NotImplemented
        return (self.system_name, self.names) == (other.system_name, other.names) and np.array_equal(
            self.values, other.values
        )

    def __hash__(self):
        return hash((self.system_name, self.names, self.values.tobytes()))

    def __repr__(self):
        body = ", ".join(f"{n}={v:g}" for n, v in zip(self.names, self.values))
        return f"ParamVector({self.system_name}: {body})"

    def __reduce__(self):
        return (ParamVector, (self.system_name, self.names, np.array(self.values), np.array(self.kernel)))
