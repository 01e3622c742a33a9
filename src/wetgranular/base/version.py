"""The installed distribution's version (``wetgranular.__version__``)."""

from __future__ import annotations

from importlib import metadata

__all__ = ["__version__", "version"]


def version() -> str:
    """The installed distribution's version, ``0.0.0+unknown`` when running from a source tree."""
    try:
        return metadata.version("wetgranular")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0.0.0+unknown"


__version__ = version()
