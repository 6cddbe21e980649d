"""The counterparts of the paper's Figs. 4-8: response against tau and phase portrait, with nldyn's
classification and its evidence (exponent convergence, section points, convergence check) beside them."""

from __future__ import annotations

import textwrap

from matplotlib.figure import Figure

from ..analysis.deciding.study import Study
from ..plot.units import axis_label
from ..system import ForcedSystem

TEXT_WIDTH = 74
"""Characters per line of the classification's text in the evidence panel (6.3-point monospace in a third of
a 15-inch figure)."""


def _wrapped(text: str, width: int) -> str:
    """Each line of ``text`` (a printed result: items indented by 2, their continuation lines by 4) joined with its
    continuation lines and wrapped again at ``width``, continuation lines indented under their first word."""
    logical: list[str] = []
    for line in text.splitlines():
        if logical and len(line) - len(line.lstrip()) >= 4:
            logical[-1] += " " + line.strip()
        else:
            logical.append(line)
    out = []
    for line in logical:
        indent = " " * (len(line) - len(line.lstrip()) + 2)
        out += textwrap.wrap(line, width, subsequent_indent=indent, break_on_hyphens=False) or [""]
    return "\n".join(out)


def response_figure(system: ForcedSystem, st: Study, title: str, show_periods: int | None = None) -> Figure:
    """The paper's layout for one studied point (:func:`nldyn.analysis.deciding.study.study`): u against tau from
    rest through the transient, the steady response, the phase portrait, and the evidence: exponent
    convergence, section points and the classification's text. Nothing is integrated here."""
    c, traj = st.classification, st.trajectory
    T = system.full_period(c.params)
    names = system.state_names
    units = system.state_units or ("",) * system.dim
    x_label, y_label = axis_label(names[0], units[0]), axis_label(names[1], units[1])
    settled = st.settling_time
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
        ax.set_xlabel("τ (dimensionless time)")
        ax.set_ylabel(x_label)
    ax_p.plot(u[steady, 0], u[steady, 1], lw=0.6)
    full = c.sections
    if full.size:
        ax_p.plot(full[:, 0], full[:, 1], ".", color="C3", ms=4, label="full-period section")
        ax_p.legend(fontsize=8, loc="upper right")
    ax_p.set_title("phase portrait", fontsize=9)
    ax_p.set_xlabel(x_label)
    ax_p.set_ylabel(y_label)
    evidence = c.evidence
    for ex, color in ((evidence.tangent, "C0"), (evidence.twin, "C1")) if evidence else ():
        if ex is not None and ex.history.size:
            ax_lle.plot(ex.history_time, ex.history, color=color, lw=0.8, label=f"{ex.method}: {ex.value:.4g}")
    ax_lle.axhline(0, color="k", lw=0.5)
    if c.lle_method == "floquet":  # the label's exponent is its orbit's, exact: the window's estimates converge to it
        ax_lle.axhline(c.lle, color="C3", lw=0.8, ls="--", label=f"Floquet: {c.lle:.4g}")
        ax_lle.set_title("largest Lyapunov exponent: window estimates and the orbit's Floquet value", fontsize=9)
    else:
        ax_lle.set_title(f"largest Lyapunov exponent, convergence (+- {c.lle_error:.2g})", fontsize=9)
    ax_lle.set_xlabel("τ in the measuring window")
    ax_lle.set_ylabel("running estimate [1/τ]")
    ax_lle.legend(fontsize=8)
    base = c.base_sections
    if base.size:
        ax_sec.plot(base[:, 0], base[:, 1], ".", ms=2, color="C2", label="every mesh period")
    if full.size:
        ax_sec.plot(full[:, 0], full[:, 1], "x", ms=5, color="C3", label="every full period")
    ax_sec.set_title("Poincare sections", fontsize=9)
    ax_sec.set_xlabel(x_label)
    ax_sec.set_ylabel(y_label)
    ax_sec.legend(fontsize=8)
    ax_txt.axis("off")
    ax_txt.text(0, 1, _wrapped(str(c), TEXT_WIDTH), va="top", ha="left", family="monospace", fontsize=6.3)
    fig.suptitle(title)
    return fig
