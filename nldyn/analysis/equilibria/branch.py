"""The results of the continuation of equilibria: an :class:`EquilibriumBranch` (arrays along it, its bifurcations,
why it ended) and each :class:`EquilibriumBifurcation` on it (a fold, a branch point or a Hopf point, with its
critical eigenvectors and, at a Hopf point, the first Lyapunov coefficient)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..._show import Shown, number
from ...params import ParamVector
from .equilibrium import eigenvalue_columns

KINDS = {"LP": "limit point (fold)", "BP": "branch point", "H": "Hopf"}


@dataclass(frozen=True)
class EquilibriumBifurcation:
    """A fold, branch point or Hopf point located on a branch of equilibria.

    :func:`nldyn.equilibrium_continuation` detects each as a sign change, between two consecutive points, of a test
    function of the eigenvalues of df/du (det J for LP and BP, the bialternate product prod_{i<j} (lambda_i +
    lambda_j) for H), and locates it by Illinois regula falsi on the arclength, every trial point corrected onto the
    branch (``nldyn.analysis.equilibria.tracing``); ``EquilibriumBranch.bifurcations`` holds them in branch order.
    One class for the three kinds: the fields a kind has no use for are NaN. A Hopf point holds what the branch
    switch to the periodic orbit born there needs: the frequency, the critical eigenvectors, l1 and the
    transversality. ``row`` gives its table row (``EquilibriumBranch.bifurcation_frame``); ``print`` it for one line.

    Attributes
    ----------
    kind : str
        "LP" (limit point, fold: a real eigenvalue through 0 where the parameter turns back), "BP" (branch point: a
        real eigenvalue through 0 on a branch that passes, as at a pitchfork or a transcritical point) or "H" (Hopf:
        a complex pair through the imaginary axis).
    name : str
        ``kind`` in words: "limit point (fold)", "branch point" or "Hopf".
    param : str
        The continuation parameter (the name of ``value``'s column in ``row``).
    value : float
        The parameter's value there (that of the corrected point ending the final bracket on the side where the test
        function is smaller).
    state : ndarray, shape (dim,)
        The equilibrium there.
    eigenvalue_re : float
        Real part of the critical eigenvalue (the one nearest 0 for LP and BP, the member of the crossing pair with
        Im > 0 for H), per time unit: 0 to the location's accuracy.
    eigenvalue_im : float
        Its imaginary part (0 for LP and BP).
    frequency : float
        H: omega = ``eigenvalue_im`` > 0, the angular frequency (radians per time unit) of the oscillation born
        there; the period of the limit cycle tends to 2 pi / omega at the bifurcation. NaN for LP and BP.
    q : ndarray of complex, shape (dim,)
        The critical eigenvector: A q = i omega q (H) or A q = 0 (LP, BP), A = df/du at ``state``, normalised
        conj(q).q = 1, its largest component real and positive.
    p : ndarray of complex, shape (dim,)
        The adjoint eigenvector: A^T p = -i omega p (H) or A^T p = 0 (LP, BP), normalised conj(p).q = 1.
    first_lyapunov : float
        H: the first Lyapunov coefficient l1 (Kuznetsov 2004, eq. (3.20) and (5.39); docs/numerics.md, "Equilibria
        and Hopf points"), with the normalisation of ``q`` and ``p``: for w' = (mu + i omega) w + c |w|^2 w in
        w = x + i y it is 2 Re(c) / omega. NaN for LP and BP.
    criticality : str
        H: "supercritical" (l1 < 0: a stable cycle is born where the equilibrium is unstable), "subcritical" (l1 >
        0) or "degenerate" (|l1| at most ``numerics.hopf_degenerate_tol`` times its scale, the sum of the
        magnitudes of its three terms over 2 omega); "unknown" if l1 could not be computed; "" for LP and BP.
    transversality : float
        H: d Re(eigenvalue)/d(param) of the critical pair along the branch (nonzero at a generic Hopf point; its
        sign says on which side the equilibrium is unstable). NaN for LP and BP.
    after_point : int
        It lies between points ``after_point`` and ``after_point + 1`` of the branch's arrays.
    bracket : float
        The length, in arclength, of the bracket it was located to (0 if a test function vanished exactly).
    located : bool
        True if the bracket was shrunk below ``numerics.bifurcation_tol`` times ``max(1, max |x|)`` (x the state and
        parameter); False if it could not be (a corrector failed): the fields are then those of the closest
        corrected point, less accurate.

    Examples
    --------
    The Hopf point of Lorenz's equilibrium C+ at rho = sigma (sigma + b + 3) / (sigma - b - 1) = 24.7368, subcritical:

    >>> import nldyn
    >>> from nldyn.models import lorenz
    >>> c = 8.0 / 3.0 * 19.0
    >>> br = nldyn.equilibrium_continuation(lorenz(), None, "rho", 20.0, 26.0, u0=(c ** 0.5, c ** 0.5, 19.0),
    ...                                     ds_max=1.0)
    >>> h = next(b for b in br.bifurcations if b.kind == "H")
    >>> h.name, round(h.value, 6), round(h.frequency, 6), h.criticality, h.located
    ('Hopf', 24.736842, 9.62453, 'subcritical', True)
    >>> bool(h.first_lyapunov > 0), bool(h.transversality > 0), h.q.shape, h.p.shape
    (True, True, (3,), (3,))
    >>> print(h)
    H Hopf at rho = 24.7368421, omega 9.62453, l1 = 0.000265...: subcritical
    """

    kind: str
    name: str
    param: str
    value: float
    state: np.ndarray
    eigenvalue_re: float
    eigenvalue_im: float
    frequency: float
    q: np.ndarray
    p: np.ndarray
    first_lyapunov: float
    criticality: str
    transversality: float
    after_point: int
    bracket: float
    located: bool

    def __eq__(self, other) -> bool:
        """Field by field, the arrays by value (the generated comparison would ask numpy for one truth value)."""
        if not isinstance(other, EquilibriumBifurcation):
            return NotImplemented
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name), equal_nan=True)
                   if isinstance(getattr(self, f.name), (np.ndarray, float)) else getattr(self, f.name) ==
                   getattr(other, f.name) for f in dataclasses.fields(self))

    __hash__ = None

    def row(self) -> dict:
        """Its table row: kind, name, the parameter, the critical eigenvalue, frequency, l1, criticality,
        transversality, where it lies, and the state components ``state_<k>``."""
        return {"kind": self.kind, "name": self.name, self.param: self.value, "eigenvalue_re": self.eigenvalue_re,
                "eigenvalue_im": self.eigenvalue_im, "frequency": self.frequency,
                "first_lyapunov": self.first_lyapunov, "criticality": self.criticality,
                "transversality": self.transversality, "after_point": self.after_point, "bracket": self.bracket,
                "located": self.located, **{f"state_{k}": float(x) for k, x in enumerate(self.state)}}

    def __str__(self) -> str:
        where = f"{self.kind} {self.name} at {self.param} = {self.value:.9g}"
        if self.kind == "H":
            text = f"{where}, omega {self.frequency:.6g}, l1 = {self.first_lyapunov:.6g}: {self.criticality}"
        else:
            text = f"{where}, eigenvalue {self.eigenvalue_re:.3g}"
        return text + ("" if self.located else " [not located to tolerance]")


@dataclass(frozen=True, repr=False)
class EquilibriumBranch(Shown):
    """A continued branch of equilibria of an autonomous flow, their stability and the bifurcations on it.

    :func:`nldyn.equilibrium_continuation` returns it (pseudo-arclength continuation of f(u, lambda) = 0 in one
    parameter). Every array has one row per point, in branch order (the parameter need not be monotonic: the branch
    is followed through folds, unstable segments included). A branch that could not start has no points
    (``len(branch) == 0``) and says why in ``status``. ``to_frame`` gives one row per point, ``bifurcation_frame``
    one per bifurcation; ``print`` it for a summary.

    Attributes
    ----------
    system : str
        The system's name.
    params : ParamVector
        The parameters at the first point: the other parameters, with ``param`` at the start value.
    param : str
        The continuation parameter.
    state_names : tuple of str
        The names of the state components (the columns of ``to_frame``).
    status : str
        Why the branch ended: "reached <param> = <stop>", "max_steps", "step below ds_min at ..." (no corrector
        converged), "left the range [lo, hi] at ...", or, with no points, why it could not start ("no equilibrium at
        ...", "no tangent at ...").
    values : ndarray, shape (n,)
        The value of ``param`` at each point.
    states : ndarray, shape (n, dim)
        The equilibria.
    eigenvalues : ndarray of complex, shape (n, dim)
        The eigenvalues of df/du at each point, per time unit, largest real part first.
    residual : ndarray, shape (n,)
        Each point's relative residual ``max |f(u)| / max(1, max |u|)``.
    arclength : ndarray, shape (n,)
        Arclength along the branch in the (state, parameter) norm: the summed chords between consecutive points, 0
        at the first.
    bifurcations : tuple of EquilibriumBifurcation
        The folds (LP), branch points (BP) and Hopf points (H) located on the branch, in branch order.
    max_real_part : ndarray, shape (n,)
        The largest real part of an eigenvalue at each point (a property; 0 at a bifurcation).
    stable : ndarray of bool, shape (n,)
        Whether every eigenvalue has a negative real part, at each point (a property).
    unstable_dimension : ndarray of int, shape (n,)
        How many eigenvalues have a positive real part, at each point (a property).

    Examples
    --------
    The fold of x' = lambda - x^2 at lambda = 0 (with y' = -y), followed round from the stable branch x = sqrt(lambda)
    to the unstable one, x = -sqrt(lambda):

    >>> import math
    >>> import nldyn
    >>> from numba import njit
    >>> @njit
    ... def fold(t, u, p, du):
    ...     du[0] = p[0] - u[0] * u[0]
    ...     du[1] = -u[1]
    >>> s = nldyn.ForcedSystem(name="fold", rhs=fold, dim=2, period=None, defaults={"lam": 1.0},
    ...                        natural_period=lambda p: 2 * math.pi, initial_state=(1.0, 0.0))
    >>> br = nldyn.equilibrium_continuation(s, None, "lam", 1.0, -1.0)
    >>> br.status, [b.kind for b in br.bifurcations]
    ('left the range [-1, 1] at lam = 1...', ['LP'])
    >>> lp = br.bifurcations[0]
    >>> abs(lp.value) < 1e-8, bool(br.stable[0]), bool(br.stable[-1])
    (True, True, False)
    >>> br.to_frame().columns[:6].tolist()
    ['lam', 'arclength', 'stable', 'unstable_dimension', 'max_real_part', 'residual']
    >>> br
    EquilibriumBranch('fold': ... points, lam 1 .. 1..., LP; left the range [-1, 1] at lam = 1...)
    """

    COMPLEX_FIELDS = ("eigenvalues",)

    system: str
    params: ParamVector
    param: str
    state_names: tuple[str, ...]
    status: str
    values: np.ndarray
    states: np.ndarray
    eigenvalues: np.ndarray
    residual: np.ndarray
    arclength: np.ndarray
    bifurcations: tuple[EquilibriumBifurcation, ...]

    @property
    def max_real_part(self) -> np.ndarray:
        return self.eigenvalues.real.max(axis=1) if len(self) else np.empty(0)

    @property
    def stable(self) -> np.ndarray:
        return np.all(self.eigenvalues.real < 0, axis=1) if len(self) else np.empty(0, dtype=bool)

    @property
    def unstable_dimension(self) -> np.ndarray:
        return np.sum(self.eigenvalues.real > 0, axis=1) if len(self) else np.empty(0, dtype=int)

    def __len__(self) -> int:
        return self.values.size

    def to_frame(self) -> pd.DataFrame:
        """One row per point: the parameter, arclength, stability, unstable dimension, the largest real part, the
        residual, the state components and the eigenvalues (``eigenvalue_<k>_re``, ``_im``)."""
        rows = []
        for i in range(len(self)):
            row = {self.param: self.values[i], "arclength": self.arclength[i], "stable": bool(self.stable[i]),
                   "unstable_dimension": int(self.unstable_dimension[i]), "max_real_part": self.max_real_part[i],
                   "residual": self.residual[i]}
            row.update({name: self.states[i, k] for k, name in enumerate(self.state_names)})
            row.update(eigenvalue_columns(self.eigenvalues[i]))
            rows.append(row)
        return pd.DataFrame(rows)

    def bifurcation_frame(self) -> pd.DataFrame:
        """One row per bifurcation (:meth:`EquilibriumBifurcation.row`)."""
        return pd.DataFrame([b.row() for b in self.bifurcations])

    def __str__(self) -> str:
        if not len(self):
            return f"branch of equilibria of {self.system!r}: no points ({self.status})"
        st = self.stable
        lines = [f"branch of equilibria of {self.system!r}, {len(self)} points, {self.param} from "
                 f"{self.values[0]:.6g} to {self.values[-1]:.6g} (range {self.values.min():.6g} .. "
                 f"{self.values.max():.6g}), {int(st.sum())} stable, {int((~st).sum())} unstable; ended: "
                 f"{self.status}"]
        lines += [f"  {b}" for b in self.bifurcations] or ["  no bifurcation detected"]
        return "\n".join(lines)

    def _short(self) -> str:
        if not len(self):
            return f"EquilibriumBranch({self.system!r}: no points, {self.status})"
        kinds = ", ".join(b.kind for b in self.bifurcations) or "no bifurcation"
        return (f"EquilibriumBranch({self.system!r}: {len(self)} points, {self.param} {number(self.values[0])} .. "
                f"{number(self.values[-1])}, {kinds}; {self.status})")
