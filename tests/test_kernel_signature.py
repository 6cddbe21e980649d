"""The kernel call is described once (nldyn/_kernels/signature.py): the kernel source, the generated entry
points of the specialised and the generic kernel, their declared types and the Python dispatcher all follow that
description, and nothing can drift from it unnoticed."""

import ast
import inspect
import itertools

import pytest

from nldyn._kernels import binding, generic, rk4, signature
from nldyn._kernels.modules import memory_module
from nldyn._kernels.signature import KERNEL_ARGS, LITERALS, NAMES

LITERAL = [a.name for a in LITERALS]
PLAIN = [n for n in NAMES if n not in LITERAL]


def _functions(tree):
    return {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)}


def _call_args(func):
    """The argument expressions of the call in the (last) return statement of ``func``, as source text."""
    ret = max((node for node in ast.walk(func) if isinstance(node, ast.Return)), key=lambda node: node.lineno)
    return [ast.unparse(a) for a in ret.value.args]


@pytest.fixture(scope="module")
def generated(duff):
    source = binding.render("sig", binding.functions_of(duff), (duff.dim, 0, 0, 5), None, cache=False)
    return _functions(ast.parse(source)), ast.parse(source)


def test_kernel_parameters_are_the_spec_in_order():
    # the numba kernel keeps its explicit parameter list; it must be the described one, name for name
    assert tuple(inspect.signature(rk4.integrate.py_func).parameters) == NAMES
    assert binding.kernel_parameters(inspect.getsource(rk4)) == NAMES
    assert len(set(NAMES)) == len(NAMES) == len(KERNEL_ARGS)
    assert all(a.doc for a in KERNEL_ARGS) and all(a.kind in signature.TYPES for a in KERNEL_ARGS)


def test_render_refuses_a_kernel_that_drifted_from_the_spec(duff, monkeypatch):
    funcs = binding.functions_of(duff)
    source = inspect.getsource(rk4)
    renamed = source.replace("record, region_counts, extent_io, bound,", "record, regions, extent_io, bound,")
    assert renamed != source
    with pytest.raises(RuntimeError, match="signature.py"):
        binding.check_signature(renamed)
    swapped = NAMES[:1] + (NAMES[2], NAMES[1]) + NAMES[3:]
    monkeypatch.setattr(binding, "NAMES", swapped)
    with pytest.raises(RuntimeError, match="same order"):
        binding.render("sig", funcs, (duff.dim, 0, 0, 5), None, cache=False)


def test_integrate_entry_takes_every_argument_and_makes_the_literals_literal(generated):
    funcs, _ = generated
    entry = funcs["integrate_entry"]
    assert tuple(a.arg for a in entry.args.args) == NAMES
    literally = [ast.unparse(c.args[0]) for c in ast.walk(entry)
                 if isinstance(c, ast.Call) and ast.unparse(c.func) == "literally"]
    assert literally == LITERAL == ["m", "twinned", "tabulated", "split"]
    assert _call_args(entry) == list(NAMES)


def test_specialised_entries_substitute_the_literals_by_constants(generated):
    funcs, tree = generated
    table = next(node.value for node in tree.body if isinstance(node, ast.Assign)
                 and ast.unparse(node.targets[0]) == "INTEGRATE_ENTRIES")
    keys = [ast.literal_eval(k) for k in table.keys]
    assert keys == list(itertools.product(*(a.values for a in LITERALS)))
    assert len(keys) == (signature.MAX_STATIC_TANGENTS + 1) * 8
    for key, name in zip(keys, table.values):
        entry = funcs[name.id]
        assert [a.arg for a in entry.args.args] == PLAIN
        expected = [repr(dict(zip(LITERAL, key)).get(n)) if n in LITERAL else n for n in NAMES]
        assert _call_args(entry) == expected, name.id


def test_dispatcher_takes_every_argument_by_name(generated, duff):
    funcs, _ = generated
    call = funcs["integrate_call"]
    assert not call.args.args and [a.arg for a in call.args.kwonlyargs] == list(NAMES)
    fallback, specialised = sorted((n for n in ast.walk(call) if isinstance(n, ast.Return)), key=lambda n: n.lineno)
    assert [ast.unparse(a) for a in fallback.value.args] == list(NAMES)
    assert [ast.unparse(a) for a in specialised.value.args] == PLAIN
    doc = ast.get_docstring(call)
    assert all(f"{a.name} " in doc for a in KERNEL_ARGS)
    # the dispatcher of a bound module refuses a call that misses an argument (before anything compiles)
    funcs = binding.functions_of(duff)
    module = memory_module("sig_dispatch", binding.render("sig", funcs, (duff.dim, 0, 0, 5), None, cache=False), funcs)
    dispatcher = module.integrate_call
    assert tuple(inspect.signature(dispatcher).parameters) == NAMES
    with pytest.raises(TypeError, match="bound"):
        dispatcher(**{n: None for n in NAMES if n != "bound"})


def test_generated_source_follows_the_spec(duff, monkeypatch):
    # a new or changed description changes the generated source, hence the module's digest and file name
    funcs = binding.functions_of(duff)
    before = binding.render("sig", funcs, (duff.dim, 0, 0, 5), None, cache=False)
    changed = tuple(signature.KernelArg(a.name, a.kind, a.doc + " (changed)", a.values) for a in KERNEL_ARGS)
    monkeypatch.setattr(signature, "KERNEL_ARGS", changed)
    assert "bound            float: a step" in before
    after = binding.render("sig", funcs, (duff.dim, 0, 0, 5), None, cache=False)
    assert after != before and "(changed)" in after
    # an added argument reaches every generated signature and call
    monkeypatch.setattr(binding, "NAMES", NAMES + ("extra",))
    defs = _functions(ast.parse(binding.integrate_entries(cache=False)))
    assert len(defs) == len(binding.STATIC_KEYS) + 2
    for func in defs.values():
        assert [a.arg for a in func.args.args + func.args.kwonlyargs][-1] == "extra"
        for ret in (node for node in ast.walk(func) if isinstance(node, ast.Return)):
            assert ast.unparse(ret.value.args[-1]) == "extra"


def test_the_generic_entry_takes_every_argument_with_its_declared_type():
    # one typed entry for every system: all arguments at run time, literal ones included, in the order of NAMES
    tree = ast.parse(generic.render_generic("stack"))
    entry = _functions(tree)["integrate_generic"]
    assert [a.arg for a in entry.args.args] == list(NAMES)
    assert _call_args(entry) == list(NAMES)
    from numba import types

    declared = eval(ast.unparse(entry.decorator_list[0].args[0]), {"types": types})
    assert declared == eval(signature.kernel_signature(), {"types": types}) and len(declared.args) == len(NAMES)
    assert not declared.args[NAMES.index("p")].mutable and declared.args[NAMES.index("u_io")].mutable


def test_a_specialised_entry_is_typed_like_the_generic_one_without_its_literals():
    from numba import types

    plain = eval(signature.kernel_signature(PLAIN), {"types": types})
    every = eval(signature.kernel_signature(), {"types": types})
    kinds = dict(zip(NAMES, every.args))
    assert list(plain.args) == [kinds[n] for n in PLAIN] and plain.return_type == every.return_type
