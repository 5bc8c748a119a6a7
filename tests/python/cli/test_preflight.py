"""Problems found before any computing: an ``--out`` that cannot be written (a regular file, a
file in the way higher up, a read-only mount) and a ``--scheduler`` that is not a Dask scheduler
(nothing listening, a web server, a port that accepts and stays silent) each give one line
within seconds, and nothing is run."""
from __future__ import annotations

import http.server
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from swarmnav.atomic import OutputError, check_writable_dir

REPO = Path(__file__).resolve().parents[3]


def _cli(*args, timeout=60):
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "swarmnav", *map(str, args)], capture_output=True, text=True,
                       timeout=timeout)
    return p, time.monotonic() - t0


def test_an_out_that_is_a_file_is_refused_before_the_run(tmp_path):
    target = tmp_path / "taken"
    target.write_text("not a folder")
    p, took = _cli("run", REPO / "scenarios" / "open-field.yaml", "--out", target, "--set", "world.duration=600")
    assert p.returncode == 1 and "taken" in p.stderr and "not a folder" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    assert target.read_text() == "not a folder"


def test_a_file_higher_up_the_out_path_is_refused(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(OutputError) as info:
        check_writable_dir(tmp_path / "f" / "deeper" / "run")
    assert "is a file" in str(info.value)


def test_a_folder_where_nothing_can_be_created_is_refused(tmp_path, monkeypatch):
    # root ignores permission bits, so the folder refuses through the probe itself
    import tempfile

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(OutputError) as info:
        check_writable_dir(tmp_path / "new" / "run")
    assert "Permission denied" in str(info.value)
    assert not (tmp_path / "new").exists()  # the check creates nothing


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(OutputError):
            check_writable_dir(ro / "run")
    finally:
        ro.chmod(0o700)


def test_a_writable_place_passes_and_is_left_as_it_was(tmp_path):
    check_writable_dir(tmp_path / "a" / "b")
    check_writable_dir(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_sweep_out_that_is_a_file_is_refused_before_any_run(tmp_path):
    (tmp_path / "open-field.yaml").write_text((REPO / "scenarios" / "open-field.yaml").read_text())
    (tmp_path / "s.yaml").write_text("scenarios: [open-field.yaml]\nseeds: 2\n")
    (tmp_path / "out").write_text("x")
    p, _ = _cli("sweep", tmp_path / "s.yaml", "--out", tmp_path / "out", "--workers", "0")
    assert p.returncode == 1 and "not a folder" in p.stderr and "Traceback" not in p.stderr


# --- --scheduler ------------------------------------------------------------------------------

pytest.importorskip("distributed")


def _spec(tmp_path) -> Path:
    (tmp_path / "open-field.yaml").write_text((REPO / "scenarios" / "open-field.yaml").read_text())
    (tmp_path / "s.yaml").write_text("scenarios: [open-field.yaml]\nseeds: 1\n")
    return tmp_path / "s.yaml"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def web_server():
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    srv = http.server.HTTPServer(("127.0.0.1", 0), Quiet)
    t = threading.Thread(target=srv.serve_forever, daemon=True)
    t.start()
    yield srv.server_address[1]
    srv.shutdown()
    srv.server_close()
    t.join(5)


@pytest.fixture
def silent_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    yield s.getsockname()[1]
    s.close()


def _assert_fast_one_line(tmp_path, address, fragment):
    p, took = _cli("sweep", _spec(tmp_path), "--out", tmp_path / "out", "--scheduler", address, timeout=60)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], p.stderr
    assert took < 20, f"took {took:.1f} s"
    assert not (tmp_path / "out").exists()


def test_scheduler_nobody_listens(tmp_path):
    _assert_fast_one_line(tmp_path, f"tcp://127.0.0.1:{_free_port()}", "cannot reach")


def test_scheduler_http_address(tmp_path, web_server):
    _assert_fast_one_line(tmp_path, f"http://127.0.0.1:{web_server}", "web address")


def test_scheduler_a_web_server_behind_tcp(tmp_path, web_server):
    _assert_fast_one_line(tmp_path, f"tcp://127.0.0.1:{web_server}", "127.0.0.1")


def test_scheduler_a_silent_port(tmp_path, silent_port):
    _assert_fast_one_line(tmp_path, f"tcp://127.0.0.1:{silent_port}", "127.0.0.1")


@pytest.mark.parametrize("address,fragment", [("127.0.0.1:8786", "tcp://HOST:PORT"),
                                              ("tcp://127.0.0.1", "needs a port"),
                                              ("gopher://x:1", "unknown protocol")])
def test_scheduler_malformed_addresses(tmp_path, address, fragment):
    _assert_fast_one_line(tmp_path, address, fragment)
