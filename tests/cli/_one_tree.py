"""Build the app's click tree once per test session, as one real process does.

The in-process runner (``conftest.run``) and :func:`wetgranular.cli._common.modern_argv` call
``typer.main.get_command(app)`` on every command line; building the tree (35 commands,
their options and hidden aliases) takes 50-150 ms, most of the time of a table row that is
refused up front (test_bad_outputs: 27 s -> 8 s for 214 rows). A real
``wetgranular`` process builds it once. The fixture :func:`one_tree` hands every caller the
tree built for the app's current registry (rebuilt when a command or group is registered),
the same pattern as ``tests/docs/test_doc_commands.py``. Nothing of a command line's run is
stored on the tree (click makes a new context per call), so the rows check the same thing.

Use in a module: ``pytestmark = pytest.mark.usefixtures("one_tree")`` with
``from ._one_tree import one_tree  # noqa: F401``.
"""

from __future__ import annotations

import pytest
import typer.main

_BUILD = typer.main.get_command
_TREES: dict[tuple, object] = {}


def _key(app) -> tuple:
    def size(a) -> tuple:
        groups = tuple(size(g.typer_instance) for g in a.registered_groups if g.typer_instance)
        return (id(a), len(a.registered_commands), groups)

    return size(app)


def _cached(app):
    from wetgranular.cli import app as root

    if app is not root:
        return _BUILD(app)
    key = _key(app)
    if key not in _TREES:
        _TREES.clear()
        _TREES[key] = _BUILD(app)
    return _TREES[key]


@pytest.fixture
def one_tree(monkeypatch):
    """During the test, ``typer.main.get_command(app)`` returns the one tree of ``app``."""
    monkeypatch.setattr(typer.main, "get_command", _cached)
