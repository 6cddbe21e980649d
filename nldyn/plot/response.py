"""Time response and phase portrait of a trajectory."""

from __future__ import annotations

from matplotlib.figure import Figure

from .._inputs import positive_int, shown
from ..errors import InputError
from ..simulate import Trajectory


def response(traj: Trajectory, steady_periods: int = 10, title: str | None = None) -> Figure:
    """Displacement response against time and the phase portrait (the paper's Figs. 4-7 layout).

    Panels: the first state component over the whole record; the same over the last ``steady_periods``
    full excitation periods; the phase portrait of that window with its stroboscopic section points.
    """
    if not isinstance(traj, Trajectory):
        raise InputError(f"traj = {shown(traj)}; allowed: a Trajectory (the result of nldyn.simulate)")
    steady_periods = positive_int("steady_periods", steady_periods)
    if title is not None and not isinstance(title, str):
        raise InputError(f"title = {shown(title)}; allowed: None or a string")
    fig = Figure(figsize=(14, 4.2), layout="constrained")
    ax_all, ax_t, ax_p = fig.subplots(1, 3, width_ratios=(1.2, 1.2, 1))
    names = traj.state_names
    if traj.plan is not None and traj.t.size:
        start = traj.t[-1] - steady_periods * traj.plan.period
        window = f"last {steady_periods} periods"
    else:
        start = traj.t[traj.t.size // 2] if traj.t.size else 0.0
        window = "second half"
    keep = traj.t >= start
    sec = traj.section_t >= start
    ax_all.plot(traj.t, traj.u[:, 0], lw=0.4, color="C0")
    ax_all.set_title("displacement response, whole run")
    ax_t.plot(traj.t[keep], traj.u[keep, 0], lw=0.7, color="C0")
    if sec.any():
        ax_t.plot(traj.section_t[sec], traj.section[sec, 0], ".", color="C3", ms=4)
    ax_t.set_title(f"displacement response, {window}")
    for ax in (ax_all, ax_t):
        ax.set_xlabel("time (system unit)")
        ax.set_ylabel(names[0])
    ax_p.plot(traj.u[keep, 0], traj.u[keep, 1], lw=0.6, color="C0")
    if sec.any():
        ax_p.plot(traj.section[sec, 0], traj.section[sec, 1], ".", color="C3", ms=4, label="section samples")
        ax_p.legend(loc="upper right", fontsize=8)
    ax_p.set_xlabel(names[0])
    ax_p.set_ylabel(names[1] if len(names) > 1 else "")
    ax_p.set_title(f"phase portrait, {window}")
    status = "" if traj.status == "ok" else f" [{traj.status} at t = {traj.diverged_at:.4g}]"
    fig.suptitle((title or traj.system) + status)
    return fig
