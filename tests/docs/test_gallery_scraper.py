"""The gallery's scraper of pyplot-free figures shows each figure once (issue 25).

A pyplot figure still held in a variable loses its manager when the "matplotlib" scraper
closes it after its block; the scraper must not take it for a pyplot-free figure in a later
block and show it again.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _scraper(monkeypatch):
    fake = types.ModuleType("sphinx_gallery.scrapers")
    fake.figure_rst = lambda names, src_dir: list(names)
    monkeypatch.setitem(sys.modules, "sphinx_gallery", types.ModuleType("sphinx_gallery"))
    monkeypatch.setitem(sys.modules, "sphinx_gallery.scrapers", fake)
    monkeypatch.syspath_prepend(str(DOCS / "_ext"))
    import wg_scrapers

    wg_scrapers._SEEN.clear()
    return wg_scrapers.figure_objects


def _block(tmp_path, env, n):
    paths = iter(tmp_path / f"img_{n}_{i}.png" for i in range(10))
    return {"src_file": "example.py", "example_globals": env, "image_path_iterator": paths}


def test_each_figure_once(tmp_path, monkeypatch):
    scrape = _scraper(monkeypatch)
    conf = {"src_dir": str(tmp_path)}
    pyfig, _ = plt.subplots()
    bare = Figure()
    bare.add_subplot()
    env = {"art": {"fig": pyfig}, "fig": bare}
    first = scrape(None, _block(tmp_path, env, 1), conf)
    assert len(first) == 1  # the bare figure; pyplot's is the "matplotlib" scraper's
    plt.close("all")  # what the "matplotlib" scraper does after the block
    assert pyfig.canvas.manager is None
    again = scrape(None, _block(tmp_path, env, 2), conf)
    assert again == []  # neither is shown a second time


def test_no_gallery_block_ends_in_a_bare_set_title():
    """A block's last expression is printed: ``ax.set_title(...)`` would leak ``Text(...)``."""
    import ast
    import re

    for path in sorted((DOCS / "examples").rglob("plot_*.py")):
        for i, block in enumerate(re.split(r"(?m)^# %%.*$", path.read_text())):
            body = ast.parse(block).body
            if not body or not isinstance(body[-1], ast.Expr):
                continue
            call = body[-1].value
            func = getattr(call, "func", None)
            name = getattr(func, "attr", getattr(func, "id", ""))
            assert not name.startswith("set_"), f"{path.name}, block {i}: leaks a repr"
