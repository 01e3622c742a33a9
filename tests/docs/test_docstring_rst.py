"""Docstrings of the public API are valid reStructuredText.

``make docs`` builds the API reference with every warning an error, so a docstring such as
``|A|`` (a substitution reference) or a table without a blank line fails the site. This test
finds those with plain docutils, quickly, so that ``make test`` catches them before a
change lands. Sphinx's roles (``:func:`` ...) are accepted as plain literals here.
"""

import copy
import functools
import importlib
import inspect
import io
import sys
import warnings
from pathlib import Path

import pytest

docutils_core = pytest.importorskip("docutils.core")
docscrape_sphinx = pytest.importorskip("numpydoc.docscrape_sphinx")
docscrape = pytest.importorskip("numpydoc.docscrape")
from docutils import io as docutils_io  # noqa: E402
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


@functools.cache
def _template():
    """numpydoc's docstring template, compiled once.

    ``docscrape_sphinx.get_doc_object`` compiles it anew (a Jinja environment of its own) for
    every object; this is its template, loaded the same way, so the text is the same.
    """
    from jinja2 import FileSystemLoader
    from jinja2.sandbox import SandboxedEnvironment

    templates = Path(docscrape_sphinx.__file__).parent / "templates"
    env = SandboxedEnvironment(loader=FileSystemLoader([str(templates)]))
    return env.get_template("numpydoc_docstring.rst")


def _rst(obj) -> str:
    """The reStructuredText that numpydoc hands to Sphinx for this object."""
    config = {**CONFIG, "template": _template()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # numpydoc: "Unknown section ..."
        if inspect.ismodule(obj):
            doc = inspect.getdoc(obj) or ""
            return str(docscrape_sphinx.SphinxDocString(doc, config=config))
        # docscrape_sphinx.get_doc_object without its per-call template compilation
        return str(
            docscrape.get_doc_object(
                obj,
                config=config,
                class_doc=docscrape_sphinx.SphinxClassDoc,
                func_doc=docscrape_sphinx.SphinxFunctionDoc,
                obj_doc=docscrape_sphinx.SphinxObjDoc,
            )
        )


#: What each docstring is parsed with (warnings and errors reported, nothing read from disk).
OVERRIDES = {
    "report_level": 2,  # warnings and errors
    "halt_level": 5,
    "file_insertion_enabled": False,
    "raw_enabled": False,
}


@functools.cache
def _settings():
    """The settings ``publish_doctree(settings_overrides=OVERRIDES)`` builds, built once.

    Building them (an option parser of every component, the config files) took a third of
    this test's time when it was done for each of the ~450 docstrings.
    """
    publisher = docutils_core.Publisher(
        reader="standalone",
        parser="restructuredtext",
        writer="null",
        source_class=docutils_io.StringInput,
        destination_class=docutils_io.NullOutput,
    )
    return publisher.get_settings(settings_overrides=OVERRIDES)


def _problems(text: str) -> str:
    errors = io.StringIO()
    settings = copy.deepcopy(_settings())  # each document gets settings of its own
    settings.warning_stream = errors
    docutils_core.publish_doctree(text, settings=settings)
    return errors.getvalue()


def test_public_docstrings_are_valid_rst():
    bad = {}
    for name, obj in _docstrings():
        found = _problems(_rst(obj))
        if found:
            bad[name] = found.strip().splitlines()[0]
    assert not bad, "\n".join(f"{k}: {v}" for k, v in bad.items())
