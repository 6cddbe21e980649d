"""Public functions and classes carry numpydoc docstrings, and their examples run. Functions: Parameters,
Returns, Raises, Examples. Classes: Examples, and every dataclass field documented (in Parameters or Attributes, or
by the field's own docstring). The API reference of the documentation site names every public object, and the
times the README quotes are the measured ones. NOT_YET lists names still in prose; it only shrinks (a name
converted must leave it, which the test checks too)."""

import ast
import dataclasses
import doctest
import inspect
import re
import textwrap
from pathlib import Path

import pytest

import nldyn
import nldyn.models
import nldyn.plot

ROOT = Path(__file__).resolve().parents[1]

SECTIONS = ("Parameters", "Returns", "Raises", "Examples")
NOT_YET: set[str] = set()
"""Public functions whose docstrings are still prose (none now; classes are not checked yet)."""

FUNCTIONS = sorted(n for n in nldyn.__all__ if inspect.isfunction(getattr(nldyn, n)))
CLASSES = sorted(n for n in nldyn.__all__ if inspect.isclass(getattr(nldyn, n)))


@pytest.mark.parametrize("name", FUNCTIONS)
def test_every_public_function_has_a_numpydoc_docstring(name):
    doc = inspect.getdoc(getattr(nldyn, name)) or ""
    missing = [s for s in SECTIONS if f"\n{s}\n" + "-" * len(s) not in doc]
    if name in NOT_YET:
        assert missing, f"{name} has every section now: remove it from NOT_YET"
        pytest.skip(f"{name}: still prose ({', '.join(missing)} missing)")
    assert not missing, f"{name}: missing {missing}"


@pytest.mark.parametrize("name", [n for n in FUNCTIONS + CLASSES if n not in NOT_YET])
def test_the_examples_in_the_docstrings_run(name):
    fn = getattr(nldyn, name)
    finder = doctest.DocTestFinder(recurse=False)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in finder.find(fn, name, globs={}):
        runner.run(test)
    assert runner.failures == 0 and runner.tries > 0, f"{name}: {runner.failures} of {runner.tries} failed"


def _documented_names(doc: str) -> set[str]:
    """Names of the entries of the Parameters and Attributes sections of a numpydoc docstring."""
    names = set()
    for section in ("Parameters", "Attributes"):
        match = re.search(rf"^{section}\n-+\n(.*?)(?=^\w[\w ]*\n-+\n|\Z)", doc, flags=re.S | re.M)
        if match:
            for line in match.group(1).splitlines():
                head = re.match(r"^([A-Za-z_][\w, ]*?)\s*(?::|$)", line)
                if head and not line.startswith(" "):
                    names.update(n.strip() for n in head.group(1).split(","))
    return names


def _field_docstrings(cls) -> set[str]:
    """Fields of ``cls`` followed in its source by a string literal (an attribute docstring, as autodoc reads)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body
    return {stmt.target.id for stmt, nxt in zip(body, body[1:]) if isinstance(stmt, ast.AnnAssign)
            and isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str)}


@pytest.mark.parametrize("name", CLASSES)
def test_every_public_class_documents_its_fields_and_has_examples(name):
    cls = getattr(nldyn, name)
    doc = inspect.getdoc(cls) or ""
    assert "\nExamples\n--------\n" in doc, f"{name}: no Examples section"
    if dataclasses.is_dataclass(cls):
        fields = [f.name for f in dataclasses.fields(cls)]
        missing = [f for f in fields if f not in _documented_names(doc) | _field_docstrings(cls)]
        assert not missing, f"{name}: fields without documentation {missing}"
    else:
        assert _documented_names(doc) or name == "InputError", f"{name}: neither Parameters nor Attributes"


def test_the_api_reference_lists_every_public_name():
    """The API reference (docs/api/*.rst, one page per capability) documents (autofunction, autoclass, ...) every
    name of nldyn, nldyn.plot and nldyn.models, and each page opens with a summary table of its names."""
    pages = sorted((ROOT / "docs" / "api").glob("*.rst"))
    for page in pages:
        body = page.read_text()
        if page.stem not in ("index", "cli"):
            assert body.find(".. autosummary::") == body.find(".. auto") > 0, page  # the table comes first
    text = "\n".join(page.read_text() for page in pages)
    listed = set(re.findall(r"^\.\. (?:auto(?:function|class|exception|data)|data):: (\w+)", text, flags=re.M))
    public = {n for n in nldyn.__all__ if n != "plot"} | set(nldyn.plot.__all__) | \
        {n for n in nldyn.models.__all__ if n != "REGISTRY"}
    assert public - listed == set()


def test_the_readme_quotes_the_measured_times():
    """Every time the README quotes is the one in nldyn/reproduce/data/timings.json (benchmarks/bench_usage.py)."""
    from nldyn.reproduce.timings import stale_quotes

    assert stale_quotes(ROOT) == []
