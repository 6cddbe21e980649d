"""The first Lyapunov coefficient of a Hopf point, and the critical eigenvectors of a fold or a Hopf point.

At an equilibrium u with Jacobian A = df/du that has the eigenvalues +-i omega (omega > 0), let A q = i omega q,
A^T p = -i omega p, normalised conj(q).q = 1 and <p, q> = conj(p).q = 1. With B and C the second and third
derivatives of f at u (symmetric multilinear forms), the first Lyapunov coefficient is (Kuznetsov, Elements of
Applied Bifurcation Theory, 3rd ed. 2004, eq. (3.20) in the plane and its n-dimensional projection, eq. (5.39);
eq. (10.53) for its numerical evaluation)

    l1 = 1/(2 omega) Re[ <p, C(q, q, conj q)> - 2 <p, B(q, A^-1 B(q, conj q))>
                         + <p, B(conj q, (2 i omega I - A)^-1 B(q, q))> ].

l1 < 0: the Hopf bifurcation is supercritical (a stable limit cycle is born on the side where the equilibrium is
unstable); l1 > 0: subcritical. l1 scales with |q|^2: with conj(q).q = 1, the normal form in w = x + i y,
w' = (mu + i omega) w + c |w|^2 w, gives l1 = 2 Re(c) / omega.

B and C are central differences of the Jacobian (the system's ``jac``, or the kernel's central differences of
``rhs``): along a real direction y, displaced by d = h max(1, |u|) along y / |y| (max norm), D_y J = [J(u + d y/|y|)
- J(u - d y/|y|)] |y| / (2 d), so B(x, y) = (D_y J) x, and the mixed second difference gives D_y D_z J, so
C(x, y, z) = (D_y D_z J) x. Complex arguments are split into real and imaginary parts (the forms are
multilinear). h is ``numerics.hopf_fd_step`` (eps^(1/4)) with ``jac``, ``numerics.hopf_fd_step_no_jac``
(eps^(1/6)) without.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .field import Flow


class Derivatives:
    """The second and third derivatives B and C of f at the state ``u`` and parameter ``value``, by central
    differences of the Jacobian (see the module docstring)."""

    def __init__(self, flow: Flow, u: np.ndarray, value: float | None):
        self.flow, self.u, self.value = flow, np.asarray(u, dtype=float), value
        self.reach = flow.fd_step * max(1.0, float(np.max(np.abs(self.u))))

    def _J(self, v: np.ndarray) -> np.ndarray:
        return self.flow.jacobian(self.u + v, self.value)

    def dJ(self, y: np.ndarray) -> np.ndarray:
        """D_y J (dim, dim) for a real direction y."""
        size = float(np.max(np.abs(y)))
        if size == 0.0:
            return np.zeros((self.flow.dim, self.flow.dim))
        d = self.reach * y / size
        return (self._J(d) - self._J(-d)) * size / (2.0 * self.reach)

    def ddJ(self, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """D_y D_z J (dim, dim) for real directions y and z (the mixed second difference)."""
        sy, sz = float(np.max(np.abs(y))), float(np.max(np.abs(z)))
        if sy == 0.0 or sz == 0.0:
            return np.zeros((self.flow.dim, self.flow.dim))
        a, b = self.reach * y / sy, self.reach * z / sz
        mixed = self._J(a + b) - self._J(a - b) - self._J(-a + b) + self._J(-a - b)
        return mixed * sy * sz / (4.0 * self.reach ** 2)

    def B(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """B(x, y), complex (dim,): (D_y J) x, y split into real and imaginary parts."""
        return self.dJ(y.real) @ x + 1j * (self.dJ(y.imag) @ x)

    def C(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """C(x, y, z), complex (dim,): (D_y D_z J) x, y and z split into real and imaginary parts."""
        yr, yi, zr, zi = y.real, y.imag, z.real, z.imag
        M = (self.ddJ(yr, zr) - self.ddJ(yi, zi)) + 1j * (self.ddJ(yr, zi) + self.ddJ(yi, zr))
        return M @ x


def critical_vectors(A: np.ndarray, eigenvalue: complex) -> tuple[np.ndarray, np.ndarray]:
    """(q, p), complex (dim,): A q = eigenvalue q with conj(q).q = 1, and A^T p = conj(eigenvalue) p with
    conj(p).q = 1 (the eigenvectors of the eigenvalues nearest those given)."""
    lam, vectors = np.linalg.eig(A)
    q = vectors[:, int(np.argmin(np.abs(lam - eigenvalue)))].astype(complex)
    q = q / np.linalg.norm(q)
    k = int(np.argmax(np.abs(q)))
    q = q * (abs(q[k]) / q[k])  # a fixed phase: the largest component real and positive
    lam_t, vectors_t = np.linalg.eig(A.T)
    p = vectors_t[:, int(np.argmin(np.abs(lam_t - np.conj(eigenvalue))))].astype(complex)
    p = p / np.conj(np.vdot(p, q))
    return q, p


@dataclass(frozen=True)
class Lyapunov:
    """The first Lyapunov coefficient ``l1`` and its ``scale`` (the sum of the magnitudes of its three terms, over
    2 omega: what 'degenerate' is measured against), with the critical vectors q and p."""

    l1: float
    scale: float
    q: np.ndarray
    p: np.ndarray


def first_lyapunov(flow: Flow, u: np.ndarray, value: float | None, A: np.ndarray, omega: float) -> Lyapunov:
    """l1 at the Hopf point (u, value) with Jacobian A and frequency omega > 0 (Kuznetsov 2004, eq. (3.20), (5.39);
    see the module docstring). NaN if A or 2 i omega I - A cannot be solved."""
    q, p = critical_vectors(A, 1j * omega)
    D = Derivatives(flow, u, value)
    qb = np.conj(q)
    try:
        h11 = np.linalg.solve(A, D.B(q, qb))
        h20 = np.linalg.solve(2j * omega * np.eye(flow.dim) - A, D.B(q, q))
    except np.linalg.LinAlgError:
        return Lyapunov(math.nan, math.nan, q, p)
    terms = (np.vdot(p, D.C(q, q, qb)), -2.0 * np.vdot(p, D.B(q, h11)), np.vdot(p, D.B(qb, h20)))
    l1 = float(np.real(sum(terms))) / (2.0 * omega)
    scale = float(sum(abs(t) for t in terms)) / (2.0 * omega)
    return Lyapunov(l1, scale, q, p)


def transversality(flow: Flow, u: np.ndarray, value: float, A: np.ndarray, q: np.ndarray, p: np.ndarray) -> float:
    """d Re(eigenvalue)/d lambda of the critical eigenvalue along the branch of equilibria through (u, value):
    Re <p, (dA/dlambda) q> / <p, q>, dA/dlambda the total derivative of the Jacobian along the branch direction
    (du/dlambda, 1), du/dlambda = -A^-1 df/dlambda (central differences with ``numerics.param_fd_step``)."""
    try:
        du = -np.linalg.solve(A, flow.dparam(u, value))
    except np.linalg.LinAlgError:
        return math.nan
    step = flow.param_step(value)
    dA = (flow.jacobian(u + step * du, value + step) - flow.jacobian(u - step * du, value - step)) / (2.0 * step)
    return float(np.real(np.vdot(p, dA @ q) / np.vdot(p, q)))
