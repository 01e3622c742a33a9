"""`wetgranular explore` bad input (one line, exit 2, before serving) and the server's safety."""

import socket

import pytest

from wetgranular.cli import main
from wetgranular.explore.server import check_host_port, is_loopback, origins


def run(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err.strip()
    return exc.value.code, err


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["explore", "--port", "70000"], "error: port=70000 is not allowed: an integer 0..65535"),
        (["explore", "missing.nc"], "error: file='missing.nc' is not allowed: it does not exist"),
        (["explore", "diag.csv"], "error: dataset='diag.csv' is not allowed: a diagram file"),
        (["explore", "--mass", "5 mm"], "error: mass='5 mm' is not allowed: a quantity"),
        (["explore", "--f", "20:10:1"], "error: f='20:10:1' is not allowed: stop must be >="),
        (["explore", "--host", "no such host.invalid"], "error: host='no such host.invalid' is"),
        (["explore", "--workers", "0"], "error: workers=0 is not allowed: an integer >= 1"),
        (["explore", "--basins", "0"], "error: basins='0' is not allowed: an integer >= 1"),
        (["explore", "--observables", "nope"], "error: observables='nope' is not allowed"),
        (["explore", "--observables", ""], "error: observables='' is not allowed"),
    ],
)
def test_bad_input_one_line_exit_2(capsys, argv, expected):
    code, err = run(capsys, argv)
    assert code == 2
    assert err.startswith(expected)
    assert "\n" not in err


def test_port_in_use(capsys):
    with socket.socket() as sk:
        sk.bind(("127.0.0.1", 0))
        sk.listen()
        port = sk.getsockname()[1]
        code, err = run(
            capsys, ["explore", "--port", str(port), "--no-browser", "--f", "40", "--gamma", "5"]
        )
    assert code == 2
    assert err.startswith(f"error: port={port} is not allowed")


def test_loopback_by_default_and_origins():
    assert is_loopback("127.0.0.1")
    assert is_loopback("localhost")
    assert is_loopback("::1")
    assert not is_loopback("0.0.0.0")
    assert not is_loopback("192.0.2.1")
    assert origins("127.0.0.1", 1234) == ["127.0.0.1:1234", "localhost:1234"]
    assert origins("192.0.2.1", 1234) == ["192.0.2.1:1234"]
    check_host_port("127.0.0.1", 0)
    from typer.testing import CliRunner

    from wetgranular.cli import app

    text = CliRunner().invoke(app, ["explore", "--help"]).output
    assert "[default: 127.0.0.1]" in text
