"""Helpers of the browser tests: headless Chromium through Selenium, deep DOM queries."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1500,1150",
)
INSTALL_HINT = (
    "needs headless Chromium and its WebDriver: apt-get install -y chromium chromium-driver "
    "(Debian; .ci/run installs them) and pip install selenium"
)


def find_browser() -> tuple[str, str] | None:
    """Paths of chromium and chromedriver, or None."""
    for name in ("chromium", "chromium-browser"):
        browser = shutil.which(name)
        if browser:
            break
    driver = shutil.which("chromedriver")
    if browser and driver:
        return browser, driver
    return None


def start_driver(user_data: Path):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    browser, driver = find_browser()
    opts = webdriver.ChromeOptions()
    for a in CHROMIUM_FLAGS:
        opts.add_argument(a)
    opts.add_argument(f"--user-data-dir={user_data}")
    opts.binary_location = browser
    d = webdriver.Chrome(service=Service(driver), options=opts)
    d.set_page_load_timeout(120)
    d.set_script_timeout(60)
    return d


# JavaScript run in the page: find elements through the shadow roots of Bokeh/Panel views.
DEEP = """
function deepAll(root, sel, out) {
  if (root.querySelectorAll) for (const e of root.querySelectorAll(sel)) out.push(e);
  const all = root.querySelectorAll ? root.querySelectorAll('*') : [];
  for (const e of all) if (e.shadowRoot) deepAll(e.shadowRoot, sel, out);
  return out;
}
function deepText(root) {
  let t = '';
  const walk = (n) => {
    if (n.nodeType === 3) { t += n.textContent + ' '; return; }
    if (n.nodeName === 'STYLE' || n.nodeName === 'SCRIPT') return;
    if (n.shadowRoot) walk(n.shadowRoot);
    for (const c of n.childNodes || []) walk(c);
  };
  walk(root);
  return t;
}
function viewOf(name) {
  const m = Bokeh.documents[0].get_model_by_name(name);
  for (const v of Bokeh.index.all_views()) if (v.model === m) return v;
  return null;
}
"""


def js(driver, body: str, *args):
    return driver.execute_script(DEEP + body, *args)


def page_text(driver) -> str:
    return js(driver, "return deepText(document.body);")


def field_input(driver, name: str):
    """The <input> element of the parameter field ``name``."""
    return js(
        driver,
        "const hosts = deepAll(document, '.wg-field-' + arguments[0], []);"
        "for (const h of hosts) { const r = deepAll(h.shadowRoot || h, 'input', []);"
        " if (r.length) return r[0]; }"
        "return null;",
        name,
    )


def cell_position(driver, f: float, gamma: float) -> tuple[float, float]:
    """Page coordinates (CSS px) of the point (f, Gamma) of the diagram."""
    x, y = js(
        driver,
        "const v = viewOf('diagram'); const r = v.el.getBoundingClientRect();"
        "return [r.left + v.frame.x_scale.compute(arguments[0]),"
        " r.top + v.frame.y_scale.compute(arguments[1])];",
        f,
        gamma,
    )
    return x, y


def click_at(driver, x: float, y: float) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    ab = ActionBuilder(driver)
    ab.pointer_action.move_to_location(int(round(x)), int(round(y)))
    ab.pointer_action.click()
    ab.perform()
    ActionChains(driver).pause(0.1).perform()


def hover_at(driver, x: float, y: float) -> None:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    ab = ActionBuilder(driver)
    ab.pointer_action.move_to_location(int(round(x)) - 3, int(round(y)))
    ab.pointer_action.move_to_location(int(round(x)), int(round(y)))
    ab.perform()


def image_checksum(driver) -> list:
    """Shape and a checksum of the diagram image held by the page."""
    return js(
        driver,
        "const d = Bokeh.documents[0].get_model_by_name('diagram_image').data;"
        "const a = d.image[0]; let s = 0; const n = a.length;"
        "for (let i = 0; i < n; i++) s = (s * 31 + (a[i] >>> 0)) % 1000000007;"
        "return [n, s];",
    )


def model_value(driver, name: str, expr: str):
    return js(
        driver, "const m = Bokeh.documents[0].get_model_by_name(arguments[0]); return " + expr,
        name,
    )  # fmt: skip


def wait_for(cond, timeout: float, what: str, poll: float = 0.05):
    t0 = time.monotonic()
    last = None
    while time.monotonic() - t0 < timeout:
        try:
            last = cond()
        except Exception as exc:  # noqa: BLE001 - the page may still be loading
            last = exc
        if last and not isinstance(last, Exception):
            return last
        time.sleep(poll)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what} (last: {last!r})")


def artefact_dir() -> Path:
    """Folder of the screenshots (gitignored): $WETGRANULAR_ARTEFACTS or test-artefacts/."""
    default = Path(__file__).parents[2] / "test-artefacts"
    root = Path(os.environ.get("WETGRANULAR_ARTEFACTS", default))
    out = root / "explore"
    out.mkdir(parents=True, exist_ok=True)
    return out


def fresh_profile() -> Path:
    return Path(tempfile.mkdtemp(prefix="wg-chromium-"))


def readme_screenshot(out: str, port: int = 0) -> None:
    """Write the README's explorer screenshot: set A, observations loaded, a cell clicked.

    Run ``python tests/explore/browser.py docs/figures/explorer.png`` (needs Chromium).
    """
    import socket
    import subprocess
    import sys

    if not port:
        with socket.socket() as sk:
            sk.bind(("127.0.0.1", 0))
            port = sk.getsockname()[1]
    tmp = Path(tempfile.mkdtemp(prefix="wg-shot-"))
    obs = tmp / "observations.csv"
    wg = [sys.executable, "-m", "wetgranular"]
    subprocess.run(wg + ["experiment", "synth", "observations", "--out", str(obs)], check=True)
    cmd = wg + ["explore", "--port", str(port), "--no-browser", "--preset", "A"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    d = None
    try:
        url = f"http://127.0.0.1:{port}/"

        def up():
            try:
                socket.create_connection(("127.0.0.1", port), timeout=5).close()
                return True
            except OSError:
                return False

        wait_for(up, 120, "the server")
        d = start_driver(fresh_profile())
        d.get(url)
        wait_for(lambda: image_checksum(d)[0] == 201 * 601, 600, "the diagram")
        upload = js(d, "return deepAll(document, 'input[type=file]', [])[0];")
        upload.send_keys(str(obs))
        wait_for(lambda: model_value(d, "onsets", "m.data.f.length") > 0, 60, "the onsets")
        x, y = cell_position(d, 60.0, 20.0)
        click_at(d, x, y)
        wait_for(lambda: "period" in model_value(d, "trajectory", "m.title.text"), 60, "orbit")
        time.sleep(1.0)
        d.save_screenshot(out)
    finally:
        if d is not None:
            d.quit()
        proc.terminate()
        proc.wait(timeout=30)


if __name__ == "__main__":
    import sys

    readme_screenshot(sys.argv[1])
