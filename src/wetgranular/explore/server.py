"""The local web server of ``wetgranular explore`` (a Bokeh server run by Panel).

Each browser tab gets its own :class:`~wetgranular.explore.session.Session` (its own
parameters, diagram and background sweep).  The server listens on 127.0.0.1 unless told
otherwise, accepts websocket connections only from the address it serves, and serves no
folder of the file system: the page's downloads are generated in memory.

Examples
--------
>>> from wetgranular.explore.server import is_loopback, origins
>>> is_loopback("127.0.0.1"), is_loopback("0.0.0.0")
(True, False)
>>> origins("127.0.0.1", 8765)
['127.0.0.1:8765', 'localhost:8765']
"""

from __future__ import annotations

import errno
import ipaddress
import logging
import os
import socket
from collections.abc import Callable
from typing import Any

from ..base.errors import InputError

log = logging.getLogger(__name__)

__all__ = ["serve", "is_loopback", "origins", "check_host_port"]


def is_loopback(host: str) -> bool:
    """Whether ``host`` is a loopback address or ``localhost``."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def origins(host: str, port: int) -> list[str]:
    """Websocket origins the server accepts: the address it serves (and its loopback names)."""
    if is_loopback(host):
        other = "127.0.0.1" if host == "localhost" else "localhost"
        return [f"{host}:{port}", f"{other}:{port}"]
    return [f"{host}:{port}"]


def check_host_port(host: str, port: int) -> None:
    """Validate ``host`` and ``port`` before starting (one-line InputError)."""
    if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
        raise InputError(f"port={port!r} is not allowed: an integer 0..65535 (0: any free port)")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError):
        raise InputError(f"host={host!r} is not allowed: not a known address") from None
    # an address of another machine, or a port in use: refused now, in one line (before the
    # warning about a public address and before the server starts)
    family, _type, _proto, _name, addr = infos[0]
    try:
        with socket.socket(family, socket.SOCK_STREAM) as sk:
            sk.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sk.bind(addr)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise InputError(
                f"port={port!r} is not allowed: it is in use on {host} (give another, or 0)"
            ) from None
        raise InputError(
            f"host={host!r} is not allowed: not an address of this machine "
            f"({os.strerror(exc.errno or 0) or exc})"
        ) from None


def serve(
    make_page: Callable[[], Any],
    *,
    host: str = "127.0.0.1",
    port: int = 8765,
    show: bool = True,
    title: str = "wetgranular explorer",
    ready: Callable[[str], None] | None = None,
) -> None:
    """Serve ``make_page()`` (called once per browser tab) until interrupted.

    Parameters
    ----------
    make_page : callable
        Returns the Panel object of a new page.
    host : str
        Address to listen on (default loopback only).
    port : int
        Port (0 picks a free one).
    show : bool
        Open the page in the default browser.
    title : str
        Browser tab title.
    ready : callable, optional
        ``ready(url)`` once the server listens (the CLI prints the address).
    """
    import panel as pn

    check_host_port(host, port)
    if not is_loopback(host):
        log.warning(
            "listening on %s: anyone who can reach this address can use the explorer", host
        )
    if port == 0:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sk:
            sk.bind((host if host != "localhost" else "127.0.0.1", 0))
            port = sk.getsockname()[1]
    try:
        server = pn.serve(
            {"/": make_page},
            port=port,
            address=host,
            websocket_origin=origins(host, port),
            show=False,
            start=False,
            title=title,
            verbose=False,
            admin=False,
        )
    except OSError as exc:
        raise InputError(f"port={port!r} is not allowed: {exc.strerror or exc}") from None
    url = f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{port}/"
    server.start()
    if ready is not None:
        ready(url)
    if show:
        import webbrowser

        server.io_loop.add_callback(lambda: webbrowser.open(url))
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        log.info("explorer stopped")
    finally:
        server.stop()
