"""Time response and phase portrait of a trajectory."""

from __future__ import annotations

from matplotlib.figure import Figure

from .._inputs import component, positive_int, shown
from ..errors import InputError
from ..trajectory import Trajectory
from .canvas import canvas, checked_size
from .units import axis_label


def response(traj: Trajectory, steady_periods: int = 10, title: str | None = None, *, x=None, y=None,
             marker_size: float | None = None, ax=None) -> Figure:
    """Time response of one state component and a phase portrait (the paper's Figs. 4-7 layout).

    Parameters
    ----------
    traj : Trajectory
        The result of :func:`nldyn.simulate`.
    steady_periods : int
        Full excitation periods shown in the middle and right panels (the end of the run); an autonomous
        trajectory shows its second half instead.
    title : str, optional
        Figure title (default: the system's name).
    x, y : int or str, optional
        The state components (index or name) of the time response and phase portrait's horizontal axis (``x``,
        default component 0) and of the phase portrait's vertical axis (``y``, default component 1).
    marker_size : float, optional
        Size of the section samples (default 4).
    ax : sequence of 3 Axes, optional
        Draw the three panels into these; default a new figure.

    Returns
    -------
    Figure
        Panels: ``x`` over the whole record; the same over the last ``steady_periods`` periods with the
        stroboscopic section samples; the phase portrait (``x``, ``y``) of that window. Axes carry the
        system's declared state and time units.

    Raises
    ------
    InputError
        For an argument outside the allowed values (each named in the message).
    """
    if not isinstance(traj, Trajectory):
        raise InputError(f"traj = {shown(traj)}; allowed: a Trajectory (the result of nldyn.simulate)")
    steady_periods = positive_int("steady_periods", steady_periods)
    if title is not None and not isinstance(title, str):
        raise InputError(f"title = {shown(title)}; allowed: None or a string")
    names = traj.state_names
    i = component("x", 0 if x is None else x, names)
    j = component("y", (1 if len(names) > 1 else 0) if y is None else y, names)
    units = traj.state_units or ("",) * len(names)
    ms = checked_size("marker_size", marker_size) or 4.0
    fig, (ax_all, ax_t, ax_p), own = canvas(ax, 3, (14, 4.2), across=True, width_ratios=(1.2, 1.2, 1))
    if traj.plan is not None and traj.t.size:
        start = traj.t[-1] - steady_periods * traj.plan.period
        window = f"last {steady_periods} periods"
    else:
        start = traj.t[traj.t.size // 2] if traj.t.size else 0.0
        window = "second half"
    keep = traj.t >= start
    sec = traj.section_t >= start
    ax_all.plot(traj.t, traj.u[:, i], lw=0.4, color="C0")
    ax_all.set_title(f"{names[i]}, whole run")
    ax_t.plot(traj.t[keep], traj.u[keep, i], lw=0.7, color="C0")
    if sec.any():
        ax_t.plot(traj.section_t[sec], traj.section[sec, i], ".", color="C3", ms=ms, label="section samples")
        ax_t.legend(loc="upper right", fontsize=8)
    ax_t.set_title(f"{names[i]}, {window}")
    for ax in (ax_all, ax_t):
        ax.set_xlabel(axis_label("t", traj.time_unit))  # plain "t" when the system declares no time unit
        ax.set_ylabel(axis_label(names[i], units[i]))
    ax_p.plot(traj.u[keep, i], traj.u[keep, j], lw=0.6, color="C0")
    if sec.any():
        ax_p.plot(traj.section[sec, i], traj.section[sec, j], ".", color="C3", ms=ms, label="section samples")
        ax_p.legend(loc="upper right", fontsize=8)
    ax_p.set_xlabel(axis_label(names[i], units[i]))
    ax_p.set_ylabel(axis_label(names[j], units[j]))
    ax_p.set_title(f"phase portrait, {window}")
    status = "" if traj.status == "ok" else f" [{traj.status} at t = {traj.diverged_at:.4g}]"
    if own:
        fig.suptitle((title or traj.system) + status)
    return fig
