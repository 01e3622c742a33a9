"""Sphinx extension: one API page per public module of wetgranular, from its ``__all__``.

Public modules are the ones the package's faces hand on, read from the source of each
package's ``__init__.py``: the package itself and the submodules its ``lazy_loader`` stub
loads (``lazy.attach(..., submodules=[...])``), and so on down; never a name with a leading
underscore, nor ``wetgranular.cli*`` (the command line has its own guide page, made from
``--help``). A face that lists names (``core``,
``calibration``, ``experiment``, ...) keeps its submodules private: its names are documented
on its own page (so ``wetgranular.core.drive`` and its numba helpers have no page, while the
kernels ``core`` hands on do). A module's public names are its ``__all__`` (or, without one,
the functions and classes defined in it whose names have no leading underscore).

Each name is documented once, at its home: the public module that defines it. A package
that re-exports a name (``wetgranular.periodicity`` is ``wetgranular.model.point.periodicity``)
lists it with a link to its home page. Functions and classes get a page of their own
(autosummary stubs, ``docs/_templates/autosummary``); data (``__version__``, tables of
constants) is documented on the module page.

At the end of reading, every public name must be a documented Python object: a name that
is missing is a warning, so the ``-W`` build fails (the API reference cannot silently lose a
name).
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import pkgutil
import shutil
import types
from pathlib import Path
from typing import Any

from sphinx.errors import PycodeError
from sphinx.pycode import ModuleAnalyzer
from sphinx.util import logging

logger = logging.getLogger(__name__)

PACKAGE = "wetgranular"
EXCLUDE_PREFIXES = ("wetgranular.cli",)
OUT = "api/generated"


def face_of(modname: str) -> tuple[list[str] | None, list[str]]:
    """``(__all__, lazy submodules)`` of a package, read from its ``__init__.py`` (no import).

    ``__all__`` is None when the file assigns no list of strings to it; the lazy submodules
    are the ``submodules=`` of a ``lazy.attach`` call (empty without one).
    """
    spec = importlib.util.find_spec(modname)
    if spec is None or not spec.origin or spec.submodule_search_locations is None:
        return None, []
    tree = ast.parse(Path(spec.origin).read_text(encoding="utf-8"))
    names: list[str] | None = None
    lazy: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(x, ast.Name) and x.id == "__all__" for x in targets):
                if isinstance(node.value, ast.List | ast.Tuple):
                    names = [ast.literal_eval(e) for e in node.value.elts]
        if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "attach":
            for kw in node.keywords:
                if kw.arg == "submodules":
                    lazy = list(ast.literal_eval(kw.value))
    return names, lazy


def public_modules() -> list[str]:
    """Names of the public modules, the package first, then sorted."""
    found: list[str] = []

    def visit(modname: str) -> None:
        found.append(modname)
        spec = importlib.util.find_spec(modname)
        if spec is None or spec.submodule_search_locations is None:
            return
        children = {info.name for info in pkgutil.iter_modules(spec.submodule_search_locations)}
        # a name of ``__all__`` may be a function named like a submodule (``dem.compare``):
        # only the lazy stub's submodules are modules handed on
        _, lazy = face_of(modname)
        for child in sorted(set(lazy) & children):
            full = f"{modname}.{child}"
            if child.startswith("_") or full.startswith(EXCLUDE_PREFIXES):
                continue
            visit(full)

    visit(PACKAGE)
    return [found[0]] + sorted(found[1:])


def public_names(modname: str) -> list[str]:
    """The public names of one module (its ``__all__``, else what it defines)."""
    mod = importlib.import_module(modname)
    names = getattr(mod, "__all__", None)
    if names is not None:
        return list(names)
    return sorted(
        k
        for k, v in vars(mod).items()
        if not k.startswith("_")
        and (inspect.isfunction(v) or inspect.isclass(v))
        and getattr(v, "__module__", None) == modname
    )


def _home(obj: Any, modname: str, modules: set[str]) -> str:
    """The public module that documents ``obj`` (its defining module when that is public)."""
    home = getattr(obj, "__module__", None)
    if isinstance(home, str) and home in modules and home != modname:
        qual = getattr(obj, "__qualname__", getattr(obj, "__name__", ""))
        if "." not in qual and qual in public_names(home):
            return home
    return modname


def _kind(obj: Any) -> str:
    """``class``, ``function`` (also numba dispatchers) or ``data`` (type aliases too)."""
    if isinstance(obj, types.GenericAlias):
        return "data"
    if inspect.isclass(obj):
        return "class"
    if inspect.isroutine(obj) or hasattr(obj, "py_func"):
        return "function"
    return "data"


def plan() -> dict[str, dict[str, list[tuple[str, str]]]]:
    """Per module: ``own`` (name, kind) documented here and ``elsewhere`` (name, target)."""
    mods = public_modules()
    modset = set(mods)
    out: dict[str, dict[str, list[tuple[str, str]]]] = {}
    for modname in mods:
        mod = importlib.import_module(modname)
        own: list[tuple[str, str]] = []
        elsewhere: list[tuple[str, str]] = []
        shadowed: list[tuple[str, str]] = []
        spec = importlib.util.find_spec(modname)
        children = (
            {i.name for i in pkgutil.iter_modules(spec.submodule_search_locations)}
            if spec is not None and spec.submodule_search_locations is not None
            else set()
        )
        lazy = set(face_of(modname)[1])
        for name in public_names(modname):
            obj = getattr(mod, name)
            if name in children and name not in lazy:
                # a function named like its package's submodule (``dem.compare``): once the
                # submodule is imported, the package's attribute is the module, so the name
                # is documented with its defining module spelled out (``module::name``)
                if inspect.ismodule(obj):
                    obj = getattr(obj, name)
                shadowed.append((name, f"{obj.__module__}::{obj.__qualname__}"))
                continue
            if inspect.ismodule(obj):  # a subpackage in __all__: it has a page of its own
                continue
            kind = _kind(obj)
            home = _home(obj, modname, modset) if kind != "data" else modname
            if home == modname:
                own.append((name, kind))
            else:
                qual = getattr(obj, "__qualname__", obj.__name__)
                elsewhere.append((name, f"{home}.{qual}"))
        out[modname] = {"own": own, "elsewhere": elsewhere, "shadowed": shadowed}
    return out


def _page(modname: str, entry: dict[str, list[tuple[str, str]]], children: list[str]) -> str:
    lines = [modname, "=" * len(modname), "", f".. automodule:: {modname}", ""]
    lines += [f".. currentmodule:: {modname}", ""]
    for kind, title in (("class", "Classes"), ("function", "Functions")):
        names = [n for n, k in entry["own"] if k == kind]
        if names:
            lines += [f".. rubric:: {title}", "", ".. autosummary::", "   :toctree: .", ""]
            lines += [f"   {n}" for n in names] + [""]
    if entry.get("shadowed"):
        lines += [".. rubric:: Named like a module", ""]
        for _, explicit in entry["shadowed"]:
            lines += [f".. autofunction:: {explicit}", ""]
    data = [n for n, k in entry["own"] if k == "data"]
    if data:
        mod = importlib.import_module(modname)
        try:
            attr_docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except PycodeError:
            attr_docs = {}
        lines += [".. rubric:: Data", ""]
        for n in data:
            obj = getattr(mod, n)
            if isinstance(obj, types.GenericAlias):  # a type alias: autodoc cannot sign it
                doc = [line for line in attr_docs.get(("", n), []) if line.strip()]
                lines += [f".. py:data:: {n}", ""] + [f"   {line}" for line in doc]
                lines += ["", f"   Type alias of ``{obj!r}``.", ""]
                continue
            if ("", n) in attr_docs:  # documented with a #: comment: autodoc shows it
                lines += [f".. autodata:: {n}", "   :no-value:", ""]
                continue
            # otherwise its value (autodoc would show the docstring of its type)
            value = repr(obj)
            if len(value) > 300:
                value = f"{type(obj).__name__} of {len(obj)} items (see the source)."
            lines += [f".. py:data:: {n}", "", "   .. code-block:: text", ""]
            lines += [f"      {line}" for line in value.splitlines()] + [""]
    if entry["elsewhere"]:
        lines += [
            ".. rubric:: Also available here",
            "",
            "Imported into this module and documented where they are defined:",
            "",
        ]
        lines += [f"- :obj:`{name} <{target}>`" for name, target in entry["elsewhere"]] + [""]
    if children:
        lines += [".. rubric:: Modules", "", ".. toctree::", "   :maxdepth: 1", ""]
        lines += [f"   {c}" for c in children] + [""]
    return "\n".join(lines)


def generate(app, config=None) -> None:
    """Write ``docs/api/generated/<module>.rst`` for every public module."""
    out = Path(app.srcdir) / OUT
    # start clean: stubs of renamed or removed names would be orphan pages (a warning)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    p = plan()
    for modname, entry in p.items():
        depth = modname.count(".")
        children = [m for m in p if m.startswith(modname + ".") and m.count(".") == depth + 1]
        text = _page(modname, entry, children)
        (out / f"{modname}.rst").write_text(text)


def check(app, env) -> None:
    """Warn about every public name that is not a documented Python object."""
    p = plan()
    objects = env.get_domain("py").objects
    for modname, entry in p.items():
        if modname not in objects:
            logger.warning(f"API reference: module {modname} is not documented")
        for name, _ in entry["own"]:
            if f"{modname}.{name}" not in objects:
                logger.warning(f"API reference: {modname}.{name} is not documented")
        for name, target in entry["elsewhere"]:
            if target not in objects:
                logger.warning(f"API reference: {modname}.{name} ({target}) is not documented")
        for name, explicit in entry.get("shadowed", []):
            if explicit.replace("::", ".") not in objects:
                logger.warning(f"API reference: {modname}.{name} ({explicit}) is not documented")


def setup(app):
    """Register the generator (before Sphinx looks for source files) and the final check."""
    app.connect("config-inited", generate)
    app.connect("env-updated", check)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
