"""Copy the figures of a ``nldyn reproduce`` run into docs/figures/ (as ``reproduce_<name>.png``, 256-colour PNGs)
and write docs/gallery.md, the documentation's gallery of the report's figures, with the report's own captions.

    nldyn reproduce --out /tmp/reproduce && python docs/scripts/report_figures.py /tmp/reproduce

Figures of the report that the docs do not show are left out; the list is GALLERY.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from PIL import Image

DOCS = Path(__file__).resolve().parents[1]
GALLERY = ("bifurcation", "regimes", "lyapunov", "continuation", "continuation_zoom", "fig04", "fig05", "fig06",
           "fig07", "fig08_backlash_20", "fig08_backlash_100", "map_omega_backlash", "basins", "basins_fractions")
RENAMED = {"map_omega_backlash": "map"}  # names the other pages already use
CALIBRATION = ("calibration_plane_k_I2", "calibration_plane_k_e1")
"""Figures that docs/reproduction.md shows under their own names, outside the gallery."""

HEADER = """# Gallery: the report's figures

What `nldyn reproduce` draws for the seed paper (Lin, Liu & Gu 2014), with the report's captions. The figures
come from a run of this version with its defaults (`python docs/scripts/report_figures.py`); the report itself
puts each next to its table and says what agrees with the paper and what does not (see
[the reproduction](reproduction.md)). Labels lead with the period in forcing periods; every label has its own
colour.
"""


def captions(report: Path) -> dict[str, str]:
    """Figure name -> caption, from the report's Markdown image lines ``![caption](figures/<name>.png)``."""
    return {m.group(2): m.group(1) for m in re.finditer(r"!\[(.*?)\]\(figures/([\w-]+)\.png\)", report.read_text())}


def main(run: Path) -> list[Path]:
    said = captions(run / "report.md")
    missing = [name for name in GALLERY if name not in said]
    if missing:
        raise SystemExit(f"{run}: the report has no figure {missing}; run nldyn reproduce (without --quick) there")
    lines, written = [HEADER], []
    for name in GALLERY:
        target = DOCS / "figures" / f"reproduce_{RENAMED.get(name, name)}.png"
        Image.open(run / "figures" / f"{name}.png").convert("RGB").quantize(256).save(target, optimize=True)
        written.append(target)
        lines.append(f"## {name.replace('_', ' ')}\n\n![{said[name]}](figures/{target.name})\n\n{said[name]}\n")
    (DOCS / "gallery.md").write_text("\n".join(lines))
    for name in CALIBRATION:
        target = DOCS / "figures" / f"{name}.png"
        Image.open(run / "figures" / f"{name}.png").convert("RGB").quantize(256).save(target, optimize=True)
        written.append(target)
    return written


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    for path in main(Path(sys.argv[1])):
        print(path, f"{path.stat().st_size / 1024:.0f} kB")
