"""Issue 10 class 9: a scheduler address that accepts but never speaks Dask, or speaks HTTP,
ends in one line within --connect-timeout instead of hanging or a traceback."""

import socket
import threading
from http.server import BaseHTTPRequestHandler, HTTPServer

import pytest

from wetgranular.cli import main


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


class _Silent:
    """Accepts connections and never sends a byte."""

    def __init__(self, banner: bytes = b""):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.banner = banner
        self.conns = []
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        self.sock.settimeout(0.1)
        while not self.stop.is_set():
            try:
                c, _ = self.sock.accept()
            except (TimeoutError, OSError):
                continue
            if self.banner:
                c.sendall(self.banner)
            self.conns.append(c)

    def close(self):
        self.stop.set()
        self.thread.join()
        for c in self.conns:
            c.close()
        self.sock.close()


class _Quiet(BaseHTTPRequestHandler):
    def do_GET(self):  # noqa: N802
        self.send_response(200)
        self.end_headers()

    def log_message(self, *args):
        pass


@pytest.fixture
def silent():
    s = _Silent()
    yield f"tcp://127.0.0.1:{s.port}"
    s.close()


@pytest.fixture
def http_banner():
    s = _Silent(banner=b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
    yield f"tcp://127.0.0.1:{s.port}"
    s.close()


@pytest.fixture
def http_server():
    srv = HTTPServer(("127.0.0.1", 0), _Quiet)
    t = threading.Thread(target=srv.serve_forever, daemon=True)
    t.start()
    yield f"tcp://127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()
    srv.server_close()


def _closed_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return f"tcp://127.0.0.1:{port}"


@pytest.mark.timeout(60)
@pytest.mark.parametrize(
    ("server", "needle"),
    [
        ("silent", "within 0.5 s"),
        ("http_server", "within 0.5 s"),
        ("http_banner", "not a Dask scheduler"),
        ("closed", "within 0.5 s"),
    ],
)
def test_bad_scheduler_is_one_line(request, tmp_path, capsys, server, needle):
    address = _closed_port() if server == "closed" else request.getfixturevalue(server)
    out = tmp_path / "d.nc"
    argv = ["diagram", "--f", "60", "--gamma", "5", "--out", out, "--quiet"]
    argv += ["--scheduler", address, "--connect-timeout", "0.5"]
    code, _, err = run(argv, capsys)
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("error: scheduler="), err
    assert needle in lines[0], err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "1e9"])
def test_connect_timeout_option_is_validated(capsys, value):
    argv = ["diagram", "--f", "60", "--gamma", "5", "--connect-timeout", value]
    code, _, err = run(argv, capsys)
    assert code == 2, err
    assert err.count("\n") == 1, err
    assert "connect_timeout=" in err, err
