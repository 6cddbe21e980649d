"""Colours and legends of labels: a colour per display label, never the same for two (label_colors), read from each
result's legend() hook, and the label legend beside a figure."""

from __future__ import annotations

from collections.abc import Mapping

from matplotlib.colors import is_color_like
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from .._inputs import shown
from ..analysis.deciding.regimes import Regime
from ..errors import InputError
from ..results import Legend
from ..sweeps.result import Sweep
from .canvas import side_legend
from .palette import (
    CHAOTIC,
    DIVERGED,
    GROUP_PERIOD,
    LONG_PERIODS,
    MAX_PERIODIC_SHOWN,
    QUASI_PERIODIC,
    UNRESOLVED,
    periodic_colors,
    spread,
)

_FIXED = {Regime.QUASI_PERIODIC: QUASI_PERIODIC, Regime.CHAOTIC: CHAOTIC, Regime.UNRESOLVED: UNRESOLVED,
          Regime.DIVERGED: DIVERGED}


_REGIME_ORDER = list(Regime)


def label_colors(results, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """A colour per display label of ``results``, never the same for two labels.

    Parameters
    ----------
    results : iterable
        Results whose ``legend()`` hook names them (e.g. classifications, ``Sweep.results``; see
        :class:`~nldyn.results.Legend`), or Legend tuples; results without a legend are left out.
    base : mapping, optional
        Label -> colour already in use (e.g. the colours of an earlier figure): its labels keep their colour, and
        the other labels get colours none of ``base``'s, so figures drawn one after another agree.

    Returns
    -------
    dict
        Label -> colour: periodic responses in order of their period, then maxima count
        (``nldyn.plot.palette.periodic_colors``), then quasi-periodic green, chaotic red, unresolved grey,
        diverged black.

    Examples
    --------
    >>> from nldyn import Regime
    >>> from nldyn.plot import label_colors
    >>> from nldyn.results import Legend
    >>> one = Legend("period-1 (1 maximum)", Regime.PERIODIC, 1, 1)
    >>> two = Legend("period-2 (2 maxima)", Regime.PERIODIC, 2, 2)
    >>> first = label_colors([two])
    >>> later = label_colors([one, two], base=first)
    >>> later["period-2 (2 maxima)"] == first["period-2 (2 maxima)"] != later["period-1 (1 maximum)"]
    True
    """
    keys = {}
    for legend in _legends(results):
        regime = legend.regime if legend.regime in _REGIME_ORDER else Regime.PERIODIC  # others: the palette's
        keys[legend.label] = (_REGIME_ORDER.index(regime), legend.period if legend.period is not None else -1,
                              legend.detail if legend.detail is not None else -1, legend.label)
    ordered = sorted(keys.items(), key=lambda kv: kv[1])
    base = dict(base or {})
    periodic = [label for label, (order, *_) in ordered if _REGIME_ORDER[order] not in _FIXED and label not in base]
    grouped = []
    if len(periodic) > MAX_PERIODIC_SHOWN:  # long periods in one colour and one legend entry (palette.py)
        grouped = [label for label in periodic if keys[label][1] >= GROUP_PERIOD]
        periodic = [label for label in periodic if label not in grouped]
    used = set(base.values())
    free = [c for c in periodic_colors(len(periodic) + len(used)) if c not in used][:len(periodic)]
    after = [LONG_PERIODS] if grouped else [_FIXED[_REGIME_ORDER[order]] for _, (order, *_) in ordered
                                            if _REGIME_ORDER[order] in _FIXED][:1]
    shades = dict(zip(periodic, spread(free, after)))
    shades.update(dict.fromkeys(grouped, LONG_PERIODS))
    return {label: base.get(label) or shades.get(label) or _FIXED[_REGIME_ORDER[order]]
            for label, (order, *_) in ordered}


def _legends(results) -> list[Legend]:
    """The legends of ``results`` (their ``legend()`` hook, or Legend tuples as they are); None ones left out."""
    out = [r if isinstance(r, Legend) else r.legend() for r in results]
    return [legend for legend in out if legend is not None]


def _colors_of(sw: Sweep, frame=None, given=None) -> dict[str, str]:
    """The colours of the labels present (in ``frame`` if given, else in the whole sweep): ``given`` (a mapping
    label -> colour, e.g. one :func:`label_colors` of several sweeps, so that their figures agree) restricted to
    them, or :func:`label_colors` of them."""
    legends = _legends(sw.results)
    if frame is not None:
        legends = [legend for legend in legends if legend.label in set(frame["label"])]
    if given is None:
        return label_colors(legends)
    if not isinstance(given, Mapping) or not all(isinstance(c, str) and is_color_like(c) for c in given.values()):
        raise InputError(f"colors = {shown(given)}; allowed: None or a mapping label -> matplotlib colour "
                         "(nldyn.plot.label_colors)")
    present = list(dict.fromkeys(legend.label for legend in legends))
    missing = [lab for lab in present if lab not in given]
    if missing:
        raise InputError(f"colors has no colour for the labels {missing}; allowed: a mapping that covers every label "
                         "of the sweep, e.g. nldyn.plot.label_colors(results of all the sweeps drawn)")
    return {lab: c for lab, c in given.items() if lab in present}


def legend_entries(colors: dict[str, str]) -> list[tuple[str, str]]:
    """(text, colour) of the label legend, in order: each label, but the long periods grouped by
    :func:`label_colors` in one entry where the first of them stood."""
    grouped = [lab for lab, c in colors.items() if c == LONG_PERIODS]
    entries = []
    for lab, c in colors.items():
        if c != LONG_PERIODS:
            entries.append((lab, c))
        elif lab == grouped[0]:
            entries.append((f"period ≥ {GROUP_PERIOD} ({len(grouped)} label{'s' if len(grouped) > 1 else ''}; "
                            "each in the CSV)", c))
    return entries


def _label_legend(fig: Figure, axes, own: bool, colors: dict[str, str], extra=()) -> None:
    """The label legend, with ``extra`` handles (the hysteresis mark) at its end: one legend, not two apart."""
    handles = [Patch(color=c, label=text) for text, c in legend_entries(colors)] + list(extra)
    side_legend(fig, axes, own, handles, title="label")
