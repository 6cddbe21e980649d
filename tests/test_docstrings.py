"""Issue 17 (in part): public functions carry numpydoc docstrings (Parameters, Returns, Raises, Examples), and
their examples run. The names still written in prose are listed in NOT_YET; the list only shrinks (a name
converted must leave it, which the test checks too)."""

import doctest
import inspect

import pytest

import nldyn

SECTIONS = ("Parameters", "Returns", "Raises", "Examples")
NOT_YET: set[str] = set()
"""Public functions whose docstrings are still prose (none now; classes are not checked yet)."""

FUNCTIONS = sorted(n for n in nldyn.__all__ if inspect.isfunction(getattr(nldyn, n)))


@pytest.mark.parametrize("name", FUNCTIONS)
def test_every_public_function_has_a_numpydoc_docstring(name):
    doc = inspect.getdoc(getattr(nldyn, name)) or ""
    missing = [s for s in SECTIONS if f"\n{s}\n" + "-" * len(s) not in doc]
    if name in NOT_YET:
        assert missing, f"{name} has every section now: remove it from NOT_YET"
        pytest.skip(f"{name}: still prose ({', '.join(missing)} missing)")
    assert not missing, f"{name}: missing {missing}"


@pytest.mark.parametrize("name", [n for n in FUNCTIONS if n not in NOT_YET])
def test_the_examples_in_the_docstrings_run(name):
    fn = getattr(nldyn, name)
    finder = doctest.DocTestFinder(recurse=False)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in finder.find(fn, name, globs={}):
        runner.run(test)
    assert runner.failures == 0 and runner.tries > 0, f"{name}: {runner.failures} of {runner.tries} failed"
