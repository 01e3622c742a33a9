"""Docstrings of the public API are valid reStructuredText.

``make docs`` builds the API reference with every warning an error, so a docstring such as
``|A|`` (a substitution reference) or a table without a blank line fails the site. This test
finds those with plain docutils, quickly, so that ``make test`` catches them before a
change lands. Sphinx's roles (``:func:`` ...) are accepted as plain literals here.
"""

import importlib
import inspect
import io
import sys
import warnings
from pathlib import Path

import pytest

docutils_core = pytest.importorskip("docutils.core")
docscrape_sphinx = pytest.importorskip("numpydoc.docscrape_sphinx")
from docutils import nodes  # noqa: E402
from docutils.parsers.rst import directives, roles  # noqa: E402
from docutils.parsers.rst.directives.admonitions import Note  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs" / "_ext"))
import wg_apigen  # noqa: E402

for _role in ("func", "class", "data", "mod", "meth", "attr", "obj", "exc", "doc", "ref"):
    roles.register_generic_role(_role, nodes.literal)
# what numpydoc emits for Sphinx: rubrics and autosummary tables, taken as plain notes here
for _directive in ("rubric", "autosummary", "seealso", "versionadded", "deprecated"):
    directives.register_directive(_directive, Note)

CONFIG = {"show_class_members": False, "xref_param_type": False}


def _docstrings():
    for modname, entry in wg_apigen.plan().items():
        mod = importlib.import_module(modname)
        yield modname, mod
        for name, kind in entry["own"]:
            obj = getattr(mod, name)
            if kind == "data":
                continue
            yield f"{modname}.{name}", obj
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if inspect.isfunction(member) or isinstance(member, property):
                        yield f"{modname}.{name}.{attr}", getattr(member, "fget", member)


def _rst(obj) -> str:
    """The reStructuredText that numpydoc hands to Sphinx for this object."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # numpydoc: "Unknown section ..."
        if inspect.ismodule(obj):
            doc = inspect.getdoc(obj) or ""
            return str(docscrape_sphinx.SphinxDocString(doc, config=CONFIG))
        return str(docscrape_sphinx.get_doc_object(obj, config=CONFIG))


def _problems(text: str) -> str:
    errors = io.StringIO()
    docutils_core.publish_doctree(
        text,
        settings_overrides={
            "report_level": 2,  # warnings and errors
            "halt_level": 5,
            "warning_stream": errors,
            "file_insertion_enabled": False,
            "raw_enabled": False,
        },
    )
    return errors.getvalue()


def test_public_docstrings_are_valid_rst():
    bad = {}
    for name, obj in _docstrings():
        found = _problems(_rst(obj))
        if found:
            bad[name] = found.strip().splitlines()[0]
    assert not bad, "\n".join(f"{k}: {v}" for k, v in bad.items())
