"""Sphinx configuration of the nldyn documentation site.

Build it with ``sphinx-build -W -b html docs docs/_build/html`` after ``pip install ".[docs]"``. The API
reference comes from the docstrings (autodoc, numpydoc); the tutorial and the examples are MyST notebooks that
run at build time (myst-nb), so every output shown is what this version of nldyn prints; the other pages are
the Markdown files of this folder as they are.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive

import nldyn

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

project = "nldyn"
author = "the nldyn developers"
copyright = "2026, the nldyn developers"
version = release = nldyn.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_nb",
]
autosummary_generate = False  # the tables link to the entries on the same page; no stub pages

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "scripts", "**.ipynb_checkpoints", "jupyter_execute"]

# --- the API reference ----------------------------------------------------------------------------------------
autodoc_default_options = {"member-order": "bysource"}
autodoc_preserve_defaults = True  # defaults as written (DEFAULT_RULES), not as reprs of their values
autodoc_typehints = "none"  # numpydoc's Parameters sections give the types, with shapes and units
numpydoc_show_class_members = False  # the API page lists the members it documents, once
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
# Every cross-reference must resolve: a reference to a name the reference does not document fails the -W build
# (internal modules are named as ``literals``). numpydoc links the names in an Attributes section to members; these
# five are properties documented in that section itself.
nitpicky = True
nitpick_ignore = [("py:obj", "amplitude"), ("py:obj", "peak"), ("py:obj", "stable"), ("py:obj", "measured_time"),
                  ("py:obj", "values")]

# --- Markdown pages and executed notebooks --------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = os.environ.get("NLDYN_DOCS_EXECUTE", "force")  # "off" for a quick look at the text
nb_execution_timeout = 600
nb_execution_raise_on_error = True  # a tutorial that fails fails the build
nb_execution_in_temp = True  # files a notebook writes (the tutorial's my_ueda.py) stay out of the tree
nb_merge_streams = True

# --- HTML -----------------------------------------------------------------------------------------------------
html_theme = "alabaster"
html_title = f"nldyn {release}"
html_static_path: list[str] = []
html_theme_options = {"description": "Nonlinear dynamics of forced oscillators", "page_width": "1100px",
                      "body_max_width": "none"}


# --- docstrings read as plain text first ------------------------------------------------------------------------
# Docstrings write absolute values and norms as in print, |u| or max |P^p(u) - u|, which is what help() shows.
# In reStructuredText |word| is a substitution; outside inline literals the bars are escaped so they print as bars.
_LITERAL = re.compile(r"(``.+?``)")
_BARS = re.compile(r"\|([^|\s`][^|`]*?)\|")


def _plain_bars(app, what, name, obj, options, lines) -> None:
    in_example = False  # a doctest block (">>>" up to the next blank line) is printed as it is
    for i, line in enumerate(lines):
        in_example = (in_example or line.lstrip().startswith(">>>")) and bool(line.strip())
        if not in_example:
            pieces = _LITERAL.split(line)
            lines[i] = "".join(p if p.startswith("``") else _BARS.sub(r"\\|\1\\|", p) for p in pieces)


class CommandLineHelp(Directive):
    """``.. nldyn-cli::``: a section per subcommand of ``nldyn``, holding what ``nldyn <command> --help`` prints."""

    def run(self):
        os.environ["COLUMNS"] = "110"
        from nldyn.cli.main import build_parser

        parser = build_parser()
        sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
        out = [nodes.literal_block(text=parser.format_help())]
        for name, command in sub.choices.items():
            section = nodes.section(ids=[f"nldyn-{name}"])
            section += nodes.title(text=f"nldyn {name}")
            section += nodes.literal_block(text=command.format_help())
            out.append(section)
        return out


def setup(app) -> None:
    app.connect("autodoc-process-docstring", _plain_bars, priority=400)
    app.add_directive("nldyn-cli", CommandLineHelp)
