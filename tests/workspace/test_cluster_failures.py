"""Dask failure modes (issue 13, item 4), against servers and clusters started here on
127.0.0.1 only: addresses where no scheduler answers, workers lost mid-sweep, a scheduler left
without workers, and ``scheduler="local"`` from a script without its ``__main__`` guard."""

from __future__ import annotations

import http.server
import json
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from cablesag.cli.main import main
from cablesag.workspace import cluster, compute_workspace, make_grid, wrench_feasible

distributed = pytest.importorskip("distributed")

LOOPBACK = "127.0.0.1"
SHORT = 2.0  # [s] the connection timeout in these tests, instead of CONNECT_TIMEOUT


@pytest.fixture
def short_timeout(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", SHORT)


def _serve(handle):
    """A TCP server on the loopback address calling ``handle(conn)`` per connection."""
    server = socket.create_server((LOOPBACK, 0))
    held = []
    stop = threading.Event()

    def loop():
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            held.append(conn)
            threading.Thread(target=handle, args=(conn,), daemon=True).start()

    threading.Thread(target=loop, daemon=True).start()
    address = f"tcp://{LOOPBACK}:{server.getsockname()[1]}"
    return address, lambda: (stop.set(), server.close(), [c.close() for c in held])


@pytest.fixture
def silent():
    """Accepts, then never answers."""
    address, close = _serve(lambda conn: None)
    yield address
    close()


@pytest.fixture
def garbage():
    """Sends bytes that read as a Dask message of exabytes."""

    def handle(conn):
        try:
            conn.sendall(b"\xff" * 64)
        except OSError:
            pass

    address, close = _serve(handle)
    yield address
    close()


@pytest.fixture
def http_server():
    """An HTTP server (what a dashboard's port answers)."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer((LOOPBACK, 0), Quiet)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"tcp://{LOOPBACK}:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


@pytest.mark.parametrize("kind", ["silent", "garbage", "http_server"])
def test_an_address_without_a_scheduler_ends_within_the_timeout(request, short_timeout, kind):
    address = request.getfixturevalue(kind)
    start = time.monotonic()
    with pytest.raises(ValueError, match=rf"scheduler '{address}': no Dask scheduler answered"):
        wrench_feasible(request.getfixturevalue("cogiro"), [[0.0, 0.0, 1.0]], scheduler=address)
    assert time.monotonic() - start < SHORT + 3.0


def test_the_command_says_so_in_one_line(capsys, tmp_path, short_timeout, garbage, silent):
    for address in (garbage, silent):
        argv = ["workspace", "--step", "2", "--no-progress", "--scheduler", address]
        assert main([*argv, "--out", str(tmp_path / "ws")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert err.startswith(f"cablesag: error: scheduler '{address}': no Dask scheduler")
    assert not (tmp_path / "ws").exists()


def test_a_silent_address_ends_the_command_within_the_stated_timeout(silent, tmp_path):
    start = time.monotonic()
    proc = subprocess.run(
        [
            *(sys.executable, "-m", "cablesag", "workspace", "--step", "2", "--no-progress"),
            *("--scheduler", silent, "--out", str(tmp_path / "ws")),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    elapsed = time.monotonic() - start
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "no Dask handshake within 20 s" in proc.stderr
    # the stated 20 s, and the interpreter's start and exit
    assert cluster.CONNECT_TIMEOUT <= elapsed < cluster.CONNECT_TIMEOUT + 15, elapsed


# ---------------------------------------------------------------------------------------------
# A real cluster: a scheduler and two workers without nannies (a killed one stays dead)


def _start(args, *, cwd):
    return subprocess.Popen(
        [sys.executable, "-m", *args],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


@pytest.fixture
def scheduler(tmp_path):
    """A Dask scheduler on the loopback address; yields (address, start_worker)."""
    info = tmp_path / "scheduler.json"
    procs = [
        _start(
            [
                *("distributed.cli.dask_scheduler", "--host", LOOPBACK, "--port", "0"),
                *("--dashboard-address", f"{LOOPBACK}:0", "--scheduler-file", str(info)),
            ],
            cwd=tmp_path,
        )
    ]
    deadline = time.monotonic() + 60
    while not info.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    address = json.loads(info.read_text())["address"]
    assert address.startswith(f"tcp://{LOOPBACK}:")

    def start_worker():
        proc = _start(
            [
                *("distributed.cli.dask_worker", address, "--nthreads", "1", "--no-nanny"),
                *("--host", LOOPBACK, "--dashboard-address", f"{LOOPBACK}:0"),
            ],
            cwd=tmp_path,
        )
        procs.append(proc)
        return proc

    yield address, start_worker
    for proc in procs:
        proc.kill()
        proc.wait()


def _workers(address, n, start_worker):
    workers = [start_worker() for _ in range(n)]
    with distributed.Client(address, timeout="30s") as client:
        client.wait_for_workers(n, timeout=60)
    return workers


def _kill_after_first_part(victims):
    """A progress callback that kills ``victims`` once the first results are in."""
    done = []

    def progress(points):
        if not done:
            for proc in victims:
                proc.send_signal(signal.SIGKILL)
                proc.wait()
        done.append(points)

    return progress, done


GRID_STEP = 0.2  # about 94,000 points: 23 tasks of 4,096


def test_losing_one_worker_gives_identical_results(cogiro, scheduler):
    address, start_worker = scheduler
    workers = _workers(address, 2, start_worker)
    grid = make_grid(cogiro.bounds, GRID_STEP)
    progress, done = _kill_after_first_part(workers[:1])
    remote = compute_workspace(cogiro, grid, mass=300.0, scheduler=address, progress=progress)
    local = compute_workspace(cogiro, grid, mass=300.0)
    assert len(done) > 5 and workers[0].poll() is not None  # killed early, many tasks after
    for region in local.masks:
        np.testing.assert_array_equal(remote.masks[region], local.masks[region])
        np.testing.assert_array_equal(remote.margins[region], local.margins[region])


def test_losing_every_worker_is_a_clear_error(cogiro, scheduler, short_timeout):
    address, start_worker = scheduler
    workers = _workers(address, 2, start_worker)
    grid = make_grid(cogiro.bounds, GRID_STEP)
    progress, _ = _kill_after_first_part(workers)
    start = time.monotonic()
    with pytest.raises(cluster.ClusterError, match=r"the Dask (sweep lost its task|scheduler has)"):
        compute_workspace(cogiro, grid, mass=300.0, scheduler=address, progress=progress)
    assert time.monotonic() - start < 30


def test_a_scheduler_without_workers_is_a_clear_error(cogiro, scheduler, short_timeout):
    address, _ = scheduler
    start = time.monotonic()
    with pytest.raises(
        cluster.ClusterError, match=rf"the Dask scheduler at '{address}' has no worker to send"
    ):
        wrench_feasible(cogiro, [[0.0, 0.0, 1.0]], scheduler=address)
    assert time.monotonic() - start < SHORT + 5


# ---------------------------------------------------------------------------------------------
# scheduler="local" and the __main__ guard


def _script(tmp_path: Path, body: str) -> subprocess.CompletedProcess:
    path = tmp_path / "sweep_script.py"
    path.write_text(textwrap.dedent(body))
    return subprocess.run(
        [sys.executable, str(path)], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )


def test_local_without_the_main_guard_is_refused_naming_the_line(tmp_path):
    proc = _script(
        tmp_path,
        """\
        import cablesag

        def run():
            robot = cablesag.load_robot("cogiro")
            return cablesag.wrench_feasible(robot, [[0, 0, 1.0]], scheduler="local")

        print(run())
        """,
    )
    assert proc.returncode != 0
    assert (
        "scheduler='local' starts worker processes that import the main script again, so the "
        "code that runs the sweep must be under 'if __name__ == \"__main__\":' (line 7 of "
        "sweep_script.py is not)" in proc.stderr
    )
    assert "Nanny" not in proc.stderr  # refused before any process started


def test_local_under_the_main_guard_runs(tmp_path):
    proc = _script(
        tmp_path,
        """\
        import cablesag

        def run():
            robot = cablesag.load_robot("cogiro")
            com = [[0, 0, 1.0], [6.5, 0, 4.8]]
            return cablesag.wrench_feasible(robot, com, mass=200.0, scheduler="local")

        if __name__ == "__main__":
            print(run().tolist())
        """,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[True, False]"


def test_python_m_cablesag_runs_a_local_cluster(tmp_path):
    # cablesag's own __main__ guards its entry point: its worker processes import it again
    out = tmp_path / "ws"
    proc = subprocess.run(
        [
            *(sys.executable, "-m", "cablesag", "workspace", "--step", "3", "--no-plots"),
            *("--no-progress", "--scheduler", "local", "--out", str(out), "--json"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert (
        json.loads(proc.stdout)["points"]
        == json.loads((out / "summary.json").read_text())["points"]
    )
