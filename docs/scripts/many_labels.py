"""The sweep figures with 2, 8, 15 and 30 labels, for the gallery (docs/gallery.md, "Many labels").

A real sweep rarely shows 30 labels, so the labels of a 300-point Duffing sweep are reassigned here, in contiguous
runs of varied widths (one of them a single grid value), to period-n labels of mixed periods and maxima, and a
few quasi-periodic and chaotic runs: the figures show how the palette, the grouped long periods, the narrow bands
and the legend cope, not a result. Run from the repository root: ``python docs/scripts/many_labels.py``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

import nldyn  # noqa: E402
from nldyn.analysis.deciding.regimes import Regime  # noqa: E402
from nldyn.models import duffing  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "figures"
POINTS = 300


def relabelled(sw, n_labels: int, seed: int = 3):
    """``sw`` with its results relabelled into ``n_labels`` labels (``n_labels - 2`` periodic), in runs."""
    rng = np.random.default_rng(seed)
    kinds = [(Regime.PERIODIC, 1 + k // 2, 1 + k // 2 + k % 2) for k in range(n_labels - 2)]
    kinds += [(Regime.QUASI_PERIODIC, None, None), (Regime.CHAOTIC, None, None)]
    widths = rng.integers(2, 25, size=len(kinds))
    widths[len(kinds) // 2] = 1  # one label at a single grid value: a band of 1/300 of the axis
    runs = np.concatenate([np.full(widths[k], k) for k in rng.permutation(len(kinds))])
    runs = np.resize(runs, POINTS)
    results = []
    for res, k in zip(sw.results, runs[np.argsort([t.position for t in sw.tasks])]):
        regime, period, cycles = kinds[k]
        results.append(dataclasses.replace(res, regime=regime, period=period, cycles=cycles))
    return dataclasses.replace(sw, results=tuple(results))


def main() -> None:
    sw = nldyn.sweep(duffing(), "gamma", np.linspace(0.2, 0.5, POINTS), seeding="fixed", transient=10, periods=10,
                     progress=False)
    shown = {2: ("strip",), 8: ("strip",), 15: ("bifurcation",), 30: ("strip", "bifurcation")}  # the gallery's
    for n, names in shown.items():
        many = relabelled(sw, n)
        for name in names:
            fig = nldyn.plot.regime_strip(many) if name == "strip" else nldyn.plot.bifurcation(many)
            fig.savefig(OUT / f"many_labels_{n}_{name}.png", dpi=80)
            print(OUT / f"many_labels_{n}_{name}.png")


if __name__ == "__main__":
    main()
