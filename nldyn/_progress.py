"""The progress bar every long run shows: tqdm's notebook widget where Jupyter can draw it, its text bar elsewhere.

``tqdm.auto`` picks the widget in any IPython kernel and, without ipywidgets, warns "IProgress not found" in every
cell (the documentation's executed pages showed it); the text bar is the right one there too. Bars redraw at most
once a second (``mininterval``), so a log written from a pipe stays short.
"""

from __future__ import annotations

import importlib.util

if importlib.util.find_spec("ipywidgets") is not None:
    from tqdm.auto import tqdm
else:
    from tqdm.std import tqdm

__all__ = ["tqdm"]
