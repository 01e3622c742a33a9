"""The package's import graph: no cycle, no import back up a layer, few floors (issue 24).

Nodes are the modules and packages of ``src/wetgranular`` (a package is its ``__init__``);
an edge is any import of one by another, at module level or inside a function (an import
inside a function still ties the two files together).  The layers are declared once, in
:data:`LAYERS`, lowest first; a module may import only from its own layer or below.
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

import pytest

sys.path.append(str(Path(__file__).resolve().parent))  # for _source_trees (no shadowing)
from _source_trees import tree as parsed  # noqa: E402 - one parse of each file per process

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = "wetgranular"

#: The layers, lowest first: every module's dotted name (without ``wetgranular.``) matches
#: exactly one entry (a package name covers its modules).  An import may go sideways (same
#: layer, but see the cycle test) or down, never up.
LAYERS: list[tuple[str, ...]] = [
    ("base",),  # errors, units, io, limits, numba_cache, version
    ("core",),  # numba kernels: floats and arrays only
    ("model",),  # params, presets, record, point, attractors, theory, formulae, reference
    ("sweep",),  # diagram, blocks, store, distributed, orbits, phase, regions
    ("calibration", "dem", "plotting"),  # plotting draws results, imports no analysis
    ("experiment",),  # lab analyses: observations, images, cameras, accelerometer
    ("patterns",),  # the k:1 CGLE, read by the experiment's tools
    ("lattice",),  # coupled columns, analysed with the patterns' tools
    ("explore", "apps"),  # the browser explorer; design and reproduce
    ("cli", "__main__", ""),  # "" is the root package's face
]
#: At most this many layers (issue 24).
MAX_LAYERS = 11


def module_name(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in (SRC / PKG).rglob("*.py")}


def _resolve(mod: str, is_pkg: bool, level: int, target: str | None) -> str:
    base = mod.split(".")
    if not is_pkg:
        base = base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join(base + ([target] if target else []))


def imports(mods: dict[str, Path]) -> dict[str, set[str]]:
    """Edges: module -> the package modules it imports (the longest existing prefix)."""
    edges: dict[str, set[str]] = defaultdict(set)
    for mod, path in mods.items():
        tree = parsed(path)
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(tree):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = _resolve(mod, is_pkg, node.level, node.module)
                else:
                    base = node.module or ""
                names = [base] + [f"{base}.{a.name}" for a in node.names]
            for n in names:
                if not (n == PKG or n.startswith(PKG + ".")):
                    continue
                # the longest prefix that is a module of the package
                parts = n.split(".")
                while parts and ".".join(parts) not in mods:
                    parts.pop()
                if parts:
                    t = ".".join(parts)
                    if t != mod:
                        edges[mod].add(t)
    return edges


def layer_of(mod: str) -> int:
    short = mod[len(PKG) + 1 :] if mod != PKG else ""
    best, best_len = None, -1
    for i, group in enumerate(LAYERS):
        for entry in group:
            if entry == "":
                hit = short == ""
            else:
                hit = short == entry or short.startswith(entry + ".")
            if hit and len(entry) > best_len:
                best, best_len = i, len(entry)
    if best is None:
        raise AssertionError(f"{mod} is in no layer of LAYERS")
    return best


def _cycles(edges: dict[str, set[str]], nodes: list[str]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in nodes:
        if v not in index:
            visit(v)
    return out


@pytest.fixture(scope="module")
def graph():
    mods = modules()
    # a package imports its submodules' names through its face; a submodule importing its
    # own package's face (``from . import x``) resolves to the submodule x when it exists
    return mods, imports(mods)


def test_every_module_has_a_layer(graph):
    mods, _ = graph
    for m in mods:
        layer_of(m)
    assert len(LAYERS) <= MAX_LAYERS


def test_no_import_cycle(graph):
    mods, edges = graph
    # a package's face importing its own submodules is not a cycle with them
    face_free = {
        m: {t for t in ts if not (m.startswith(t + ".") and mods[t].name == "__init__.py")}
        for m, ts in edges.items()
    }
    cycles = _cycles(face_free, sorted(mods))
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def test_no_import_back_up_a_layer(graph):
    _, edges = graph
    bad = []
    for m, ts in edges.items():
        for t in ts:
            if m.startswith(t + ".") and t != PKG:
                continue  # a module may use its own package's face? no: checked by cycles
            if layer_of(t) > layer_of(m):
                bad.append(f"{m} (layer {layer_of(m)}) -> {t} (layer {layer_of(t)})")
    assert not bad, "imports back up a layer:\n" + "\n".join(sorted(bad))


def test_no_private_name_across_modules(graph):
    """``from .x import _name`` across modules is a hidden coupling (issue 24)."""
    mods, _ = graph
    bad = []
    for mod, path in mods.items():
        tree = parsed(path)
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                base = (
                    _resolve(mod, is_pkg, node.level, node.module) if node.level else node.module
                )
                if not (base == PKG or base.startswith(PKG + ".")):
                    continue  # another package's private names are its business
                for a in node.names:
                    if f"{base}.{a.name}" in mods:
                        continue  # a submodule, not a name inside one
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        bad.append(f"{mod}: from {'.' * node.level}{node.module or ''} "
                                   f"import {a.name}")  # fmt: skip
    assert not bad, "private names imported across modules:\n" + "\n".join(sorted(bad))
