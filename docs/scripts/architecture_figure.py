"""Draw docs/figures/architecture.png: nldyn's layers and the path of one typed point result.

    python docs/scripts/architecture_figure.py
"""

from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

LAYERS = [  # (name, modules, colour), top to bottom
    ("application", "reproduce, cli, studies/", "#f2e6ff"),
    ("outputs", "plot, validation", "#fff6cc"),
    ("orchestration", "sweeps (chains, executors, checkpoints), calibration", "#dff3e4"),
    ("models", "flows and maps -> ForcedSystem (imports the core only)", "#ffe9d6"),
    ("analysis", None, "#dcecff"),
    ("core", "ForcedSystem, Map (maps.py), RunSettings, Numerics, Integrator, lanes, PointResult", "#eeeeee"),
    ("kernels", "numba RK4 and map-iteration sources + generated bindings (one signature)", "#e0e0e0"),
]
ANALYSIS = [  # the analysis sub-packages, bottom to top
    ("signals", "periods, maxima,\n0-1 test"),
    ("running", "Run, FlowRun,\nIteratedMap"),
    ("measuring", "lyapunov,\npoincare"),
    ("orbits", "shooting,\ncontinuation"),
    ("deciding", "rules, classify,\nstudy"),
]
FLOW = ["kernel call", "Map.measure -> Window", "Facts", "rules", "Classification", "Sweep.results",
        "to_frame / plots / report"]


def main() -> Path:
    fig = Figure(figsize=(10.0, 5.6), layout="constrained")
    ax = fig.subplots()
    ax.set_xlim(0, 10.6)
    ax.set_ylim(0, len(LAYERS) + 0.45)
    ax.axis("off")
    for k, (name, modules, colour) in enumerate(LAYERS):
        y = len(LAYERS) - 1 - k
        ax.add_patch(FancyBboxPatch((0.05, y + 0.1), 6.4, 0.8, boxstyle="round,pad=0.02", fc=colour, ec="#555555"))
        ax.text(0.2, y + 0.62, name, fontsize=10, weight="bold", va="center")
        if modules is not None:
            ax.text(0.2, y + 0.32, modules, fontsize=8, va="center")
            continue
        width = 5.15 / len(ANALYSIS)
        for j, (sub, holds) in enumerate(ANALYSIS):
            x = 1.25 + j * width
            ax.add_patch(FancyBboxPatch((x, y + 0.14), width - 0.14, 0.72, boxstyle="round,pad=0.01", fc="white",
                                        ec="#1f77b4"))
            ax.text(x + (width - 0.14) / 2, y + 0.71, sub, fontsize=8, weight="bold", ha="center", va="center")
            ax.text(x + (width - 0.14) / 2, y + 0.38, holds, fontsize=6.5, ha="center", va="center",
                    linespacing=1.1)
            if j:
                ax.annotate("", (x - 0.01, y + 0.5), (x - 0.13, y + 0.5),
                            arrowprops={"arrowstyle": "<|-", "color": "#1f77b4", "lw": 0.8})
    ax.text(3.2, len(LAYERS) + 0.3, "each layer imports only layers below it; inside analysis, each sub-package "
            "only those to its left", ha="center", va="top", fontsize=8, style="italic")
    step = (len(LAYERS) - 0.5) / (len(FLOW) - 1)
    for k, name in enumerate(FLOW):
        y = 0.2 + k * step
        ax.text(8.6, y, name, ha="center", va="center", fontsize=9,
                bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "#1f77b4"})
        if k:
            ax.add_patch(FancyArrowPatch((8.6, y - step + 0.22), (8.6, y - 0.22), arrowstyle="-|>",
                                         mutation_scale=10, color="#1f77b4"))
    ax.text(8.6, len(LAYERS) + 0.3, "one point's typed result", ha="center", va="top", fontsize=9, weight="bold")
    out = Path(__file__).resolve().parents[1] / "figures" / "architecture.png"
    fig.savefig(out, dpi=110)
    return out


if __name__ == "__main__":
    print(main())
