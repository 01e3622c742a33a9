"""Every ``wetgranular ...`` command line in the docs uses today's grammar.

The old command names (``wetgranular strobe``, ``dem-compare``, ``dem --f ...``) and option
names (``--plot``, ``--out`` for a figure, ``--nf``) still run for one release, with a
deprecation line; the docs must not teach them. The command lines of the README, the topic
texts and guide pages (``docs/**/*.md``), the tutorial notebook and the gallery scripts are
checked against the command line's own tables: the typer app's commands, the hidden
commands that carry a deprecated name (``new_name``), each command's ``renamed`` options
and its hidden (deprecated) options, and :func:`wetgranular.cli._common.modern_argv`. No
command is run.
"""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

from wetgranular.cli._common import click_tree, modern_argv  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
START = re.compile(r"(?:\S*/)?wetgranular\s")


def _fenced(text: str) -> list[str]:
    """Command lines of the fenced blocks (``\\`` continuations joined, ``$`` prompts cut)."""
    out = []
    for block in re.findall(r"^```[^\n]*\n(.*?)^```", text, flags=re.S | re.M):
        lines = block.split("\n")
        i = 0
        while i < len(lines):
            line = lines[i]
            while line.rstrip().endswith("\\") and i + 1 < len(lines):
                i += 1
                line = line.rstrip()[:-1] + " " + lines[i].strip()
            line = re.sub(r"^\s*\$ ", "", line).strip()
            if START.match(line):
                out.append(line)
            i += 1
    return out


def _inline(text: str, quote: str = "`") -> list[str]:
    q = re.escape(quote)
    return [
        " ".join(m.split())
        for m in re.findall(rf"(?<!`){q}((?:\S*/)?wetgranular [^`]+?){q}(?!`)", text)
    ]


def command_lines() -> list[tuple[str, str]]:
    """(where, command line) for every ``wetgranular ...`` line in the docs."""
    found = []
    markdown = [ROOT / "README.md"] + sorted(DOCS.rglob("*.md"))
    for path in markdown:
        if {"_build", "auto_examples"} & set(path.parts):
            continue
        text = path.read_text(encoding="utf-8")
        prose = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
        where = str(path.relative_to(ROOT))
        found += [(where, c) for c in _fenced(text) + _inline(prose)]
    for path in sorted(DOCS.glob("tutorials/*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        for cell in nb["cells"]:
            if cell["cell_type"] == "markdown":
                text = "".join(cell["source"])
                found += [(str(path.relative_to(ROOT)), c) for c in _inline(text)]
    for path in sorted((DOCS / "examples").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        found += [(str(path.relative_to(ROOT)), c) for c in _inline(text, "``")]
    return found


def problems(line: str) -> list[str]:
    """What in one command line is deprecated or unknown to the app (empty: none)."""
    text = re.sub(r"\s+#.*$", "", line)  # a shell comment
    try:
        tokens = shlex.split(text)
    except ValueError:
        tokens = text.split()
    tokens = tokens[1:]
    node = click_tree()
    path: list[str] = []
    i = 0
    out = []
    while hasattr(node, "commands") and i < len(tokens):
        tok = tokens[i]
        if tok.startswith("-"):
            if tok not in ("--help", "-h", "--version") and node.default_command:
                out.append(
                    f"`{' '.join(path)}` is a group: `{' '.join(path)} {tok}` is deprecated"
                )
            return out
        if tok == "...":
            return out
        sub = node.commands.get(tok)
        if sub is None:
            return out + [
                f"no command {tok!r} in `wetgranular {' '.join(path)}`".replace("  ", " ")
            ]
        if getattr(sub, "new_name", None):
            out.append(f"`wetgranular {' '.join([*path, tok])}` is deprecated: {sub.new_name}")
        path.append(tok)
        node = sub
        i += 1
    if hasattr(node, "commands"):
        return out  # a group named in prose (`wetgranular experiment`)
    options = {o: p for p in node.params for o in (*p.opts, *p.secondary_opts)}
    renamed = getattr(node, "renamed", None) or {}
    for tok in tokens[i:]:
        for piece in re.split(r"[\[\]|(),]", tok):
            flag = piece.split("=")[0]
            if not re.fullmatch(r"--[a-z][\w-]*", flag):
                continue
            if flag in renamed:
                out.append(f"{flag} is deprecated: {renamed[flag]}")
            elif flag not in options:
                out.append(f"`wetgranular {' '.join(path)}` has no option {flag}")
            elif getattr(options[flag], "hidden", False):
                out.append(f"{flag} of `wetgranular {' '.join(path)}` is deprecated (hidden)")
    if not out and modern_argv(tokens) != tokens:  # the app's own translation agrees
        out.append(f"modern_argv rewrites it: {' '.join(modern_argv(tokens))}")
    return out


LINES = command_lines()


def test_the_docs_have_command_lines():
    assert len(LINES) >= 150, len(LINES)  # the extractor finds them (157 today)


@pytest.mark.parametrize(
    ("line", "expected"),
    [
        ("wetgranular strobe rec.tif --f 60", "is deprecated: wetgranular experiment strobe"),
        ("wetgranular dem-compare --auto 12 --out d", "is deprecated: wetgranular dem compare"),
        ("wetgranular dem --f 60 --gamma 17 --out d", "is a group"),
        ("wetgranular diagram --preset A --plot d.png", "--plot is deprecated: --figure"),
        ("wetgranular experiment mobility s.tif --out m.png", "--out is deprecated: --figure"),
        ("wetgranular design --period 2 --nf 20 --out d", "--nf of `wetgranular design`"),
        ("wetgranular point --f 60 [--no-such 1]", "has no option --no-such"),
        ("wetgranular no-such --f 60", "no command 'no-such'"),
    ],
)
def test_the_check_finds_old_names(line, expected):
    assert any(expected in p for p in problems(line)), problems(line)


def test_the_check_passes_the_grammar():
    assert problems("wetgranular experiment strobe rec.tif --f 60 --figure a.png") == []
    assert problems("wetgranular dem run --preset A --f 60 [--beads 2000] --out DIR") == []
    assert problems("wetgranular experiment") == []


def test_no_doc_command_line_uses_a_deprecated_or_unknown_name():
    bad = [f"{where}: {line}\n    {p}" for where, line in LINES if (p := problems(line))]
    assert bad == [], "\n".join(bad)
