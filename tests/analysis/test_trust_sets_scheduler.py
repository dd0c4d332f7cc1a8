"""--scheduler checks that a Dask scheduler answers and has a worker."""

from __future__ import annotations

import http.server
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from analysis import campaign
from tests.paths import EXAMPLE as _EXAMPLE

from .cli_helpers import CREDS, one_line_error, run_cli

EXAMPLE = str(_EXAMPLE)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args: object) -> None:
        pass


@pytest.fixture
def http_port() -> Iterator[int]:
    """An HTTP server on a free port: it accepts TCP connections but speaks no Dask."""
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Quiet)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    try:
        yield int(srv.server_address[1])
    finally:
        srv.shutdown()
        srv.server_close()


@pytest.fixture
def silent_port() -> Iterator[int]:
    """A TCP server that accepts connections and never says anything."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(8)
    try:
        yield int(sock.getsockname()[1])
    finally:
        sock.close()


def test_http_server_is_not_a_scheduler(http_port: int, tmp_path: Path, capsys,
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(campaign.scheduler, "SCHEDULER_TIMEOUT_S", 2.0)
    db = tmp_path / "b.db"
    t0 = time.perf_counter()
    code, out, err = run_cli(["benchmark", EXAMPLE, "-m", "edf", "--db", str(db),
                              "--scheduler", f"tcp://127.0.0.1:{http_port}"], capsys)
    assert time.perf_counter() - t0 < 15
    assert code == 2 and out == ""
    one_line_error(err, f"tcp://127.0.0.1:{http_port}", "Dask scheduler")
    assert not db.exists()


def test_silent_tcp_server_is_not_a_scheduler(silent_port: int, tmp_path: Path, capsys,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(campaign.scheduler, "SCHEDULER_TIMEOUT_S", 1.0)
    code, _, err = run_cli(["benchmark", EXAMPLE, "-m", "edf", "--db", str(tmp_path / "b.db"),
                            "--scheduler", f"127.0.0.1:{silent_port}"], capsys)
    assert code == 2
    one_line_error(err, "Dask scheduler")
    assert not (tmp_path / "b.db").exists()


def test_http_server_as_a_real_process_exits_2_quickly(http_port: int, tmp_path: Path) -> None:
    """The defaults, as a user meets them: one line and exit 2 within the 10 s timeout."""
    t0 = time.perf_counter()
    proc = subprocess.run([*CREDS, "benchmark", EXAMPLE, "-m", "edf", "--db",
                           str(tmp_path / "b.db"), "--scheduler",
                           f"tcp://127.0.0.1:{http_port}"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert time.perf_counter() - t0 < 40  # 10 s timeout plus start-up on a loaded machine
    assert proc.returncode == 2 and proc.stdout == ""
    one_line_error(proc.stderr, "Dask scheduler")
    assert list(tmp_path.iterdir()) == []


def test_scheduler_without_workers_is_refused(tmp_path: Path, capsys,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    distributed = pytest.importorskip("distributed")
    monkeypatch.setattr(campaign.scheduler, "SCHEDULER_WORKERS_WAIT_S", 1.0)
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp",
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://")
        db = tmp_path / "b.db"
        t0 = time.perf_counter()
        code, _, err = run_cli(["benchmark", EXAMPLE, "-m", "edf", "--db", str(db),
                                "--scheduler", address], capsys)
        assert time.perf_counter() - t0 < 15
    assert code == 2
    one_line_error(err, address, "no workers")
    assert not db.exists()


def test_scheduler_with_a_worker_passes_the_check() -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  protocol="tcp", dashboard_address=None) as cluster:
        campaign.check_scheduler(cluster.scheduler_address, timeout=5, workers_timeout=5)


def test_paper_with_an_unreachable_scheduler_leaves_no_store(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    code, stdout, err = run_cli(["paper", "--runs", "1", "--out", str(out), "--scheduler",
                                 "tcp://127.0.0.1:1"], capsys)
    assert code == 2 and stdout == ""
    one_line_error(err, "tcp://127.0.0.1:1")
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_paper_with_an_http_server_leaves_no_store(http_port: int, tmp_path: Path, capsys,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(campaign.scheduler, "SCHEDULER_TIMEOUT_S", 1.0)
    db = tmp_path / "p.db"
    code, _, err = run_cli(["paper", "--runs", "1", "--out", str(tmp_path / "out"), "--db",
                            str(db), "--scheduler", f"tcp://127.0.0.1:{http_port}"], capsys)
    assert code == 2
    one_line_error(err, "Dask scheduler")
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_while_checking_exits_at_once(http_port: int, tmp_path: Path) -> None:
    """Ctrl-C during the check: status 130 and one line at once (no client left to wait 20 s)."""
    import signal

    proc = subprocess.Popen([*CREDS, "benchmark", EXAMPLE, "-m", "edf", "--db",
                             str(tmp_path / "b.db"), "--scheduler",
                             f"tcp://127.0.0.1:{http_port}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
    try:
        time.sleep(6.0)  # start-up, then inside the check (it waits up to 10 s)
        assert proc.poll() is None
        t0 = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        assert time.perf_counter() - t0 < 5
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130 and err.strip() == "creds: interrupted", err
    assert list(tmp_path.iterdir()) == []
