"""The area argument: a forced oscillator in the plane whose period map shrinks every area has no torus.

For du/dt = f(t, u) with u in the plane and f(t + T, u) = f(t, u), the period map P (u at t to u at t + T,
the same map whatever period it starts in) has the Jacobian determinant exp(integral of div f over one
period) (Liouville). If div f < 0 on a disc D, P shrinks the area of D. An invariant closed curve C in the
plane bounds a disc D (Jordan-Schoenflies) that P maps onto itself, keeping its area: so, if the divergence
is negative there, no such curve exists, and the section of a response cannot be a torus's closed curve.
The argument needs all of its premises, each checked here:

- the state is 2-D and no coordinate is an angle (a curve winding around a cylinder bounds no disc);
- f is periodic with the declared period, checked at the sampled states (a damped oscillator driven at two
  incommensurate frequencies is sectioned at one of them, so its period map changes from period to period
  and its torus is genuine: ``nldyn.validation.two_tone``);
- the divergence is negative: central differences of f at base-section points of the window, at points
  halfway to their centroid and at the centroid (the disc a closed curve through them would bound).

A self-excited oscillator (van der Pol) has a positive divergence near its unstable equilibrium, inside
its limit cycle, and keeps its tori.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..running.engine import Run, Window
from ..signals.periodicity import extent_scale


@dataclass(frozen=True)
class Contraction:
    """Whether the period map of a response provably contracts area (``contracting``), why not if it does
    not (``reason``), and the largest divergence at the sampled states (``max_divergence``, per unit time;
    NaN if not sampled)."""

    contracting: bool
    max_divergence: float
    reason: str


def sample_states(win: Window, count: int) -> tuple[np.ndarray, np.ndarray]:
    """At most ``count`` base-section points of the window, evenly spread, each also halfway to their
    centroid, and the centroid: times (m,) and states (m, dim), m <= 2 count + 1 (the centroid at the time
    of the first point)."""
    take = np.unique(np.linspace(0, win.sections.shape[0] - 1, count).round().astype(int))
    t, u = win.section_t[take], win.sections[take]
    centre = u.mean(axis=0)
    return np.concatenate([t, t, t[:1]]), np.vstack([u, 0.5 * (u + centre), centre[None, :]])


def divergence(run: Run, t: float, u: np.ndarray, scale: float) -> float:
    """Trace of df/du at (t, u) by central differences of f (per unit time), the step of coordinate j
    ``numerics.divergence_step`` x max(|u_j|, ``scale``)."""
    total = 0.0
    for j in range(u.size):
        h = run.numerics.divergence_step * max(abs(u[j]), scale)
        up, down = u.copy(), u.copy()
        up[j] += h
        down[j] -= h
        total += (run.integ.derivative(t, up)[j] - run.integ.derivative(t, down)[j]) / (2 * h)
    return total


def plane_contraction(run: Run, win: Window) -> Contraction:
    """The premises of the area argument for the response measured in ``win`` (see the module docstring)."""
    system, num, T = run.system, run.numerics, run.plan.period
    angles = tuple(getattr(system, "angles", ()) or ())
    if system.autonomous or system.dim != 2 or angles:
        why = ("the system is autonomous (no period map)" if system.autonomous else f"the state is {system.dim}-D"
               if system.dim != 2 else f"coordinate(s) {angles} are angles")
        return Contraction(False, np.nan, why)
    times, states = sample_states(win, num.contraction_samples)
    phases = np.mod(times, T)  # f is evaluated at small times, where t + T is exact to rounding
    f0 = np.array([run.integ.derivative(t, u) for t, u in zip(phases, states)])
    fT = np.array([run.integ.derivative(t + T, u) for t, u in zip(phases, states)])
    size, gap = max(float(np.abs(f0).max()), 1e-300), float(np.abs(fT - f0).max())
    if gap > num.forcing_period_tol * size:
        return Contraction(False, np.nan, f"f(t + T, u) differs from f(t, u) by up to {gap:.3g} (|f| up to "
                                          f"{size:.3g}): f is not periodic with the declared period")
    scale = extent_scale(win.extent)
    top = float(max(divergence(run, t, u, scale) for t, u in zip(phases, states)))
    if top < -num.divergence_floor:
        return Contraction(True, top, f"the divergence is at most {top:.3g} at {len(states)} sampled states")
    return Contraction(False, top, f"the divergence reaches {top:.3g} at the sampled states")
