"""The layers of nldyn (docs/architecture.md): every import, those inside functions included, goes down or sideways
within a layer, never up, and no modules import each other in a circle.

The layers, bottom up, are LAYERS below; inside the analysers each sub-package's docstring says what it may import
("May import: core, signals, ..."), and the test reads it from there.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import nldyn

PACKAGE = Path(nldyn.__file__).resolve().parent

LAYERS = (
    ("base", ("nldyn._version", "nldyn.errors", "nldyn._show", "nldyn._importable", "nldyn._progress",
              "nldyn._process", "nldyn._inputs", "nldyn._files", "nldyn._fields", "nldyn._sums")),
    ("kernels", ("nldyn._kernels",)),
    ("core", ("nldyn.system_parts", "nldyn._system_checks", "nldyn.params", "nldyn.system", "nldyn.execution",
              "nldyn.numerics", "nldyn.settings",
              "nldyn.integrator", "nldyn.lane_engine", "nldyn.lanes", "nldyn.trajectory", "nldyn.maps", "nldyn.results",
              "nldyn.protocol")),
    ("analysis", ("nldyn.analysis",)),
    ("models", ("nldyn.models",)),
    ("orchestration", ("nldyn.sweeps", "nldyn.calibration", "nldyn.multistability")),
    ("outputs", ("nldyn.plot", "nldyn.validation")),
    ("application", ("nldyn.reproduce", "nldyn.cli", "nldyn.__main__", "nldyn")),
)
"""Layers bottom up: a module imports only from its own layer and those below it. A prefix holds its package's
modules, except "nldyn", which is the package's own ``__init__`` alone (a new module must be given a layer). The
models sit above the analysers only in the sense that nothing below imports them: a model imports the core alone
(MODELS_MAY_IMPORT)."""
MODELS_MAY_IMPORT = ("base", "kernels", "core", "models")
SUBPACKAGES = ("signals", "running", "measuring", "orbits", "deciding", "equilibria")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}


def imports_of(name: str) -> set[str]:
    """The nldyn modules ``name`` imports anywhere in its source (module level and inside functions)."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base for alias in node.names]
        else:
            continue
        found |= {t for t in targets if t in MODULES and t != name}
    return found


GRAPH = {name: imports_of(name) for name in MODULES}


def layer_of(name: str) -> int:
    best = None
    for rank, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            inside = name == prefix or (prefix != "nldyn" and name.startswith(prefix + "."))
            if inside and (best is None or len(prefix) > best[1]):
                best = (rank, len(prefix))
    assert best is not None, f"{name} is in no layer of LAYERS"
    return best[0]


LAYER_NAMES = [layer for layer, _ in LAYERS]


def subpackage_of(name: str) -> str | None:
    parts = name.split(".")
    return parts[2] if len(parts) > 2 and parts[1] == "analysis" and parts[2] in SUBPACKAGES else None


def allowed_subpackages(sub: str) -> set[str]:
    doc = ast.get_docstring(ast.parse(MODULES[f"nldyn.analysis.{sub}"].read_text())) or ""
    line = re.search(r"May import: ([^.\n]+)\.", doc)
    assert line, f"nldyn.analysis.{sub} does not say what it may import"
    return {w.strip() for w in line.group(1).split(",")}


def test_every_import_goes_down_the_layers():
    upward = []
    for name, targets in GRAPH.items():
        for target in targets:
            here, there = layer_of(name), layer_of(target)
            ok = LAYER_NAMES[there] in MODELS_MAY_IMPORT if LAYER_NAMES[here] == "models" else there <= here
            if not ok:
                upward.append(f"{name} ({LAYER_NAMES[here]}) imports {target} ({LAYER_NAMES[there]})")
    assert not upward, "\n".join(upward)


def test_the_core_and_the_analysers_never_import_a_model():
    bad = [f"{n} imports {t}" for n, ts in GRAPH.items() for t in ts
           if LAYER_NAMES[layer_of(n)] in ("base", "kernels", "core", "analysis") and t.startswith("nldyn.models")]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("sub", SUBPACKAGES)
def test_each_analysis_subpackage_imports_only_what_its_docstring_allows(sub):
    allowed = allowed_subpackages(sub) | {sub}
    bad = []
    for name, targets in GRAPH.items():
        if subpackage_of(name) != sub:
            continue
        for target in targets:
            there = subpackage_of(target) or ("core" if LAYER_NAMES[layer_of(target)] in ("base", "kernels", "core")
                                              else LAYER_NAMES[layer_of(target)])
            if there not in allowed and not (target == "nldyn.analysis"):
                bad.append(f"{name} imports {target} ({there}); allowed: {sorted(allowed)}")
    assert not bad, "\n".join(bad)


def test_no_modules_import_each_other_in_a_circle():
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in GRAPH:
        if v not in index:
            visit(v)
    assert not circles, "\n".join(" <-> ".join(c) for c in circles)


def test_the_graph_sees_imports_inside_functions():
    # the test would pass vacuously if it missed them: sweeps.runner imports the lanes inside a function
    assert "nldyn.lanes" in GRAPH["nldyn.sweeps.runner"]
    assert len(MODULES) > 100 and sum(map(len, GRAPH.values())) > 300
