"""The API reference documents the public names: the faces' names, no private or numba module.

``make docs`` builds the reference from ``docs/_ext/wg_apigen.py``'s plan. These tests read
the package's source (the faces' ``__init__.py`` files and the modules' decorators) and
compare it with that plan, without building Sphinx: the reference may neither list a module
that no face hands on (``wetgranular.core.drive`` and its numba helpers such as ``head_row``)
nor miss a name a face hands on.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "wetgranular"
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
sys.path.append(str(Path(__file__).resolve().parents[1]))  # for _source_trees (no shadowing)
from _source_trees import tree as parsed  # noqa: E402 - each file parsed once per process

wg_apigen = pytest.importorskip("wg_apigen")

#: decorators that make a numba kernel (the package's own wrappers included)
NUMBA_DECORATOR = re.compile(r"^\s*@(numba\.)?(njit|jit|jit_inline|_jit\w*|kernel)\b", re.M)


def _source(modname: str) -> Path:
    rel = Path(*modname.split(".")[1:])
    package = SRC / rel / "__init__.py"
    return package if package.exists() else (SRC / rel).with_suffix(".py")


def _face(path: Path) -> tuple[list[str], list[str], list[tuple[str, str]]]:
    """``(__all__, lazy submodules, lazy (module, attribute))`` of an ``__init__.py``."""
    tree = parsed(path)
    names: list[str] = []
    submodules: list[str] = []
    attrs: list[tuple[str, str]] = []
    for node in tree.body:
        if isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name) and target.id == "__all__":
                    names = list(ast.literal_eval(node.value))
        value = getattr(node, "value", None)
        if isinstance(value, ast.Call) and getattr(value.func, "attr", "") == "attach":
            for kw in value.keywords:
                if kw.arg == "submodules":
                    submodules = list(ast.literal_eval(kw.value))
                if kw.arg == "submod_attrs":
                    table = ast.literal_eval(kw.value)
                    attrs = [(m, a) for m, names in table.items() for a in names]
    return names, submodules, attrs


def _handed_on() -> set[str]:
    """The modules the faces hand on, from the root down (the command line excepted)."""
    out, todo = set(), ["wetgranular"]
    while todo:
        mod = todo.pop()
        out.add(mod)
        path = _source(mod)
        if path.name != "__init__.py":
            continue
        _, submodules, _ = _face(path)
        for sub in submodules:
            if sub != "cli" and not sub.startswith("_"):
                todo.append(f"{mod}.{sub}")
    return out


@pytest.fixture(scope="module")
def plan():
    return wg_apigen.plan()


def test_the_reference_has_exactly_the_modules_the_faces_hand_on(plan):
    documented = set(plan)
    expected = _handed_on()
    assert documented == expected, (
        f"documented but not handed on by a face: {sorted(documented - expected)}; "
        f"handed on but not documented: {sorted(expected - documented)}"
    )


def test_no_private_or_numba_module_is_documented(plan):
    for mod in plan:
        assert not any(part.startswith("_") for part in mod.split(".")), mod
        assert not mod.startswith("wetgranular.cli"), mod
        text = _source(mod).read_text(encoding="utf-8")
        assert not NUMBA_DECORATOR.search(text), f"{mod} defines numba kernels"
    assert "wetgranular.core.drive" not in plan
    names = {n for entry in plan.values() for key in entry for n, _ in entry[key]}
    assert "head_row" not in names
    assert not [n for n in names if n.startswith("_") and n != "__version__"]


def test_every_name_a_face_hands_on_is_documented(plan):
    for mod in sorted(plan):
        path = _source(mod)
        if path.name != "__init__.py":
            continue
        names, submodules, attrs = _face(path)
        shown = {n for key in ("own", "elsewhere", "shadowed") for n, _ in plan[mod][key]}
        modules = {name for m, name in attrs if f"{mod}.{m}.{name}" in plan}  # model.theory
        for name in set(names) | {name for _, name in attrs}:
            if name in submodules or name in modules:
                continue  # a module with a page of its own
            assert name in shown, f"{mod}.{name} is handed on by the face but not documented"


def test_every_public_name_of_a_documented_module_is_documented(plan):
    """A leaf module's ``__all__`` (read from its source) is documented whole."""
    for mod in sorted(plan):
        path = _source(mod)
        if path.name == "__init__.py":
            continue
        tree = parsed(path)
        names = []
        for node in tree.body:
            if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
            ):
                names = list(ast.literal_eval(node.value))
        shown = {n for key in ("own", "elsewhere", "shadowed") for n, _ in plan[mod][key]}
        assert set(names) <= shown, f"{mod}: {sorted(set(names) - shown)} not documented"
