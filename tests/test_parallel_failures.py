"""A scheduler answers or is refused within scheduler_timeout, naming what happened; a
failed start leaves nothing that blocks the next run; Ctrl-C stops a pooled sweep at once; a factory that exits is
a failure.

Every scheduler failure said "did not answer within 10 s", whatever its cause; an HTTP server on the address (the
dashboard's port, given by mistake) hung the CLI for 10 min 36 s; a scheduler with no workers waited silently.
"""

from __future__ import annotations

import http.server
import os
import signal
import socket
import socketserver
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import nldyn
from nldyn.errors import InputError
from nldyn.models import duffing
from nldyn.sweeps.executors import DaskExecutor, SchedulerLost

distributed = pytest.importorskip("distributed")
ROOT = Path(nldyn.__file__).resolve().parents[1]


def _refused_within(address: str, timeout: float, match: str) -> None:
    start = time.monotonic()
    with pytest.raises(InputError, match=match):
        DaskExecutor(address, timeout)
    assert time.monotonic() - start < timeout + 2.0


def test_an_http_server_at_the_scheduler_address_is_refused_within_the_timeout():
    server = socketserver.TCPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        _refused_within(f"tcp://127.0.0.1:{server.server_address[1]}", 1.0,
                        "gave no Dask handshake within scheduler_timeout = 1 s.*not a Dask scheduler")
    finally:
        server.shutdown()
        server.server_close()


def test_bytes_that_are_not_dasks_protocol_are_named_not_taken_for_a_memory_error():
    """distributed read 8 bytes as a frame length and raised MemoryError, reported as 'out of memory'."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen()

    def serve():
        conn, _ = listener.accept()
        conn.sendall(b"SSH-2.0-OpenSSH_9.6\r\n")
        conn.close()
    threading.Thread(target=serve, daemon=True).start()
    try:
        _refused_within(f"tcp://127.0.0.1:{listener.getsockname()[1]}", 2.0, "not Dask's protocol")
    finally:
        listener.close()


def test_nothing_listening_is_named_as_such():
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    _refused_within(f"tcp://127.0.0.1:{port}", 2.0, "nothing listens at scheduler .*connection refused")


@pytest.fixture(scope="module")
def idle_cluster():
    """A scheduler with no workers."""
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1", dashboard_address=":0") as cluster:
        yield cluster


def test_a_scheduler_without_workers_is_refused_and_a_failed_start_leaves_no_checkpoint(idle_cluster, tmp_path):
    """A scheduler with no workers waited 9 min 52 s in silence; a failed connect left checkpoint/manifest.json, so
    the same command with a good scheduler was refused ('already holds a run')."""
    _refused_within(idle_cluster.scheduler_address, 1.0, "has no workers .*dask worker")
    folder = tmp_path / "checkpoint"
    args = dict(progress=False, transient=2, periods=4, checkpoint=folder)
    with pytest.raises(InputError, match="has no workers"):
        nldyn.sweep(duffing(), "omega", [1.0, 1.1], scheduler=idle_cluster.scheduler_address, scheduler_timeout=1,
                    **args)
    assert not folder.exists()
    nldyn.sweep(duffing(), "omega", [1.0, 1.1], workers=1, **args)  # no --resume, no --overwrite needed


def test_a_closed_client_is_named():
    """sweep(..., scheduler=client) with a closed Client raised AttributeError: 'NoneType' object has no
    attribute 'ncores'."""
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cl:
        client = distributed.Client(cl)
        client.close()
        with pytest.raises(InputError, match="a dask Client that is 'closed'"):
            nldyn.sweep(duffing(), "omega", [1.0, 1.1], scheduler=client, progress=False)


def test_a_scheduler_lost_during_a_sweep_is_named_as_such():
    """A scheduler killed mid-sweep ended with 'Stream is closed (a file or folder could not be read or written;
    check the path ...)'."""
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=":0") as cluster:
        executor = DaskExecutor(cluster.scheduler_address, 5.0)
        future = executor.submit(time.sleep, 30)
        threading.Timer(1.0, lambda: cluster.scheduler.loop.add_callback(cluster.scheduler.close)).start()
        start = time.monotonic()
        with pytest.raises(SchedulerLost, match="was lost during the sweep.*resume"):
            while not executor.wait_any([future]):
                pass
        assert time.monotonic() - start < 20


SLOW_SWEEP = """
import nldyn
from nldyn.models import curve_face_gear
nldyn.sweep(curve_face_gear(), "Omega", [0.5 + 0.01 * k for k in range(64)], direction="up", seeding="fixed",
            workers=2, progress=False, transient=5, periods=300000, checkpoint={checkpoint!r})
"""


@pytest.mark.parametrize("to", ["the process group", "the parent alone"])
def test_ctrl_c_stops_a_pooled_sweep_within_2_s_and_keeps_its_workers_from_running_on(tmp_path, to):
    """SIGINT to a pooled sweep with long points took 47.7 s (process group) and 209 s (the parent alone): the
    pool finished its running batches first. The workers are now ended at once."""
    script = tmp_path / "slow.py"
    script.write_text(SLOW_SWEEP.format(checkpoint=str(tmp_path / "checkpoint")))
    proc = subprocess.Popen([sys.executable, str(script)], env={**os.environ, "PYTHONPATH": str(ROOT)},
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(_children(proc.pid)) < 2:  # the pool's workers are running
        time.sleep(0.2)
    workers = _children(proc.pid)
    assert len(workers) >= 2, "the pool did not start"
    time.sleep(3.0)  # well inside the long points
    start = time.monotonic()
    if to == "the process group":
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)
    assert time.monotonic() - start < 2.0
    time.sleep(0.3)
    assert not [pid for pid in workers if _alive(pid)], "a pool worker outlived the interrupted sweep"


def _children(pid: int) -> list[int]:
    found = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()
    return [int(p) for p in found]


def _alive(pid: int) -> bool:
    try:
        return "State:\tZ" not in Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False


@pytest.mark.parametrize("factory", ["sys:exit", "facs:exits"])
def test_a_model_factory_that_exits_is_an_error_with_status_2(tmp_path, factory):
    """--model facs:exits, whose factory calls sys.exit(0), and --model sys:exit ended with status 0 and nothing
    written: a script or a CI step took the sweep for a success."""
    (tmp_path / "facs.py").write_text("import sys\n\ndef exits():\n    sys.exit(0)\n")
    done = subprocess.run([sys.executable, "-m", "nldyn", "sweep", "--model", factory, "--param", "omega",
                           "--range", "1:1.1:2", "--out", str(tmp_path / "out")], cwd=tmp_path,
                          capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("nldyn: error: --model") and "SystemExit" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
