"""Explorer latency: parameter change -> coarse and full diagram, click -> trajectory panel.

Measured in one run against the equivalent library calls and CLI commands:

* **parameter change**: a new mass typed into the page's field (``Explorer`` driven from
  Python, no browser) until the coarse diagram (101 x 301 cells, every second cell of the
  requested grid) is drawn, and until the requested grid (the CLI's default 201 x 601) is
  drawn.  References: ``wg.diagram`` on the coarse and the full grid, and
  ``wetgranular diagram --mass M --f 20:120:0.5 --gamma 0:30:0.05 --quiet`` (a new process).
* **click**: ``Explorer.tap`` on a cell until the point table and the trajectory panel's data
  are set.  References: ``wg.periodicity`` + ``wg.trajectory`` of the same cell, and
  ``wetgranular trajectory --f F --gamma G --cycles C --out t.png`` (a new process).
* **in the browser** (when headless Chromium is installed): the same actions typed and
  clicked in the served page, until the page holds the new image / trajectory title.

Targets of issue 15: coarse diagram <= 1 s, click -> trajectory <= 0.3 s.
Run: ``python benchmarks/bench_explore.py [--repeat 5] [--no-browser]``.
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
from wetgranular.explore import make_session  # noqa: E402
from wetgranular.explore.app import Explorer  # noqa: E402
from wetgranular.explore.session import coarse_axes  # noqa: E402

F_TEXT, G_TEXT = "20:120:0.5", "0:30:0.05"
CELLS = [(60.0, 20.0), (40.0, 12.0), (90.0, 25.0), (30.0, 8.0), (75.0, 16.0)]
CLI = [sys.executable, "-m", "wetgranular"]


def wait(cond, timeout=600.0, poll=0.002):
    t0 = time.perf_counter()
    while not cond():
        if time.perf_counter() - t0 > timeout:
            raise TimeoutError
        time.sleep(poll)
    return time.perf_counter()


def page_latency(page: Explorer, masses: list[str]) -> tuple[list[float], list[float]]:
    """(coarse, full) seconds from a mass typed into the field to the diagram drawn."""
    s = page.session
    coarse, full = [], []
    for m in masses:
        t0 = time.perf_counter()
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

        coarse.append(wait(lambda: drawn(False)) - t0)  # the first new diagram drawn
        full.append(wait(lambda: drawn(True)) - t0)
    return coarse, full


def click_latency(page: Explorer, cells) -> list[float]:
    out = []
    for f, g in cells:
        t0 = time.perf_counter()
        page.tap(f, g)
        out.append(time.perf_counter() - t0)
    return out


def cli_seconds(args: list[str], repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(CLI + args, check=True, capture_output=True)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def browser_latency(repeat: int) -> dict[str, float] | None:
    """Medians measured in headless Chromium on a served page, or None without a browser."""
    sys.path.insert(0, str(Path(__file__).parents[1] / "tests" / "explore"))
    try:
        import browser as B  # the browser tests' helpers
    except ImportError:
        return None
    if B.find_browser() is None:
        return None
    import socket

    with socket.socket() as sk:
        sk.bind(("127.0.0.1", 0))
        port = sk.getsockname()[1]
    cmd = CLI + ["explore", "--port", str(port), "--no-browser", "--f", F_TEXT, "--gamma", G_TEXT]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}/"
    d = None
    try:
        wait(lambda: _reachable(port), timeout=120, poll=0.3)
        d = B.start_driver(B.fresh_profile())
        d.get(url)
        full_n = 201 * 601

        def size():
            try:
                return B.image_checksum(d)
            except Exception:  # noqa: BLE001 - page still loading
                return (0, 0)

        wait(lambda: size()[0] == full_n and _idle(B, d), timeout=600, poll=0.05)
        res: dict[str, list[float]] = {"coarse": [], "full": [], "click": []}
        for i in range(repeat):
            before = size()
            inp = B.field_input(d, "mass")
            inp.clear()
            t0 = time.perf_counter()
            inp.send_keys(f"{95 + 3 * i} g\n")
            res["coarse"].append(wait(lambda b=before: size() != b, poll=0.01) - t0)
            res["full"].append(wait(lambda: size()[0] == full_n and _idle(B, d), poll=0.01) - t0)
        for f, g in CELLS[:repeat]:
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
        return {k: statistics.median(v) for k, v in res.items()}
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-browser", action="store_true")
    a = ap.parse_args()
    r = a.repeat
    print(
        f"bench_explore: preset A (willett), grid {F_TEXT} Hz x {G_TEXT}; {os.cpu_count()} cores"
    )

    session = make_session(preset="A", f=F_TEXT, gamma=G_TEXT)
    page = Explorer(session)
    assert session.wait(timeout=600)  # also warms the compiled kernels
    fa, ga = session.f, session.gamma
    fc, gc = coarse_axes(fa, ga)
    print(f"requested grid {fa.size} x {ga.size} = {fa.size * ga.size} cells, "
          f"coarse pass {fc.size} x {gc.size} = {fc.size * gc.size} cells")  # fmt: skip

    masses = [f"{100 + 2 * i} g" for i in range(r)]
    coarse, full = page_latency(page, masses)
    p = wg.preset("A", mass=masses[-1])
    lib_coarse = median_time(lambda: wg.diagram(p, fc, gc, progress=False), r)
    lib_full = median_time(lambda: wg.diagram(p, fa, ga, progress=False), max(1, r // 2))
    cli_full = cli_seconds(
        ["diagram", "--mass", masses[-1], "--f", F_TEXT, "--gamma", G_TEXT, "--quiet"],
        max(1, r // 2),
    )

    cells = (CELLS * (1 + r // len(CELLS)))[: max(r, len(CELLS))]
    page.tap(*cells[0])  # warm the trajectory path
    clicks = click_latency(page, cells)
    pm = session.shown.params

    def lib_click(f, g):
        wg.periodicity(pm, f, g)
        res = wg.periodicity(pm, f, g)
        k = res.attractor_period or res.stick_period or 3
        wg.trajectory(pm, f, g, float(min(24, max(6, 2 * k))))

    lib_clicks = [median_time(lambda c=c: lib_click(*c), 1) for c in cells]
    with tempfile.TemporaryDirectory() as tmp:
        f, g = cells[0]
        cli_traj = cli_seconds(
            ["trajectory", "--mass", masses[-1], "--f", f"{f:g}", "--gamma", f"{g:g}",
             "--cycles", "8", "--out", str(Path(tmp) / "t.png")],
            max(1, r // 2),
        )  # fmt: skip

    med = statistics.median
    print()
    print(f"parameter change -> diagram (median of {r})")
    print(f"  page, coarse {fc.size}x{gc.size} drawn     {med(coarse):7.3f} s   (target <= 1 s)")
    print(f"  library wg.diagram, coarse grid      {lib_coarse:7.3f} s   "
          f"page/library {med(coarse) / lib_coarse:5.2f}")  # fmt: skip
    print(f"  page, full {fa.size}x{ga.size} drawn       {med(full):7.3f} s")
    print(f"  library wg.diagram, full grid        {lib_full:7.3f} s   "
          f"page/library {med(full) / lib_full:5.2f}")  # fmt: skip
    print(f"  CLI `wetgranular diagram` full grid  {cli_full:7.3f} s   "
          f"CLI/page-coarse {cli_full / med(coarse):5.1f}x, CLI/page-full "
          f"{cli_full / med(full):5.2f}")  # fmt: skip
    print(f"click -> trajectory panel (median of {len(cells)} cells)")
    print(f"  page tap                             {med(clicks):7.3f} s   (target <= 0.3 s)")
    print(f"  library periodicity + trajectory     {med(lib_clicks):7.3f} s   "
          f"page/library {med(clicks) / med(lib_clicks):5.2f}")  # fmt: skip
    print(f"  CLI `wetgranular trajectory --out`   {cli_traj:7.3f} s   "
          f"CLI/page {cli_traj / med(clicks):5.1f}x")  # fmt: skip
    if not a.no_browser:
        b = browser_latency(min(r, len(CELLS)))
        if b is None:
            print("in the browser: skipped (no headless Chromium: apt-get install chromium "
                  "chromium-driver)")  # fmt: skip
        else:
            print("in headless Chromium (served page, typed / clicked; medians)")
            print(f"  mass typed -> new (coarse) image     {b['coarse']:7.3f} s")
            print(f"  mass typed -> full image, idle       {b['full']:7.3f} s")
            print(f"  click -> trajectory title            {b['click']:7.3f} s")


if __name__ == "__main__":
    main()
