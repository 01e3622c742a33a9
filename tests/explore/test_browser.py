"""End-to-end: the explorer served by `wetgranular explore`, driven in headless Chromium.

Steps (a screenshot of each is saved under test-artefacts/explore/, paths printed at the end
of the run): the page loads and the diagram renders; the hover readout names a cell's
periodicity; clicking a known cell shows that cell's periodicity in the trajectory panel and
the bifurcation strip at its f beside it;
changing the mass changes the diagram; a bad mass shows the CLI's one-line message and
recomputes nothing.
"""

import io
import os
import re
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import wetgranular as wg

from . import browser as B
from .conftest import ARTEFACTS

# without Chromium these skip naming the Debian packages (tests/conftest.py)
pytestmark = [pytest.mark.slow, pytest.mark.needs_chromium]

F, GAMMA = "20:120:0.5", "0:30:0.1"  # 201 x 301 cells: a coarse pass first, then the grid
CELL = (60.0, 20.0)  # a class II cell of set A with a sticking period-4 orbit


@pytest.fixture(scope="module")
def _server_process(tmp_path_factory):
    """The `wetgranular explore` process, started (not yet listening)."""
    if B.find_browser() is None:  # the needs_chromium marker skips first; kept as a guard
        pytest.skip(B.INSTALL_HINT)
    with socket.socket() as sk:
        sk.bind(("127.0.0.1", 0))
        port = sk.getsockname()[1]
    log = tmp_path_factory.mktemp("server") / "server.log"
    cmd = [sys.executable, "-m", "wetgranular", "explore", "--port", str(port), "--no-browser"]
    cmd += ["--preset", "A", "--f", F, "--gamma", GAMMA]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    with open(log, "w") as fh:
        proc = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, env=env)
    try:
        yield proc, port, log
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def _chromium(_server_process):
    """Headless Chromium, started while the server process boots (both take seconds)."""
    d = B.start_driver(B.fresh_profile())
    try:
        yield d
    finally:
        # the server is stopped first so that its shutdown and Chromium's overlap (the
        # server's fixture then only waits for it)
        _server_process[0].terminate()
        d.quit()


@pytest.fixture(scope="module")
def server(_server_process, _chromium):
    """The explorer's address, once its server listens."""
    proc, port, log = _server_process
    t0 = time.monotonic()
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=5).close()
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() - t0 > 120:
                pytest.fail("explorer server did not start:\n" + log.read_text())
            time.sleep(0.05)
    return f"http://127.0.0.1:{port}/"


@pytest.fixture(scope="module")
def driver(_chromium, server):
    _chromium.get(server)
    return _chromium


def shot(driver, name: str) -> None:
    path = B.artefact_dir() / name
    driver.save_screenshot(str(path))
    ARTEFACTS.append(str(path))


def status(driver) -> str:
    return B.js(
        driver,
        "const e = deepAll(document, '.wg-status-text', [])[0];"
        "return e ? e.getAttribute('data-state') + '|' + e.textContent : '';",
    )


def wait_idle(driver, timeout=300):
    return B.wait_for(
        lambda: (s := status(driver)).startswith("idle|diagram ") and s, timeout, "the diagram"
    )


def test_01_diagram_renders(driver):
    text = wait_idle(driver)
    assert "diagram 201 x 301 cells shown" in text
    # the image data (a binary buffer) may reach the page just after the status line
    B.wait_for(lambda: B.image_checksum(driver)[0] == 201 * 301, 60, "the full image")
    # the canvas shows the periodicity colours: many distinct colours in the plot's pixels
    import imageio.v3 as iio

    host = B.js(driver, "return viewOf('diagram').el;")
    pixels = iio.imread(io.BytesIO(host.screenshot_as_png))[..., :3]
    colours = np.unique(pixels.reshape(-1, 3), axis=0)
    assert len(colours) > 12
    legend = B.page_text(driver)
    for label in ("1", "2", "3", "chaotic", "no detachment"):
        assert f" {label} " in legend
    shot(driver, "01_diagram.png")


def expected_period() -> int:
    r = wg.periodicity(wg.preset("A"), *CELL)
    return r.attractor_period


def test_02_hover_readout(driver):
    x, y = B.cell_position(driver, *CELL)
    B.hover_at(driver, x, y)
    k = expected_period()
    text = B.wait_for(
        lambda: (t := B.page_text(driver)) and "attractor period:" in t and t, 30, "the tooltip"
    )
    after = text.split("attractor period:")[1].split()
    assert after[0] == str(k)
    shot(driver, "02_hover.png")


def test_03_click_shows_the_cell_orbit(driver):
    x, y = B.cell_position(driver, *CELL)
    B.click_at(driver, x, y)
    title = B.wait_for(
        lambda: (t := B.model_value(driver, "trajectory", "m.title.text")) and "period" in t and t,
        60,
        "the trajectory panel",
    )
    # the clicked cell: the one under the pointer (a pixel is about half a cell here)
    m = re.match(r"f = ([\d.]+) Hz, Γ = ([\d.]+): (\w+), period (\d+), class (I+)$", title)
    assert m, title
    f, g = float(m[1]), float(m[2])
    assert abs(f - CELL[0]) <= 0.5
    assert abs(g - CELL[1]) <= 0.1
    r = wg.periodicity(wg.preset("A"), f, g)
    assert (m[3], int(m[4]), m[5]) == (r.state, r.attractor_period, r.orbit_class)
    text = " ".join(B.page_text(driver).split()) + " "
    assert f"attractor period {r.attractor_period} " in text
    n = B.model_value(driver, "traj_lines", "m.data.t.length")
    assert n > 1000  # the layer, bottom and lid over several cycles
    # the bifurcation strip beside the orbit: impacts against Gamma at the clicked f, drawn
    from wetgranular.base.units import parse_range
    from wetgranular.explore.session import STRIP_IMPACTS, strip_axis

    ga = parse_range("gamma", GAMMA)
    axis = strip_axis(ga, int(np.abs(ga - g).argmin()))
    strip = wg.bifurcation(wg.preset("A"), f, axis, impacts=STRIP_IMPACTS, locate=False)
    want = int(np.isfinite(strip.phase).sum())
    got = B.wait_for(lambda: B.model_value(driver, "strip_points", "m.data.gamma.length"), 30,
                     "the strip")  # fmt: skip
    assert got == want
    assert f"f = {f:.6g} Hz" in B.model_value(driver, "strip", "m.title.text")
    host = B.js(driver, "return viewOf('strip').el;")
    assert host.size["width"] > 200  # laid out beside the trajectory panel
    import imageio.v3 as iio

    pixels = iio.imread(io.BytesIO(host.screenshot_as_png))[..., :3]
    red = (pixels[..., 0] > 180) & (pixels[..., 1] < 90) & (pixels[..., 2] < 90)
    assert red.sum() > 50  # bottom impacts painted on the canvas
    shot(driver, "03_click.png")


def test_04_mass_changes_the_diagram(driver):
    before = B.image_checksum(driver)
    inp = B.field_input(driver, "mass")
    inp.clear()
    inp.send_keys("90 g\n")
    B.wait_for(lambda: B.image_checksum(driver) != before, 120, "a new diagram")
    text = wait_idle(driver)
    assert "diagram 201 x 301 cells shown" in text
    B.wait_for(lambda: B.image_checksum(driver)[0] == 201 * 301, 60, "the full image")
    # the full grid (the coarse pass has another size) of the new mass, not the old image
    assert B.image_checksum(driver) != before
    shot(driver, "04_mass_90g.png")


def test_05_bad_value_shows_the_cli_message(driver):
    before = B.image_checksum(driver)
    inp = B.field_input(driver, "mass")
    inp.clear()
    inp.send_keys("5 mm\n")
    msg = "error: mass='5 mm' is not allowed: a quantity convertible to kg"
    B.wait_for(lambda: msg in B.page_text(driver), 30, "the error message")
    time.sleep(0.5)  # a recompute, if one were wrongly started, would show as busy by now
    assert status(driver).startswith("idle|")
    assert B.image_checksum(driver) == before  # nothing recomputed
    shot(driver, "05_bad_mass.png")
