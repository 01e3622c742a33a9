"""Parsed source files shared by the tests that read the package's code (test-only helper).

Several test files walk the syntax trees of every module of ``src/wetgranular`` (the import
layers, the private-name rule, the cross-references of docstrings, the constants written once);
parsing the package takes about 0.6 s, so each file is read and parsed once per test process.
The trees are shared: callers only read them.

Import it with ``sys.path`` holding ``tests/`` (the suite runs with ``--import-mode=importlib``).
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path


@functools.cache
def _read(path: Path, mtime_ns: int) -> str:
    return path.read_text(encoding="utf-8")


@functools.cache
def _parse(path: Path, mtime_ns: int) -> ast.Module:
    return ast.parse(_read(path, mtime_ns))


def _key(path: Path | str) -> tuple[Path, int]:
    p = Path(path).resolve()
    return p, p.stat().st_mtime_ns  # an edited file is read again


def source(path: Path | str) -> str:
    """The text of ``path`` (UTF-8), read once per test process."""
    return _read(*_key(path))


def tree(path: Path | str) -> ast.Module:
    """The syntax tree of ``path``, parsed once per test process (do not modify it)."""
    return _parse(*_key(path))
