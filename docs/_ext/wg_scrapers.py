"""A sphinx-gallery image scraper for matplotlib figures made without pyplot.

The experiment figures (``wetgranular.experiment.plot_stability``, ``plot_compare``,
``figures.plot_maps``) build ``matplotlib.figure.Figure`` objects directly, so that the
library never touches pyplot's global state; the standard ``"matplotlib"`` scraper only sees
pyplot's figures. This scraper finds the other ones among the example's variables (a
``Figure``, or a dict returned by a plot function holding one under ``"fig"`` or as
``"ax".figure``) and saves each once, after the code block that made it.
"""

from __future__ import annotations

from typing import Any

_SEEN: dict[str, set[int]] = {}


def _candidates(value: Any) -> list[Any]:
    from matplotlib.figure import Figure

    if isinstance(value, Figure):
        return [value]
    if isinstance(value, dict):
        out = [value.get("fig"), getattr(value.get("ax"), "figure", None)]
        return [f for f in out if isinstance(f, Figure)]
    return []


def figure_objects(block, block_vars, gallery_conf, **kwargs):
    """Save the new pyplot-free figures of this block; return their reST."""
    from sphinx_gallery.scrapers import figure_rst

    seen = _SEEN.setdefault(str(block_vars["src_file"]), set())
    figures = []
    for value in list(block_vars["example_globals"].values()):
        for fig in _candidates(value):
            if id(fig) in seen:
                continue
            seen.add(id(fig))
            # pyplot's own figures have a manager; the "matplotlib" scraper saves those (and
            # closes them, which drops the manager: remembered here, so that a pyplot figure
            # still held in a variable is not shown a second time after a later block)
            if fig.canvas.manager is None:
                figures.append(fig)
    names = []
    paths = block_vars["image_path_iterator"]
    for fig in figures:
        path = next(paths)
        fig.savefig(path, dpi=100)
        names.append(path)
    return figure_rst(names, gallery_conf["src_dir"])
