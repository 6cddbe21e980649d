"""The counterparts of the paper's Figs. 4-8: response against tau and phase portrait, with nldyn's
classification and its evidence (exponent convergence, section points, convergence check) beside them."""

from __future__ import annotations

from dataclasses import dataclass

from matplotlib.figure import Figure

from ..analysis.classify import Classification, classify
from ..analysis.periodicity import extent_scale
from ..analysis.transient import settling_time
from ..numerics import Numerics
from ..simulate import Trajectory, simulate
from ..system import ForcedSystem, ParamVector


@dataclass(frozen=True)
class FigureStudy:
    """One figure's point: its classification (with verification) and the trajectory drawn."""

    name: str
    params: ParamVector
    classification: Classification
    trajectory: Trajectory
    figure: Figure
    settling_time: float


def response_study(system: ForcedSystem, params: ParamVector, name: str, title: str, numerics: Numerics,
                   verify: bool = True, show_periods: int | None = None) -> FigureStudy:  # fmt: skip
    """Classify the point (``verify``: also with h/2 and twice the transient) and draw the paper's layout:
    u against tau from rest through the transient, the steady response, the phase portrait, and the
    evidence: exponent convergence and full-period section points."""
    c = classify(system, params, numerics=numerics, verify=verify)
    T = system.full_period(params)
    periods = c.transient.periods + (show_periods or max(4, (c.period or 1) * 2))
    traj = simulate(system, params, periods=periods, numerics=numerics)
    settled = _settling(system, params, c, traj, numerics)
    fig = Figure(figsize=(15, 7.6), layout="constrained")
    grid = fig.subplots(2, 3)
    (ax_all, ax_t, ax_p), (ax_lle, ax_sec, ax_txt) = grid
    t, u = traj.t, traj.u
    early = t <= max(4 * settled if settled == settled else 0.0, 4 * T)  # the start-up, as in the paper
    ax_all.plot(t[early], u[early, 0], lw=0.5)
    ax_all.set_title(f"response from rest (on the periodic orbit from tau = {settled:.4g})", fontsize=9)
    steady = t >= t[-1] - (show_periods or max(2, (c.period or 1))) * T if t.size else t
    ax_t.plot(t[steady], u[steady, 0], lw=0.7)
    ax_t.set_title("steady response", fontsize=9)
    for ax in (ax_all, ax_t):
        ax.set_xlabel("tau")
        ax.set_ylabel(f"{system.state_names[0]} [{system.state_units[0]}]" if system.state_units else "u")
    ax_p.plot(u[steady, 0], u[steady, 1], lw=0.6)
    full = c.evidence.full_sections
    if full.size:
        ax_p.plot(full[:, 0], full[:, 1], ".", color="C3", ms=4, label="full-period section")
        ax_p.legend(fontsize=8, loc="upper right")
    ax_p.set_title("phase portrait", fontsize=9)
    ax_p.set_xlabel(system.state_names[0])
    ax_p.set_ylabel(system.state_names[1])
    for ex, color in ((c.evidence.tangent, "C0"), (c.evidence.twin, "C1")):
        if ex is not None and ex.history.size:
            ax_lle.plot(ex.history_time, ex.history, color=color, lw=0.8, label=f"{ex.method}: {ex.value:.4g}")
    ax_lle.axhline(0, color="k", lw=0.5)
    ax_lle.set_title(f"largest Lyapunov exponent, convergence (+- {c.lle_error:.2g})", fontsize=9)
    ax_lle.set_xlabel("time in the measuring window")
    ax_lle.legend(fontsize=8)
    base = c.evidence.base_sections
    if base.size:
        ax_sec.plot(base[:, 0], base[:, 1], ".", ms=2, color="C2", label="every mesh period")
    if full.size:
        ax_sec.plot(full[:, 0], full[:, 1], "x", ms=5, color="C3", label="every full period")
    ax_sec.set_title("Poincare sections", fontsize=9)
    ax_sec.legend(fontsize=8)
    ax_txt.axis("off")
    ax_txt.text(0, 1, str(c), va="top", ha="left", family="monospace", fontsize=6.3, wrap=True)
    fig.suptitle(title)
    return FigureStudy(name, c.params, c, traj, fig, settled)


def _settling(system, params, c: Classification, traj: Trajectory, numerics: Numerics) -> float:
    """Time from rest until the base-section samples stay within attractor_match_tol x size of the final
    periodic orbit (NaN if not periodic)."""
    if c.period is None or traj.section.shape[0] == 0:
        return float("nan")
    per_orbit = c.period * system.sections(params)
    orbit = traj.section[-per_orbit:]
    tol = numerics.attractor_match_tol * extent_scale(c.extent)
    return settling_time(traj.section_t, traj.section, orbit, tol)
