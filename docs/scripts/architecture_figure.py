"""Draw docs/figures/architecture.png: nldyn's layers and the path of one typed point result.

    python docs/scripts/architecture_figure.py
"""

from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

LAYERS = [  # (name, modules, colour), top to bottom
    ("application", "reproduce, cli, studies/", "#f2e6ff"),
    ("models", "curve_face_gear, spur_gear, duffing, ... -> ForcedSystem", "#ffe9d6"),
    ("orchestration", "sweeps (chains, executors, checkpoints), calibration", "#dff3e4"),
    ("analysis", "classify + regime rules, lyapunov, poincare, study; PointResult, protocol", "#dcecff"),
    ("core", "ForcedSystem, RunSettings, Numerics, Integrator, simulate", "#eeeeee"),
    ("kernels", "numba RK4 source + generated bindings (one signature)", "#e0e0e0"),
]
FLOW = ["kernel call", "Window", "Facts", "rules", "Classification", "Sweep.results", "to_frame / plots / report"]


def main() -> Path:
    fig = Figure(figsize=(9.0, 4.6), layout="constrained")
    ax = fig.subplots()
    ax.set_xlim(0, 10)
    ax.set_ylim(0, len(LAYERS) + 0.45)
    ax.axis("off")
    for k, (name, modules, colour) in enumerate(LAYERS):
        y = len(LAYERS) - 1 - k
        ax.add_patch(FancyBboxPatch((0.05, y + 0.1), 5.9, 0.8, boxstyle="round,pad=0.02", fc=colour, ec="#555555"))
        ax.text(0.2, y + 0.62, name, fontsize=10, weight="bold", va="center")
        ax.text(0.2, y + 0.32, modules, fontsize=8, va="center")
    ax.text(3.0, len(LAYERS) + 0.3, "each layer imports only layers below it", ha="center", va="top", fontsize=8,
            style="italic")
    step = (len(LAYERS) - 0.5) / (len(FLOW) - 1)
    for k, name in enumerate(FLOW):
        y = 0.2 + k * step
        ax.text(8.0, y, name, ha="center", va="center", fontsize=9,
                bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "#1f77b4"})
        if k:
            ax.add_patch(FancyArrowPatch((8.0, y - step + 0.22), (8.0, y - 0.22), arrowstyle="-|>",
                                         mutation_scale=10, color="#1f77b4"))
    ax.text(8.0, len(LAYERS) + 0.3, "one point's typed result", ha="center", va="top", fontsize=9, weight="bold")
    out = Path(__file__).resolve().parents[1] / "figures" / "architecture.png"
    fig.savefig(out, dpi=110)
    return out


if __name__ == "__main__":
    print(main())
