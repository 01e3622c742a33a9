"""Explorer latency: parameter change -> coarse and full diagram, click -> orbit panels.

Measured in one run, against the library calls and CLI commands that give the same result,
on two requested grids: the CLI's default 201 x 601 (coarse pass 101 x 301) and 201 x 301
(coarse pass 101 x 151, the grid of the browser test and of issue 27's "full 201 x 301"):

* **redraw, page driven from Python** (no browser): a new mass typed into the page's field
  until the coarse diagram is drawn, and until the requested grid is drawn; wall and CPU
  seconds (``time.process_time``: all threads of this process, so the sweep's too).
* **its parts**: *compute*, ``wg.diagram`` on the coarse and on the full grid (wall, CPU);
  *draw*, the page's redraw of a published diagram (image and hover columns, overlays,
  legend); *serialise*, Bokeh's PATCH-DOC message of that redraw (what the server sends:
  JSON plus binary buffers) with its size.
* **redraw in headless Chromium** (when installed): the served page, the mass typed; the
  time is taken in the page (``Date.now()`` when the image source's data changes), so the
  polling of the test driver is not counted; the server's CPU seconds over the same time
  (psutil), and the canvas repaint measured in the page.
* **click**: ``Explorer.tap`` until the point table, the trajectory and the bifurcation strip
  are set; references ``wg.periodicity`` + ``wg.trajectory`` of the cell and
  ``wetgranular trajectory --out`` (a new process).
* **click over many calls** (``--clicks N``, default 1000): the same tap N times in one
  process over a few cells, the page in a Bokeh document whose change messages are built
  after every tap as the server builds them; the median of the first and of the last 100
  (wall and CPU) and their ratio: the click path must not slow down (issue 27).

Targets (issue 27, quiet machine): coarse redraw <= 1 s, full 201 x 301 redraw <= 5 s; click
<= 0.3 s (issue 15).  On a shared machine quote the CPU seconds and the ratios.
Run: ``python benchmarks/bench_explore.py [--repeat 5] [--no-browser] [--clicks 1000]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _util import median_time  # noqa: E402

import wetgranular as wg  # noqa: E402
from wetgranular.base.units import parse_range  # noqa: E402
from wetgranular.explore import make_session  # noqa: E402
from wetgranular.explore.app import Explorer  # noqa: E402
from wetgranular.explore.session import Shown, coarse_axes  # noqa: E402

GRIDS = [("20:120:0.5", "0:30:0.05"), ("20:120:0.5", "0:30:0.1")]
CELLS = [(60.0, 20.0), (40.0, 12.0), (90.0, 25.0), (30.0, 8.0), (75.0, 16.0)]
CLI = [sys.executable, "-m", "wetgranular"]
med = statistics.median


def wait(cond, timeout=600.0, poll=0.002):
    t0 = time.perf_counter()
    while not cond():
        if time.perf_counter() - t0 > timeout:
            raise TimeoutError
        time.sleep(poll)
    return time.perf_counter()


def timed(fn):
    """(result, wall s, CPU s of the process) of ``fn()``."""
    w, c = time.perf_counter(), time.process_time()
    r = fn()
    return r, time.perf_counter() - w, time.process_time() - c


def page_latency(page: Explorer, masses: list[str]) -> dict[str, list[float]]:
    """Wall and CPU seconds from a mass typed into the field to the coarse / full drawing."""
    s = page.session
    out: dict[str, list[float]] = {"coarse": [], "full": [], "coarse_cpu": [], "full_cpu": []}
    for m in masses:
        c0, t0 = time.process_time(), time.perf_counter()
        page.inputs["mass"].value = m
        mass = wg.preset("A", mass=m).mass

        def drawn(full_only, mass=mass):
            page.poll()
            sh = s.shown
            return (
                sh is not None
                and abs(sh.params.mass - mass) < 1e-12
                and not (full_only and sh.coarse)
                and page._shown_id == id(sh)
            )

        out["coarse"].append(wait(lambda: drawn(False)) - t0)  # the first new diagram drawn
        out["coarse_cpu"].append(time.process_time() - c0)
        out["full"].append(wait(lambda: drawn(True)) - t0)
        out["full_cpu"].append(time.process_time() - c0)
    return out


class Served:
    """The page's layout in a Bokeh document whose change events are sent as the server does.

    :meth:`flush` turns the events since the last call into the PATCH-DOC message the server
    would send (JSON and binary buffers) and drops them; returns (seconds, bytes).
    """

    def __init__(self, page: Explorer) -> None:
        from bokeh.document import Document
        from bokeh.protocol import Protocol

        self.doc = Document()
        self.doc.add_root(page.layout.get_root(self.doc))
        self.events: list = []
        self.doc.on_change(self.events.append)
        self.proto = Protocol()

    def flush(self) -> tuple[float, int]:
        if not self.events:
            return 0.0, 0
        msg, t, _ = timed(lambda: self.proto.create("PATCH-DOC", list(self.events)))
        self.events.clear()
        return t, len(msg.content_json) + sum(len(b.to_bytes()) for b in msg.buffers)


def draw_cost(page: Explorer, served: Served, datasets, params, repeat: int):
    """Median (draw s, serialise s, message bytes) of redrawing published diagrams."""
    served.flush()
    draws, sers, sizes = [], [], []
    for i in range(repeat):
        shown = Shown(datasets[i % len(datasets)], params, False, 0.0, 10_000 + i)
        _, t, _ = timed(lambda sh=shown: page._draw_diagram(sh))
        ts, size = served.flush()
        draws.append(t)
        sers.append(ts)
        sizes.append(size)
    return med(draws), med(sers), int(med(sizes))


def click_latency(page: Explorer, cells) -> list[float]:
    out = []
    for f, g in cells:
        t0 = time.perf_counter()
        page.tap(f, g)
        out.append(time.perf_counter() - t0)
    return out


def many_clicks(page: Explorer, served: Served, n: int) -> tuple[list[float], list[float]]:
    """Wall and CPU seconds of each of ``n`` taps (cells of CELLS in turn), message included."""
    walls, cpus = [], []
    served.flush()
    for i in range(n):
        f, g = CELLS[i % len(CELLS)]
        w, c = time.perf_counter(), time.process_time()
        page.tap(f, g)
        served.flush()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return walls, cpus


def cli_seconds(args: list[str], repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(CLI + args, check=True, capture_output=True)
        ts.append(time.perf_counter() - t0)
    return med(ts)


# in the page: the time of every change of the diagram image's data, and of every repaint
_LISTEN = """
window.wgT = []; window.wgR = [];
const m = Bokeh.documents[0].get_model_by_name('diagram_image');
m.connect(m.change, () => window.wgT.push([Date.now(), m.data.image[0].length]));
const v = viewOf('diagram'); const paint = v.paint.bind(v);
v.paint = function (...a) {
  const t0 = performance.now(); const r = paint(...a);
  window.wgR.push(performance.now() - t0); return r;
};
"""


def browser_latency(f_text: str, g_text: str, repeat: int, cells) -> dict | None:
    """Medians measured in headless Chromium on a served page, or None without a browser."""
    sys.path.insert(0, str(Path(__file__).parents[1] / "tests" / "explore"))
    try:
        import browser as B  # the browser tests' helpers
        import psutil
    except ImportError:
        return None
    if B.find_browser() is None:
        return None
    import socket

    with socket.socket() as sk:
        sk.bind(("127.0.0.1", 0))
        port = sk.getsockname()[1]
    cmd = CLI + ["explore", "--port", str(port), "--no-browser", "--f", f_text, "--gamma", g_text]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    server = psutil.Process(proc.pid)
    fa = parse_range("f", f_text, "Hz")
    ga = parse_range("gamma", g_text)
    fc, gc = coarse_axes(fa, ga)
    full_n, coarse_n = fa.size * ga.size, fc.size * gc.size
    d = None

    def cpu():
        t = server.cpu_times()
        return t.user + t.system

    try:
        wait(lambda: _reachable(port), timeout=120, poll=0.3)
        d = B.start_driver(B.fresh_profile())
        d.get(f"http://127.0.0.1:{port}/")

        def size():
            try:
                return B.image_checksum(d)
            except Exception:  # noqa: BLE001 - page still loading
                return (0, 0)

        wait(lambda: size()[0] == full_n and _idle(B, d), timeout=600, poll=0.2)
        time.sleep(0.5)
        B.js(d, _LISTEN)
        res: dict[str, list[float]] = {k: [] for k in ("coarse", "full", "cpu", "click")}
        for i in range(repeat):
            inp = B.field_input(d, "mass")
            inp.clear()
            time.sleep(0.3)
            n0 = len(B.js(d, "return window.wgT;"))
            c0, t0 = cpu(), time.time()
            inp.send_keys(f"{95 + 3 * i} g\n")
            wait(lambda n0=n0: any(x[1] == full_n for x in B.js(d, "return window.wgT;")[n0:]),
                 poll=0.05)  # fmt: skip
            res["cpu"].append(cpu() - c0)
            new = B.js(d, "return window.wgT;")[n0:]
            first = new[0][0] / 1e3
            res["coarse"].append(first - t0)
            res["full"].append(next(t for t, n in new if n == full_n) / 1e3 - t0)
            if coarse_n == full_n or new[0][1] != coarse_n:
                res["coarse"][-1] = float("nan")
            wait(lambda: _idle(B, d), poll=0.05)
        for f, g in cells[:repeat]:
            x, y = B.cell_position(d, f, g)
            want = f"f = {f:.0f}"  # the cell under the pointer (within a pixel)
            t0 = time.perf_counter()
            B.click_at(d, x, y)
            res["click"].append(
                wait(
                    lambda w=want: (
                        B.model_value(d, "trajectory", "m.title.text") or ""
                    ).startswith(w),
                    poll=0.01,
                )
                - t0
            )
        out = {k: med(v) for k, v in res.items()}
        out["paint_ms"] = med(B.js(d, "return window.wgR;") or [float("nan")])
        return out
    finally:
        if d is not None:
            d.quit()
        proc.terminate()
        proc.wait(timeout=30)


def _reachable(port) -> bool:
    import socket

    try:
        socket.create_connection(("127.0.0.1", port), timeout=5).close()
        return True
    except OSError:
        return False


def _idle(B, d) -> bool:
    return bool(
        B.js(
            d,
            "const e = deepAll(document, '.wg-status-text', [])[0];"
            "return e && e.getAttribute('data-state') === 'idle';",
        )
    )


def redraw_section(f_text: str, g_text: str, r: int, m0: int, browser: bool) -> Explorer:
    session = make_session(preset="A", f=f_text, gamma=g_text)
    page = Explorer(session)
    assert session.wait(timeout=600)  # also warms the compiled kernels
    fa, ga = session.f, session.gamma
    fc, gc = coarse_axes(fa, ga)
    print(f"\ngrid {f_text} Hz x {g_text}: {fa.size} x {ga.size} = {fa.size * ga.size} cells, "
          f"coarse pass {fc.size} x {gc.size} = {fc.size * gc.size} cells")  # fmt: skip
    masses = [f"{m0 + 2 * i} g" for i in range(r)]
    lat = page_latency(page, masses)
    p = wg.preset("A", mass=masses[-1])
    lib_c = [timed(lambda: wg.diagram(p, fc, gc, progress=False)) for _ in range(r)]
    lib_f = [timed(lambda: wg.diagram(p, fa, ga, progress=False)) for _ in range(max(1, r // 2))]
    ds_c, ds_f = lib_c[0][0], lib_f[0][0]
    served = Served(page)
    dc = draw_cost(page, served, [ds_c, session.shown.ds], p, r)
    df = draw_cost(page, served, [ds_f, session.shown.ds], p, r)
    page.served = served
    cw, cc = med(x[1] for x in lib_c), med(x[2] for x in lib_c)
    fw, fcpu = med(x[1] for x in lib_f), med(x[2] for x in lib_f)
    print(f"parameter change -> diagram drawn (median of {r}; wall s, CPU s of the process)")
    print(f"  page, coarse drawn            {med(lat['coarse']):7.3f} s  CPU "
          f"{med(lat['coarse_cpu']):6.3f} s   (target <= 1 s)")  # fmt: skip
    print(f"  page, full drawn              {med(lat['full']):7.3f} s  CPU "
          f"{med(lat['full_cpu']):6.3f} s   (target <= 5 s for 201 x 301)")  # fmt: skip
    print(f"  compute: wg.diagram coarse    {cw:7.3f} s  CPU {cc:6.3f} s   "
          f"page/library {med(lat['coarse']) / cw:5.2f}")  # fmt: skip
    print(f"  compute: wg.diagram full      {fw:7.3f} s  CPU {fcpu:6.3f} s   "
          f"page-full/(coarse+full) {med(lat['full']) / (cw + fw):5.2f}")  # fmt: skip
    print(f"  draw + serialise, coarse      {dc[0] * 1e3:6.1f} + {dc[1] * 1e3:5.1f} ms, "
          f"message {dc[2] / 1e6:5.2f} MB")  # fmt: skip
    print(f"  draw + serialise, full        {df[0] * 1e3:6.1f} + {df[1] * 1e3:5.1f} ms, "
          f"message {df[2] / 1e6:5.2f} MB")  # fmt: skip
    if browser:
        b = browser_latency(f_text, g_text, min(r, len(CELLS)), CELLS)
        if b is None:
            print("  in the browser: skipped (no headless Chromium: apt-get install chromium "
                  "chromium-driver)")  # fmt: skip
        else:
            print("  in headless Chromium (served page; times taken in the page; medians)")
            print(f"    mass typed -> coarse image     {b['coarse']:7.3f} s")
            print(f"    mass typed -> full image       {b['full']:7.3f} s  server CPU "
                  f"{b['cpu']:6.3f} s")  # fmt: skip
            print(f"    canvas repaint                 {b['paint_ms']:7.1f} ms")
            print(f"    click -> trajectory title      {b['click']:7.3f} s")
    return page


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-browser", action="store_true")
    ap.add_argument("--clicks", type=int, default=1000, help="taps of the many-clicks loop")
    a = ap.parse_args()
    r = a.repeat
    la = os.getloadavg()[0]
    print(f"bench_explore: preset A (willett); {os.cpu_count()} cores, load average {la:.1f}")
    pages = [
        redraw_section(fx, gx, r, 100 + 20 * i, not a.no_browser)
        for i, (fx, gx) in enumerate(GRIDS)
    ]
    page = pages[0]
    session = page.session

    cells = (CELLS * (1 + r // len(CELLS)))[: max(r, len(CELLS))]
    page.tap(*cells[0])  # warm the trajectory path
    clicks = click_latency(page, cells)
    pm = session.shown.params

    def lib_click(f, g):
        res = wg.periodicity(pm, f, g)
        k = res.attractor_period or res.stick_period or 3
        wg.trajectory(pm, f, g, float(min(24, max(6, 2 * k))))

    lib_clicks = [median_time(lambda c=c: lib_click(*c), 1) for c in cells]
    with tempfile.TemporaryDirectory() as tmp:
        f, g = cells[0]
        cli_traj = cli_seconds(
            ["trajectory", "--mass", "108 g", "--f", f"{f:g}", "--gamma", f"{g:g}",
             "--cycles", "8", "--out", str(Path(tmp) / "t.png")],
            max(1, r // 2),
        )  # fmt: skip
    parts = session.timings
    print(f"\nclick -> point table, trajectory and strip (median of {len(cells)} cells)")
    print(f"  page tap                      {med(clicks):7.3f} s   (target <= 0.3 s)")
    for k in ("click_point", "click_trajectory", "click_strip"):
        if k in parts:
            print(f"    of which {k[6:]:<12}       {parts[k]:7.3f} s   (last click)")
    print(f"  library periodicity + trajectory {med(lib_clicks):7.3f} s   "
          f"page/library {med(clicks) / med(lib_clicks):5.2f}")  # fmt: skip
    print(f"  CLI `wetgranular trajectory --out` {cli_traj:7.3f} s   "
          f"CLI/page {cli_traj / med(clicks):5.1f}x")  # fmt: skip
    if a.clicks >= 200:
        walls, cpus = many_clicks(page, page.served, a.clicks)
        w0, w1 = med(walls[:100]), med(walls[-100:])
        c0, c1 = med(cpus[:100]), med(cpus[-100:])
        print(f"{a.clicks} taps in one process (cells in turn; medians of 100)")
        print(f"  first 100: {w0 * 1e3:7.2f} ms wall, {c0 * 1e3:7.2f} ms CPU")
        print(f"  last 100:  {w1 * 1e3:7.2f} ms wall, {c1 * 1e3:7.2f} ms CPU   "
              f"last/first: wall {w1 / w0:5.2f}, CPU {c1 / c0:5.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
