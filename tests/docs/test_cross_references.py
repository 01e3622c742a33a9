"""Cross-references in the docs and docstrings are links, and every link has a target.

A plain-text reference ("model.md section 6", "see docs/dem.md", "section 11") cannot be
followed on the repository nor on the site. The topic texts ``docs/*.md`` and the README
link as Markdown (``[docs/io.md](io.md#exit-codes)``), which works on the repository and,
through ``docs/_ext/wg_links.py``, on the site; docstrings use ``:doc:``. These tests read
the files (no Sphinx build).
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
SRC = ROOT / "src" / "wetgranular"
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.append(str(Path(__file__).resolve().parents[1]))  # for _source_trees (no shadowing)
from _source_trees import tree as parsed  # noqa: E402 - each file parsed once per process

MARKDOWN = sorted(DOCS.glob("*.md")) + sorted((DOCS / "guide").glob("*.md")) + [ROOT / "README.md"]
#: "model.md section 6", "docs/experiment.md, section 11", "model.md sections 4 and 7"
FILE_SECTION = re.compile(r"\b[\w-]+\.md,? sections? \d", re.I)
#: a numbered section of the same text: "(section 11)", "see section 6"
SECTION = re.compile(r"\bsections? \d+[a-z]?\b", re.I)
#: a topic text named as a path: "see docs/dem.md", "(docs/io.md)"
DOC_PATH = re.compile(r"\bdocs/[\w-]+\.md\b")
LINK = re.compile(r"\[(?P<text>[^\]]*)\]\((?P<target>[^)\s]+)\)")


def _prose(text: str) -> str:
    """Markdown without fenced code, inline code and link targets (what a reader sees)."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    text = re.sub(r"`[^`\n]*`", "", text)
    return LINK.sub(lambda m: "[" + m.group("text") + "]", text)


def _plain_references(text: str) -> list[str]:
    prose = _prose(text)
    unlinked = LINK.sub("", re.sub(r"\[[^\]]*\]", "", prose))
    found = FILE_SECTION.findall(unlinked) + SECTION.findall(unlinked)
    return found + DOC_PATH.findall(unlinked)


def test_the_detector_finds_plain_references():
    """The patterns this file forbids are found in prose and ignored in links and code."""
    assert _plain_references("the estimates of model.md section 5 hold") != []
    assert _plain_references("see docs/dem.md for the set-up") != []
    assert _plain_references("fitted to the onsets (section 11)") != []
    assert _plain_references("[docs/io.md section 2](io.md#exit-codes) and `docs/io.md`") == []
    assert _plain_references("```\nmodel.md section 5\n```\n") == []


@pytest.mark.parametrize("path", MARKDOWN, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_plain_text_cross_reference_in_markdown(path):
    if path.name == "mutation-report.md":  # a generated report, quoted as it was written
        pytest.skip("generated report")
    assert _plain_references(path.read_text(encoding="utf-8")) == []


def _docstrings():
    for path in sorted(SRC.rglob("*.py")):
        if "cli" in path.relative_to(SRC).parts:  # --help text for the terminal, not the site
            continue
        tree = parsed(path)
        nodes = [tree] + [
            n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.ClassDef)
        ]
        for node in nodes:
            doc = ast.get_docstring(node, clean=False)
            if doc:
                yield f"{path.relative_to(SRC)}:{getattr(node, 'name', '<module>')}", doc


def test_no_plain_text_cross_reference_in_docstrings():
    bad = []
    for where, doc in _docstrings():
        text = re.sub(r"``[^`]*``", "", doc)
        hits = FILE_SECTION.findall(text) + DOC_PATH.findall(text)
        if hits:
            bad.append(f"{where}: {hits}")
    assert bad == []


def test_doc_roles_in_docstrings_name_existing_pages():
    for where, doc in _docstrings():
        for page in re.findall(r":doc:`(?:[^`<]*<)?(/[^`>]+)>?`", doc):
            assert (DOCS / (page.lstrip("/") + ".md")).exists(), f"{where}: {page}"


def _slugs(path: Path) -> set[str]:
    from myst_parser.slugs import github_slugify

    text = re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"), flags=re.S | re.M)
    return {github_slugify(m.group(1)) for m in re.finditer(r"^#{1,6} (.+)$", text, re.M)}


@pytest.mark.parametrize("path", MARKDOWN, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_have_targets(path):
    pytest.importorskip("myst_parser")
    text = re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"), flags=re.S | re.M)
    for m in LINK.finditer(text):
        target = m.group("target")
        if re.match(r"[a-z]+:", target):  # https:, mailto:
            continue
        file, _, anchor = target.partition("#")
        dest = (path.parent / file) if file else path
        assert dest.exists(), f"{path.name}: link to {target}: no such file"
        if anchor and dest.suffix == ".md":
            assert anchor in _slugs(dest), f"{path.name}: link to {target}: no such heading"


def test_every_topic_text_a_link_names_is_a_guide_page():
    """The site rewrites a link to a topic text to the guide page that includes it."""
    wg_links = pytest.importorskip("wg_links")
    for path in MARKDOWN:
        text = re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"), flags=re.S | re.M)
        for m in LINK.finditer(text):
            file = m.group("target").partition("#")[0]
            if path.parent == DOCS and file.endswith(".md") and "/" not in file:
                if path.name in ("testing.md", "mutation-report.md"):
                    continue  # developer texts, not on the site
                assert file in wg_links.GUIDE, f"{path.name} links {file}: not on the site"
    for name, page in wg_links.GUIDE.items():
        guide = (DOCS / "guide" / f"{page}.md").read_text(encoding="utf-8")
        assert f"{{include}} ../{name}" in guide, f"guide/{page}.md does not include {name}"


def test_links_into_the_second_half_of_diagram_md_go_to_the_regions_page():
    wg_links = pytest.importorskip("wg_links")
    pytest.importorskip("myst_parser")
    out = wg_links.rewrite(
        "[a](diagram.md#the-study-side-by-side-wetgranular-reproduce) [b](diagram.md#sweeps) "
        "[c](io.md#exit-codes) [d](testing.md)",
        DOCS,
    )
    assert out == (
        "[a](regions.md#the-study-side-by-side-wetgranular-reproduce) [b](diagrams.md#sweeps) "
        "[c](io.md#exit-codes) [d](testing.md)"
    )
