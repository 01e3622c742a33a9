"""Sphinx extension: the topic texts' links between each other point at their guide pages.

The topic texts ``docs/*.md`` are read on the repository too, so they link to each other as
files (``[docs/io.md](io.md#exit-codes)``). On the site they are folded into the user guide
pages (``docs/guide/*.md``, ``{include}``), so when a guide page includes one, each such
link is rewritten to the guide page that holds the target (``io.md#exit-codes`` becomes
``io.md#exit-codes`` of ``guide/io``; a heading of the second half of ``diagram.md`` lives on
``guide/regions``). A link to a topic text that no guide page includes is left alone, and
Sphinx (``-W``) then fails on it.
"""

from __future__ import annotations

import re
from pathlib import Path

#: topic text -> guide page that includes it (``diagram.md`` is split, see ``_REGIONS``)
GUIDE = {
    "attractors.md": "attractors",
    "calibration.md": "calibration",
    "cluster.md": "cluster",
    "dem.md": "dem",
    "diagram.md": "diagrams",
    "drive.md": "drive",
    "experiment.md": "experiment",
    "explore.md": "explore",
    "io.md": "io",
    "lattice.md": "lattice",
    "model.md": "model",
    "patterns.md": "patterns",
}
#: the heading of ``diagram.md`` from which on its text is on ``guide/regions``
_REGIONS = "## Regions and boundaries"

LINK = re.compile(r"\]\((?P<file>[a-z-]+\.md)(?P<anchor>#[\w-]+)?\)")


def _regions_anchors(docs: Path) -> set[str]:
    from myst_parser.slugs import github_slugify

    text = (docs / "diagram.md").read_text(encoding="utf-8")
    tail = text[text.index(_REGIONS) :]
    return {github_slugify(m.group(1)) for m in re.finditer(r"^#{1,3} (.+)$", tail, re.M)}


def rewrite(text: str, docs: Path) -> str:
    """The topic text with its links to other topic texts pointing at guide pages."""
    regions = None

    def repl(m: re.Match) -> str:
        nonlocal regions
        name, anchor = m.group("file"), m.group("anchor") or ""
        page = GUIDE.get(name)
        if page is None:
            return m.group(0)
        if name == "diagram.md" and anchor:
            regions = _regions_anchors(docs) if regions is None else regions
            if anchor[1:] in regions:
                page = "regions"
        return f"]({page}.md{anchor})"

    return LINK.sub(repl, text)


def _include_read(app, relative_path, parent_docname, content) -> None:
    docs = Path(app.srcdir)
    path = (docs / relative_path).resolve()
    if path.parent == docs.resolve():  # a topic text (only the guide pages include them)
        content[0] = rewrite(content[0], docs)


def setup(app):
    """Register the rewrite of included topic texts."""
    app.connect("include-read", _include_read)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
