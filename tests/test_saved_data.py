"""What nldyn reads back from a folder is data, never code, never unbounded work, and never a traceback.

The readers of saved data (``Sweep.load``, a sweep's checkpoint with its manifest and point files, a calibration's
journal) are attacked as a careless or hostile user would: a result type naming a module to import, a small file
that claims an 8 GiB array, symbolic links where nldyn keeps its own files, and some 2,000 crafted files made by
hypothesis from genuine ones (a field deleted or replaced by any JSON value, bytes flipped or cut, arrays of
other shapes and types, object arrays). Each gives a result or an InputError naming the file, nothing else.
"""

from __future__ import annotations

import io
import json
import shutil
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import nldyn
from nldyn.calibration.journal import Journal
from nldyn.errors import InputError
from nldyn.models import duffing

DUFF = duffing()
RUN = dict(workers=1, progress=False, transient=2, periods=4)
VALUES = [1.0, 1.1, 1.2]
FUZZ = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A genuine 3-point sweep, saved (Sweep.save) and checkpointed: (sweep, its folder, its checkpoint folder)."""
    root = tmp_path_factory.mktemp("saved")
    sw = nldyn.sweep(DUFF, "omega", VALUES, checkpoint=root / "checkpoint", **RUN)
    sw.save(root / "sweep")
    return sw, root / "sweep", root / "checkpoint"


def _copy(folder: Path, to: Path) -> Path:
    if to.exists():
        shutil.rmtree(to)
    shutil.copytree(folder, to)
    return to


# -- no code from a folder ----------------------------------------------------------------------------------

def test_a_saved_sweep_never_imports_the_result_type_it_names(saved, tmp_path, monkeypatch):
    """The attack: result_type edited to 'payload:Classification', with payload.py beside it; loading from that
    folder ran payload.py. Now the name is looked up among nldyn's result types and types=, never imported."""
    sw, folder, _ = saved
    work = _copy(folder, tmp_path / "w")
    (work / "payload.py").write_text("import pathlib\npathlib.Path('PWNED').write_text('ran')\n"
                                     "from nldyn.analysis.deciding.classification import Classification\n")
    state = json.loads((work / "sweep_state.json").read_text())
    monkeypatch.chdir(work)
    monkeypatch.syspath_prepend(str(work))
    for name in ("payload:Classification", "this:x", "os:system"):
        state["result_type"] = name
        (work / "sweep_state.json").write_text(json.dumps(state))
        with pytest.raises(InputError, match="is not one of nldyn's, nor among types="):
            nldyn.Sweep.load(".")
    assert not (work / "PWNED").exists() and "payload" not in sys.modules and "this" not in sys.modules


def test_a_result_type_of_ones_own_is_passed_by_the_caller(saved, tmp_path):
    """A sweep of the caller's own result type loads with types=[...]; types= takes only classes."""
    from nldyn.analysis.deciding.classification import Classification

    sw, folder, _ = saved
    work = _copy(folder, tmp_path / "w")
    state = json.loads((work / "sweep_state.json").read_text())

    class Mine(Classification):
        pass

    state["result_type"] = f"{Mine.__module__}:{Mine.__qualname__}"
    (work / "sweep_state.json").write_text(json.dumps(state))
    back = nldyn.Sweep.load(work, types=[Mine])
    assert all(type(r) is Mine for r in back.results)
    assert back.to_frame()["label"].tolist() == sw.to_frame()["label"].tolist()
    with pytest.raises(InputError, match="types= holds 'Mine'"):
        nldyn.Sweep.load(work, types=["Mine"])


def _bomb_member(name: str, n_floats: int) -> tuple[str, bytes]:
    """A .npy member whose header claims ``n_floats`` float64 (8 bytes each) and that holds almost nothing."""
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": (n_floats,)})
    return name + ".npy", buf.getvalue() + b"\0" * 64


def _rezip(path: Path, replace: dict[str, bytes]) -> None:
    """Rewrite the .npz at ``path`` with the members ``replace`` (name.npy -> bytes) in place of or beside its own."""
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist()}
    members.update(replace)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for n, data in members.items():
            z.writestr(n, data)


def test_a_small_file_claiming_8_gib_is_refused_before_anything_is_allocated(saved, tmp_path):
    """The attack: a 37 MB sweep_state.npz holding an unused 8 GiB array made Sweep.load allocate 8 GiB. Unused
    arrays are now never decompressed, and the used ones are checked against the memory budget from their headers
    (the same for checkpoint point files)."""
    import tracemalloc

    _, folder, checkpoint = saved
    work = _copy(folder, tmp_path / "w")
    _rezip(work / "sweep_state.npz", dict([_bomb_member("unused", 1 << 30)]))
    tracemalloc.start()
    nldyn.Sweep.load(work)  # the unused member is never read
    assert tracemalloc.get_traced_memory()[1] < 200e6
    _rezip(work / "sweep_state.npz", dict([_bomb_member("initial_states", 1 << 30)]))
    with pytest.raises(InputError, match=r"8590 MB, above numerics.execution.memory_budget_mb = 4096"):
        nldyn.Sweep.load(work)
    assert tracemalloc.get_traced_memory()[1] < 200e6
    tracemalloc.stop()
    with pytest.raises(InputError, match=r"above numerics.execution.memory_budget_mb = 1"):
        nldyn.Sweep.load(folder, memory_budget_mb=1e-6)
    ck = _copy(checkpoint, tmp_path / "ck")
    _rezip(ck / "point-000001.npz", dict([_bomb_member("array_sections", 1 << 30)]))
    with pytest.raises(InputError, match=r"point-000001.npz' is damaged .*8590 MB"):
        nldyn.sweep(DUFF, "omega", VALUES, checkpoint=ck, resume=True, **RUN)


# -- nothing outside the folder ------------------------------------------------------------------------------

def _victim(tmp_path: Path) -> tuple[Path, bytes]:
    victim = tmp_path / "victim.txt"
    victim.write_bytes(b"the user's own file\nlast line\n")
    return victim, victim.read_bytes()


@pytest.mark.parametrize("name", ["manifest.json", ".lock", "point-000001.npz"])
def test_a_link_in_a_sweep_checkpoint_is_refused_and_its_target_untouched(saved, tmp_path, name):
    _, _, checkpoint = saved
    ck = _copy(checkpoint, tmp_path / "ck")
    victim, before = _victim(tmp_path)
    (ck / name).unlink(missing_ok=True)
    (ck / name).symlink_to(victim)
    with pytest.raises(InputError, match=rf"{name}' is a symbolic link where nldyn keeps its own"):
        nldyn.sweep(DUFF, "omega", VALUES, checkpoint=ck, resume=True, **RUN)
    assert victim.read_bytes() == before


def test_a_new_checkpoint_whose_lock_is_a_dangling_link_creates_nothing(tmp_path):
    """The attack: a .lock that is a symbolic link created the file it points to."""
    ck = tmp_path / "ck"
    ck.mkdir()
    (ck / ".lock").symlink_to(tmp_path / "created-elsewhere")
    with pytest.raises(InputError, match="is a symbolic link"):
        nldyn.sweep(DUFF, "omega", VALUES, checkpoint=ck, **RUN)
    assert not (tmp_path / "created-elsewhere").exists()


def _journal(folder: Path, sw) -> None:
    """A calibration journal holding the sweep's points (as a calibration writes them)."""
    j = Journal(folder, {"what": "test"}, resume=False)
    for n, result in enumerate(sw.results):
        j.append("d" * 20, n, result)
    j.close()


@pytest.mark.parametrize("name", ["points.jsonl", ".lock", "manifest.json"])
def test_a_link_in_a_calibration_journal_is_refused_and_its_target_untouched(saved, tmp_path, name):
    """The attack: points.jsonl a link to the user's file; on resume its last line was taken for a line cut short
    by a kill and truncated, then 163 kB of journal were appended to it."""
    sw, _, _ = saved
    folder = tmp_path / "journal"
    _journal(folder, sw)
    victim, before = _victim(tmp_path)
    (folder / name).unlink()
    (folder / name).symlink_to(victim)
    with pytest.raises(InputError, match=rf"{name}' is a symbolic link"):
        Journal(folder, {"what": "test"}, resume=True)
    assert victim.read_bytes() == before


@pytest.mark.parametrize("name", ["sweep.csv", "sweep.json", "sweep_sections.npz", "sweep_state.json",
                                  "sweep_state.npz"])
def test_outputs_are_never_written_through_a_link(saved, tmp_path, name):
    """Every file Sweep.save writes (all outputs go through nldyn/_files.py's atomic write, which refuses a link)."""
    sw, _, _ = saved
    out = tmp_path / "out"
    out.mkdir()
    victim, before = _victim(tmp_path)
    (out / name).symlink_to(victim)
    with pytest.raises(InputError, match=f"{name}' is a symbolic link"):
        sw.save(out)
    assert victim.read_bytes() == before and (out / name).is_symlink()


# -- damaged data: an InputError naming the file, never a traceback -----------------------------------------

def _paths(value, prefix=()):
    """Every path (tuple of keys and indices) into a JSON value, the root excluded."""
    found = []
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, child in items:
        found.append((*prefix, key))
        found += _paths(child, (*prefix, key))
    return found


JSON = st.recursive(st.none() | st.booleans() | st.integers(-2**70, 2**70) | st.floats() | st.text(max_size=8),
                    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
                    max_leaves=8)
DELETE = object()


def _mutated(value, path, new):
    """A deep copy of ``value`` with the item at ``path`` replaced by ``new`` (or deleted)."""
    value = json.loads(json.dumps(value))
    parent = value
    for key in path[:-1]:
        parent = parent[key]
    if new is DELETE:
        del parent[path[-1]]
    else:
        parent[path[-1]] = new
    return value


def _only_input_errors(call, where: str) -> None:
    try:
        call()
    except InputError as exc:
        assert where in str(exc), str(exc)


def _crafted_npz(draw, genuine: bytes) -> bytes:
    """Bytes of a damaged or hostile .npz made from ``genuine``."""
    kind = draw(st.sampled_from(["random", "cut", "flipped", "arrays", "object", "bomb"]))
    if kind == "random":
        return draw(st.binary(max_size=200))
    if kind == "cut":
        return genuine[:draw(st.integers(0, len(genuine) - 1))]
    if kind == "flipped":
        data = bytearray(genuine)
        for at in draw(st.lists(st.integers(0, len(data) - 1), min_size=1, max_size=5)):
            data[at] ^= draw(st.integers(1, 255))
        return bytes(data)
    with np.load(io.BytesIO(genuine)) as z:
        arrays = {k: z[k] for k in z.files}
    name = draw(st.sampled_from(sorted(arrays)))
    buf = io.BytesIO()
    if kind == "bomb":
        with zipfile.ZipFile(buf, "w") as z:
            for k, v in arrays.items():
                if k == name:
                    continue
                member = io.BytesIO()
                np.save(member, v)
                z.writestr(k + ".npy", member.getvalue())
            z.writestr(*_bomb_member(name, draw(st.integers(1 << 29, 1 << 40))))
        return buf.getvalue()
    if kind == "object":
        arrays[name] = np.array([object(), 1], dtype=object)
    else:
        shape = draw(st.lists(st.integers(0, 3), max_size=3))
        dtype = draw(st.sampled_from(["f8", "i8", "U3", "c16", "?"]))
        if draw(st.booleans()):
            arrays.pop(name)
        else:
            arrays[name] = np.zeros(shape, dtype=dtype)
    np.savez(buf, **arrays)
    return buf.getvalue()


@settings(FUZZ, max_examples=700)
@given(data=st.data())
def test_fuzz_a_saved_sweeps_state_json(saved, tmp_path_factory, data):
    _, folder, _ = saved
    state = json.loads((folder / "sweep_state.json").read_text())
    path = data.draw(st.sampled_from(_paths(state)))
    crafted = _mutated(state, path, data.draw(st.just(DELETE) | JSON))
    work = _copy(folder, tmp_path_factory.getbasetemp() / "fuzz-state")
    (work / "sweep_state.json").write_text(json.dumps(crafted))
    _only_input_errors(lambda: nldyn.Sweep.load(work), "saved sweep")


@settings(FUZZ, max_examples=500)
@given(data=st.data())
def test_fuzz_a_saved_sweeps_arrays(saved, tmp_path_factory, data):
    _, folder, _ = saved
    work = _copy(folder, tmp_path_factory.getbasetemp() / "fuzz-npz")
    (work / "sweep_state.npz").write_bytes(_crafted_npz(data.draw, (folder / "sweep_state.npz").read_bytes()))
    _only_input_errors(lambda: nldyn.Sweep.load(work), "saved sweep")


@settings(FUZZ, max_examples=400)
@given(data=st.data())
def test_fuzz_a_checkpoint_point_file(saved, tmp_path_factory, data):
    _, _, checkpoint = saved
    ck = _copy(checkpoint, tmp_path_factory.getbasetemp() / "fuzz-point")
    name = data.draw(st.sampled_from(sorted(p.name for p in ck.glob("point-*.npz"))))
    (ck / name).write_bytes(_crafted_npz(data.draw, (checkpoint / name).read_bytes()))
    _only_input_errors(lambda: nldyn.sweep(DUFF, "omega", VALUES, checkpoint=ck, resume=True, **RUN), name)


@settings(FUZZ, max_examples=200)
@given(data=st.data())
def test_fuzz_a_checkpoint_manifest(saved, tmp_path_factory, data):
    _, _, checkpoint = saved
    ck = _copy(checkpoint, tmp_path_factory.getbasetemp() / "fuzz-manifest")
    manifest = json.loads((ck / "manifest.json").read_text())
    if data.draw(st.booleans()):
        crafted = data.draw(JSON)
    else:
        crafted = _mutated(manifest, data.draw(st.sampled_from(_paths(manifest))), data.draw(st.just(DELETE) | JSON))
    (ck / "manifest.json").write_text(json.dumps(crafted))
    _only_input_errors(lambda: nldyn.sweep(DUFF, "omega", VALUES, checkpoint=ck, resume=True, **RUN), "checkpoint")


def _open_and_decode(folder: Path) -> None:
    """Open the journal in ``folder`` as a resumed calibration does, and decode every point it holds as the
    calibration's evaluator does."""
    from types import SimpleNamespace

    from nldyn.analysis.deciding.classification import Classification
    from nldyn.calibration.evaluate import Evaluator

    journal = Journal(folder, {"what": "test"}, resume=True)
    try:
        evaluator = SimpleNamespace(system=DUFF, journal=journal)
        for digest, points in journal.done.items():
            for index, record in points.items():
                Evaluator._decode(evaluator, digest, index, record, Classification)
    finally:
        journal.close()


def _rehashed(body: dict) -> bytes:
    """A journal line for ``body`` with a matching digest: what an editor who read journal.py would write."""
    from nldyn.calibration.journal import _hash

    text = json.dumps(body)
    return f'{{"h": "{_hash(text)}", "p": {text}}}'.encode()


@settings(FUZZ, max_examples=400)
@given(data=st.data())
def test_fuzz_a_calibration_journal_line_rehashed_after_the_edit(saved, tmp_path_factory, data):
    """Lines edited and re-hashed (so that the checksum passes): a field missing, "i": 1e400, "lle": "abc",
    a nested list: the journal opens, or refuses with the file and line, and each point it holds decodes to a
    Classification or is refused the same way (Evaluator._decode)."""
    sw, _, _ = saved
    folder = tmp_path_factory.getbasetemp() / "fuzz-journal"
    if folder.exists():
        shutil.rmtree(folder)
    _journal(folder, sw)
    lines = (folder / "points.jsonl").read_bytes().splitlines()
    n = data.draw(st.integers(0, len(lines) - 2))  # not the last: a damaged last line is dropped as cut by a kill
    body = json.loads(lines[n])["p"]
    lines[n] = _rehashed(_mutated(body, data.draw(st.sampled_from(_paths(body))), data.draw(st.just(DELETE) | JSON)))
    (folder / "points.jsonl").write_bytes(b"\n".join(lines) + b"\n")
    _only_input_errors(lambda: _open_and_decode(folder), "points.jsonl")


def test_the_journal_refuses_the_lines_of_the_attack_naming_the_line(saved, tmp_path):
    sw, _, _ = saved
    folder = tmp_path / "journal"
    _journal(folder, sw)
    lines = (folder / "points.jsonl").read_bytes().splitlines()
    body = json.loads(lines[0])["p"]
    for crafted, message in (({**body, "i": 1e400}, "line 1"), (_mutated(body, ("fields", "lle"), "abc"), "line 1"),
                             ({k: v for k, v in body.items() if k != "d"}, "line 1")):
        (folder / "points.jsonl").write_bytes(b"\n".join([_rehashed(crafted), *lines[1:]]) + b"\n")
        _only_input_errors(lambda: _open_and_decode(folder), message)
    (folder / "points.jsonl").write_bytes(b"[" * 100_000 + b"\n" + b"\n".join(lines[1:]) + b"\n")
    with pytest.raises(InputError, match="damaged at line 1"):
        Journal(folder, {"what": "test"}, resume=True)


def test_a_checkpointed_state_that_turned_complex_is_refused_and_multipliers_stay_complex():
    """results.decode: a real array field (a classification's final state) stored as complex numbers is a
    ValueError (the checkpoint loader's "holds a value nldyn refuses"), not a ComplexWarning and a state cut to its
    real part; a field the class names in COMPLEX_FIELDS (a periodic orbit's Floquet multipliers) keeps its
    imaginary parts."""
    import warnings

    from nldyn.results import decode, encode

    duffing = nldyn.models.duffing()
    c = nldyn.classify(duffing, {}, transient=5, periods=8)
    fields, arrays = encode(c)
    bad = dict(arrays, final_state=arrays["final_state"] + 1e-3j)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="final_state holds complex numbers"):
            decode(type(c), fields, bad, duffing)
    orbit = nldyn.periodic_orbit(duffing, {})
    fields, arrays = encode(orbit)
    assert np.iscomplexobj(arrays["multipliers"])
    back = decode(type(orbit), fields, arrays, duffing)
    assert np.array_equal(back.multipliers, orbit.multipliers) and np.iscomplexobj(back.multipliers)
